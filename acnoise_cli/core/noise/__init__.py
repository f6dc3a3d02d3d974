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

from acnoise_cli.core.checks import number, one_of
from acnoise_cli.core.noise.base import NoiseProcess, RngLike, StateFilter
from acnoise_cli.core.noise.colored import ColoredNoise
from acnoise_cli.core.noise.moving_average import AR1Noise, MovingAverageNoise, OUNoise, WhiteNoise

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


NOISE_KINDS: dict[str, type[NoiseProcess]] = {
    cls.kind: cls for cls in (WhiteNoise, MovingAverageNoise, AR1Noise, OUNoise, ColoredNoise)
}


def make_noise(
    kind: str, sigma: float, shape: tuple[int, int], rng: RngLike, **params: float
) -> NoiseProcess:
    """A noise process by kind name: make_noise("moving_average", 2.0, (4, 1), rng, M=10)."""
    return noise_class(kind)(sigma=sigma, shape=shape, rng=rng, **params)


def noise_class(kind: str) -> type[NoiseProcess]:
    """The class of a noise kind; an unknown kind is an InvalidValue naming the valid ones."""
    return NOISE_KINDS[one_of("kind", kind, NOISE_KINDS)]


def noise_at_power(
    kind: str, power: float, dt: float, shape: tuple[int, int], rng: RngLike, **params: float
) -> NoiseProcess:
    """A process of the given kind whose power at step dt is `power` (σ chosen to match)."""
    number("power", float(power), minimum=0, strict=False)
    cls = noise_class(kind)
    params = cls.params_at(params, dt)
    return cls(sigma=math.sqrt(power / cls.unit_power(params, dt)), shape=shape, rng=rng,
               **params)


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
