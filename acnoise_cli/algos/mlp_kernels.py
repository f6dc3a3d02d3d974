"""Compiled (numba) forward pass, gradient and actor-critic update of the stacked MLPs.

One agent's parameters are one flat row (layout in `mlp.Layout`): W1 (in × 2H, row-major;
the first H columns the actor's), b1 (2H), W2a (H × out), b2a (out), w2c (H), b2c (1).
Every function here works row by row, so agent k's numbers never depend on which other
agents share the batch.  `fastmath` stays off: sums run in the order written.

Why compiled: per agent and step the arithmetic is a few thousand flops, but a numpy
formulation needs ~40 array calls of ~1 µs each whatever B is; compiled, the whole
actor-critic step for 10 agents costs a few µs.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# tanh in plain arithmetic, so that a compiled loop over hidden units vectorises: libm's
# tanh is a scalar call (7.7 µs for 800 units), numpy's SIMD tanh cannot be called from
# compiled code, this one takes 2.3 µs (measured here). Max error 1.6 ulp against an 80-bit
# reference over 4.5M points (tests/test_actor_critic.py checks ≤ 2), vs 1.2 numpy, 2.1 libm.
# |x| < 0.625: x + x z P(z)/Q(z), z = x², the rational approximation of Cephes' tanh
# (S. L. Moshier). Otherwise (1 − t)/(1 + t), t = e^(−2|x|) = 2^(−n) e^(−r) with Cody–Waite
# reduction (ln 2 split in two, as fdlibm) and e^(−r) by its Taylor series to r¹³
# (|r| ≤ ln2/2: truncation < 4e−18). |x| is capped at 22, where tanh is 1 in float64.
_TANH_P = (-9.64399179425052238628e-1, -9.92877231001918586564e1, -1.61468768441708447952e3)
_TANH_Q = (1.12811678491632931402e2, 2.23548839060100448583e3, 4.84406305325125486048e3)
_LN2_HI, _LN2_LO = 6.93147180369123816490e-01, 1.90821492927058770002e-10
_LOG2E = 1.4426950408889634
_HALF_POWERS = np.array([0.5**n for n in range(72)])  # 2^(−n) for n ≤ 63 = ⌊44 log2 e + ½⌋
_E0, _E1, _E2, _E3, _E4, _E5, _E6, _E7, _E8, _E9, _E10, _E11, _E12, _E13 = (
    1.0 / math.factorial(k) for k in range(14))


@njit(cache=True, inline="always", error_model="numpy")
def _tanh(x: float) -> float:
    p0, p1, p2 = _TANH_P
    q0, q1, q2 = _TANH_Q
    z = x * x
    small = x + x * z * ((p0 * z + p1) * z + p2) / (((z + q0) * z + q1) * z + q2)
    a = abs(x)
    a = a if a < 22.0 else 22.0  # NaN → 22 too: the table index stays valid
    y = 2.0 * a
    n = np.floor(y * _LOG2E + 0.5)
    q = n * _LN2_LO - (y - n * _LN2_HI)  # −r
    e = ((((((((((((_E13 * q + _E12) * q + _E11) * q + _E10) * q + _E9) * q + _E8) * q
                 + _E7) * q + _E6) * q + _E5) * q + _E4) * q + _E3) * q + _E2) * q + _E1) * q \
        + _E0
    t = e * _HALF_POWERS[int(n)]
    large = math.copysign((1.0 - t) / (1.0 + t), x)
    out = math.copysign(small, x) if a < 0.625 else large  # copysign: tanh(−0) = −0
    return out if x == x else x  # NaN stays NaN


@njit(cache=True, error_model="numpy")
def tanh_inplace(v: np.ndarray) -> None:
    """v ← tanh(v) for a 1-d array (branch-free arithmetic, so the loop vectorises)."""
    for j in range(v.shape[0]):
        v[j] = _tanh(v[j])


# tanh in float32 for the torch learner's hidden layers (`torch_nets.tanh_`): torch's CPU
# tanh costs several times its other elementwise ops at ACER's sizes, and its sigmoid, though
# fast, rounds its vector loop's tail differently from its body, which would make a seed's
# numbers depend on its batch. Here only +, ×, ÷ and comparisons, each rounded once, in a loop
# LLVM vectorises: every element gets the same arithmetic wherever it sits.
# tanh(x) ≈ x P(t)/Q(t), t = (x/9)², |x| clamped to 9 (beyond, tanh is ±1 in float32); P, Q
# as fitted by scripts/fit_tanh32.py, whose float32 evaluation errs by < 3.8e-7 (tested).
_T32_P = tuple(np.float32(c) for c in (
    0.9999999403953552, 10.594117164611816, 20.330223083496094, 5.8999223709106445,
    -0.8621932864189148, 0.18105275928974152, -0.02341604232788086))
_T32_Q = tuple(np.float32(c) for c in (
    1.0, 37.5941047668457, 160.57215881347656, 134.91110229492188))
_T32_CLAMP, _T32_INV_CLAMP, _F32_ONE = np.float32(9.0), np.float32(1 / 9.0), np.float32(1.0)


@njit(cache=True, error_model="numpy")
def tanh32_inplace(v: np.ndarray) -> None:
    """v ← tanh(v) for a 1-d float32 array (NaN stays NaN)."""
    p0, p1, p2, p3, p4, p5, p6 = _T32_P
    q0, q1, q2, q3 = _T32_Q
    for j in range(v.shape[0]):
        x = v[j]
        c = x if x < _T32_CLAMP else _T32_CLAMP
        c = c if c > -_T32_CLAMP else -_T32_CLAMP
        u = c * _T32_INV_CLAMP
        t = u * u
        num = ((((((p6 * t + p5) * t + p4) * t + p3) * t + p2) * t + p1) * t + p0) * c
        r = num / (((q3 * t + q2) * t + q1) * t + q0)
        # ±1 exactly where clamped (tanh rounds to it there), and never past it: 1 − h² ≥ 0.
        r = r if r < _F32_ONE else _F32_ONE
        r = r if c < _T32_CLAMP else _F32_ONE
        r = r if r > -_F32_ONE else -_F32_ONE
        r = r if c > -_T32_CLAMP else -_F32_ONE
        v[j] = r if x == x else x


@njit(cache=True, inline="always")
def _offsets(n_in: int, h: int, n_out: int) -> tuple[int, int, int, int, int]:
    """Where b1, W2a, b2a, w2c, b2c start in a row (W1 starts at 0)."""
    b1 = n_in * 2 * h
    w2a = b1 + 2 * h
    b2a = w2a + h * n_out
    w2c = b2a + n_out
    return b1, w2a, b2a, w2c, w2c + h


@njit(cache=True)
def preactivation_row(p: np.ndarray, x: np.ndarray, n_in: int, h: int, n_out: int,
                      first: int, out: np.ndarray) -> None:
    """out ← (xᵀW1 + b1)[first : first + len(out)]: hidden units before their tanh."""
    o_b1 = _offsets(n_in, h, n_out)[0]
    width, n = 2 * h, out.shape[0]
    for j in range(n):
        out[j] = p[o_b1 + first + j]
    # Input-major: the inner loop runs along a row of W1 (contiguous, vectorised), and each
    # unit still sums its terms in input order.
    for i in range(n_in):
        xi, row = x[i], i * width + first
        for j in range(n):
            out[j] += xi * p[row + j]


@njit(cache=True)
def heads_row(p: np.ndarray, hidden: np.ndarray, n_in: int, h: int, n_out: int,
              mean: np.ndarray) -> float:
    """mean (out,) ← g from the hidden units (2H,); returns V."""
    o_w2a, o_b2a = _offsets(n_in, h, n_out)[1:3]
    for o in range(n_out):
        g = p[o_b2a + o]
        for j in range(h):
            g += hidden[j] * p[o_w2a + j * n_out + o]
        mean[o] = g
    return critic_head_row(p, hidden[h:], n_in, h, n_out)


@njit(cache=True)
def critic_head_row(p: np.ndarray, hidden_c: np.ndarray, n_in: int, h: int, n_out: int
                    ) -> float:
    """V from the critic's hidden units (H,)."""
    o_w2c, o_b2c = _offsets(n_in, h, n_out)[3:]
    v = p[o_b2c]
    for j in range(h):
        v += hidden_c[j] * p[o_w2c + j]
    return v


