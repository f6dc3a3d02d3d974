"""Noise-free evaluation: each trained seed's policy mean g(s) played with learning off.

Training episodes show the policy with its exploration noise, which on the walkers is
what knocks the robot over; what a trained controller does without it is a different
question, answered here after training (`eval_episodes` per seed, `eval.csv` beside
`episodes.csv`). Each seed's env continues its own random stream, so the numbers are as
reproducible as training's, resumed runs included.
"""

from __future__ import annotations

import numpy as np

from .episode_stats import EpisodeStats


def evaluate(trainer, episodes: int) -> list[list[dict]]:
    """Per seed, `episodes` log rows of g(s) alone (none for a seed that diverged)."""
    env, agent, n = trainer.env, trainer.agent, len(trainer.seeds)
    playing = np.array([status == "finished" for status in trainer.loop.status])
    rows: list[list[dict]] = [[] for _ in range(n)]
    stats = EpisodeStats(n, env.action_dim, env.max_steps, env.force_limit)
    # A conditioning agent's extra inputs are the noise's state, all 0 without noise (and
    # only its critic reads them).
    pad = np.zeros((n, trainer.agent_inputs - env.obs_dim))
    no_noise = np.zeros((n, env.action_dim))
    obs = env.reset() * trainer.obs_scale
    while any(len(rows[k]) < episodes for k in np.flatnonzero(playing)):
        action = agent.act(np.concatenate([obs, pad], axis=1), no_noise)
        action[~playing] = 0.0  # a diverged seed's weights may be NaN: keep its env sane
        obs, reward, terminated, truncated = env.step(action)
        obs = obs * trainer.obs_scale
        stats.add(action, env.applied_force, reward)
        done = terminated | truncated
        if done.any():
            for k in np.flatnonzero(done):
                row = stats.pop(k, bool(terminated[k]), trainer.dt)
                if playing[k] and len(rows[k]) < episodes:
                    rows[k].append(row)
            obs = env.reset(done) * trainer.obs_scale
    return rows
