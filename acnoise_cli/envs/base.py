"""What every batch of n envs (one per agent) shares; the interface is in envs/__init__.py.

`BatchEnv` owns the episode's length: the duration checked to be a whole number of control
steps (`max_steps`), the per-env step counters `steps`, truncation when a counter reaches
max_steps, and which envs a reset mask selects. `SteppedBatchEnv` adds what SB3's
DummyVecEnv does: the observation and applied-force buffers, a masked reset that calls the
task's `_reset_one(k)` for each selected env, a step that calls its `_step_one(k, action)`
for each env in turn, and checkpoint hooks that save those buffers with the task's own
simulator state. A task writes its reset-one and step-one; Cart-Pole, whose step is one
compiled call over all carts, uses `BatchEnv` alone.

Nothing resets on its own: an env that is done keeps its last observation until the caller
passes it to reset(mask), and each env draws its starts from its own generator `rngs[k]`
(read at each reset, so a caller may swap the list for another stream).
"""

from __future__ import annotations

import numpy as np

from acnoise_cli.core.checks import InvalidValue, number, require, whole_multiple

# The buffers a checkpoint holds besides the simulators: key -> attribute.
_LOOP_STATE = {"steps": "steps", "obs": "_obs", "applied_force": "applied_force"}


class BatchEnv:
    """n envs with one control step dt and one episode length; subclasses add the rest of
    the interface (obs_dim, action_dim, action_limit, force_limit, reward_factor,
    applied_force, reset, step)."""

    def __init__(self, rngs: list[np.random.Generator], dt: float, duration: float | None,
                 own_steps: int | None = None):
        """An episode lasts duration / dt steps, which must be a whole number ≥ 1; with
        duration None, the env's own episode length, own_steps."""
        self.dt = number("dt", dt, minimum=0)
        self.rngs = list(rngs)
        self.n_envs = len(self.rngs)
        if duration is None:
            require(own_steps is not None, "duration is required: the env has no episode "
                                           "length of its own")
            self.max_steps = int(own_steps)
        else:
            self.max_steps = whole_multiple("duration", duration, "dt", self.dt)
        self.steps = np.zeros(self.n_envs, dtype=np.int64)  # control steps since each reset
        # max_steps per env: numpy compares two arrays faster than an array and a Python int.
        self._limit = np.full(self.n_envs, self.max_steps)

    def reset_stream(self, k: int) -> dict:
        """The state of what env k's next resets draw from (plain values)."""
        return self.rngs[k].bit_generator.state

    def set_reset_stream(self, k: int, state: dict) -> None:
        self.rngs[k].bit_generator.state = state

    def _rows(self, mask: np.ndarray | None):
        """The envs a reset mask (n_envs,) selects: all if None."""
        if mask is None:
            return range(self.n_envs)
        mask = np.asarray(mask, dtype=bool)
        if mask.shape != (self.n_envs,):  # not require(): its message would be built each call
            raise InvalidValue(f"mask shape {mask.shape} is invalid; expected ({self.n_envs},)")
        return np.flatnonzero(mask)

    def _count_step(self, terminated: np.ndarray) -> np.ndarray:
        """Advance every counter by one step; truncated where an env reached max_steps and
        did not terminate (a termination takes precedence over the time limit)."""
        self.steps += 1
        return np.greater(self.steps >= self._limit, terminated)  # a > b: a and not b


class SteppedBatchEnv(BatchEnv):
    """n independent simulators stepped in turn; arrays over envs in and out.

    A subclass calls `_buffers(obs_dim, action_dim)` once its sizes are known, and writes:
    - `_reset_one(k)` -> env k's first observation, drawn from rngs[k] only;
    - `_actions(actions)` -> the per-env commands (clipped, mapped), all envs at once;
    - `_step_one(k, command)` -> (obs, reward, terminated, applied force) of env k, the
      reward already scaled as the task scales it;
    - `_sim_state()` -> (arrays, plain values) and `_set_sim_state(arrays, plain)`: the
      simulators' state and the generators, for checkpoints.
    """

    def _buffers(self, obs_dim: int, action_dim: int) -> None:
        self.obs_dim, self.action_dim = int(obs_dim), int(action_dim)
        self.applied_force = np.zeros((self.n_envs, self.action_dim))
        self._obs = np.zeros((self.n_envs, self.obs_dim))

    def reset(self, mask: np.ndarray | None = None) -> np.ndarray:
        """Reset the envs where mask is True (all if None); return all observations."""
        for k in self._rows(mask):
            self._obs[k] = self._reset_one(k)
            self.steps[k] = 0
        return self._obs.copy()

    def step(self, actions: np.ndarray):
        """Actions (n_envs, action_dim); (obs, reward, terminated, truncated)."""
        commands = self._actions(actions)
        reward = np.zeros(self.n_envs)
        terminated = np.zeros(self.n_envs, dtype=bool)
        for k in range(self.n_envs):
            obs, reward[k], terminated[k], force = self._step_one(k, commands[k])
            self._obs[k], self.applied_force[k] = obs, force
        truncated = self._count_step(terminated)
        return self._obs.copy(), reward, terminated, truncated

    def _actions(self, actions: np.ndarray) -> np.ndarray:
        return actions

    def _reset_one(self, k: int) -> np.ndarray:
        raise NotImplementedError

    def _step_one(self, k: int, command: np.ndarray) -> tuple:
        raise NotImplementedError

    def _sim_state(self) -> tuple[dict[str, np.ndarray], dict]:
        raise NotImplementedError

    def _set_sim_state(self, arrays: dict[str, np.ndarray], plain: dict) -> None:
        raise NotImplementedError

    # The simulators' state lives outside Python attributes (MuJoCo's C structs), so the
    # checkpoint asks for it (store.snapshot calls these instead of walking attributes).
    # A subclass's own buffers, key -> attribute, added after checkpoints had been written:
    # a checkpoint without one leaves the fresh env's value.
    _LATER_STATE: dict[str, str] = {}

    def snapshot_state(self) -> tuple[dict[str, np.ndarray], dict]:
        arrays, plain = self._sim_state()
        arrays |= {key: getattr(self, name).copy()
                   for key, name in (_LOOP_STATE | self._LATER_STATE).items()}
        return arrays, plain

    def restore_state(self, arrays: dict[str, np.ndarray], plain: dict) -> None:
        self._set_sim_state(arrays, plain)
        for key, name in _LOOP_STATE.items():
            getattr(self, name)[...] = arrays[key]
        for key, name in self._LATER_STATE.items():
            if key in arrays:
                getattr(self, name)[...] = arrays[key]