@njit(cache=True)
def gradient_row(p: np.ndarray, x: np.ndarray, hidden: np.ndarray, u: np.ndarray,
                 n_in: int, h: int, n_out: int, grad: np.ndarray) -> None:
    """grad ← [Σ_o u_o ∂g_o/∂θ, ∂V/∂w] at the forward pass (x, hidden); disjoint parameters."""
    o_b1, o_w2a, o_b2a, o_w2c, o_b2c = _offsets(n_in, h, n_out)
    width = 2 * h
    for o in range(n_out):
        grad[o_b2a + o] = u[o]
    for j in range(h):
        back = 0.0
        for o in range(n_out):
            grad[o_w2a + j * n_out + o] = hidden[j] * u[o]
            back += p[o_w2a + j * n_out + o] * u[o]
        grad[o_b1 + j] = back * (1.0 - hidden[j] * hidden[j])
        grad[o_w2c + j] = hidden[h + j]
        hc = hidden[h + j]
        grad[o_b1 + h + j] = p[o_w2c + j] * (1.0 - hc * hc)
    grad[o_b2c] = 1.0
    for i in range(n_in):
        for j in range(width):
            grad[i * width + j] = x[i] * grad[o_b1 + j]


@njit(cache=True)
def state_slope_row(p: np.ndarray, hidden_c: np.ndarray, n_in: int, h: int, n_out: int,
                    first_state: int, b_vec: np.ndarray, weight: float, du: np.ndarray) -> None:
    """du (out,) ← −weight · Σ_s B_s ∂V/∂x[first_state + s·out + o]: the slope of V along the
    move of the next noise state when g_o rises (the pathwise term); hidden_c (H,) are the
    critic's hidden units at that input x."""
    o_w2c = _offsets(n_in, h, n_out)[3]
    width = 2 * h
    for o in range(n_out):
        total = 0.0
        for s in range(b_vec.shape[0]):
            if b_vec[s] == 0.0:
                continue
            row = (first_state + s * n_out + o) * width + h
            slope = 0.0
            for j in range(h):
                hc = hidden_c[j]
                slope += p[row + j] * (p[o_w2c + j] * (1.0 - hc * hc))
            total += b_vec[s] * slope
        du[o] = -weight * total


