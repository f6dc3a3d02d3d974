"""`acnoise check-theory`: the paper's formulas measured by simulation, with 95 % CIs.

1. Every noise kind: stationary variance σ², lag differences E(ξ_t − ξ_{t−i})² (eq. 8 for
   the moving average: 2iσ²/M), zero correlation at lags ≥ M (moving average), power
   (eq. 11–15). Each estimate is a mean over independent env rows, so its CI is
   mean ± 1.96·sd/√n (what is shown). A check fails when the formula lies more than z
   standard errors away, z set for the whole family of checks (Bonferroni): with every
   formula right, all of them pass together with probability ≥ 1 − FAMILY_ALPHA.
2. Noise set in seconds: moving average, AR(1) and OU at one correlation time τ measure
   that τ (= P_ξ/σ²) at every δ.
3. Cart-Pole under the fixed policy g ≡ 0: the conditional variance V[s(τ+Δ) | s(τ)] at
   several δ, with noise of equal power (M scaled by eq. 32) and with white noise of
   unchanged σ. Eq. 27 says the first stays constant and the second shrinks ∝ δ.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import pandas as pd
from scipy import stats

from acnoise_cli.core.noise import CORRELATED_KINDS, make_noise, params_for_correlation_time
from acnoise_cli.envs.cartpole import CartPoleSwingUpBatch

Z_CI = 1.96
FAMILY_ALPHA = 0.01  # chance that some right formula fails, over all checks of a run
STATE_NAMES = ("x", "x_dot", "theta", "theta_dot")


@dataclass(frozen=True)
class Check:
    """One formula against its measurement."""

    group: str
    quantity: str
    formula: str
    expected: float
    measured: float
    se: float
    # Allowed relative model error on top of sampling error (eq. 27 is a linearisation).
    model_tol: float = 0.0
    z_fail: float = 5.0  # standard errors a miss may reach, until family_judged() sets it

    @property
    def ok(self) -> bool:
        return abs(self.measured - self.expected) <= self.z_fail * self.se + self.model_tol * abs(
            self.expected)

    def row(self) -> dict:
        return {"group": self.group, "quantity": self.quantity, "formula": self.formula,
                "expected": self.expected, "measured": self.measured,
                "ci_low": self.measured - Z_CI * self.se, "ci_high": self.measured + Z_CI * self.se,
                "z_fail": self.z_fail, "model_tol": self.model_tol, "ok": self.ok}


def family_judged(checks: list[Check], alpha: float = FAMILY_ALPHA) -> list[Check]:
    """The checks with z_fail for a family-wise error rate alpha: two-sided, Bonferroni."""
    z = float(stats.norm.isf(alpha / (2 * len(checks))))
    return [replace(check, z_fail=z) for check in checks]


def _mean_se(samples: np.ndarray) -> tuple[float, float]:
    return float(samples.mean()), float(samples.std(ddof=1) / math.sqrt(samples.size))


NOISE_CASES = (
    ("white", {}, "white"),
    ("moving_average", {"M": 5}, "moving average M=5"),
    ("ar1", {"alpha": 0.8}, "AR(1) α=0.8"),
    ("ou", {"theta": 4.0, "dt": 0.05}, "OU θ=4/s, δ=0.05"),
    ("colored", {"beta": 1.0, "horizon": 64}, "pink β=1"),
)


def _lag_rho(proc, lag: int) -> float:
    """The process's theoretical autocorrelation at a lag, from its own parameters."""
    if proc.kind in ("white", "moving_average"):
        M = getattr(proc, "M", 1)
        return max(0.0, (M - lag) / M)
    if proc.kind in ("ar1", "ou"):
        return proc.alpha**lag
    return float("nan")


def noise_checks(n_envs: int = 20_000, dt: float = 0.05, seed: int = 0) -> list[Check]:
    """Variance, lag differences, decorrelation and power of every noise kind."""
    checks: list[Check] = []
    for i, (kind, params, label) in enumerate(NOISE_CASES):
        proc = make_noise(kind, 1.5, (n_envs, 1), np.random.default_rng([seed, i]), **params)
        steps = 12
        xs = np.stack([proc.sample()[:, 0] for _ in range(steps)])  # (steps, n_envs)
        sig2 = proc.sigma**2
        checks.append(Check(label, "Var ξ_0 (first step after reset)", "σ²", sig2,
                            *_mean_se(xs[0] ** 2)))
        checks.append(Check(label, f"Var ξ_{steps - 1}", "σ²", sig2, *_mean_se(xs[-1] ** 2)))
        for lag in (1, 3):
            rho = _lag_rho(proc, lag)
            if math.isnan(rho):
                continue
            formula = "2iσ²/M (eq. 8)" if kind == "moving_average" else "2σ²(1−ρ_i)"
            checks.append(Check(label, f"E(ξ_t − ξ_t−{lag})²", formula, 2 * sig2 * (1 - rho),
                                *_mean_se((xs[-1] - xs[-1 - lag]) ** 2)))
        if kind == "moving_average":
            M = proc.M
            prod = xs[-1] * xs[-1 - M] / sig2
            checks.append(Check(label, f"corr(ξ_t, ξ_t−{M})", "0 for lags ≥ M", 0.0,
                                *_mean_se(prod)))
        checks.append(_power_check(kind, params, label, dt, seed + i))
    return checks


