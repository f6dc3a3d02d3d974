"""acnoise noise for other code: Stable-Baselines3 `action_noise`, and a gymnasium wrapper.

    from stable_baselines3 import TD3
    noise = MovingAverageNoise(sigma=0.3, M=5, shape=(n_envs, action_dim), rng=rng)
    TD3("MlpPolicy", vec_env, action_noise=SB3ActionNoise(noise))

SB3 adds action_noise() to the policy's actions in its normalised [−1, 1] space, so σ is
in those units. SB3 deep-copies a plain ActionNoise once per env, which would give every
env the same noise; this adapter is already vectorised (one independent stream per env
row) and SB3 resets the rows of the envs whose episode ended.
"""

from __future__ import annotations

from collections.abc import Iterable

import gymnasium as gym
import numpy as np

from acnoise_cli.core.noise import NoiseProcess

try:  # optional: only for SB3 users
    from stable_baselines3.common.noise import VectorizedActionNoise as _SB3Vectorized
except ImportError:  # pragma: no cover - exercised only without SB3
    _SB3Vectorized = object


class SB3ActionNoise(_SB3Vectorized):
    """Any acnoise process as SB3 `action_noise` (TD3, DDPG, SAC), one row per env."""

    def __init__(self, noise: NoiseProcess):
        if _SB3Vectorized is object:
            raise ImportError("SB3ActionNoise needs stable-baselines3 (pip install acnoise[bench])")
        # Not calling the parent: it deep-copies a base noise per env (identical streams).
        self.noise = noise
        self.n_envs = noise.shape[0]

    def __call__(self) -> np.ndarray:
        """The next ξ of every env: (n_envs, action_dim)."""
        return self.noise.sample()

    def reset(self, indices: Iterable[int] | None = None) -> None:
        """Restart the given envs' noise (all if None), as SB3 does at episode ends."""
        if indices is None:
            self.noise.reset()
            return
        mask = np.zeros(self.n_envs, bool)
        mask[list(indices)] = True
        self.noise.reset(mask)

    def __repr__(self) -> str:
        return f"SB3ActionNoise({self.noise!r})"


class NoisyActions(gym.ActionWrapper, gym.utils.RecordConstructorArgs):
    """Adds acnoise noise to a (deterministic) policy's actions; restarts it at every reset.

    reset(seed=s) also reseeds the noise, from s (through a SeedSequence keyed apart from
    the env's own use of s), so equal seeds and actions give equal steps, as gymnasium's
    check_env expects.
    """

    def __init__(self, env: gym.Env, noise: NoiseProcess, clip: bool = True):
        # Recorded so that gymnasium can rebuild the wrapped env from its spec (check_env does).
        gym.utils.RecordConstructorArgs.__init__(self, noise=noise, clip=clip)
        gym.ActionWrapper.__init__(self, env)
        shape = env.action_space.shape
        if noise.shape != (1, int(np.prod(shape))):
            raise ValueError(f"noise shape {noise.shape} is invalid for action shape {shape}; "
                             f"expected (1, {int(np.prod(shape))})")
        self.noise, self.clip = noise, clip

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        if seed is None:
            self.noise.reset()
        else:
            self.noise.reseed(np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(1,))))
        return self.env.reset(seed=seed, options=options)

    def action(self, action):
        noisy = np.asarray(action, dtype=float) + self.noise.sample()[0].reshape(
            self.env.action_space.shape)
        if self.clip:
            noisy = np.clip(noisy, self.env.action_space.low, self.env.action_space.high)
        return noisy.astype(self.env.action_space.dtype)