# ----------------------------------------------------------------------------- batches


@njit(cache=True)
def state_slope_rows(params: np.ndarray, hidden_c: np.ndarray, n_in: int, h: int, n_out: int,
                     first_state: int, b_vec: np.ndarray, weights: np.ndarray,
                     du: np.ndarray) -> None:
    for k in range(params.shape[0]):
        state_slope_row(params[k], hidden_c[k], n_in, h, n_out, first_state, b_vec,
                        weights[k], du[k])


@njit(cache=True)
def preactivation_rows(params: np.ndarray, x: np.ndarray, n_in: int, h: int, n_out: int,
                       first: int, out: np.ndarray) -> None:
    """out (B, N, width) for states x (B, N, in): agent k's units first … first + width."""
    for k in range(params.shape[0]):
        for t in range(x.shape[1]):
            preactivation_row(params[k], x[k, t], n_in, h, n_out, first, out[k, t])


@njit(cache=True)
def heads_rows(params: np.ndarray, hidden: np.ndarray, n_in: int, h: int, n_out: int,
               mean: np.ndarray, value: np.ndarray) -> None:
    """mean (B, N, out) and value (B, N) from hidden (B, N, 2H)."""
    for k in range(params.shape[0]):
        for t in range(hidden.shape[1]):
            value[k, t] = heads_row(params[k], hidden[k, t], n_in, h, n_out, mean[k, t])


