"""The actor-critic on Cart-Pole, many steps per compiled call: the Fig. 3b training loop.

Why: the generic step (train.trainer.BatchTrainer) calls ~10 compiled kernels and numpy
functions per control step, and for 10 agents that dispatch costs more than the arithmetic (~70 µs
per batched step against a few µs of flops per agent). Here one numba call runs noise,
policy, physics, logging and the TD(λ) update of every agent for up to a block of steps,
and returns to Python only at an event: an episode that ended, an agent whose TD error is
no longer finite, a used-up block of noise, or the caller's step limit (a checkpoint).

All state stays in the usual objects (env, noise, agent, episode stats, the loop's obs),
updated in place, so checkpoints, resume and the bookkeeping at events are the generic
ones; the compiled loop sees them through one FusedState, namedtuples (which numba takes
as arguments) of references to their arrays and of their fixed constants. The arithmetic
is the generic path's, from the same per-row kernels (tanh included) in the same order,
so both paths give the same numbers bit for bit (tests). Each agent is still its own
loop iteration: agent k's numbers do not depend on the rest of the batch.
One difference: an agent that has finished its episodes (or diverged) is no longer
stepped here, while the generic path goes on stepping and updating it unlogged (either
way its evaluation starts from where its training ended: BatchTrainer.back_to_training_end).

Used when the task is Cart-Pole, the algorithm the actor-critic with a linear mean (the
default), and the noise a moving average (white is M = 1), under either density; anything
else runs the generic step.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from acnoise_cli.algos.actor_critic import BatchedActorCritic
from acnoise_cli.algos.mlp_kernels import (
    actor_critic_row,
    critic_head_row,
    gradient_row,
    heads_row,
    history_score_row,
    preactivation_row,
    state_slope_row,
    tanh_inplace,
)
from acnoise_cli.core.noise import MovingAverageNoise, WhiteNoise
from acnoise_cli.envs import cartpole
from acnoise_cli.envs.cartpole_kernels import step_cart
from acnoise_cli.train.episode_stats import EpisodeStats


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


class CartPoleState(NamedTuple):
    """The batch env's arrays (written in place) and its fixed constants."""
    y: np.ndarray  # (4, B) physics state
    steps: np.ndarray  # (B,) control steps since each env's reset
    applied: np.ndarray  # (B,) force delivered at the last step
    n_sub: int
    h: float
    phys: np.ndarray  # physics_constants()
    force_limit: float
    inv_ml: float
    track_limit: float
    penalty: float
    reward_factor: float
    max_steps: int


class NoiseState(NamedTuple):
    """MovingAverageNoise.stream(): normals (B, block, dim) from pos, past ζ (B, M−1, dim)
    with ring slot oldest next; and 1/ζ scale, the noise-state inputs' scale."""
    normals: np.ndarray
    pos: int
    past: np.ndarray
    oldest: int
    zeta_scale: float
    inv_state_scale: float


class AgentState(NamedTuple):
    """BatchedActorCritic's weights, traces, gradient scratch and fixed update constants."""
    params: np.ndarray  # (B, size)
    trace: np.ndarray  # (B, size)
    grad: np.ndarray  # (B, size)
    gamma: float  # update_constants() ...
    decay: float
    inv_var: float
    step_size: np.ndarray
    bound: float
    pullback_step: np.ndarray
    n_in: int  # ... nets.dims ...
    nh: int
    n_out: int
    first_state: int  # ... pathwise_constants(); b_vec empty under the marginal density
    b_vec: np.ndarray
    path_weight: float
    actor_step: np.ndarray
    z_grad: np.ndarray  # ... history_constants(); (B, 0, out, R) unless score=history
    source: np.ndarray
    coef: np.ndarray
    state_b: np.ndarray
    state_c: np.ndarray
    moving: np.ndarray


class StatsState(NamedTuple):
    """EpisodeStats' accumulators of the episodes in progress."""
    actions: np.ndarray  # (B, max_steps, out)
    forces: np.ndarray  # (B, max_steps, 1)
    ret: np.ndarray
    length: np.ndarray
    env_steps: np.ndarray


