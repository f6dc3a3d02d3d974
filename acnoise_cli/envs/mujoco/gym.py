"""B gymnasium MuJoCo environments behind the batched-env interface (one per agent).

Used for Half-Cheetah and task=gym (any gymnasium MuJoCo env): gymnasium's HalfCheetah-v5
(itself after Wawrzyński's cat-like robot, the paper's ref. [9]) with the control step δ set
through frame_skip × the model's physics timestep (0.01 s), so δ = 0.02 is frame_skip 2.
Episodes last a fixed simulated time (steps = duration/δ). Its reward is a velocity per
step (minus a control cost), so the δ'/δ reward rule applies as to any other task: every
reward is multiplied by reward_factor.

What the MuJoCo batches share lives here too (servo.py builds on it): `frame_skip_for` (δ
as a whole number of physics steps) and `MujocoBatchEnv`, whose checkpoints hold each
simulation's state. The loop over envs, the buffers and truncation are envs/base.py's.

Not gymnasium.vector.SyncVectorEnv: its autoreset modes either reset a done env by itself
(NEXT_STEP, SAME_STEP, from the env's own seed rather than its generator here) or refuse
to step it (DISABLED asserts), where a batch here steps on and resets only on request; and
it returns neither the actuator forces nor our time limit, so the loop over envs would
stay, with its private observation list to checkpoint as well.
"""

from __future__ import annotations

import numpy as np

from acnoise_cli.core.checks import InvalidValue, require, whole_multiple
from acnoise_cli.envs.base import SteppedBatchEnv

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
    return whole_multiple("dt", dt, "the physics timestep", timestep)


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


class MujocoBatchEnv(SteppedBatchEnv):
    """A SteppedBatchEnv of MuJoCo simulations; a subclass has `_sims()` -> (models, datas)."""

    def _sims(self) -> tuple[list, list]:
        raise NotImplementedError

    def _sim_state(self) -> tuple[dict[str, np.ndarray], dict]:
        return mujoco_snapshot(self._sims()[1], self.rngs)

    def _set_sim_state(self, arrays: dict[str, np.ndarray], plain: dict) -> None:
        mujoco_restore(*self._sims(), self.rngs, arrays, plain)


def mujoco_env_spec(env_id: str) -> tuple[float, float | None]:
    """(physics timestep, the env's own episode length in seconds: its step limit × its
    own δ) of a gymnasium MuJoCo env with Box actions; ValueError for anything else."""
    import gymnasium as gym

    quiet_known_mujoco_warnings()  # this is the first model a GymBatch compiles
    try:
        env = gym.make(env_id)
    except gym.error.Error as err:
        raise InvalidValue(f"task.env_id={env_id} cannot be made by gymnasium: {err}") from None
    try:
        space, inner = env.action_space, env.unwrapped
        require(isinstance(space, gym.spaces.Box),
                f"task.env_id={env_id} has {type(space).__name__} actions; acnoise needs "
                "continuous-control (Box) actions")
        require(hasattr(inner, "model") and hasattr(inner, "frame_skip"),
                f"task.env_id={env_id} is not a gymnasium MuJoCo env; task=gym sets δ by "
                "frame_skip, so it takes those (Hopper-v5, ...)")
        require(np.all(np.isfinite(space.low)) and np.all(np.isfinite(space.high)),
                f"task.env_id={env_id} has an unbounded action box")
        limit = env.spec.max_episode_steps
        return float(inner.model.opt.timestep), None if limit is None else limit * inner.dt
    finally:
        env.close()


class GymBatch(MujocoBatchEnv):
    """n gymnasium MuJoCo envs stepped in turn; arrays over envs in and out, no auto-reset.

    The policy acts in [−1, 1] per action dimension, mapped affinely onto the env's action
    box (for a box of [−1, 1], as HalfCheetah's, the map is exactly the identity).
    `distance(k)` is the travel since env k's reset by the env's own `x_velocity` (its
    info, in the locomotion envs: HalfCheetah, Hopper, Walker2d, Ant, Humanoid, ...), logged
    per episode as its forward speed; 0 for an env that reports none.
    """

    # The per-episode travel; from an older checkpoint without it, only the episode in
    # progress logs the travel since the resume.
    _LATER_STATE = {"travel": "_travel"}

    def __init__(self, env_id: str, dt: float, rngs: list[np.random.Generator],
                 duration: float | None, reward_factor: float, **env_kwargs):
        import gymnasium as gym

        timestep, own_duration = mujoco_env_spec(env_id)
        skip = frame_skip_for(dt, timestep)
        own_steps = None
        if duration is None:  # the env's own episode, in seconds, to the nearest step
            require(own_duration is not None,
                    f"{env_id} has no step limit; set task.env.duration (s)")
            own_steps = max(1, int(round(own_duration / float(dt))))
        super().__init__(rngs, dt, duration, own_steps)
        self.envs = [gym.make(env_id, frame_skip=skip, **env_kwargs).unwrapped for _ in rngs]
        space = self.envs[0].action_space
        self._buffers(self.envs[0].observation_space.shape[0], space.shape[0])
        self._center = (space.high + space.low) / 2
        self._half = (space.high - space.low) / 2
        self.action_limit = 1.0  # the range the policy mean must stay in, before the map
        model = self.envs[0].model
        # Actuator maxima at the box's edge: gear × the largest |ctrl| (N·m).
        self.force_limit = model.actuator_gear[:, 0] * np.maximum(-space.low, space.high)
        self.reward_factor = float(reward_factor)
        self._travel = np.zeros(self.n_envs)

    def _sims(self) -> tuple[list, list]:
        return [env.model for env in self.envs], [env.data for env in self.envs]

    def _reset_one(self, k: int) -> np.ndarray:
        # gymnasium seeds the env's start; the seed comes from this env's generator only.
        obs, _ = self.envs[k].reset(seed=int(self.rngs[k].integers(2**31)))
        self._travel[k] = 0.0
        return obs

    def distance(self, k: int) -> float:
        """How far env k has moved forward since its reset [m], as the env measures it."""
        return float(self._travel[k])

    def _actions(self, actions: np.ndarray) -> np.ndarray:
        """Actions (n, action_dim) in [−1, 1] (clipped), mapped onto the env's box."""
        return self._center + np.clip(actions, -1.0, 1.0) * self._half

    def _step_one(self, k: int, command: np.ndarray) -> tuple:
        env = self.envs[k]
        obs, reward, terminated, _, info = env.step(command)
        # x_velocity is the env's (x after − x before) / its dt: the sum is the travel.
        self._travel[k] += info.get("x_velocity", 0.0) * env.dt
        return obs, float(reward) * self.reward_factor, terminated, env.data.actuator_force
