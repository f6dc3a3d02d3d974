"""Changing the control step δ → δ' (paper eq. 28–32) as a pure function.

    γ' = 1 − (1−γ) δ'/δ        λ' = 1 − (1−λ) δ'/δ        (eq. 28, 29)
    non-terminal rewards × δ'/δ, step sizes β^θ, β^v × δ'/δ  (eq. 30, 31)
    M' = M δ/δ'  (eq. 32)   — or, to keep power with M fixed, σ'² = σ² δ/δ'

Arithmetic is exact on the decimal values the user wrote (fractions), so the paper's
Cart-Pole row δ = 0.1 → 0.01 gives exactly γ = 0.995, λ = 0.95, β = 0.0003, M = 10.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from fractions import Fraction
from typing import Literal

NoiseRule = Literal["M", "sigma", "none"]
NOISE_RULES: tuple[str, ...] = ("M", "sigma", "none")

# How far from a whole number M' may be and still count as one: forgives dt=0.0333333 for 1/30.
_M_TOLERANCE = 1e-6


class RescaleError(ValueError):
    """A rescaling the paper's rules cannot give (one line, names the value and valid ones)."""


@dataclass(frozen=True)
class Setup:
    """A time-step-dependent setup: the paper's table row (δ, σ, M, γ, λ, β^θ, β^v).

    `reward_factor` multiplies every non-terminal reward relative to the reference setup's
    rewards; step sizes are None where the algorithm sets them itself (paper, Bioloid row).
    """

    dt: float
    gamma: float
    lam: float
    sigma: float
    M: int = 1
    actor_lr: float | None = None
    critic_lr: float | None = None
    reward_factor: float = 1.0

    @property
    def power(self) -> float:
        """Moving-average noise power per dimension, P_ξ = σ² δ M (eq. 15)."""
        return self.sigma**2 * self.dt * self.M


def _exact(x: float) -> Fraction:
    """The decimal number the user wrote, as an exact fraction (0.1 → 1/10, not 0.1000…0555)."""
    return Fraction(str(x)) if isinstance(x, float) else Fraction(x)


def _one_minus_scaled(x: float, ratio: Fraction) -> float:
    return float(1 - (1 - _exact(x)) * ratio)


def _scaled(x: float | None, ratio: Fraction) -> float | None:
    return None if x is None else float(_exact(x) * ratio)


def _whole_M(ref: Setup, dt: float, round_M: bool) -> int:
    """M' = Mδ/δ' (eq. 32), which must be a whole number unless rounding is asked for."""
    exact = ref.M * _exact(ref.dt) / _exact(dt)
    nearest = max(1, round(exact))
    if abs(exact - nearest) <= _M_TOLERANCE * exact or round_M:
        return nearest
    lo, hi = math.floor(exact), math.ceil(exact)
    options = [f"dt={float(ref.M * _exact(ref.dt) / k):.8g} (M'={k})" for k in (hi, lo) if k >= 1]
    raise RescaleError(
        f"dt={dt:g} gives M' = M·δ/dt = {ref.M}·{ref.dt:g}/{dt:g} = {float(exact):.4g}, "
        f"not a whole number; nearest valid: {', '.join(options)}; "
        f"or set policy.round_M=true to use M'={nearest}"
    )


def _check_discounts(ref: Setup, dt: float, gamma: float, lam: float) -> None:
    for name, value, ref_value in (("gamma", gamma, ref.gamma), ("lambda", lam, ref.lam)):
        if not 0.0 <= value < 1.0 and ref_value < 1.0:
            limit = float(_exact(ref.dt) / (1 - _exact(ref_value)))
            raise RescaleError(
                f"dt={dt:g} gives {name}' = {value:g}, outside [0, 1); "
                f"valid: dt < {limit:g} for the reference δ={ref.dt:g}, {name}={ref_value:g}"
            )


def rescale(
    ref: Setup, dt: float, *, noise_rule: NoiseRule = "M", round_M: bool = False
) -> Setup:
    """The setup for control step `dt`, derived from the reference setup `ref` (eq. 28–32).

    noise_rule: "M" keeps power through M' = Mδ/δ' (the paper's choice), "sigma" through
    σ'² = σ²δ/δ' with M fixed, "none" keeps σ and M (power then changes with δ).
    """
    if not (isinstance(dt, int | float) and math.isfinite(dt) and dt > 0):
        raise RescaleError(f"dt={dt!r} is invalid; expected a number of seconds > 0")
    if noise_rule not in NOISE_RULES:
        raise RescaleError(f"noise_rule={noise_rule!r} is unknown; valid: {', '.join(NOISE_RULES)}")
    ratio = _exact(dt) / _exact(ref.dt)
    gamma, lam = _one_minus_scaled(ref.gamma, ratio), _one_minus_scaled(ref.lam, ratio)
    _check_discounts(ref, dt, gamma, lam)
    M, sigma = ref.M, ref.sigma
    if noise_rule == "M":
        M = _whole_M(ref, dt, round_M)
    elif noise_rule == "sigma":
        sigma = float(math.sqrt(_exact(ref.sigma) ** 2 / ratio))
    return replace(
        ref,
        dt=float(dt),
        gamma=gamma,
        lam=lam,
        M=M,
        sigma=sigma,
        actor_lr=_scaled(ref.actor_lr, ratio),
        critic_lr=_scaled(ref.critic_lr, ratio),
        reward_factor=float(_exact(ref.reward_factor) * ratio),
    )
