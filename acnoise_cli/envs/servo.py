"""Walking robots driven by position servos: the paper's Bioloid setting (Sec. V-D), simulated.

The Bioloid's Dynamixel servos take a desired joint angle and hold it with their own
feedback loop; the policy never commands a torque. Here each motor of a dm_control model
is replaced by a MuJoCo position actuator (a PD servo):

    τ_j = clip(kp_j (q*_j − q_j) − kv_j q̇_j, ±τmax_j),   q*_j = clip(q0_j + a_j · ACTION_SCALE)

with τmax_j the original motor's gear (the same torque budget as dm_control's task), kp_j =
τmax_j / SATURATION_ERROR (the servo saturates 0.1 rad from its set-point, as a Dynamixel
reaches full torque within a few degrees), and kv_j from a damping ratio of 1 about the
joint's own inertia (MuJoCo's `dampratio`). Softer servos (0.5 rad) made standing still an
active balance problem: the walker's ankles (2 × 40 N·m/rad) were weaker than gravity's pull
(~280 N·m per rad of lean) and it toppled even with a zero action. The model is
integrated with `implicitfast`, which keeps stiff servos stable at the model's timestep.
The set-point is clipped to the joint's range. The action a_j is the offset from the
standing pose q0 in units of ACTION_SCALE = 1 rad, with the policy mean kept in [−1, 1].

Models (both ship with dm_control, so nothing is downloaded; MuJoCo Menagerie is not used):
- `walker`: dm_control's planar walker (6 servos, 28.5 kg, timestep 2.5 ms).
- `humanoid`: dm_control's humanoid (21 servos, 40.8 kg, timestep 5 ms).

Reward per step: `alive_bonus` + the torso subtree's forward velocity [m/s] − SPIN_COST ·
(yaw rate)² [rad²/s²] (the paper's "without spinning about the vertical axis"; the planar
walker cannot spin), times the reward factor δ/δref (eq. 30, δref = 0.03 s). Falling — the
torso centre below the robot's fall height — ends the episode with the unscaled
`fall_penalty`. The alive bonus (1 per 0.03 s, as gymnasium's Walker2d gives 1 per step)
is what makes not falling worth learning: without it a robot that dives forward earns a
positive return. Held in its standing pose, the walker stands; the humanoid topples in ~2 s.
The paper's ref. [5] adds the policy's output to a periodic reference gait; this stand-in
learns the whole set-point signal (no reference gait).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .gym_batch import MujocoBatchState, frame_skip_for

REFERENCE_DT = 0.03  # the paper's Bioloid control step
ACTION_SCALE = 1.0  # rad of set-point offset per unit of action
SATURATION_ERROR = 0.1  # rad: a servo this far from its set-point delivers its full torque
SPIN_COST = 0.1
INIT_NOISE = 0.01  # half-width of the uniform perturbation of the standing pose (rad, rad/s)


@dataclass(frozen=True)
class Robot:
    """One dm_control model and what the task reads from it."""

    xml: str
    fall_height: float  # m: torso centre below this counts as fallen
    planar: bool  # True: no yaw, no spin cost


ROBOTS = {
    "walker": Robot("walker.xml", fall_height=0.8, planar=True),
    "humanoid": Robot("humanoid.xml", fall_height=0.9, planar=False),
}


def servo_model(robot: Robot):
    """The robot's MjModel with every motor replaced by a position servo (see module doc)."""
    import mujoco
    from dm_control.suite import common

    spec = mujoco.MjSpec.from_string(common.read_model(robot.xml), include=common.ASSETS)
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    for act in spec.actuators:
        torque = float(act.gear[0])
        act.gear[0] = 1.0
        act.set_to_position(kp=torque / SATURATION_ERROR, dampratio=1.0)
        act.ctrllimited = mujoco.mjtLimited.mjLIMITED_FALSE  # set-points are clipped here
        act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.forcerange = [-torque, torque]
    return spec.compile()


