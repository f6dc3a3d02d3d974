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

import numpy as np
from numba import njit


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
    """out ← (xᵀW1 + b1)[first : first + len(out)]: hidden units before their tanh.

    The tanh itself is left to numpy, whose vectorised tanh is ~5× faster than a compiled
    scalar loop calling libm's (measured: 1.5 µs vs 8.6 µs for 800 units).
    """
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


# ----------------------------------------------------------------------------- batches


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
def pull_back_rows(params: np.ndarray, x: np.ndarray, hidden: np.ndarray, mean: np.ndarray,
                   bound: float, step: np.ndarray, n_in: int, h: int, n_out: int,
                   scratch: np.ndarray, u: np.ndarray) -> None:
    for k in range(params.shape[0]):
        pull_back_row(params[k], x[k], hidden[k], mean[k], bound, step, n_in, h, n_out,
                      scratch[k], u)


@njit(cache=True)
def actor_critic_update(params: np.ndarray, trace: np.ndarray, grad: np.ndarray,
                        obs: np.ndarray, hidden: np.ndarray, mean: np.ndarray,
                        value: np.ndarray, action: np.ndarray, reward: np.ndarray,
                        next_value: np.ndarray, terminated: np.ndarray, gamma: float,
                        decay: float, inv_var: float, slope: np.ndarray,
                        step_size: np.ndarray, bound: float, pullback_step: np.ndarray,
                        n_in: int, h: int, n_out: int, td: np.ndarray) -> None:
    """One TD(λ) actor-critic step of every agent (see actor_critic.py), td (B,) written.

    grad is scratch.  bound ≤ 0 turns the pull-back off.  slope (B, out) multiplies the
    actor's output gradient (1 for a linear mean, 1 − tanh² for a squashed one).
    """
    u = np.empty(n_out)
    for k in range(params.shape[0]):
        p, e, g = params[k], trace[k], grad[k]
        bootstrap = 0.0 if terminated[k] else next_value[k]
        td[k] = reward[k] + gamma * bootstrap - value[k]
        for o in range(n_out):
            u[o] = (action[k, o] - mean[k, o]) * inv_var * slope[k, o]
        gradient_row(p, obs[k], hidden[k], u, n_in, h, n_out, g)
        for i in range(p.shape[0]):
            e[i] = decay * e[i] + g[i]
            p[i] += td[k] * (step_size[i] * e[i])
        if bound > 0.0:
            pull_back_row(p, obs[k], hidden[k], mean[k], bound, pullback_step, n_in, h,
                          n_out, g, u)
