"""Compiled inner loops of the Cart-Pole Swing-Up (numba): the ODE, RK4 and one control step.

Why compiled: with ~10 carts per batch, a numpy formulation costs ~100 array calls of ~0.7 µs
per physics step and was 60 % of a training step; one compiled call does the same arithmetic
in a few µs.  Each cart is integrated by its own loop iteration, so cart k's numbers never
depend on the other carts of the batch.  `fastmath` stays off: results follow IEEE order.

The equations and constants are documented in `cartpole.py`.  `k` is the float64 array
(a, b_a, g_a, mup_a, mu_c, g) of `cartpole.physics_constants`: the equations divided through
by a = m l / M, with f = F / (m l).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True, inline="always")
def _sign(v: float) -> float:
    return 1.0 if v > 0.0 else (-1.0 if v < 0.0 else 0.0)


@njit(cache=True, inline="always")
def _accelerations(th: float, xd: float, thd: float, f: float, k: np.ndarray
                   ) -> tuple[float, float]:
    """(ẍ, θ̈) at pole angle th, cart velocity xd, pole rate thd, scaled force f = F/(m l)."""
    a, b_a, g_a, mup_a, mu_c, g = k[0], k[1], k[2], k[3], k[4], k[5]
    s = math.sin(th)
    c = math.cos(th)
    msg = mu_c * _sign(xd)  # μc sgn ẋ: Coulomb friction, zero for a cart at rest
    p = s + msg * c  # sinθ + μc sgn ẋ cosθ
    q = c - msg * s  # cosθ − μc sgn ẋ sinθ
    t = f + thd * thd * p  # [F + m l θ̇² p] / (m l)
    thdd = (g_a * p - c * t - mup_a * thd) / (b_a - c * q)
    xdd = a * (t - q * thdd) - g * msg
    return xdd, thdd


@njit(cache=True)
def accelerations(y: np.ndarray, f: np.ndarray, k: np.ndarray, out: np.ndarray) -> None:
    """out (2, n) ← (ẍ, θ̈) at states y (4, n) = rows x, θ, ẋ, θ̇ under scaled forces f (n,)."""
    for j in range(y.shape[1]):
        out[0, j], out[1, j] = _accelerations(y[1, j], y[2, j], y[3, j], f[j], k)


@njit(cache=True)
def advance(y: np.ndarray, f: np.ndarray, n_sub: int, h: float, k: np.ndarray,
            x_max: np.ndarray) -> None:
    """n_sub RK4 steps of h with f held, y (4, n) updated in place; x_max ← max |x| seen.

    The track is checked after every substep, so when a crash is noticed depends only on
    the physics step, never on the control step.
    """
    half, sixth = 0.5 * h, h / 6.0
    for j in range(y.shape[1]):
        x, th, xd, thd, fj = y[0, j], y[1, j], y[2, j], y[3, j], f[j]
        widest = 0.0
        for _ in range(n_sub):
            a1, b1 = _accelerations(th, xd, thd, fj, k)
            xd2, thd2 = xd + half * a1, thd + half * b1
            a2, b2 = _accelerations(th + half * thd, xd2, thd2, fj, k)
            xd3, thd3 = xd + half * a2, thd + half * b2
            a3, b3 = _accelerations(th + half * thd2, xd3, thd3, fj, k)
            xd4, thd4 = xd + h * a3, thd + h * b3
            a4, b4 = _accelerations(th + h * thd3, xd4, thd4, fj, k)
            x += sixth * (xd + 2.0 * xd2 + 2.0 * xd3 + xd4)
            th += sixth * (thd + 2.0 * thd2 + 2.0 * thd3 + thd4)
            xd += sixth * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
            thd += sixth * (b1 + 2.0 * b2 + 2.0 * b3 + b4)
            widest = max(widest, abs(x))
        y[0, j], y[1, j], y[2, j], y[3, j] = x, th, xd, thd
        x_max[j] = widest


@njit(cache=True)
def observe(y: np.ndarray, obs: np.ndarray) -> None:
    """obs (n, 5) ← [x, ẋ, sin θ, cos θ, θ̇] of states y (4, n)."""
    for j in range(y.shape[1]):
        obs[j, 0], obs[j, 1], obs[j, 4] = y[0, j], y[2, j], y[3, j]
        obs[j, 2], obs[j, 3] = math.sin(y[1, j]), math.cos(y[1, j])


@njit(cache=True)
def control_step(y: np.ndarray, force: np.ndarray, force_limit: float, inv_ml: float,
                 n_sub: int, h: float, k: np.ndarray, track_limit: float, penalty: float,
                 reward_factor: float, obs: np.ndarray, reward: np.ndarray,
                 terminated: np.ndarray) -> None:
    """One control step of every cart: clip force in place, integrate, observe, reward.

    force (n,) [N] is clipped to ±force_limit in place (the delivered force); a cart whose
    |x| exceeded track_limit at any substep end is terminated and gets the penalty, others
    reward_factor · cos θ.
    """
    n = y.shape[1]
    f = np.empty(n)
    for j in range(n):
        force[j] = min(max(force[j], -force_limit), force_limit)
        f[j] = force[j] * inv_ml
    x_max = np.empty(n)
    advance(y, f, n_sub, h, k, x_max)
    observe(y, obs)
    for j in range(n):
        terminated[j] = x_max[j] > track_limit
        reward[j] = penalty if terminated[j] else reward_factor * obs[j, 3]
