"""Exploration-noise processes ξ_t, vectorised over environments.

Every process has a stationary std ``sigma`` per dimension, a shape ``(n_envs, action_dim)``
and explicit random generators: one per env row, so that row k's noise depends only on its
own generator (a seed run alone gives the same noise as in a batch of seeds).

    noise = MovingAverageNoise(sigma=2.0, M=10, shape=(8, 1), rng=np.random.default_rng(0))
    xi = noise.sample()          # (8, 1), the next ξ_t of every env
    noise.reset(done)            # restart some envs; their next ξ is already stationary
    noise.power(dt=0.01)         # P_ξ per dimension (paper eq. 11, 15)

Power is the same for every kind: P_ξ = δ σ² Σ_k ρ_k, ρ the autocorrelation of the step
sequence, so each class only states its correlation sum.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .seeding import row_generators

RngLike = np.random.Generator | Sequence[np.random.Generator]

__all__ = [
    "AR1Noise",
    "ColoredNoise",
    "MovingAverageNoise",
    "NOISE_KINDS",
    "NoiseProcess",
    "OUNoise",
    "StateFilter",
    "WhiteNoise",
    "make_noise",
    "noise_at_power",
    "params_for_correlation_time",
]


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


def _check_positive(name: str, value: float, *, allow_zero: bool = False) -> None:
    bad = value < 0 if allow_zero else value <= 0
    if not math.isfinite(value) or bad:
        valid = "a finite number ≥ 0" if allow_zero else "a finite number > 0"
        raise ValueError(f"{name}={value!r} is invalid; expected {valid}")


class NoiseProcess(ABC):
    """A stationary zero-mean Gaussian process, one independent copy per env row."""

    kind: str = ""

    def __init__(self, sigma: float, shape: tuple[int, int], rng: RngLike):
        _check_positive("sigma", float(sigma), allow_zero=True)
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
        _check_positive("dt", float(dt))
        return dt * self.correlation_sum()

    def power(self, dt: float) -> float:
        """P_ξ per dimension when each ξ_t is held for dt seconds (eq. 11)."""
        _check_positive("dt", float(dt))
        return dt * self.sigma**2 * self.correlation_sum()

    # A process with a finite state splits the next ξ_t into a part its state predicts and
    # a fresh draw independent of everything before; an agent may condition on the state
    # (runner: algo.density=conditional). Processes without one keep these defaults.
    has_state = False

    @property
    def state_size(self) -> int:
        """State features per row."""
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


class MovingAverageNoise(NoiseProcess):
    """ξ_t = Σ_{j<M} ζ_{t−j}, ζ ~ N(0, σ²/M) i.i.d. (eq. 4–5); M = 1 is white noise."""

    kind = "moving_average"
    has_state = True

    def __init__(self, sigma: float, M: int, shape: tuple[int, int], rng: RngLike):
        if isinstance(M, bool) or int(M) != M or M < 1:
            raise ValueError(f"M={M!r} is invalid; expected a whole number ≥ 1")
        super().__init__(sigma, shape, rng)
        self.M = int(M)
        # The M−1 most recent ζ of each row, scaled; ξ_t adds the fresh ζ_t to their sum.
        self._past = np.zeros((self.shape[0], self.M - 1, self.shape[1]))
        self._new_streams()
        self.reset()

    def _new_streams(self) -> None:
        self._normals = _RowNormals(self._rngs, self.shape[1])
        self._oldest = 0  # ring-buffer slot that the next ζ_t overwrites (shared by all rows)

    def reset(self, mask: np.ndarray | None = None) -> None:
        # Fresh ζ's, never zeros: a zero buffer would make the first M−1 actions too quiet.
        rows = self._rows(mask)
        if self.M > 1 and rows.size:
            self._past[rows] = self._zeta_scale() * self._normals.for_reset(rows, self.M - 1)

    def sample(self) -> np.ndarray:
        zeta = self._zeta_scale() * self._normals.step()
        if self.M == 1:
            return zeta
        xi = zeta + self._past.sum(axis=1)
        self._past[:, self._oldest] = zeta
        self._oldest = (self._oldest + 1) % (self.M - 1)
        return xi

    def correlation_sum(self) -> float:
        return float(self.M)  # ρ_k = (M − |k|)/M for |k| < M

    @property
    def state_size(self) -> int:
        return (self.M - 1) * self.shape[1]

    def state(self) -> tuple[np.ndarray, np.ndarray]:
        """The M − 1 past ζ oldest first, ÷ their std, flattened per row; and their sum."""
        oldest_first = np.roll(self._past, -self._oldest, axis=1) if self.M > 1 else self._past
        scale = self._zeta_scale()
        features = oldest_first.reshape(self.shape[0], -1) * (1 / scale if scale else 0.0)
        return features, self._past.sum(axis=1)

    def fresh_std(self) -> float:
        return self._zeta_scale()

    def state_filter(self) -> StateFilter:
        # Oldest first: z = (ζ_{t−M+1}, …, ζ_{t−1}) shifts by one, and ζ_t enters last.
        size = self.M - 1
        return StateFilter(A=np.eye(size, k=1), B=np.eye(size)[-1] if size else np.zeros(0),
                           C=np.ones(size), scale=self._zeta_scale())

    def stream(self) -> tuple[np.ndarray, int, np.ndarray, int, float]:
        """What a compiled loop needs to draw the next samples itself (`fused_loop`):
        (unit normals (n, block, dim), next position, past ζ (n, M−1, dim), next ring slot,
        ζ scale). After drawing k samples it calls `advance(k)`."""
        normals, pos = self._normals.block()
        return normals, pos, self._past, self._oldest, self._zeta_scale()

    def advance(self, count: int) -> None:
        """Account for `count` samples drawn by a compiled loop from `stream()`."""
        self._normals.skip(count)
        if self.M > 1:
            self._oldest = (self._oldest + count) % (self.M - 1)

    def _zeta_scale(self) -> float:
        return self.sigma / math.sqrt(self.M)

    def _params(self) -> str:
        return f", M={self.M}"


class WhiteNoise(MovingAverageNoise):
    """Independent N(0, σ²) at every step: the ordinary Gaussian policy's noise."""

    kind = "white"

    def __init__(self, sigma: float, shape: tuple[int, int], rng: RngLike):
        super().__init__(sigma, 1, shape, rng)

    def _params(self) -> str:
        return ""


