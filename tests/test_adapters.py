"""acnoise noise inside Stable-Baselines3 and behind a gymnasium wrapper."""

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from acnoise_cli.adapters import NoisyActions, SB3ActionNoise
from acnoise_cli.core.noise import MovingAverageNoise, make_noise


class Recording(SB3ActionNoise):
    """The adapter, remembering what SB3 asked of it."""

    def __init__(self, noise):
        super().__init__(noise)
        self.samples, self.resets = [], []

    def __call__(self):
        self.samples.append(super().__call__().copy())
        return self.samples[-1]

    def reset(self, indices=None):
        self.resets.append(None if indices is None else list(indices))
        super().reset(indices)


def test_td3_runs_with_moving_average_noise_per_env():
    pytest.importorskip("stable_baselines3")
    from stable_baselines3 import TD3
    from stable_baselines3.common.env_util import make_vec_env

    env = make_vec_env("Pendulum-v1", n_envs=2, seed=0)
    noise = Recording(MovingAverageNoise(0.3, 5, (2, 1), np.random.default_rng(0)))
    model = TD3("MlpPolicy", env, action_noise=noise, learning_starts=50, seed=0, device="cpu",
                policy_kwargs={"net_arch": [16]})
    model.learn(total_timesteps=420)  # Pendulum episodes are 200 steps: each env ends one
    assert model.action_noise is noise  # SB3 kept ours (no per-env deep copies)
    xs = np.array(noise.samples)
    assert xs.shape[1:] == (2, 1) and len(xs) > 100
    assert not np.allclose(xs[:, 0], xs[:, 1])  # independent noise per env
    assert [0] in noise.resets and [1] in noise.resets  # per env, at its episode end
    # Autocorrelated as asked: eq. 8 gives 2σ²/M between steps, against 2σ² for white noise.
    assert np.mean(np.diff(xs[:, 0, 0]) ** 2) < 0.5 * 2 * 0.3**2


def test_gymnasium_wrapper_adds_noise_and_restarts_it():
    env = NoisyActions(gym.make("Pendulum-v1"), MovingAverageNoise(
        0.5, 4, (1, 1), np.random.default_rng(1)))
    env.reset(seed=0)
    sent = []
    env.env.step = lambda a: (sent.append(np.array(a)), (np.zeros(3), 0.0, False, False, {}))[1]
    for _ in range(50):
        env.step(np.zeros(1, dtype=np.float32))
    sent = np.array(sent)[:, 0]
    assert sent.std() > 0.2 and np.all(np.abs(sent) <= 2.0)
    with pytest.raises(ValueError, match="noise shape"):
        NoisyActions(gym.make("Pendulum-v1"), MovingAverageNoise(0.5, 4, (2, 1),
                                                                 np.random.default_rng(1)))


@pytest.mark.parametrize("kind, params", [("moving_average", {"M": 4}), ("ar1", {"alpha": 0.9}),
                                          ("white", {})])
def test_noisy_actions_pass_gymnasiums_check_env(kind, params):
    """reset(seed=s) reseeds the noise too, so equal seeds and actions give equal steps."""
    noise = make_noise(kind, 0.5, (1, 1), np.random.default_rng(1), **params)
    env = NoisyActions(gym.make("Pendulum-v1"), noise)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # Pendulum's own complaints are not ours
        check_env(env, skip_render_check=True)
    first = [env.reset(seed=5)[0]] + [env.step(np.zeros(1, np.float32))[0] for _ in range(5)]
    again = [env.reset(seed=5)[0]] + [env.step(np.zeros(1, np.float32))[0] for _ in range(5)]
    np.testing.assert_array_equal(first, again)
    other = [env.reset(seed=6)[0]] + [env.step(np.zeros(1, np.float32))[0] for _ in range(5)]
    assert not np.array_equal(first[1:], other[1:])
