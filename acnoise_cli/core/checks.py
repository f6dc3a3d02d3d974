"""The one validator of single values: a bad one raises `InvalidValue` naming it and what
would be valid.

`InvalidValue` is a `UserError` (one line, exit 2, when it reaches the command line) and a
`ValueError` (so a layer that adds context, such as `task=cartpole: ...`, catches it as any
other bad-value error).
"""

from __future__ import annotations

import math

import numpy as np

from acnoise_cli.core.errors import UserError


class InvalidValue(UserError, ValueError):
    """A single bad value; the message names it and the valid range."""


def _is_number(value: object) -> bool:
    return (isinstance(value, int | float | np.integer | np.floating)
            and not isinstance(value, bool | np.bool_))


def number(name: str, value: object, *, minimum: float | None = None, strict: bool = True,
           below: float | None = None, allow_none: bool = False) -> float | None:
    """`value` as a finite float (> minimum, or ≥ it if not strict; < below), else
    InvalidValue."""
    if value is None and allow_none:
        return None
    bound = "" if minimum is None else f" {'>' if strict else '≥'} {minimum:g}"
    bound += "" if below is None else f"{' and' if bound else ''} < {below:g}"
    valid = f"expected a number{bound}"
    if not _is_number(value):
        raise InvalidValue(f"{name}={value!r} is not a number; {valid}")
    x = float(value)
    too_small = minimum is not None and (x <= minimum if strict else x < minimum)
    too_big = below is not None and x >= below
    if not math.isfinite(x) or too_small or too_big:
        raise InvalidValue(f"{name}={value!r} is invalid; {valid}")
    return x


def whole(name: str, value: object, *, minimum: int = 1, allow_none: bool = False) -> int | None:
    """`value` as an int ≥ minimum, else InvalidValue."""
    if value is None and allow_none:
        return None
    if not _is_number(value) or int(value) != value:
        raise InvalidValue(f"{name}={value!r} is not a whole number; "
                           f"expected an integer ≥ {minimum}")
    if value < minimum:
        raise InvalidValue(f"{name}={value!r} is invalid; expected an integer ≥ {minimum}")
    return int(value)


def one_of(name: str, value: object, valid) -> object:
    """`value` if it is among `valid`, else InvalidValue listing them."""
    if value not in valid:
        raise InvalidValue(f"{name}={value!r} is invalid; valid: {', '.join(map(str, valid))}")
    return value


def require(ok: bool, message: str) -> None:
    """InvalidValue(message) unless ok: for a condition that ties several values together."""
    if not ok:
        raise InvalidValue(message)


def whole_multiple(name: str, value: float, base_name: str, base: float,
                   rtol: float = 1e-9) -> int:
    """value / base as an int ≥ 1, else InvalidValue naming the nearest valid values."""
    number(name, value, minimum=0)
    ratio = value / base
    k = round(ratio)
    if k >= 1 and abs(ratio - k) <= rtol * max(ratio, 1.0):
        return k
    options = [f"{name}={j * base:.10g}" for j in (math.floor(ratio), math.ceil(ratio)) if j >= 1]
    raise InvalidValue(f"{name}={value:g} is not a whole multiple of {base_name}={base:g}; "
                       f"nearest valid: {' or '.join(dict.fromkeys(options))}")