class AR1Noise(NoiseProcess):
    """ξ_t = α ξ_{t−1} + √(1−α²) σ ε_t, as in ACERAC; stationary std σ for any α ∈ [0, 1)."""

    kind = "ar1"
    has_state = True

    def __init__(self, sigma: float, alpha: float, shape: tuple[int, int], rng: RngLike):
        if not 0.0 <= alpha < 1.0:
            raise ValueError(f"alpha={alpha!r} is invalid; expected 0 ≤ alpha < 1")
        super().__init__(sigma, shape, rng)
        self.alpha = float(alpha)
        self._prev = np.zeros(self.shape)
        self._new_streams()
        self.reset()

    def _new_streams(self) -> None:
        self._normals = _RowNormals(self._rngs, self.shape[1])

    def reset(self, mask: np.ndarray | None = None) -> None:
        # ξ_{−1} drawn from the stationary law, so ξ_0 is stationary too.
        rows = self._rows(mask)
        if rows.size:
            self._prev[rows] = self.sigma * self._normals.for_reset(rows, 1)[:, 0]

    def sample(self) -> np.ndarray:
        eps = self._normals.step()
        self._prev = self.alpha * self._prev + math.sqrt(1 - self.alpha**2) * self.sigma * eps
        return self._prev.copy()

    def correlation_sum(self) -> float:
        return (1 + self.alpha) / (1 - self.alpha)

    @property
    def state_size(self) -> int:
        return self.shape[1]

    def state(self) -> tuple[np.ndarray, np.ndarray]:
        """ξ_{t−1} ÷ σ, and α ξ_{t−1}."""
        return self._prev * (1 / self.sigma if self.sigma else 0.0), self.alpha * self._prev

    def fresh_std(self) -> float:
        return math.sqrt(1 - self.alpha**2) * self.sigma

    def state_filter(self) -> StateFilter:
        # z = ξ_{t−1}; ξ_t = α z + ε_t is the next state.
        return StateFilter(A=np.array([[self.alpha]]), B=np.ones(1), C=np.array([self.alpha]),
                           scale=self.sigma)

    def _params(self) -> str:
        return f", alpha={self.alpha:g}"


class OUNoise(AR1Noise):
    """Ornstein–Uhlenbeck with rate θ (1/s), sampled exactly every dt: AR(1), α = e^{−θ dt}."""

    kind = "ou"

    def __init__(
        self, sigma: float, theta: float, dt: float, shape: tuple[int, int], rng: RngLike
    ):
        _check_positive("theta", float(theta))
        _check_positive("dt", float(dt))
        self.theta, self.dt = float(theta), float(dt)
        super().__init__(sigma, math.exp(-theta * dt), shape, rng)

    def _params(self) -> str:
        return f", theta={self.theta:g}, dt={self.dt:g}"