class ServoWalkerBatch(MujocoBatchState):
    """n copies of one servo-driven robot, stepped in turn; arrays over envs in and out."""

    def __init__(self, robot: str, dt: float, rngs: list[np.random.Generator],
                 duration: float, reward_factor: float, alive_bonus: float = 1.0,
                 fall_penalty: float = 0.0):
        import mujoco

        if robot not in ROBOTS:
            raise ValueError(f"robot={robot!r} is unknown; valid: {', '.join(ROBOTS)}")
        self.robot = ROBOTS[robot]
        self.model = servo_model(self.robot)
        self.dt = float(dt)
        self._skip = frame_skip_for(self.dt, self.model.opt.timestep)
        self.max_steps = int(round(duration / self.dt))
        if self.max_steps < 1 or abs(self.max_steps * self.dt - duration) > 1e-9:
            raise ValueError(f"duration={duration:g} is not a whole multiple of dt={dt:g}")
        self.datas = [mujoco.MjData(self.model) for _ in rngs]
        self.rngs, self.n_envs = list(rngs), len(rngs)
        m = self.model
        joints = m.actuator_trnid[:, 0]
        self._qadr = m.jnt_qposadr[joints]
        self._pose = m.qpos0[self._qadr].copy()  # the standing pose q0 of the servoed joints
        self._lo, self._hi = m.jnt_range[joints, 0], m.jnt_range[joints, 1]
        self._torso = m.body("torso").id
        self._vel_adr = m.sensor_adr[m.sensor("torso_subtreelinvel").id]
        self.action_dim = m.nu
        self.obs_dim = len(self._observe(self.datas[0]))
        self.action_limit = 1.0
        self.force_limit = m.actuator_forcerange[:, 1].copy()
        self.reward_factor, self.fall_penalty = float(reward_factor), float(fall_penalty)
        self.alive_bonus = float(alive_bonus)
        self.applied_force = np.zeros((self.n_envs, self.action_dim))
        self.steps = np.zeros(self.n_envs, int)
        self._obs = np.zeros((self.n_envs, self.obs_dim))

    def _observe(self, d) -> np.ndarray:
        """[torso height, torso orientation, servoed joint angles, all velocities]."""
        if self.robot.planar:  # rootz, rootx, rooty: the pitch angle as (sin, cos)
            pitch = d.qpos[2]
            orientation = np.array([np.sin(pitch), np.cos(pitch)])
        else:  # free joint: the torso's rotation matrix's z row tells up from down
            orientation = d.xmat[self._torso].reshape(3, 3)[2]
        return np.concatenate([[d.xpos[self._torso, 2]], orientation, d.qpos[self._qadr],
                               d.qvel])

    def _yaw_rate(self, d) -> float:
        if self.robot.planar:
            return 0.0
        local = d.qvel[3:6]  # a free joint's angular velocity, in the body frame
        return float(d.xmat[self._torso].reshape(3, 3)[2] @ local)

    def _sims(self) -> tuple[list, list]:
        return [self.model] * self.n_envs, self.datas

    def reset(self, mask: np.ndarray | None = None) -> np.ndarray:
        """Standing pose plus a small perturbation from each env's own generator."""
        import mujoco

        rows = range(self.n_envs) if mask is None else np.flatnonzero(mask)
        for k in rows:
            d, rng = self.datas[k], self.rngs[k]
            mujoco.mj_resetData(self.model, d)
            d.qpos[self._qadr] += rng.uniform(-INIT_NOISE, INIT_NOISE, self.action_dim)
            d.qvel[:] = rng.uniform(-INIT_NOISE, INIT_NOISE, self.model.nv)
            d.ctrl[:] = d.qpos[self._qadr]  # the servos start by holding the pose they are in
            mujoco.mj_forward(self.model, d)
            self._obs[k] = self._observe(d)
            self.steps[k] = 0
        return self._obs.copy()

    def step(self, actions: np.ndarray):
        """Set-point offsets (n, action_dim) [units of ACTION_SCALE]; (obs, reward, term, trunc)."""
        import mujoco

        targets = np.clip(self._pose + np.asarray(actions) * ACTION_SCALE, self._lo, self._hi)
        reward = np.zeros(self.n_envs)
        terminated = np.zeros(self.n_envs, bool)
        for k, d in enumerate(self.datas):
            d.ctrl[:] = targets[k]
            mujoco.mj_step(self.model, d, nstep=self._skip)
            self._obs[k] = self._observe(d)
            self.applied_force[k] = d.actuator_force
            terminated[k] = d.xpos[self._torso, 2] < self.robot.fall_height
            speed = d.sensordata[self._vel_adr]
            reward[k] = (self.fall_penalty if terminated[k] else
                         self.reward_factor * (self.alive_bonus + speed
                                               - SPIN_COST * self._yaw_rate(d) ** 2))
        self.steps += 1
        truncated = (self.steps >= self.max_steps) & ~terminated
        return self._obs.copy(), reward, terminated, truncated