@njit(cache=True)
def critic_head_rows(params: np.ndarray, hidden_c: np.ndarray, n_in: int, h: int,
                     n_out: int, value: np.ndarray) -> None:
    """value (B, N) from the critic's hidden units (B, N, H)."""
    for k in range(params.shape[0]):
        for t in range(hidden_c.shape[1]):
            value[k, t] = critic_head_row(params[k], hidden_c[k, t], n_in, h, n_out)


@njit(cache=True)
def gradient_rows(params: np.ndarray, x: np.ndarray, hidden: np.ndarray, u: np.ndarray,
                  n_in: int, h: int, n_out: int, grad: np.ndarray) -> None:
    for k in range(params.shape[0]):
        gradient_row(params[k], x[k], hidden[k], u[k], n_in, h, n_out, grad[k])


@njit(cache=True)
def pull_back_row(p: np.ndarray, x: np.ndarray, hidden: np.ndarray, mean: np.ndarray,
                  bound: float, step: np.ndarray, n_in: int, h: int, n_out: int,
                  scratch: np.ndarray, u: np.ndarray) -> None:
    """p += step ⊙ ∇ Σ (clip(g) − g)·g where the mean g leaves ±bound (else nothing)."""
    outside = False
    for o in range(n_out):
        u[o] = min(max(mean[o], -bound), bound) - mean[o]
        outside = outside or u[o] != 0.0
    if outside:
        gradient_row(p, x, hidden, u, n_in, h, n_out, scratch)
        for i in range(p.shape[0]):
            p[i] += step[i] * scratch[i]


@njit(cache=True)
def actor_critic_row(p: np.ndarray, e: np.ndarray, g: np.ndarray, obs: np.ndarray,
                     hidden: np.ndarray, mean: np.ndarray, value: float, action: np.ndarray,
                     reward: float, next_value: float, terminated: bool, gamma: float,
                     decay: float, inv_var: float, slope: np.ndarray, step_size: np.ndarray,
                     bound: float, pullback_step: np.ndarray, n_in: int, h: int, n_out: int,
                     u: np.ndarray, extra: np.ndarray) -> float:
    """One TD(λ) actor-critic step of one agent (see actor_critic.py); returns its TD error.

    g (size,) and u (out,) are scratch.  bound ≤ 0 turns the pull-back off.  slope (out,)
    multiplies the actor's output gradient (1 for a linear mean, 1 − tanh² for a squashed one).
    extra (size,) is added to the score (empty: nothing).
    """
    bootstrap = 0.0 if terminated else next_value
    td = reward + gamma * bootstrap - value
    for o in range(n_out):
        u[o] = (action[o] - mean[o]) * inv_var * slope[o]
    gradient_row(p, obs, hidden, u, n_in, h, n_out, g)
    if extra.shape[0] > 0:  # the history score's part (history_score_row)
        for i in range(p.shape[0]):
            g[i] += extra[i]
    for i in range(p.shape[0]):
        e[i] = decay * e[i] + g[i]
        p[i] += td * (step_size[i] * e[i])
    if bound > 0.0:
        pull_back_row(p, obs, hidden, mean, bound, pullback_step, n_in, h, n_out, g, u)
    return td


