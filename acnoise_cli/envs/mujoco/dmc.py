"""DeepMind Control Suite tasks behind the batched-env interface, δ = their control timestep.

A thin adapter, so each claim can also be checked on DeepMind's standard versions:
`dmc_cartpole_swingup` and `dmc_cheetah_run`. dm_control itself requires δ to be a whole
multiple of the physics timestep and says so; episodes last a fixed simulated time; its
rewards (in [0, 1] per step) are multiplied by reward_factor like every other task's.
"""

from __future__ import annotations

import numpy as np

from acnoise_cli.envs.base import SteppedBatchEnv


def _load(suite, domain: str, task: str, seed: int, dt: float):
    """One suite env with control timestep dt. Some tasks (walker's, ...) fix their own
    control timestep in their loader, so it cannot be passed; for those the env's number
    of physics steps per control step is set after loading, as its constructor would."""
    from dm_control.rl import control

    kwargs = {"random": seed, "time_limit": float("inf")}
    try:
        return suite.load(domain, task, task_kwargs=kwargs,
                          environment_kwargs={"control_timestep": dt})
    except TypeError:  # "got multiple values for keyword argument 'control_timestep'"
        env = suite.load(domain, task, task_kwargs=kwargs)
        env._n_sub_steps = control.compute_n_steps(dt, env.physics.timestep())
        return env


class DMCBatch(SteppedBatchEnv):
    """n dm_control environments of one (domain, task), stepped in turn."""

    def __init__(self, domain: str, task: str, dt: float, rngs: list[np.random.Generator],
                 duration: float, reward_factor: float):
        from absl import logging as absl_logging
        from dm_control import suite

        # MuJoCo 4 warns on every model load about an attribute of DeepMind's XML files.
        absl_logging.set_verbosity(absl_logging.ERROR)
        # Loading first: dm_control's own check of dt against the physics timestep comes
        # before the duration's check against dt.
        envs = [_load(suite, domain, task, int(g.integers(2**31)), float(dt)) for g in rngs]
        super().__init__(rngs, dt, duration)
        self.envs = envs
        spec = self.envs[0].action_spec()
        self._buffers(sum(int(np.prod(v.shape)) for v in self.envs[0].observation_spec()
                          .values()), spec.shape[0])
        self.action_limit = float(spec.maximum[0])
        self.force_limit = self.envs[0].physics.model.actuator_gear[:, 0].copy()
        self.reward_factor = float(reward_factor)

    @staticmethod
    def _flat(observation) -> np.ndarray:
        return np.concatenate([np.ravel(v) for v in observation.values()])

    def _reset_one(self, k: int) -> np.ndarray:
        # The task draws the start from its own RandomState, seeded from this env's generator.
        return self._flat(self.envs[k].reset().observation)

    def _actions(self, actions: np.ndarray) -> np.ndarray:
        return np.clip(actions, -self.action_limit, self.action_limit)

    def _step_one(self, k: int, command: np.ndarray) -> tuple:
        env = self.envs[k]
        ts = env.step(command)
        # Episodes end at max_steps only: a task's own termination (discount 0) is not read.
        return (self._flat(ts.observation), float(ts.reward or 0.0) * self.reward_factor,
                False, env.physics.data.actuator_force)

    def _sim_state(self) -> tuple[dict[str, np.ndarray], dict]:
        """Physics state, solver warm start and each task's RandomState (for resume)."""
        arrays = {"state": np.stack([e.physics.get_state() for e in self.envs]),
                  "warmstart": np.stack([e.physics.data.qacc_warmstart.copy()
                                         for e in self.envs]),
                  "ctrl": np.stack([e.physics.data.ctrl.copy() for e in self.envs])}
        return arrays, {"randoms": [self.reset_stream(k) for k in range(self.n_envs)]}

    def reset_stream(self, k: int) -> list:
        """Env k's task RandomState, which draws its starts, as plain values."""
        name, keys, pos, has_gauss, cached = self.envs[k].task.random.get_state()
        return [name, keys.tolist(), int(pos), int(has_gauss), float(cached)]

    def set_reset_stream(self, k: int, state: list) -> None:
        name, keys, pos, has_gauss, cached = state
        self.envs[k].task.random.set_state((name, np.array(keys, dtype=np.uint32), pos,
                                            has_gauss, cached))

    def _set_sim_state(self, arrays: dict[str, np.ndarray], plain: dict) -> None:
        for k, env in enumerate(self.envs):
            with env.physics.reset_context():
                env.physics.set_state(arrays["state"][k])
            env.physics.data.qacc_warmstart[...] = arrays["warmstart"][k]
            env.physics.data.ctrl[...] = arrays["ctrl"][k]
            self.set_reset_stream(k, plain["randoms"][k])