def _power_samples(proc, dt: float, steps: int) -> np.ndarray:
    """Per env row, (1/(tδ)) (δ Σ ξ)² over t = steps·δ: its mean estimates P_ξ (eq. 12)."""
    total = np.zeros(proc.shape[0])
    for _ in range(steps):
        total += proc.sample()[:, 0]
    return (dt * total) ** 2 / (steps * dt)


def _power_check(kind: str, params: dict, label: str, dt: float, seed: int,
                 n_envs: int = 4000, steps: int = 1024) -> Check:
    """P_ξ = (1/(tδ)) E(δ Σ ξ)² (eq. 12) against power(dt) (eq. 15 for the moving average)."""
    proc = make_noise(kind, 1.5, (n_envs, 1), np.random.default_rng([seed, 99]), **params)
    formula = "σ²δM (eq. 15)" if kind in ("white", "moving_average") else "δσ²Σρ_k"
    # Finite t biases the estimate low by O(correlation time / t): allowed as model error.
    return Check(label, f"power P_ξ at δ={dt:g}", formula, proc.power(dt),
                 *_mean_se(_power_samples(proc, dt, steps)), model_tol=0.02)


def correlation_time_checks(tau_s: float = 0.2, dts=(0.1, 0.05, 0.02, 0.01),
                            n_envs: int = 4000, horizon_s: float = 10.0, seed: int = 0
                            ) -> list[Check]:
    """Noise set in seconds (policy.correlation_time_s): at every δ, the measured
    correlation time P_ξ/σ² of moving-average, AR(1) and OU noise is the same τ seconds."""
    checks = []
    for i, kind in enumerate(CORRELATED_KINDS):
        for j, dt in enumerate(dts):
            params = params_for_correlation_time(kind, tau_s, dt)
            if kind == "moving_average":
                params["M"] = round(params["M"])
            if kind == "ou":
                params["dt"] = dt
            proc = make_noise(kind, 1.0, (n_envs, 1), np.random.default_rng([seed, 7, i, j]),
                              **params)
            steps = int(round(horizon_s / dt))
            # Over a finite t the estimate is low by O(τ/t) (2 % at τ/t = 0.02).
            checks.append(Check(f"{kind} at τ={tau_s:g} s", f"correlation time at δ={dt:g}",
                                "τ = δ Σ_k ρ_k = P_ξ/σ²", tau_s,
                                *_mean_se(_power_samples(proc, dt, steps)), model_tol=0.02))
    return checks


def conditional_variance(dt: float, kind: str, sigma: float, M: int, horizon_s: float,
                         n_envs: int, seed: int) -> np.ndarray:
    """Var of [x, ẋ, θ, θ̇] after horizon_s seconds from one state, policy g ≡ 0: (4,)."""
    rngs = list(np.random.default_rng([seed, int(round(1 / dt))]).spawn(2))
    env = CartPoleSwingUpBatch(n_envs, dt, duration=max(horizon_s, dt) * 2, rngs=rngs[0])
    env.reset()
    env.set_state(np.tile([0.0, 0.0, math.pi, 0.0], (n_envs, 1)))  # hanging at rest
    params = {"M": M} if kind == "moving_average" else {}
    noise = make_noise(kind, sigma, (n_envs, 1), rngs[1], **params)
    for _ in range(int(round(horizon_s / dt))):
        env.step(noise.sample())
    return env.state.var(axis=0, ddof=1)


def cartpole_checks(dts=(0.1, 0.05, 0.02, 0.01), ref_dt: float = 0.1, sigma: float = 2.0,
                    horizon_s: float = 1.0, n_envs: int = 3000, seed: int = 0
                    ) -> tuple[list[Check], pd.DataFrame]:
    """Eq. 27 on Cart-Pole: equal power keeps V[s(τ+Δ)|s(τ)] constant; white σ shrinks it ∝ δ."""
    rows = []
    for dt in dts:
        M = int(round(ref_dt / dt))
        for setting, kind, m in (("equal power (M scaled)", "moving_average", M),
                                 ("white, σ unchanged", "white", 1)):
            var = conditional_variance(dt, kind, sigma, m, horizon_s, n_envs, seed)
            rows += [{"setting": setting, "dt": dt, "M": m, "power": sigma**2 * dt * m,
                      "state": name, "variance": v, "se": v * math.sqrt(2 / (n_envs - 1))}
                     for name, v in zip(STATE_NAMES, var, strict=True)]
    table = pd.DataFrame(rows)
    checks = []
    for (setting, state), group in table.groupby(["setting", "state"], sort=False):
        ref = group[group["dt"] == ref_dt].iloc[0]
        for r in group[group["dt"] != ref_dt].itertuples():
            # Ratio to the reference δ; eq. 27 predicts power ratio (1 for equal power).
            expect = r.power / ref.power
            ratio = r.variance / ref.variance
            se = ratio * math.hypot(r.se / r.variance, ref.se / ref.variance)
            checks.append(Check(f"cart-pole {setting}", f"V[{state}] ratio δ={r.dt:g}/δ={ref_dt:g}",
                                "P_ξ(δ)/P_ξ(δ_ref) (eq. 27)", expect, ratio, se, model_tol=0.1))
    return checks, table
