"""The actor-critic on Cart-Pole, many steps per compiled call: the Fig. 3b training loop.

Why: the generic step (runner.BatchTrainer) calls ~10 compiled kernels and numpy functions
per control step, and for 10 agents that dispatch costs more than the arithmetic (~70 µs
per batched step against a few µs of flops per agent). Here one numba call runs noise,
policy, physics, logging and the TD(λ) update of every agent for up to a block of steps,
and returns to Python only at an event: an episode that ended, an agent whose TD error is
no longer finite, a used-up block of noise, or the caller's step limit (a checkpoint).

All state stays in the usual objects (env, noise, agent, episode stats, the loop's obs),
updated in place, so checkpoints, resume and the bookkeeping at events are the generic
ones. The arithmetic is the generic path's, from the same per-row kernels (tanh included)
in the same order, so both paths give the same numbers bit for bit (tests). Each agent is
still its own loop iteration: agent k's numbers do not depend on the rest of the batch.
One difference: an agent that has finished its episodes (or diverged) is no longer
stepped here, while the generic path goes on stepping and updating it unlogged.

Used when the task is Cart-Pole, the algorithm the actor-critic with a linear mean (the
default), and the noise a moving average (white is M = 1), under either density; anything
else runs the generic step.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .algos.actor_critic import BatchedActorCritic
from .algos.mlp_kernels import (
    actor_critic_row,
    critic_head_row,
    gradient_row,
    heads_row,
    preactivation_row,
    state_slope_row,
    tanh_inplace,
)
from .envs import cartpole
from .envs.cartpole_kernels import step_cart
from .episode_stats import EpisodeStats
from .noise import MovingAverageNoise, WhiteNoise


@njit(cache=True)
def _moving_average(normals: np.ndarray, slot: int, past: np.ndarray, ring: int,
                    zeta_scale: float, xi: np.ndarray, predicted: np.ndarray) -> None:
    """xi (dim,) ← ζ_t + Σ past ζ of one row, and ζ_t stored at its ring slot (as the class);
    predicted (dim,) ← Σ past ζ, the part of ξ_t that the state held."""
    for o in range(xi.shape[0]):
        zeta = zeta_scale * normals[slot, o]
        if past.shape[0] == 0:
            xi[o] = zeta
            predicted[o] = 0.0
            continue
        total = past[0, o]  # summed in slot order, as numpy's sum over that axis
        for m in range(1, past.shape[0]):
            total += past[m, o]
        xi[o] = zeta + total
        predicted[o] = total
        past[ring, o] = zeta


@njit(cache=True)
def _inputs(obs: np.ndarray, past: np.ndarray, oldest: int, inv_scale: float,
            x: np.ndarray) -> None:
    """x ← [obs, the M − 1 past ζ oldest first × inv_scale], as the noise's state() is laid
    out after the observations (conditioning.NoiseConditioning)."""
    n_obs, n_past = obs.shape[0], x.shape[0] - obs.shape[0]
    for i in range(n_obs):
        x[i] = obs[i]
    if n_past == 0:
        return
    size, dim = past.shape[0], past.shape[1]
    for m in range(size):
        slot = (oldest + m) % size
        for o in range(dim):
            x[n_obs + m * dim + o] = past[slot, o] * inv_scale


@njit(cache=True)
def _run(limit, active, obs, obs_scale,
         y, n_sub, h, phys, force_limit, inv_ml, track_limit, penalty, reward_factor,
         env_steps, max_steps, applied,
         normals, pos, past, oldest, zeta_scale,
         params, trace, grad, gamma, decay, inv_var, step_size, bound, pullback_step,
         n_in, nh, n_out, first_state, b_vec, path_weight, actor_step, inv_state_scale,
         log_actions, log_forces, ret, length, logged_steps,
         terminated, truncated, td) -> int:
    """Up to `limit` steps of every active agent; stops after a step with an event.

    Returns the number of steps taken; terminated, truncated, td (B,) are the last step's.
    Under the conditional density (b_vec not empty) the agent's inputs are the observations
    and the noise's state, its own action a − Σ past ζ, and the actor also takes the
    pathwise step (actor_critic.BatchedActorCritic.learn).
    """
    n_agents, n_obs = obs.shape
    conditional = b_vec.shape[0] > 0
    hidden, hidden_next = np.empty(2 * nh), np.empty(nh)
    mean, xi, action, u = np.empty(n_out), np.empty(n_out), np.empty(n_out), np.empty(n_out)
    predicted, own, du = np.empty(n_out), np.empty(n_out), np.empty(n_out)
    x, x_next, path = np.empty(n_in), np.empty(n_in), np.empty(params.shape[1])
    slope = np.ones(n_out)
    raw, next_obs = np.empty(n_obs), np.empty(n_obs)
    ring_size, log_size = max(past.shape[1], 1), log_actions.shape[1]
    steps = 0
    while steps < limit and pos + steps < normals.shape[1]:
        ring = (oldest + steps) % ring_size
        event = False
        for k in range(n_agents):
            terminated[k] = truncated[k] = False
            if not active[k]:
                continue
            p = params[k]
            _inputs(obs[k], past[k], ring, inv_state_scale, x)
            _moving_average(normals[k], pos + steps, past[k], ring, zeta_scale, xi, predicted)
            preactivation_row(p, x, n_in, nh, n_out, 0, hidden)
            tanh_inplace(hidden)
            value = heads_row(p, hidden, n_in, nh, n_out, mean)
            for o in range(n_out):
                action[o] = mean[o] + xi[o]
            delivered, reward, crashed = step_cart(
                y, k, action[0], force_limit, inv_ml, n_sub, h, phys, track_limit, penalty,
                reward_factor, raw)
            env_steps[k] += 1
            for i in range(n_obs):
                next_obs[i] = raw[i] * obs_scale[i]
            _inputs(next_obs, past[k], ring + 1, inv_state_scale, x_next)
            preactivation_row(p, x_next, n_in, nh, n_out, nh, hidden_next)
            tanh_inplace(hidden_next)
            next_value = critic_head_row(p, hidden_next, n_in, nh, n_out)
            for o in range(n_out):
                own[o] = action[o] - predicted[o] if conditional else action[o]
            if conditional:
                state_slope_row(p, hidden_next, n_in, nh, n_out, first_state, b_vec,
                                path_weight * (0.0 if crashed else 1.0), du)
                gradient_row(p, x, hidden, du, n_in, nh, n_out, path)
            td[k] = actor_critic_row(p, trace[k], grad[k], x, hidden, mean, value,
                                     own, reward, next_value, crashed, gamma, decay,
                                     inv_var, slope, step_size, bound, pullback_step, n_in,
                                     nh, n_out, u)
            if conditional:
                for i in range(p.shape[0]):
                    p[i] += actor_step[i] * path[i]
            slot = length[k] % log_size  # as EpisodeStats: past its budget it wraps around
            for o in range(n_out):
                log_actions[k, slot, o] = action[o]
            log_forces[k, slot, 0] = delivered
            applied[k] = delivered
            ret[k] += reward
            length[k] += 1
            logged_steps[k] += 1
            for i in range(n_obs):
                obs[k, i] = next_obs[i]
            terminated[k] = crashed
            truncated[k] = env_steps[k] >= max_steps and not crashed
            event = event or crashed or truncated[k] or not math.isfinite(td[k])
        steps += 1
        if event:
            break
    return steps


class FusedCartPoleLoop:
    """Runs a BatchTrainer's env, noise, agent and stats many steps per compiled call."""

    def __init__(self, env: cartpole.CartPoleSwingUpBatch, noise: MovingAverageNoise,
                 agent: BatchedActorCritic, stats: EpisodeStats, obs_scale: np.ndarray):
        self.env, self.noise, self.agent, self.stats = env, noise, agent, stats
        self._scale = np.ascontiguousarray(obs_scale, dtype=np.float64)
        n = env.n_envs
        self.terminated, self.truncated = np.zeros(n, np.bool_), np.zeros(n, np.bool_)
        self.td = np.zeros(n)

    @staticmethod
    def supports(env, noise, agent) -> bool:
        return (isinstance(env, cartpole.CartPoleSwingUpBatch)
                and type(noise) in (MovingAverageNoise, WhiteNoise)  # their sample(), nothing else
                and isinstance(agent, BatchedActorCritic) and not agent.squashed)

    def run(self, obs: np.ndarray, active: np.ndarray, limit: int) -> int:
        """Up to `limit` steps from observations obs (B, in), updated in place; steps taken."""
        env, agent, stats, physics = self.env, self.agent, self.stats, self.env.physics
        normals, pos, past, oldest, zeta_scale = self.noise.stream()
        nets = agent.nets
        steps = _run(
            limit, active, obs, self._scale,
            physics.y, env.n_substeps, physics.h, physics.constants, cartpole.FORCE_LIMIT,
            1.0 / cartpole.POLE_ML, cartpole.TRACK_LIMIT, env.terminal_penalty,
            env.reward_factor, env.steps, env.max_steps, env.applied_force,
            normals, pos, past, oldest, zeta_scale,
            nets.params, agent.trace, nets.grad, *agent.update_constants(), *nets.dims,
            *agent.pathwise_constants(), 1.0 / zeta_scale if zeta_scale else 0.0,
            stats.actions, stats.forces, stats.ret, stats.length, stats.env_steps,
            self.terminated, self.truncated, self.td)
        self.noise.advance(steps)
        return steps