class LoopState(NamedTuple):
    """The trainer's observations (B, in) and active mask; the last step's flags and TD errors."""
    obs: np.ndarray
    obs_scale: np.ndarray
    active: np.ndarray
    terminated: np.ndarray
    truncated: np.ndarray
    td: np.ndarray


class FusedState(NamedTuple):
    """Everything `_run` reads or writes."""
    env: CartPoleState
    noise: NoiseState
    agent: AgentState
    stats: StatsState
    loop: LoopState


@njit(cache=True)
def _run(state: tuple, limit: int) -> int:
    """Up to `limit` steps of every active agent; stops after a step with an event, or when
    the noise block is used up. Returns the steps taken; the loop's terminated, truncated
    and td (B,) are the last step's. Under the conditional density (b_vec not empty) the
    agent's inputs are the observations and the noise's state, its own action a − Σ past ζ,
    and the actor also takes the pathwise step, or with score=history (z_grad not empty)
    the history score's part instead (actor_critic.BatchedActorCritic.learn).

    state: a FusedState as plain tuples, named again here. Why: numba's dispatcher types
    plain tuples in C but namedtuples in Python, which added ~20–25 µs to each call (a call
    that takes no step costs ~10–17 µs in all). One function, longer than the rest, on
    purpose: split into per-agent helpers that take the namedtuples, the loop took ~20%
    more CPU time (Cart-Pole δ = 0.1, 10 seeds); so the groups are named once here.
    """
    env, noise, agent = CartPoleState(*state[0]), NoiseState(*state[1]), AgentState(*state[2])
    stats, loop = StatsState(*state[3]), LoopState(*state[4])
    n_agents, n_obs = loop.obs.shape
    n_in, nh, n_out = agent.n_in, agent.nh, agent.n_out
    conditional = agent.b_vec.shape[0] > 0
    history = agent.z_grad.shape[1] > 0
    extra = np.zeros(agent.params.shape[1] if history else 0)
    unit, old = np.empty(n_out), np.empty(agent.z_grad.shape[1])
    hidden, hidden_next = np.empty(2 * nh), np.empty(nh)  # at s: actor, critic; at s': critic
    mean, xi, action, u = np.empty(n_out), np.empty(n_out), np.empty(n_out), np.empty(n_out)
    predicted, own, du = np.empty(n_out), np.empty(n_out), np.empty(n_out)
    x, x_next, path = np.empty(n_in), np.empty(n_in), np.empty(agent.params.shape[1])
    slope = np.ones(n_out)  # a linear mean
    raw, next_obs = np.empty(n_obs), np.empty(n_obs)
    ring_size, log_size = max(noise.past.shape[1], 1), stats.actions.shape[1]
    steps = 0
    while steps < limit and noise.pos + steps < noise.normals.shape[1]:
        ring = (noise.oldest + steps) % ring_size
        event = False
        for k in range(n_agents):
            loop.terminated[k] = loop.truncated[k] = False
            if not loop.active[k]:
                continue
            p, past = agent.params[k], noise.past[k]
            _inputs(loop.obs[k], past, ring, noise.inv_state_scale, x)
            _moving_average(noise.normals[k], noise.pos + steps, past, ring, noise.zeta_scale,
                            xi, predicted)
            preactivation_row(p, x, n_in, nh, n_out, 0, hidden)
            tanh_inplace(hidden)
            value = heads_row(p, hidden, n_in, nh, n_out, mean)
            for o in range(n_out):
                action[o] = mean[o] + xi[o]
            delivered, reward, crashed = step_cart(
                env.y, k, action[0], env.force_limit, env.inv_ml, env.n_sub, env.h, env.phys,
                env.track_limit, env.penalty, env.reward_factor, raw)
            env.steps[k] += 1
            for i in range(n_obs):
                next_obs[i] = raw[i] * loop.obs_scale[i]
            _inputs(next_obs, past, ring + 1, noise.inv_state_scale, x_next)
            preactivation_row(p, x_next, n_in, nh, n_out, nh, hidden_next)
            tanh_inplace(hidden_next)
            next_value = critic_head_row(p, hidden_next, n_in, nh, n_out)
            for o in range(n_out):
                own[o] = action[o] - predicted[o] if conditional else action[o]
            if history:
                for o in range(n_out):
                    du[o] = own[o] - mean[o]
                history_score_row(p, x, hidden, du, agent.inv_var, slope, agent.z_grad[k],
                                  agent.source, agent.coef, agent.state_b, agent.state_c,
                                  agent.moving, n_in, nh, n_out, unit, path, old, extra)
            elif conditional:
                state_slope_row(p, hidden_next, n_in, nh, n_out, agent.first_state,
                                agent.b_vec, agent.path_weight * (0.0 if crashed else 1.0), du)
                gradient_row(p, x, hidden, du, n_in, nh, n_out, path)
            loop.td[k] = actor_critic_row(
                p, agent.trace[k], agent.grad[k], x, hidden, mean, value, own, reward,
                next_value, crashed, agent.gamma, agent.decay, agent.inv_var, slope,
                agent.step_size, agent.bound, agent.pullback_step, n_in, nh, n_out, u, extra)
            if conditional and not history:
                for i in range(p.shape[0]):
                    p[i] += agent.actor_step[i] * path[i]
            slot = stats.length[k] % log_size  # as EpisodeStats: past its budget it wraps
            for o in range(n_out):
                stats.actions[k, slot, o] = action[o]
            stats.forces[k, slot, 0] = delivered
            env.applied[k] = delivered
            stats.ret[k] += reward
            stats.length[k] += 1
            stats.env_steps[k] += 1
            for i in range(n_obs):
                loop.obs[k, i] = next_obs[i]
            loop.terminated[k] = crashed
            loop.truncated[k] = env.steps[k] >= env.max_steps and not crashed
            event = event or crashed or loop.truncated[k] or not math.isfinite(loop.td[k])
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
        # Built once: their arrays are written in place (checkpoint restores too), all but
        # env.applied_force, which env.step() replaces: run() checks that one.
        physics = env.physics
        self._env_state = CartPoleState(
            physics.y, env.steps, env.applied_force, env.n_substeps, physics.h,
            physics.constants, cartpole.FORCE_LIMIT, 1.0 / cartpole.POLE_ML,
            cartpole.TRACK_LIMIT, env.terminal_penalty, env.reward_factor, env.max_steps)
        self._agent_state = AgentState(agent.nets.params, agent.trace, agent.nets.grad,
                                       *agent.update_constants(), *agent.nets.dims,
                                       *agent.pathwise_constants(),
                                       *agent.history_constants())
        self._stats_state = StatsState(stats.actions, stats.forces, stats.ret, stats.length,
                                       stats.env_steps)

    @staticmethod
    def supports(env, noise, agent) -> bool:
        return (isinstance(env, cartpole.CartPoleSwingUpBatch)
                and type(noise) in (MovingAverageNoise, WhiteNoise)  # their sample(), nothing else
                and isinstance(agent, BatchedActorCritic) and not agent.squashed)

    def run(self, obs: np.ndarray, active: np.ndarray, limit: int) -> int:
        """Up to `limit` steps from observations obs (B, in), updated in place; steps taken."""
        if self._env_state.applied is not self.env.applied_force:  # env.step() replaces it
            self._env_state = self._env_state._replace(applied=self.env.applied_force)
        # Per call: the noise's block and ring positions move, and the trainer's obs array
        # is a new one after every reset.
        normals, pos, past, oldest, zeta_scale = self.noise.stream()
        noise = NoiseState(normals, pos, past, oldest, zeta_scale,
                           1.0 / zeta_scale if zeta_scale else 0.0)
        loop = LoopState(obs, self._scale, active, self.terminated, self.truncated, self.td)
        state = FusedState(self._env_state, noise, self._agent_state, self._stats_state, loop)
        steps = _run(tuple(map(tuple, state)), limit)  # plain tuples: see _run
        self.noise.advance(steps)
        return steps
