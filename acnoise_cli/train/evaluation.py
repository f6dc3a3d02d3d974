"""Noise-free evaluation: the trainer's episodes with learning and noise off, g(s) alone.

Training episodes show the policy with its exploration noise, which on the walkers is
what knocks the robot over; what a trained controller does without it is a different
question, answered here after training (`eval_episodes` per seed, `eval.csv` beside
`episodes.csv`). Each seed's env continues its own random stream, so the numbers are as
reproducible as training's, resumed runs included.
"""

from __future__ import annotations

import numpy as np


def evaluate(trainer, episodes: int) -> list[list[dict]]:
    """Per seed, `episodes` log rows of g(s) alone (none for a seed that diverged), with g
    and the env's starts as the seed's last training episode left them, whichever seeds
    shared its batch."""
    trainer.back_to_training_end()
    n = len(trainer.seeds)
    # A conditioning agent's extra inputs are the noise's state, all 0 without noise (and
    # only its critic reads them).
    pad = np.zeros((n, trainer.agent_inputs - trainer.env.obs_dim))
    no_noise = np.zeros((n, trainer.env.action_dim))
    return trainer.play(
        episodes, lambda obs: trainer.agent.act(np.concatenate([obs, pad], axis=1), no_noise))


def open_loop(trainer, episodes: int) -> list[list[dict]] | None:
    """Per seed, `episodes` rows of the task's motion primitive alone (a zero correction, no
    noise), or None for a task without one. Each env draws its starts from a stream of its
    own for this, and gets its training stream back after: the baseline does not depend on
    how long the seed trained, and nothing after it changes."""
    env = trainer.env
    if getattr(env, "gait", None) is None:
        return None
    kept = env.rngs
    env.rngs = [np.random.default_rng([seed, 3]) for seed in trainer.seeds]
    try:
        zero = np.zeros((len(trainer.seeds), env.action_dim))
        return trainer.play(episodes, lambda obs: zero.copy())
    finally:
        env.rngs = kept
