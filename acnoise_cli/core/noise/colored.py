"""Colored (1/f^β) noise over a finite horizon, for comparison with pink-noise exploration."""

from __future__ import annotations

import math

import numpy as np

from acnoise_cli.core.checks import number, require, whole
from acnoise_cli.core.noise.base import NoiseProcess, RngLike


class ColoredNoise(NoiseProcess):
    """Power-law noise, spectrum ∝ 1/f^β (β = 1: pink), generated in chunks by inverse FFT.

    Each chunk of `horizon` steps is a circular-stationary Gaussian sequence whose k-th
    frequency has amplitude max(f_k, 1/horizon)^(−β/2) (the zero frequency gets the lowest
    non-zero one's, so the power is finite); chunks are independent. A reset starts a fresh
    chunk. β = 0 is white noise.
    """

    kind = "colored"
    parameters = ("beta", "horizon")

    def __init__(
        self, sigma: float, beta: float, shape: tuple[int, int], rng: RngLike, horizon: int = 1024
    ):
        number("beta", beta, minimum=0, strict=False)
        require(whole("horizon", horizon, minimum=2) % 2 == 0,
                f"horizon={horizon!r} is invalid; expected an even number ≥ 2")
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
