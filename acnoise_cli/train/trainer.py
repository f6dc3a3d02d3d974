"""B agents trained together: the step loop over one configuration's seeds.

Seeds are a batch dimension: B agents, each with its own env, noise stream and weights
derived from its seed, stepped together so one set of array operations serves all seeds.
"""

from __future__ import annotations

from collections.abc import Callable
from types import SimpleNamespace

import numpy as np

from acnoise_cli.algos import make_agent
from acnoise_cli.algos.conditioning import NoiseConditioning, Unconditioned
from acnoise_cli.algos.replay import check_fits
from acnoise_cli.core.errors import UserError
from acnoise_cli.core.noise import make_noise
from acnoise_cli.core.specs import AlgoSpec, NoiseSpec, RunSpec, TaskSpec
from acnoise_cli.core.timescale import Setup
from acnoise_cli.envs import make_batch_env
from acnoise_cli.train.episode_stats import EpisodeStats, walked
from acnoise_cli.train.fused_loop import FusedCartPoleLoop

LogFn = Callable[[int, dict], None]  # (agent, its finished episode's log row)


def seed_generators(seed: int) -> tuple[np.random.Generator, ...]:
    """(env, noise, agent) generators of one seed; independent, and never shared across seeds."""
    return tuple(np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(3))


def _scale(task: TaskSpec, obs_dim: int) -> np.ndarray:
    if task.obs_scale is None:
        return np.ones(obs_dim)
    if len(task.obs_scale) != obs_dim:
        raise UserError(f"task.obs_scale has {len(task.obs_scale)} entries; "
                        f"the env has {obs_dim} inputs")
    return np.asarray(task.obs_scale, dtype=float)


def _make_noise(noise: NoiseSpec, env, rngs: list[np.random.Generator]):
    return make_noise(noise.kind, noise.sigma, (len(rngs), env.action_dim), rngs, **noise.params)


def _noise_view(algo: AlgoSpec, noise) -> NoiseConditioning | Unconditioned:
    return NoiseConditioning(noise) if algo.density == "conditional" else Unconditioned()


def _make_agent(algo: AlgoSpec, setup: Setup, env, rngs: list[np.random.Generator],
                view: NoiseConditioning | Unconditioned):
    return make_agent(algo.name, env.obs_dim + view.extra_inputs, env.action_dim, setup, rngs,
                      action_bound=env.action_limit, device=algo.device, **algo.options,
                      **view.agent_options())


def check_buildable(spec: RunSpec) -> int:
    """Build the run's trainer for one seed: bad dt or algorithm options fail here, before
    anything is written; so does a replay memory whose batch of seeds the device cannot
    hold (one seed's is checked as it is built). Returns the bytes one seed's replay
    memory holds (0 for an on-policy learner), so a caller can check arms run at once."""
    agent = BatchTrainer(spec, spec.seeds[:1], spec.episodes, fused=False).agent
    mem = getattr(agent, "mem", None)  # the replay learner's (ACER); none on-policy
    if mem is None:
        return 0
    try:
        check_fits(spec.batch, mem.capacity, mem.step_bytes, mem.device)
    except ValueError as err:
        raise UserError(f"algo={spec.algo.name}: {err}") from None
    return mem.capacity * mem.step_bytes


def _plain(row: dict) -> dict:
    """A log row in plain Python types (checkpoints store it as JSON)."""
    return {key: value.item() if isinstance(value, np.generic) else value
            for key, value in row.items()}


