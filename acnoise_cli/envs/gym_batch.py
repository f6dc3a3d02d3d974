"""B gymnasium MuJoCo environments behind the batched-env interface (one per agent).

Used for Half-Cheetah and task=gym (any gymnasium MuJoCo env): gymnasium's HalfCheetah-v5
(itself after Wawrzyński's cat-like robot, the paper's ref. [9]) with the control step δ set
through frame_skip × the model's physics timestep (0.01 s), so δ = 0.02 is frame_skip 2.
Episodes last a fixed simulated time (steps = duration/δ). Its reward is a velocity per
step (minus a control cost), so the δ'/δ reward rule applies as to any other task: every
reward is multiplied by reward_factor.
"""

from __future__ import annotations

import numpy as np

MODEL_TIMESTEP = 0.01  # HalfCheetah-v5's MuJoCo timestep (s)
# What determines a MuJoCo simulation's future: positions, velocities, actuator activations,
# controls, and the solver's warm start (without it a resumed run differs in the last bits).
_MJ_STATE = ("qpos", "qvel", "act", "ctrl", "qacc_warmstart")


def quiet_known_mujoco_warnings() -> None:
    """Drop MuJoCo's deprecation warning for `settotalmass`, forward every other warning.

    gymnasium's half_cheetah.xml sets `<compiler settotalmass="14">`; MuJoCo still honours
    it and prints a multi-line notice per env built (dozens per `make reproduce`).
    """
    import sys

    import mujoco

    def forward(message: str) -> None:
        if "'settotalmass' is deprecated" not in message:
            sys.stderr.write(f"WARNING: {message}\n")

    mujoco.set_mju_user_warning(forward)


