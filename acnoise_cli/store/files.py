"""Writes that readers never see half done, and an early check that a directory is writable."""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path

from acnoise_cli.core.errors import UserError


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write via a temp file in the same directory and rename: readers never see half a file."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def atomic_write_text(path: Path, text: str) -> None:
    atomic_write_bytes(path, text.encode())


def check_writable(root: Path, name: str = "results_dir") -> None:
    """A clear error now, rather than a traceback mid-run, if the directory `root` (given
    as `name`) cannot be made or written. It leaves no trace: directories it had to make
    for the test are removed again, so bad input found later still changes nothing."""
    root = Path(root)
    missing = [p for p in (root, *root.parents) if not p.exists()]
    try:
        root.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=root, prefix=".write-test-"):
            pass
    except OSError as err:
        raise UserError(f"{name}={root} is not writable: {err.strerror}") from None
    finally:
        for made in missing:  # deepest first
            with contextlib.suppress(OSError):
                made.rmdir()
