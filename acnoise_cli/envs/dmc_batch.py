"""DeepMind Control Suite tasks behind the batched-env interface, δ = their control timestep.

A thin adapter, so each claim can also be checked on DeepMind's standard versions:
`dmc_cartpole_swingup` and `dmc_cheetah_run`. dm_control itself requires δ to be a whole
multiple of the physics timestep and says so; episodes last a fixed simulated time; its
rewards (in [0, 1] per step) are multiplied by reward_factor like every other task's.
"""

from __future__ import annotations

import numpy as np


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


class DMCBatch:
    """n dm_control environments of one (domain, task), stepped in turn."""

    def __init__(self, domain: str, task: str, dt: float, rngs: list[np.random.Generator],
                 duration: float, reward_factor: float):
        from absl import logging as absl_logging
        from dm_control import suite

        # MuJoCo 4 warns on every model load about an attribute of DeepMind's XML files.
        absl_logging.set_verbosity(absl_logging.ERROR)
        self.dt, self.rngs, self.n_envs = float(dt), list(rngs), len(rngs)
        self.envs = [_load(suite, domain, task, int(g.integers(2**31)), self.dt)
                     for g in self.rngs]
        self.max_steps = int(round(duration / self.dt))
        if self.max_steps < 1 or abs(self.max_steps * self.dt - duration) > 1e-9:
            raise ValueError(f"duration={duration:g} is not a whole multiple of dt={dt:g}")
        spec = self.envs[0].action_spec()
        self.action_dim = spec.shape[0]
        self.action_limit = float(spec.maximum[0])
        physics = self.envs[0].physics
        self.force_limit = physics.model.actuator_gear[:, 0].copy()
        self.obs_dim = sum(int(np.prod(v.shape)) for v in self.envs[0].observation_spec()
                           .values())
        self.reward_factor = float(reward_factor)
        self.applied_force = np.zeros((self.n_envs, self.action_dim))
        self.steps = np.zeros(self.n_envs, int)
        self._obs = np.zeros((self.n_envs, self.obs_dim))

    @staticmethod
    def _flat(observation) -> np.ndarray:
        return np.concatenate([np.ravel(v) for v in observation.values()])

    def reset(self, mask: np.ndarray | None = None) -> np.ndarray:
        rows = range(self.n_envs) if mask is None else np.flatnonzero(mask)
        for k in rows:  # the task's own RandomState, seeded from this env's generator
            self._obs[k] = self._flat(self.envs[k].reset().observation)
            self.steps[k] = 0
        return self._obs.copy()

    def step(self, actions: np.ndarray):
        actions = np.clip(actions, -self.action_limit, self.action_limit)
        reward = np.zeros(self.n_envs)
        for k, env in enumerate(self.envs):
            ts = env.step(actions[k])
            self._obs[k], reward[k] = self._flat(ts.observation), ts.reward or 0.0
            self.applied_force[k] = env.physics.data.actuator_force
        self.steps += 1
        truncated = self.steps >= self.max_steps
        return (self._obs.copy(), reward * self.reward_factor, np.zeros(self.n_envs, bool),
                truncated)

    def snapshot_state(self) -> tuple[dict[str, np.ndarray], dict]:
        """Physics state, solver warm start and each task's RandomState (for resume)."""
        arrays = {"state": np.stack([e.physics.get_state() for e in self.envs]),
                  "warmstart": np.stack([e.physics.data.qacc_warmstart.copy()
                                         for e in self.envs]),
                  "ctrl": np.stack([e.physics.data.ctrl.copy() for e in self.envs]),
                  "steps": self.steps.copy(), "obs": self._obs.copy(),
                  "applied_force": self.applied_force.copy()}
        randoms = []
        for env in self.envs:
            name, keys, pos, has_gauss, cached = env.task.random.get_state()
            randoms.append([name, keys.tolist(), int(pos), int(has_gauss), float(cached)])
        return arrays, {"randoms": randoms}

    def restore_state(self, arrays: dict[str, np.ndarray], plain: dict) -> None:
        for k, env in enumerate(self.envs):
            with env.physics.reset_context():
                env.physics.set_state(arrays["state"][k])
            env.physics.data.qacc_warmstart[...] = arrays["warmstart"][k]
            env.physics.data.ctrl[...] = arrays["ctrl"][k]
            name, keys, pos, has_gauss, cached = plain["randoms"][k]
            env.task.random.set_state((name, np.array(keys, dtype=np.uint32), pos, has_gauss,
                                       cached))
        self.steps[...] = arrays["steps"]
        self._obs[...] = arrays["obs"]
        self.applied_force[...] = arrays["applied_force"]
