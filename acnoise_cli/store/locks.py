"""Per-seed locks: two processes never train the same seed of one configuration at once."""

from __future__ import annotations

import fcntl
import os
import socket
from contextlib import contextmanager
from pathlib import Path

from acnoise_cli.core.errors import UserError


@contextmanager
def seed_locks(base: Path, seeds: list[int]):
    """Exclusive use of some seeds of one configuration: a second process that wants any of
    them gets a clear error, while other seeds of the same configuration can train beside
    (reproduce splits an arm's seeds over idle cores).

    The locks are the OS's (flock): they go with their holder, so a killed or preempted run
    never leaves one behind, whether it is not yet reaped or was on another host.
    """
    base.mkdir(parents=True, exist_ok=True)
    held: list[tuple[Path, int]] = []
    try:
        for seed in sorted(set(seeds)):  # one order for every process: no lock cycles
            lock = base / f".lock-seed{seed}"
            held.append((lock, _take_lock(base, lock)))
        yield
    finally:
        for lock, fd in reversed(held):
            lock.unlink(missing_ok=True)  # before the unlock: see _take_lock
            os.close(fd)


def _take_lock(base: Path, lock: Path) -> int:
    """Lock `lock` (made if missing) and write its holder into it; the open descriptor."""
    while True:
        fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            holder = os.read(fd, 200).decode(errors="replace").strip() or "another process"
            os.close(fd)
            raise UserError(f"{base} is in use by {holder}; wait for it to finish") from None
        if _same_file(fd, lock):
            break
        os.close(fd)  # locked a file its holder had just removed: take the new one
    os.ftruncate(fd, 0)
    os.write(fd, f"process {os.getpid()} on {socket.gethostname()}\n".encode())
    return fd


def _same_file(fd: int, path: Path) -> bool:
    try:
        return os.path.samestat(os.fstat(fd), os.stat(path))
    except FileNotFoundError:
        return False