def frame_skip_for(dt: float, timestep: float = MODEL_TIMESTEP) -> int:
    """The frame_skip giving control step dt; a dt the timestep does not divide is an error."""
    if not dt > 0:
        raise ValueError(f"dt={dt!r} is invalid; expected a positive multiple of {timestep:g} s")
    k = round(dt / timestep)
    if k < 1 or abs(k * timestep - dt) > 1e-9 * max(dt, 1.0):
        lo, hi = max(1, int(dt // timestep)), max(1, int(dt // timestep)) + 1
        raise ValueError(f"dt={dt:g} is not a whole multiple of the physics timestep "
                         f"{timestep:g} s; nearest valid: dt={lo * timestep:g} or "
                         f"dt={hi * timestep:g}")
    return k


def mujoco_snapshot(datas: list, rngs: list[np.random.Generator]
                    ) -> tuple[dict[str, np.ndarray], dict]:
    """The simulation state of several MjData, and the envs' generators, as plain values."""
    arrays = {name: np.stack([getattr(d, name).copy() for d in datas]) for name in _MJ_STATE}
    arrays["time"] = np.array([d.time for d in datas])
    return arrays, {"rngs": [g.bit_generator.state for g in rngs]}


def mujoco_restore(models: list, datas: list, rngs: list[np.random.Generator],
                   arrays: dict[str, np.ndarray], plain: dict) -> None:
    """Undo mujoco_snapshot: write states back into datas (one model each) and generators."""
    import mujoco

    for k, (model, d) in enumerate(zip(models, datas, strict=True)):
        for name in _MJ_STATE:
            getattr(d, name)[...] = arrays[name][k]
        d.time = float(arrays["time"][k])
        mujoco.mj_forward(model, d)
    for gen, state in zip(rngs, plain["rngs"], strict=True):
        gen.bit_generator.state = state


class MujocoBatchState:
    """Checkpoint hooks for batches of MuJoCo simulations (their state lives in C structs).

    A subclass has `rngs`, `steps`, `_obs`, `applied_force` and `_sims()` -> (models, datas).
    """

    _LOOP_STATE = {"steps": "steps", "obs": "_obs", "applied_force": "applied_force"}

    def snapshot_state(self) -> tuple[dict[str, np.ndarray], dict]:
        arrays, plain = mujoco_snapshot(self._sims()[1], self.rngs)
        arrays |= {key: getattr(self, name).copy() for key, name in self._LOOP_STATE.items()}
        return arrays, plain

    def restore_state(self, arrays: dict[str, np.ndarray], plain: dict) -> None:
        mujoco_restore(*self._sims(), self.rngs, arrays, plain)
        for key, name in self._LOOP_STATE.items():
            getattr(self, name)[...] = arrays[key]


def mujoco_env_spec(env_id: str) -> tuple[float, float | None]:
    """(physics timestep, the env's own episode length in seconds: its step limit × its
    own δ) of a gymnasium MuJoCo env with Box actions; ValueError for anything else."""
    import gymnasium as gym

    try:
        env = gym.make(env_id)
    except gym.error.Error as err:
        raise ValueError(f"task.env_id={env_id} cannot be made by gymnasium: {err}") from None
    try:
        space, inner = env.action_space, env.unwrapped
        if not isinstance(space, gym.spaces.Box):
            raise ValueError(f"task.env_id={env_id} has {type(space).__name__} actions; acnoise "
                             "needs continuous-control (Box) actions")
        if not hasattr(inner, "model") or not hasattr(inner, "frame_skip"):
            raise ValueError(f"task.env_id={env_id} is not a gymnasium MuJoCo env; task=gym "
                             "sets δ by frame_skip, so it takes those (Hopper-v5, ...)")
        if not (np.all(np.isfinite(space.low)) and np.all(np.isfinite(space.high))):
            raise ValueError(f"task.env_id={env_id} has an unbounded action box")
        limit = env.spec.max_episode_steps
        return float(inner.model.opt.timestep), None if limit is None else limit * inner.dt
    finally:
        env.close()


class GymBatch(MujocoBatchState):
    """n gymnasium MuJoCo envs stepped in turn; arrays over envs in and out, no auto-reset.

    The policy acts in [−1, 1] per action dimension, mapped affinely onto the env's action
    box (for a box of [−1, 1], as HalfCheetah's, the map is exactly the identity).
    """

    def __init__(self, env_id: str, dt: float, rngs: list[np.random.Generator],
                 duration: float | None, reward_factor: float, **env_kwargs):
        import gymnasium as gym

        self.dt = float(dt)
        timestep, own_duration = mujoco_env_spec(env_id)
        skip = frame_skip_for(self.dt, timestep)
        quiet_known_mujoco_warnings()
        self.envs = [gym.make(env_id, frame_skip=skip, **env_kwargs).unwrapped for _ in rngs]
        self.rngs = list(rngs)
        self.n_envs = len(rngs)
        if duration is None:  # the env's own episode, in seconds, to the nearest step
            if own_duration is None:
                raise ValueError(f"{env_id} has no step limit; set task.env.duration (s)")
            self.max_steps = max(1, int(round(own_duration / self.dt)))
        else:
            self.max_steps = int(round(duration / self.dt))
            if self.max_steps < 1 or abs(self.max_steps * self.dt - duration) > 1e-9:
                raise ValueError(f"duration={duration:g} is not a whole multiple of dt={dt:g}")
        space = self.envs[0].action_space
        self.obs_dim = self.envs[0].observation_space.shape[0]
        self.action_dim = space.shape[0]
        self._center = (space.high + space.low) / 2
        self._half = (space.high - space.low) / 2
        self.action_limit = 1.0  # the range the policy mean must stay in, before the map
        model = self.envs[0].model
        # Actuator maxima at the box's edge: gear × the largest |ctrl| (N·m).
        self.force_limit = model.actuator_gear[:, 0] * np.maximum(-space.low, space.high)
        self.reward_factor = float(reward_factor)
        self.applied_force = np.zeros((self.n_envs, self.action_dim))
        self.steps = np.zeros(self.n_envs, int)
        self._obs = np.zeros((self.n_envs, self.obs_dim))

    def _sims(self) -> tuple[list, list]:
        return [env.model for env in self.envs], [env.data for env in self.envs]

    def reset(self, mask: np.ndarray | None = None) -> np.ndarray:
        """Reset the envs where mask is True (all if None); return all observations."""
        rows = range(self.n_envs) if mask is None else np.flatnonzero(mask)
        for k in rows:  # each env's starts come from its own generator only
            obs, _ = self.envs[k].reset(seed=int(self.rngs[k].integers(2**31)))
            self._obs[k] = obs
            self.steps[k] = 0
        return self._obs.copy()

    def step(self, actions: np.ndarray):
        """Actions (n, action_dim) in [−1, 1] (clipped), mapped onto the env's box;
        (obs, reward, term, trunc)."""
        actions = self._center + np.clip(actions, -1.0, 1.0) * self._half
        reward = np.zeros(self.n_envs)
        terminated = np.zeros(self.n_envs, bool)
        for k, env in enumerate(self.envs):
            obs, r, term, _, _ = env.step(actions[k])
            self._obs[k], reward[k], terminated[k] = obs, r, term
            self.applied_force[k] = env.data.actuator_force
        self.steps += 1
        truncated = (self.steps >= self.max_steps) & ~terminated
        return self._obs.copy(), reward * self.reward_factor, terminated, truncated