class ColoredNoise(NoiseProcess):
    """Power-law noise, spectrum ∝ 1/f^β (β = 1: pink), generated in chunks by inverse FFT.

    Each chunk of `horizon` steps is a circular-stationary Gaussian sequence whose k-th
    frequency has amplitude max(f_k, 1/horizon)^(−β/2) (the zero frequency gets the lowest
    non-zero one's, so the power is finite); chunks are independent. A reset starts a fresh
    chunk. β = 0 is white noise.
    """

    kind = "colored"

    def __init__(
        self, sigma: float, beta: float, shape: tuple[int, int], rng: RngLike, horizon: int = 1024
    ):
        if not math.isfinite(beta) or beta < 0:
            raise ValueError(f"beta={beta!r} is invalid; expected a finite number ≥ 0")
        if horizon < 2 or horizon % 2:
            raise ValueError(f"horizon={horizon!r} is invalid; expected an even number ≥ 2")
        super().__init__(sigma, shape, rng)
        self.beta, self.horizon = float(beta), int(horizon)
        freqs = np.fft.rfftfreq(self.horizon)
        self._amplitude = np.maximum(freqs, 1.0 / self.horizon) ** (-self.beta / 2)
        self._unit_scale = 1.0 / math.sqrt(self._unit_variance())
        self._chunks = np.zeros((self.shape[0], self.horizon, self.shape[1]))
        self._pos = np.zeros(self.shape[0], dtype=int)
        self.reset()

    def _unit_variance(self) -> float:
        """Per-step variance of an unscaled chunk: (a_0² + 4Σ a_k² + a_{N/2}²)/N²."""
        a2 = self._amplitude**2
        return (a2[0] + 4 * a2[1:-1].sum() + a2[-1]) / self.horizon**2

    def _new_chunk(self, row: int) -> np.ndarray:
        gen, n_freq = self._rngs[row], self._amplitude.size
        coef = gen.standard_normal((n_freq, self.shape[1])) + 1j * gen.standard_normal(
            (n_freq, self.shape[1])
        )
        coef[0].imag = 0.0  # the zero and Nyquist frequencies of a real signal are real
        coef[-1].imag = 0.0
        coef *= self._amplitude[:, None]
        return self.sigma * self._unit_scale * np.fft.irfft(coef, n=self.horizon, axis=0)

    def reset(self, mask: np.ndarray | None = None) -> None:
        for r in self._rows(mask):
            self._chunks[r] = self._new_chunk(r)
            self._pos[r] = 0

    def sample(self) -> np.ndarray:
        for r in np.flatnonzero(self._pos >= self.horizon):
            self._chunks[r] = self._new_chunk(r)
            self._pos[r] = 0
        xi = self._chunks[self._all_rows, self._pos]
        self._pos += 1
        return xi

    def correlation_sum(self) -> float:
        # A chunk's sum is its zero-frequency coefficient; chunks are independent, so
        # Σ_k ρ_k = Var(chunk sum) / (N σ²) = a_0² · scale² / N.
        return self._amplitude[0] ** 2 * self._unit_scale**2 / self.horizon

    def _params(self) -> str:
        return f", beta={self.beta:g}, horizon={self.horizon}"


NOISE_KINDS: dict[str, type[NoiseProcess]] = {
    cls.kind: cls for cls in (WhiteNoise, MovingAverageNoise, AR1Noise, OUNoise, ColoredNoise)
}


def make_noise(
    kind: str, sigma: float, shape: tuple[int, int], rng: RngLike, **params: float
) -> NoiseProcess:
    """A noise process by kind name: make_noise("moving_average", 2.0, (4, 1), rng, M=10)."""
    if kind not in NOISE_KINDS:
        raise ValueError(f"kind={kind!r} is unknown; valid: {', '.join(NOISE_KINDS)}")
    return NOISE_KINDS[kind](sigma=sigma, shape=shape, rng=rng, **params)


def noise_at_power(
    kind: str, power: float, dt: float, shape: tuple[int, int], rng: RngLike, **params: float
) -> NoiseProcess:
    """A process of the given kind whose power at step dt is `power` (σ chosen to match)."""
    _check_positive("power", float(power), allow_zero=True)
    if kind == "ou":  # OU's per-step correlation depends on the step it is sampled at
        params = {**params, "dt": dt}
    # Power is linear in σ², so one unit-σ probe gives the σ that meets the target.
    unit = make_noise(kind, 1.0, (1, 1), np.random.default_rng(0), **params).power(dt)
    return make_noise(kind, math.sqrt(power / unit), shape, rng, **params)


CORRELATED_KINDS = ("moving_average", "ar1", "ou")


def params_for_correlation_time(kind: str, tau: float, dt: float) -> dict[str, float]:
    """The parameter that gives noise of `kind` the correlation time τ = δ Σ_k ρ_k seconds
    at step dt (so that its power is σ²τ at every dt):

    - moving_average: M = τ/δ (ρ_k = (M − |k|)/M sums to M); a float, whole-number rule
      left to the caller;
    - ar1: α = (τ − δ)/(τ + δ), from Σ_k α^|k| = (1 + α)/(1 − α);
    - ou: θ = −ln α / δ with that α, since OU sampled every δ is AR(1) with α = e^(−θδ).
    """
    if kind not in CORRELATED_KINDS:
        raise ValueError(f"kind={kind!r} has no correlation-time parameter; valid: "
                         f"{', '.join(CORRELATED_KINDS)}")
    if not tau >= dt:
        raise ValueError(f"correlation time {tau:g} s is below one step dt={dt:g} s; "
                         f"expected τ ≥ dt")
    if kind == "moving_average":
        return {"M": tau / dt}
    alpha = (tau - dt) / (tau + dt)
    if kind == "ar1":
        return {"alpha": alpha}
    if alpha == 0.0:
        raise ValueError(f"correlation time {tau:g} s equals dt for OU noise; expected τ > dt")
    return {"theta": -math.log(alpha) / dt}
