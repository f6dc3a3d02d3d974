"""The noise processes' common base: stationary σ, one generator per env row, power from the
correlation sum; and the law of motion of a finite noise state (StateFilter)."""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from acnoise_cli.core.checks import number
from acnoise_cli.core.seeding import row_generators

RngLike = np.random.Generator | Sequence[np.random.Generator]

@dataclass(frozen=True)
class StateFilter:
    """How a noise process with a finite state z (S components per action dimension, each
    dimension alike and independent) moves: with ζ_t the fresh draw of step t,

        ξ_t = C·z_t + ζ_t,    z_{t+1} = A z_t + B ζ_t,

    and `state()`'s features are z ÷ `scale`. A (S, S), B (S,), C (S,): arrays here, tensors
    of the same values in a torch learner."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    scale: float

    @property
    def size(self) -> int:
        """S, the state components per action dimension."""
        return self.C.shape[0]

    def sparse_transition(self) -> tuple[np.ndarray, np.ndarray]:
        """(source, coef), each (S,), with A z = z[source] · coef: every noise kind's A has
        one entry per row at most (a shift, or α), which keeps the learners' recursions
        elementwise. ValueError for an A that has more."""
        A = np.asarray(self.A, dtype=float)
        if not ((A != 0).sum(axis=1) <= 1).all():
            raise ValueError("noise_filter: a state transition with one entry per row at most "
                             "is expected")
        source = np.abs(A).argmax(axis=1)
        return source, A[np.arange(len(A)), source]


class _RowNormals:
    """Standard-normal vectors, one pair of independent streams per row, drawn in blocks.

    Steps draw for every row at once, so they share one block position (a cheap slice);
    resets draw for some rows only, from each row's second stream. Both depend on nothing
    but the row's own generator, which is what keeps a seed's numbers batch-independent.
    """

    def __init__(self, rngs: list[np.random.Generator], dim: int, block: int = 256):
        pairs = [rng.spawn(2) for rng in rngs]
        self._step_rngs = [p[0] for p in pairs]
        self._reset_rngs = [p[1] for p in pairs]
        self._dim, self._block = dim, block
        self._buf = np.empty((len(rngs), block, dim))
        self._pos = block  # the block starts used up

    def step(self) -> np.ndarray:
        """The next vector of every row: (n_rows, dim)."""
        self.block()
        self._pos += 1
        return self._buf[:, self._pos - 1]

    def block(self) -> tuple[np.ndarray, int]:
        """(buffer (n_rows, block, dim), position of the next unused vector), refilled first
        if used up; a caller that reads k vectors from there calls skip(k)."""
        if self._pos == self._block:
            for r, rng in enumerate(self._step_rngs):
                self._buf[r] = rng.standard_normal((self._block, self._dim))
            self._pos = 0
        return self._buf, self._pos

    def skip(self, count: int) -> None:
        self._pos += count

    def for_reset(self, rows: np.ndarray, count: int) -> np.ndarray:
        """`count` fresh vectors for each row in `rows`: (len(rows), count, dim)."""
        out = np.empty((len(rows), count, self._dim))
        for i, r in enumerate(rows):
            out[i] = self._reset_rngs[r].standard_normal((count, self._dim))
        return out


class NoiseProcess(ABC):
    """A stationary zero-mean Gaussian process, one independent copy per env row."""

    kind: str = ""
    # What a user sets for this kind besides σ (policy.<name>); M comes from the timescale
    # rules, and dt from the control step (`params_at`).
    parameters: tuple[str, ...] = ()
    sampled_at_dt: bool = False  # True where the per-step law depends on the control step

    @classmethod
    def params_at(cls, params: dict, dt: float) -> dict:
        """The constructor's parameters at control step dt: dt added where the kind needs it."""
        return {**params, "dt": dt} if cls.sampled_at_dt else dict(params)

    @classmethod
    def unit_power(cls, params: dict, dt: float) -> float:
        """P_ξ per dimension at σ = 1. Power is linear in σ², so σ = √(P / unit_power) meets a
        power P; it is a property of the process, so any generator serves the probe."""
        probe = cls(sigma=1.0, shape=(1, 1), rng=np.random.default_rng(0),
                    **cls.params_at(params, dt))
        return probe.power(dt)

    def __init__(self, sigma: float, shape: tuple[int, int], rng: RngLike):
        number("sigma", float(sigma), minimum=0, strict=False)
        n_envs, action_dim = shape
        if n_envs < 1 or action_dim < 1:
            raise ValueError(f"shape={shape!r} is invalid; expected (n_envs ≥ 1, action_dim ≥ 1)")
        self.sigma = float(sigma)
        self.shape = (int(n_envs), int(action_dim))
        self._rngs = row_generators(rng, self.shape[0], name="rng")
        self._all_rows = np.arange(self.shape[0])

    def reseed(self, rng: RngLike) -> None:
        """New generators for every row, then a reset: from here on, the numbers of a process
        newly made with this rng (what gymnasium's reset(seed=...) promises)."""
        self._rngs = row_generators(rng, self.shape[0], name="rng")
        self._new_streams()
        self.reset()

    def _new_streams(self) -> None:  # noqa: B027 - a hook: most kinds draw from _rngs directly
        """Rebuild whatever draws from self._rngs (nothing, unless a subclass buffers)."""

    @abstractmethod
    def sample(self) -> np.ndarray:
        """The next ξ_t of every env: (n_envs, action_dim)."""

    @abstractmethod
    def reset(self, mask: np.ndarray | None = None) -> None:
        """Restart the envs where mask is True (all if None); their next ξ is stationary."""

    @abstractmethod
    def correlation_sum(self) -> float:
        """Σ_k ρ_k over all lags k ∈ ℤ of the per-step autocorrelation."""

    def correlation_time(self, dt: float) -> float:
        """τ = δ Σ_k ρ_k in seconds, the integrated autocorrelation time: P_ξ = σ²τ."""
        number("dt", float(dt), minimum=0)
        return dt * self.correlation_sum()

    def power(self, dt: float) -> float:
        """P_ξ per dimension when each ξ_t is held for dt seconds (eq. 11)."""
        number("dt", float(dt), minimum=0)
        return dt * self.sigma**2 * self.correlation_sum()

    # A process with a finite state splits the next ξ_t into a part its state predicts and
    # a fresh draw independent of everything before; an agent may condition on the state
    # (the trainer, with algo.density=conditional). Processes without one keep these defaults.
    has_state = False
    # True where the state is the last step's noise alone (A = B Cᵀ in `state_filter`): one
    # step back recovers it under any policy means, which ACER's history score needs.
    state_is_last_noise = False

    @property
    def state_size(self) -> int:
        """State features per row."""
        from acnoise_cli.core.noise import NOISE_KINDS  # the registry lists every kind

        raise ValueError(f"{self.kind} noise has no finite state to condition on; valid: "
                         f"{', '.join(k for k, c in NOISE_KINDS.items() if c.has_state)}")

    def state(self) -> tuple[np.ndarray, np.ndarray]:
        """(features (n_envs, state_size), each of unit variance; E[next ξ | state])."""
        raise NotImplementedError

    def fresh_std(self) -> float:
        """Std of the next ξ_t less its predicted part, per dimension."""
        raise NotImplementedError

    def state_filter(self) -> StateFilter:
        """The state's linear law of motion, in the units of `state()`'s features."""
        raise NotImplementedError

    def _rows(self, mask: np.ndarray | None) -> np.ndarray:
        if mask is None:
            return self._all_rows
        mask = np.asarray(mask, dtype=bool)
        if mask.shape != (self.shape[0],):
            raise ValueError(f"mask has shape {mask.shape}; expected ({self.shape[0]},)")
        return np.flatnonzero(mask)

    def _params(self) -> str:
        return ""

    def __repr__(self) -> str:
        extra = self._params()
        return f"{type(self).__name__}(sigma={self.sigma:g}{extra}, shape={self.shape})"
