"""One independent random stream per env row: the rule noise processes and envs share."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


def row_generators(rngs: object, n_rows: int, name: str = "rngs") -> list[np.random.Generator]:
    """n_rows Generators: a sequence of exactly that many, or one Generator to spawn from."""
    if isinstance(rngs, np.random.Generator):
        return list(rngs.spawn(n_rows))
    if not isinstance(rngs, Sequence) or len(rngs) != n_rows:
        size = len(rngs) if isinstance(rngs, Sequence) else type(rngs).__name__
        raise ValueError(f"{name}={size} is invalid; expected a numpy Generator or a sequence "
                         f"of {n_rows} Generators")
    for k, rng in enumerate(rngs):
        if not isinstance(rng, np.random.Generator):
            raise ValueError(f"{name}[{k}] has type {type(rng).__name__}; "
                             "expected numpy.random.Generator")
    return list(rngs)
