"""Moving-average noise (the paper's ξ, eq. 7) and white noise (M = 1); AR(1) and OU."""

from __future__ import annotations

import math

import numpy as np

from acnoise_cli.core.checks import number, whole
from acnoise_cli.core.noise.base import NoiseProcess, RngLike, StateFilter, _RowNormals


class MovingAverageNoise(NoiseProcess):
    """ξ_t = Σ_{j<M} ζ_{t−j}, ζ ~ N(0, σ²/M) i.i.d. (eq. 4–5); M = 1 is white noise."""

    kind = "moving_average"
    has_state = True

    def __init__(self, sigma: float, M: int, shape: tuple[int, int], rng: RngLike):
        whole("M", M)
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
    parameters = ("alpha",)
    has_state = True
    state_is_last_noise = True

    def __init__(self, sigma: float, alpha: float, shape: tuple[int, int], rng: RngLike):
        number("alpha", alpha, minimum=0, strict=False, below=1)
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
    parameters = ("theta",)
    sampled_at_dt = True

    def __init__(
        self, sigma: float, theta: float, dt: float, shape: tuple[int, int], rng: RngLike
    ):
        number("theta", theta, minimum=0)
        number("dt", dt, minimum=0)
        self.theta, self.dt = float(theta), float(dt)
        super().__init__(sigma, math.exp(-theta * dt), shape, rng)

    def _params(self) -> str:
        return f", theta={self.theta:g}, dt={self.dt:g}"