@njit(cache=True)
def actor_critic_update(params: np.ndarray, trace: np.ndarray, grad: np.ndarray,
                        obs: np.ndarray, hidden: np.ndarray, mean: np.ndarray,
                        value: np.ndarray, action: np.ndarray, reward: np.ndarray,
                        next_value: np.ndarray, terminated: np.ndarray, gamma: float,
                        decay: float, inv_var: float, slope: np.ndarray,
                        step_size: np.ndarray, bound: float, pullback_step: np.ndarray,
                        n_in: int, h: int, n_out: int, extra: np.ndarray,
                        td: np.ndarray) -> None:
    """actor_critic_row for every agent k (row k of each array; extra (B, size) or (B, 0));
    td (B,) written."""
    u = np.empty(n_out)
    for k in range(params.shape[0]):
        td[k] = actor_critic_row(
            params[k], trace[k], grad[k], obs[k], hidden[k], mean[k], value[k], action[k],
            reward[k], next_value[k], terminated[k], gamma, decay, inv_var, slope[k],
            step_size, bound, pullback_step, n_in, h, n_out, u, extra[k])


@njit(cache=True)
def history_score_row(p: np.ndarray, x: np.ndarray, hidden: np.ndarray, zeta: np.ndarray,
                      inv_var: float, slope: np.ndarray, z_grad: np.ndarray,
                      source: np.ndarray, coef: np.ndarray, b_vec: np.ndarray,
                      c_vec: np.ndarray, moving: np.ndarray, n_in: int, h: int, n_out: int,
                      unit: np.ndarray, scratch: np.ndarray, old: np.ndarray,
                      extra: np.ndarray) -> None:
    """The score of a_t given the episode's history, beyond ∂g/∂θ (docs/conditional.md),
    and the step of its trace. With ζ_t the innovation and Z = ∂z_t(θ)/∂θ (S, out, R), the
    noise state as the current weights recover it from the episode's actions:

        extra ← Σ_o ζ_o/q · Σ_s C_s Z[s, o]
        Z[s, o] ← coef_s Z[source_s, o] − B_s (∂g_o/∂θ + Σ_s C_s Z[s, o])    (∂z_{t+1}/∂θ)

    On the R actor weights that move (`moving`, their indices in the row; the others keep
    extra 0); slope (out,) as in actor_critic_row. unit (out,), scratch (size,) and old (S,)
    are scratch."""
    n_state, n_moving = z_grad.shape[0], moving.shape[0]
    for i in range(extra.shape[0]):
        extra[i] = 0.0
    for o in range(n_out):
        weight = zeta[o] * inv_var
        for s in range(n_state):
            cs = c_vec[s] * weight
            for r in range(n_moving):
                extra[moving[r]] += cs * z_grad[s, o, r]
    for o in range(n_out):
        for j in range(n_out):
            unit[j] = 0.0
        unit[o] = slope[o]
        gradient_row(p, x, hidden, unit, n_in, h, n_out, scratch)  # ∂g_o/∂θ on the actor's
        for r in range(n_moving):
            shifted = scratch[moving[r]]  # −∂ζ_o/∂θ
            for s in range(n_state):
                old[s] = z_grad[s, o, r]
                shifted += c_vec[s] * old[s]
            for s in range(n_state):
                z_grad[s, o, r] = coef[s] * old[source[s]] - b_vec[s] * shifted


@njit(cache=True)
def history_score_rows(params: np.ndarray, x: np.ndarray, hidden: np.ndarray,
                       zeta: np.ndarray, inv_var: float, slope: np.ndarray,
                       z_grad: np.ndarray, source: np.ndarray, coef: np.ndarray,
                       b_vec: np.ndarray, c_vec: np.ndarray, moving: np.ndarray, n_in: int,
                       h: int, n_out: int, extra: np.ndarray) -> None:
    """history_score_row for every agent k (row k of each array)."""
    unit, old = np.empty(n_out), np.empty(z_grad.shape[1])
    scratch = np.empty(params.shape[1])
    for k in range(params.shape[0]):
        history_score_row(params[k], x[k], hidden[k], zeta[k], inv_var, slope[k], z_grad[k],
                          source, coef, b_vec, c_vec, moving, n_in, h, n_out, unit, scratch,
                          old, extra[k])
