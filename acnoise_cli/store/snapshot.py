"""Checkpoints of live objects as plain arrays + JSON: no pickle, so loading runs no code.

`capture(obj)` walks an object's attributes: numpy arrays become named arrays, numbers,
strings and lists of them go to JSON, np.random.Generators are saved by their bit
generator's state, and nested objects are walked in turn. `restore(obj, ...)` writes the
values back in place (arrays with `[...] =`, so views into shared buffers stay views).

Each file carries a SHA-256 of its contents, and saving keeps the one it replaces beside it
(`previous(path)`), so a file damaged on disk is detected and an older good one remains.
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import zipfile
from pathlib import Path

import numpy as np

from acnoise_cli.store.files import atomic_write_bytes

_SCALARS = (bool, int, float, str, type(None))


def _is_plain(value) -> bool:
    if isinstance(value, _SCALARS):
        return True
    if isinstance(value, list | tuple):
        return all(_is_plain(v) for v in value)
    return isinstance(value, dict) and all(_is_plain(v) for v in value.values())


def _is_frozen(obj) -> bool:
    """Frozen dataclasses (setups, layouts) are configuration, not state: never rewritten."""
    params = getattr(type(obj), "__dataclass_params__", None)
    return params is not None and params.frozen


def _walk(obj, prefix: str, arrays: dict, plain: dict, seen: set) -> None:
    if id(obj) in seen or _is_frozen(obj):
        return
    seen.add(id(obj))
    if hasattr(obj, "snapshot_state"):  # objects whose state lives outside Python attributes
        own_arrays, own_plain = obj.snapshot_state()
        arrays.update({f"{prefix}{k}": v for k, v in own_arrays.items()})
        plain[f"{prefix}__own__"] = own_plain
        return
    if isinstance(obj, dict):
        items = obj.items()
    else:
        items = vars(obj).items() if hasattr(obj, "__dict__") else enumerate(obj)
    for name, value in items:
        key = f"{prefix}{name}"
        if isinstance(value, np.ndarray):
            arrays[key] = value.copy()
        elif isinstance(value, np.random.Generator):
            plain[key] = {"__rng__": value.bit_generator.state}
        elif isinstance(value, np.generic):
            plain[key] = value.item()
        elif _is_plain(value):
            plain[key] = value
        elif isinstance(value, list | tuple | dict) or hasattr(value, "__dict__"):
            _walk(value, f"{key}.", arrays, plain, seen)


def capture(obj) -> tuple[dict[str, np.ndarray], dict[str, object]]:
    """(arrays, plain values) describing everything mutable in obj, keyed by attribute path."""
    arrays: dict[str, np.ndarray] = {}
    plain: dict[str, object] = {}
    _walk(obj, "", arrays, plain, set())
    return arrays, plain


def _resolve(obj, path: str):
    *parents, last = path.split(".")
    for part in parents:
        obj = _get(obj, part)
    return obj, last


def _assign(parent, name: str, value) -> None:
    if isinstance(parent, list):
        parent[int(name)] = value
    elif isinstance(parent, dict):
        parent[name] = value
    elif not isinstance(parent, tuple):
        setattr(parent, name, value)


def _get(parent, name: str):
    if isinstance(parent, dict):
        return parent[name]
    return parent[int(name)] if isinstance(parent, list | tuple) else getattr(parent, name)


def _restore_own(obj, arrays: dict, plain: dict) -> tuple[dict, dict]:
    """Hand snapshot_state objects their entries back; return the rest."""
    owners = {k[: -len("__own__")]: v for k, v in plain.items() if k.endswith("__own__")}
    for prefix, own_plain in owners.items():
        target = obj
        if prefix:
            parent, name = _resolve(obj, prefix[:-1])
            target = _get(parent, name)
        own = {k[len(prefix):]: v for k, v in arrays.items() if k.startswith(prefix)
               and "." not in k[len(prefix):]}
        target.restore_state(own, own_plain)
    rest_arrays = {k: v for k, v in arrays.items()
                   if not any(k.startswith(p) and "." not in k[len(p):] for p in owners)}
    rest_plain = {k: v for k, v in plain.items() if not k.endswith("__own__")}
    return rest_arrays, rest_plain


def restore(obj, arrays: dict[str, np.ndarray], plain: dict[str, object]) -> None:
    """Put captured values back into obj (same structure as when captured)."""
    arrays, plain = _restore_own(obj, arrays, plain)
    for key, value in arrays.items():
        parent, name = _resolve(obj, key)
        current = _get(parent, name)
        if isinstance(current, np.ndarray) and current.shape == value.shape:
            current[...] = value
        else:
            _assign(parent, name, value.copy())
    for key, value in plain.items():
        parent, name = _resolve(obj, key)
        if isinstance(value, dict) and "__rng__" in value:
            _get(parent, name).bit_generator.state = value["__rng__"]
        elif isinstance(value, list):  # JSON turned tuples into lists; give back the type
            current = _get(parent, name)
            _assign(parent, name, tuple(value) if isinstance(current, tuple) else list(value))
        else:
            _assign(parent, name, value)


class CorruptSnapshot(Exception):
    """A snapshot file that cannot be read, or whose contents fail its checksum."""


def previous(path: Path) -> Path:
    """Where save() keeps the snapshot it replaced."""
    path = Path(path)
    return path.with_name(path.name + ".prev")


def _checksum(payload: dict[str, np.ndarray]) -> str:
    digest = hashlib.sha256()
    for key in sorted(payload):
        value = np.ascontiguousarray(payload[key])
        digest.update(f"{key}|{value.dtype.str}|{value.shape}|".encode())
        digest.update(value.tobytes())
    return digest.hexdigest()


def save(path: Path, obj, extra: dict | None = None) -> None:
    """Write obj's snapshot to path (.npz: arrays, one JSON string, their checksum), keeping
    the file it replaces as previous(path). Each rename is atomic: a crash at any point
    leaves at least one complete snapshot."""
    path = Path(path)
    arrays, plain = capture(obj)
    payload = {f"a/{k}": v for k, v in arrays.items()}
    payload["__plain__"] = np.array(json.dumps({"values": plain, "extra": extra or {}}))
    payload["__checksum__"] = np.array(_checksum(payload))
    buffer = io.BytesIO()
    np.savez(buffer, **payload)
    if path.exists():
        os.replace(path, previous(path))
    atomic_write_bytes(path, buffer.getvalue())


def load(path: Path) -> tuple[dict[str, np.ndarray], dict[str, object], dict]:
    """(arrays, plain values, extra) from a snapshot file; never unpickles.

    Raises CorruptSnapshot if the file is unreadable or fails its checksum (files written
    before checksums existed are taken as they are).
    """
    try:
        with np.load(Path(path), allow_pickle=False) as data:
            payload = {k: data[k] for k in data.files}
        stored = payload.pop("__checksum__", None)
        meta = json.loads(str(payload["__plain__"]))
    except (OSError, ValueError, EOFError, KeyError, zipfile.BadZipFile) as err:
        raise CorruptSnapshot(f"unreadable ({type(err).__name__})") from None
    if stored is not None and str(stored) != _checksum(payload):
        raise CorruptSnapshot("its checksum does not match its contents")
    arrays = {k[2:]: v for k, v in payload.items() if k.startswith("a/")}
    return arrays, meta["values"], meta["extra"]
