"""The batch-env base: episode length, truncation, masked reset, the step loop, checkpoints."""

from types import SimpleNamespace

import numpy as np
import pytest

from acnoise_cli.core.checks import InvalidValue
from acnoise_cli.envs.base import SteppedBatchEnv
from acnoise_cli.envs.cartpole import CartPoleSwingUpBatch
from acnoise_cli.store import snapshot


class Walk(SteppedBatchEnv):
    """Each env a point on a line: the action moves it; past x = 5 it terminates."""

    def __init__(self, n: int = 3, dt: float = 0.1, duration: float | None = 0.5):
        super().__init__([np.random.default_rng(k) for k in range(n)], dt, duration)
        self._buffers(obs_dim=1, action_dim=1)
        self.x = np.zeros(n)
        self.reward_factor = 0.5

    def _reset_one(self, k):
        self.x[k] = self.rngs[k].uniform(-1.0, 1.0)
        return [self.x[k]]

    def _step_one(self, k, command):
        self.x[k] += command[0]
        return [self.x[k]], self.x[k] * self.reward_factor, self.x[k] > 5.0, command

    def _sim_state(self):
        return {"x": self.x.copy()}, {"rngs": [g.bit_generator.state for g in self.rngs]}

    def _set_sim_state(self, arrays, plain):
        self.x[...] = arrays["x"]
        for gen, state in zip(self.rngs, plain["rngs"], strict=True):
            gen.bit_generator.state = state


def test_episodes_are_truncated_at_max_steps_unless_they_terminate():
    env = Walk(duration=0.5)
    assert env.max_steps == 5
    env.reset()
    env.x[:] = [0.0, 0.0, 3.0]
    for t in range(1, 6):
        obs, reward, terminated, truncated = env.step(np.array([[0.1], [0.1], [0.5]]))
        np.testing.assert_array_equal(env.steps, [t] * 3)
        np.testing.assert_array_equal(obs[:, 0], env.x)
        np.testing.assert_array_equal(reward, env.x * 0.5)
        np.testing.assert_array_equal(env.applied_force[:, 0], [0.1, 0.1, 0.5])
        # Env 2 passes x = 5 on the 5th step: terminated, so not truncated.
        np.testing.assert_array_equal(terminated, [False, False, t == 5])
        np.testing.assert_array_equal(truncated, [t == 5, t == 5, False])


def test_a_masked_reset_resets_only_the_masked_envs():
    env = Walk()
    first = env.reset()
    for _ in range(3):
        env.step(np.full((3, 1), 0.25))
    before = env.reset(np.zeros(3, bool))  # nothing selected: nothing changes
    states = [g.bit_generator.state for g in env.rngs]
    after = env.reset(np.array([False, True, False]))
    np.testing.assert_array_equal(env.steps, [3, 0, 3])
    np.testing.assert_array_equal(after[[0, 2]], before[[0, 2]])
    np.testing.assert_allclose(after[[0, 2]], first[[0, 2]] + 0.75, rtol=0, atol=1e-12)
    assert after[1, 0] != before[1, 0] and after[1, 0] == env.x[1]
    # Only the reset env drew from its generator, and only from its own.
    assert [g.bit_generator.state for g in env.rngs][::2] == states[::2]
    assert env.rngs[1].bit_generator.state != states[1]
    with pytest.raises(InvalidValue, match=r"mask shape \(2,\) is invalid; expected \(3,\)"):
        env.reset(np.ones(2, bool))


def test_the_duration_must_be_whole_control_steps():
    with pytest.raises(InvalidValue, match="duration=0.55 is not a whole multiple of dt=0.1; "
                                           "nearest valid: duration=0.5 or duration=0.6"):
        Walk(duration=0.55)
    with pytest.raises(InvalidValue, match="dt=0 is invalid"):
        Walk(dt=0)
    with pytest.raises(InvalidValue, match="duration is required"):
        Walk(duration=None)


def test_a_restored_checkpoint_continues_bit_identically():
    env, actions = Walk(), np.random.default_rng(9).normal(0.0, 1.0, (12, 3, 1))
    env.reset()
    for a in actions[:4]:
        env.step(a)
    arrays, plain = snapshot.capture(SimpleNamespace(env=env))
    resumed = Walk()
    resumed.reset()
    snapshot.restore(SimpleNamespace(env=resumed), arrays, plain)
    for a in actions[4:]:
        out, again = env.step(a), resumed.step(a)
        for x, y in zip(out, again, strict=True):
            np.testing.assert_array_equal(x, y)
        done = out[2] | out[3]
        np.testing.assert_array_equal(env.reset(done), resumed.reset(done))


def test_cartpole_shares_the_truncation_and_the_masked_reset():
    env = CartPoleSwingUpBatch(2, 0.1, duration=0.3, rngs=[np.random.default_rng(k)
                                                           for k in range(2)])
    first = env.reset()
    for t in range(1, 4):
        _, _, terminated, truncated = env.step(np.zeros(2))
        assert not terminated.any() and list(truncated) == [t == 3] * 2
    stepped = env.reset(np.array([True, False]))
    np.testing.assert_array_equal(env.steps, [0, 3])
    assert (stepped[0] != first[0]).any()
    with pytest.raises(InvalidValue, match="mask shape"):
        env.reset(np.ones(3, bool))