class BatchTrainer:
    """len(seeds) agents trained together; its mutable state is exactly what a checkpoint holds."""

    def __init__(self, spec: RunSpec, seeds: list[int], episodes: int, fused: bool = True):
        """fused=False forces the generic per-step path where `fused_loop` would apply."""
        gens = [seed_generators(s) for s in seeds]
        env_rngs, noise_rngs, agent_rngs = (list(g) for g in zip(*gens, strict=True))
        setup = spec.effective.setup
        self.env = make_batch_env(spec.task, setup, env_rngs)
        self.noise = _make_noise(spec.noise, self.env, noise_rngs)
        self._view = _noise_view(spec.algo, self.noise)
        self.agent = _make_agent(spec.algo, setup, self.env, agent_rngs, self._view)
        self.stats = EpisodeStats(len(seeds), self.env.action_dim, self.env.max_steps,
                                  self.env.force_limit)
        nets = self.agent.nets
        # As agent k's last training episode ended (valid where final_kept[k]): its parameters
        # and its env's reset stream. The generic path goes on stepping and updating a
        # finished agent, unlogged, until its whole batch has finished; its evaluation
        # starts from these instead, as it would have alone.
        self.loop = SimpleNamespace(
            steps=0, returns=[[] for _ in seeds], status=["running"] * len(seeds),
            active=np.ones(len(seeds), bool), obs=None,
            final_params=np.stack([nets.agent_params(k) for k in range(len(seeds))]),
            final_streams=[None] * len(seeds), final_kept=np.zeros(len(seeds), bool),
            beyond=[[] for _ in seeds])
        # beyond[k]: the log rows of a finished agent's episodes since, unlogged, so that a
        # longer run of the same seeds can go on from a checkpoint of this one (reopen).
        self._scale = _scale(spec.task, self.env.obs_dim)
        self._dt, self._episodes, self.seeds = setup.dt, episodes, list(seeds)
        self.loop.obs = self.env.reset() * self._scale
        # Not part of checkpointed(): it holds only references to the objects above.
        self._fused = (FusedCartPoleLoop(self.env, self.noise, self.agent, self.stats,
                                         self._scale)
                       if fused and FusedCartPoleLoop.supports(self.env, self.noise, self.agent)
                       else None)

    def checkpointed(self) -> SimpleNamespace:
        """The objects whose state a checkpoint captures (everything that changes)."""
        return SimpleNamespace(env=self.env, noise=self.noise, agent=self.agent,
                               stats=self.stats, loop=self.loop)

    def step(self, log: LogFn | None = None, limit: int = 1) -> list[float]:
        """Up to `limit` steps of every agent (fewer if an episode ends or an agent diverges);
        returns the returns of episodes that just finished."""
        fused = self._fused
        if fused is None:
            terminated, truncated, td = self._generic_step()
        else:
            self.loop.steps += fused.run(self.loop.obs, self.loop.active, limit)
            terminated, truncated, td = fused.terminated, fused.truncated, fused.td
        return self._after_step(terminated, truncated, td, log)

    def _generic_step(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """One step of every agent through the env, noise and agent objects' own methods."""
        loop = self.loop
        inputs, predicted = self._view.inputs(loop.obs)
        action = self.agent.act(inputs, self.noise.sample())
        next_obs, reward, terminated, truncated = self.env.step(action)
        loop.obs = next_obs * self._scale
        td = self.agent.learn(action - predicted, reward, self._view.inputs(loop.obs)[0],
                              terminated)
        self.stats.add(action, self.env.applied_force, reward)
        loop.steps += 1
        return terminated, truncated, td

    def _after_step(self, terminated: np.ndarray, truncated: np.ndarray, td: np.ndarray,
                    log: LogFn | None) -> list[float]:
        """Mark diverged agents, log finished episodes and restart those envs."""
        loop, stats = self.loop, self.stats
        diverged = () if np.isfinite(td).all() else np.flatnonzero(loop.active & ~np.isfinite(td))
        for k in diverged:
            loop.status[k] = f"diverged at episode {stats.finished[k] + 1}, step {stats.length[k]}"
            loop.active[k] = False
        done = terminated | truncated
        finished = []
        if done.any():
            past_budget = done & ~loop.active & (np.array(loop.status) == "finished")
            for k, row in self.end_episodes(stats, terminated, past_budget):
                loop.beyond[k].append(_plain(row))
            for k, row in self.end_episodes(stats, terminated, done & loop.active):
                loop.returns[k].append(row["return"])
                finished.append(row["return"])
                if log is not None:
                    log(k, row)
                if row["episode"] >= self._episodes:
                    loop.active[k], loop.status[k] = False, "finished"
                    self._keep_final(k)
            loop.obs = self.env.reset(done) * self._scale
            self.noise.reset(done)
            self.agent.start_episodes(done)
        return finished

    def play(self, episodes: int, policy: Callable[[np.ndarray], np.ndarray]
             ) -> list[list[dict]]:
        """The trainer with learning and noise off: per seed that finished training,
        `episodes` log rows of actions = policy(scaled obs), with statistics of their own
        (training's, and the agents, are left as they are)."""
        env, n = self.env, len(self.seeds)
        playing = np.array([status == "finished" for status in self.loop.status])
        rows: list[list[dict]] = [[] for _ in range(n)]
        stats = EpisodeStats(n, env.action_dim, env.max_steps, env.force_limit)
        obs = env.reset() * self._scale
        while any(len(rows[k]) < episodes for k in np.flatnonzero(playing)):
            action = policy(obs)
            action[~playing] = 0.0  # a diverged seed's weights may be NaN: keep its env sane
            obs, reward, terminated, truncated = env.step(action)
            obs = obs * self._scale
            stats.add(action, env.applied_force, reward)
            done = terminated | truncated
            if done.any():
                for k, row in self.end_episodes(stats, terminated, done):
                    if playing[k] and len(rows[k]) < episodes:
                        rows[k].append(row)
                obs = env.reset(done) * self._scale
        return rows

    def reopen(self, log: LogFn | None = None) -> None:
        """After resuming a checkpoint of a shorter run of the same seeds: every agent that
        finished there short of this trainer's budget goes on, and the episodes it ran past
        its old budget are logged now. (A resumed run of the same budget has none.)"""
        loop = self.loop
        for k, status in enumerate(loop.status):
            if status != "finished" or len(loop.returns[k]) >= self._episodes:
                continue
            rows, loop.beyond[k] = loop.beyond[k], []
            if len(loop.returns[k]) + len(rows) >= self._episodes:
                raise ValueError(f"agent {k} ran past this budget unlogged; it cannot go on")
            for row in rows:
                loop.returns[k].append(row["return"])
                if log is not None:
                    log(k, row)
            loop.status[k], loop.active[k], loop.final_kept[k] = "running", True, False

    def _keep_final(self, k: int) -> None:
        loop = self.loop
        loop.final_params[k] = self.agent.nets.agent_params(k)
        loop.final_streams[k] = self.env.reset_stream(k)
        loop.final_kept[k] = True

    def back_to_training_end(self) -> None:
        """Give every agent that has finished training its parameters and env reset stream
        of that moment back (a checkpoint from before they were kept has none: then the
        current ones stay)."""
        for k in np.flatnonzero(self.loop.final_kept):
            self.agent.nets.set_agent_params(k, self.loop.final_params[k])
            self.env.set_reset_stream(k, self.loop.final_streams[k])

    def end_episodes(self, stats: EpisodeStats, terminated: np.ndarray, which: np.ndarray
                     ) -> list[tuple[int, dict]]:
        """(agent, log row) of each episode that ends where `which` is True, taken from
        `stats` (training's, or an evaluation's own)."""
        return [(k, stats.pop(k, bool(terminated[k]), self._dt, *walked(self.env, k)))
                for k in np.flatnonzero(which)]

    @property
    def extendable(self) -> bool:
        """Whether a longer run of these seeds can go on from this trainer's state (reopen):
        on the generic path a finished agent goes on as in a longer run, and `beyond` keeps
        its episodes. The fused loop stops a finished agent while the noise stream it
        shares with the batch moves on, so its seeds could not pick up where they were."""
        return self._fused is None

    @property
    def running(self) -> bool:
        return bool(self.loop.active.any())

    @property
    def obs_scale(self) -> np.ndarray:
        return self._scale

    @property
    def dt(self) -> float:
        return self._dt

    @property
    def noise_view(self) -> NoiseConditioning | Unconditioned:
        """How the agent sees the noise: its inputs from scaled observations, and whether
        they include the noise's state."""
        return self._view

    @property
    def agent_inputs(self) -> int:
        """The agent's input size: the env's observations, and the noise's state if it
        conditions on it."""
        return self.env.obs_dim + self._view.extra_inputs
