"""Walking robots driven by position servos: the paper's Bioloid setting (Sec. V-D), simulated.

The Bioloid's Dynamixel servos take a desired joint angle and hold it with their own
feedback loop; the policy never commands a torque. Here each motor of a dm_control model
is replaced by a MuJoCo position actuator (a PD servo):

    τ_j = clip(kp_j (q*_j − q_j) − kv_j q̇_j, ±τmax_j),   q*_j = clip(q0_j + a_j · ACTION_SCALE)

with τmax_j the original motor's gear (the same torque budget as dm_control's task), kp_j =
τmax_j / SATURATION_ERROR (the servo saturates 0.1 rad from its set-point, as a Dynamixel
reaches full torque within a few degrees), and kv_j from a damping ratio of 1 about the
joint's own inertia (MuJoCo's `dampratio`); why 0.1 rad: docs/tasks.md. The model is
integrated with `implicitfast`, which keeps stiff servos stable at the model's timestep.
The set-point is clipped to the joint's range. The action a_j is the offset from the
standing pose q0 in units of ACTION_SCALE = 1 rad, with the policy mean kept in [−1, 1].

Models (nothing is downloaded; MuJoCo Menagerie is not used):
- `walker`: dm_control's planar walker (6 servos, 28.5 kg, timestep 2.5 ms).
- `humanoid`: dm_control's humanoid (21 servos, 40.8 kg, timestep 5 ms).
- `bioloid`: a Bioloid-sized humanoid of this package's own (`assets/bioloid.xml`: 18 servos
  with the AX-12A's 1.5 N·m, 1.71 kg, flat feet, timestep 2.5 ms; docs/tasks.md).

Reward per step: `alive_bonus` + the torso subtree's forward velocity [m/s] − SPIN_COST ·
(yaw rate)² [rad²/s²] (the paper's "without spinning about the vertical axis"; the planar
walker cannot spin), times the reward factor δ/δref (eq. 30, δref = 0.03 s). Falling — the
torso centre below the robot's fall height — ends the episode with the unscaled
`fall_penalty`. The alive bonus (1 per 0.03 s, as gymnasium's Walker2d gives 1 per step)
is what makes not falling worth learning: without it a robot that dives forward earns a
positive return. task=walker_gait takes conf/reward/walk_fast.yaml instead (docs/tasks.md).
`distance(k)` is the torso's forward travel since the reset, logged per episode as
its forward speed; `spin_cost(k)` is what spinning has cost since then (the sum of the
reward's −SPIN_COST · yaw rate² terms, reward factor included, as a positive number),
logged per episode as `spin_cost`, so that a return splits exactly into its terms.
Held in its standing pose (zero action), each robot stands for the 12 s.

Standing pose q0 (`standing_qpos`). The walker's is dm_control's `qpos0`. The humanoid's
is the drawn pose leaned back HUMANOID_LEAN at the ankles, soles level, lowered onto the
floor; the Bioloid's is its crouch (BIOLOID_CROUCH), lowered likewise; why, and how they
were found: docs/tasks.md.

Reference gait (`gait`, optional; as in the paper's ref. [5], the policy's output is added
to a periodic reference gait). With a gait the set-point becomes

    q*_j(t) = clip(q0_j + o_j + A_j sin(2π (t/T + φ_j)) + a_j · ACTION_SCALE)

with t = (steps since the episode began) · δ, the time at the start of the control step
(the set-point is held for the step), period T [s], offsets o_j and amplitudes A_j [rad]
and phases φ_j [fractions of a period], one per servo. The observation gains two inputs,
sin and cos of 2π t/T at the next step, so the correction can depend on the phase. The
time comes from `steps`, which checkpoints already hold, so resume stays bit-identical.
Without a gait (null, the default of task=walker and task=humanoid) nothing changes: same
set-points, same inputs. task=walker_gait's gait, how it was found and what it does
alone: docs/tasks.md.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from acnoise_cli.core.checks import number, require
from acnoise_cli.envs.mujoco.gym import MujocoBatchEnv, frame_skip_for

ASSETS = Path(__file__).parent / "assets"
REFERENCE_DT = 0.03  # the paper's Bioloid control step
ACTION_SCALE = 1.0  # rad of set-point offset per unit of action
SATURATION_ERROR = 0.1  # rad: a servo this far from its set-point delivers its full torque
SPIN_COST = 0.1
INIT_NOISE = 0.01  # half-width of the uniform perturbation of the standing pose (rad, rad/s)
HUMANOID_LEAN = 0.027  # rad: the humanoid's standing pose leans back this much (docs/tasks.md)
# The Bioloid's standing crouch, feet flat and torso upright (hip −θ, knee 2θ, ankle −θ), as
# the kit stands: knees bent leave the gait room to lift a foot and lower the hips.
BIOLOID_CROUCH = (("hip_y", -0.35), ("knee", 0.7), ("ankle_y", -0.35))


@dataclass(frozen=True)
class Robot:
    """One dm_control model and what the task reads from it."""

    xml: str
    fall_height: float  # m: torso centre below this counts as fallen
    planar: bool  # True: no yaw, no spin cost
    # Free-root robots only (see standing_qpos): the standing pose leans back this much [rad]
    # at these ankle joints, soles level, and is lowered onto the floor. Empty: qpos0 as is.
    lean: float = 0.0
    ankles: tuple[str, ...] = ()
    # Free-root robots only: joint angles [rad] set before the robot is lowered onto the floor.
    pose: tuple[tuple[str, float], ...] = ()
    bundled: bool = False  # True: `xml` is in this package's assets/, not in dm_control


ROBOTS = {
    "walker": Robot("walker.xml", fall_height=0.8, planar=True),
    "humanoid": Robot("humanoid.xml", fall_height=0.9, planar=False, lean=HUMANOID_LEAN,
                      ankles=("right_ankle_y", "left_ankle_y")),
    "bioloid": Robot("bioloid.xml", fall_height=0.18, planar=False, bundled=True,
                     pose=tuple((f"{side}_{joint}", angle) for side in ("right", "left")
                                for joint, angle in BIOLOID_CROUCH)),
}


@dataclass(frozen=True)
class Gait:
    """A periodic reference gait: set-point offsets o + A sin(2π (t/T + φ)) per servo [rad]."""

    period: float  # T [s]
    amplitude: tuple[float, ...]  # A_j [rad]
    offset: tuple[float, ...]  # o_j [rad], from the standing pose q0
    phase: tuple[float, ...]  # φ_j [fractions of a period]

    @classmethod
    def from_config(cls, cfg: Mapping | None, n_servos: int) -> Gait | None:
        """A Gait from {period, amplitude, offset, phase} (lists of n_servos); None: none."""
        if cfg is None:
            return None
        keys = ("period", "amplitude", "offset", "phase")
        require(set(cfg) == set(keys), f"gait has keys {sorted(cfg)}; expected {', '.join(keys)}")
        period = number("gait.period", cfg["period"], minimum=0)
        lists = {}
        for key in keys[1:]:
            values = cfg[key]
            require(isinstance(values, Sequence) and not isinstance(values, str),
                    f"gait.{key}={values!r} is invalid; expected a list of {n_servos} numbers "
                    "(one per servo)")
            require(len(values) == n_servos, f"gait.{key} has {len(values)} entries; the robot "
                                             f"has {n_servos} servos")
            lists[key] = tuple(float(v) for v in values)
        return cls(period, **lists)

    def offsets(self, t: np.ndarray) -> np.ndarray:
        """Set-point offsets (n, n_servos) at times t (n,) [s]."""
        angle = 2 * np.pi * (np.asarray(t, float)[:, None] / self.period
                             + np.asarray(self.phase))
        return np.asarray(self.offset) + np.asarray(self.amplitude) * np.sin(angle)

    def clock(self, t: float) -> np.ndarray:
        """The policy's phase inputs at time t: (sin, cos) of 2π t/T."""
        angle = 2 * np.pi * t / self.period
        return np.array([np.sin(angle), np.cos(angle)])


def standing_qpos(model, robot: Robot) -> np.ndarray:
    """The standing pose q0 (model.nq,): `model.qpos0`, and for a robot with `ankles` (and
    a free root joint first) its root pitched back by `robot.lean`, each ankle bent so its
    foot's sole is level, and the root lowered until the lowest geom touches the floor (see
    module doc)."""
    import mujoco

    q = model.qpos0.copy()
    if not (robot.ankles or robot.pose):
        return q
    d = mujoco.MjData(model)
    if robot.ankles:
        half = -robot.lean / 2  # a rotation about the world y axis by −lean: the top moves back
        q[3:7] = [np.cos(half), 0.0, np.sin(half), 0.0]
        d.qpos[:] = q
        mujoco.mj_kinematics(model, d)
        for name in robot.ankles:  # the ankle's hinge is its foot's pitch axis
            joint = model.joint(name)
            foot = d.xmat[joint.bodyid[0]].reshape(3, 3)
            q[model.jnt_qposadr[joint.id]] -= np.arctan2(-foot[2, 0], foot[2, 2])
    for name, angle in robot.pose:
        q[model.jnt_qposadr[model.joint(name).id]] = angle
    d.qpos[:] = q
    mujoco.mj_kinematics(model, d)
    floor = model.geom("floor").id
    body = [g for g in range(model.ngeom) if model.geom_bodyid[g] != 0]
    fromto = np.zeros(6)
    q[2] -= min(mujoco.mj_geomDistance(model, d, floor, g, 1.0, fromto) for g in body)
    return q


def servo_model(robot: Robot):
    """The robot's MjModel with every motor replaced by a position servo (see module doc)."""
    import mujoco

    if robot.bundled:
        spec = mujoco.MjSpec.from_string((ASSETS / robot.xml).read_text())
    else:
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


class ServoWalkerBatch(MujocoBatchEnv):
    """n copies of one servo-driven robot, stepped in turn; arrays over envs in and out."""

    def __init__(self, robot: str, dt: float, rngs: list[np.random.Generator],
                 duration: float, reward_factor: float, alive_bonus: float = 1.0,
                 fall_penalty: float = 0.0, gait: Mapping | None = None):
        import mujoco

        require(robot in ROBOTS, f"robot={robot!r} is unknown; valid: {', '.join(ROBOTS)}")
        self.robot = ROBOTS[robot]
        self.model = m = servo_model(self.robot)
        self._skip = frame_skip_for(dt, m.opt.timestep)
        super().__init__(rngs, dt, duration)
        self.datas = [mujoco.MjData(m) for _ in self.rngs]
        joints = m.actuator_trnid[:, 0]
        self._qadr = m.jnt_qposadr[joints]
        self._stand = standing_qpos(m, self.robot)
        self._pose = self._stand[self._qadr].copy()  # the standing pose q0 of the servos
        self._lo, self._hi = m.jnt_range[joints, 0], m.jnt_range[joints, 1]
        self._torso = m.body("torso").id
        self._vel_adr = m.sensor_adr[m.sensor("torso_subtreelinvel").id]
        self.gait = Gait.from_config(gait, m.nu)
        self._buffers(len(self._observe(self.datas[0], 0)), m.nu)
        self.action_limit = 1.0
        self.force_limit = m.actuator_forcerange[:, 1].copy()
        self.reward_factor, self.fall_penalty = float(reward_factor), float(fall_penalty)
        self.alive_bonus = float(alive_bonus)
        self._start_x = np.zeros(self.n_envs)
        self._spin = np.zeros(self.n_envs)

    # The per-episode accumulators; from an older checkpoint without them, only the episode
    # in progress logs the fresh env's values.
    _LATER_STATE = {"start_x": "_start_x", "spin": "_spin"}

    def _observe(self, d, step: int) -> np.ndarray:
        """[torso height, torso orientation, servoed joint angles, all velocities] and, with a
        gait, [sin, cos] of its phase at the start of control step `step`."""
        if self.robot.planar:  # rootz, rootx, rooty: the pitch angle as (sin, cos)
            pitch = d.qpos[2]
            orientation = np.array([np.sin(pitch), np.cos(pitch)])
        else:  # free joint: the torso's rotation matrix's z row tells up from down
            orientation = d.xmat[self._torso].reshape(3, 3)[2]
        clock = () if self.gait is None else self.gait.clock(step * self.dt)
        return np.concatenate([[d.xpos[self._torso, 2]], orientation, d.qpos[self._qadr],
                               d.qvel, clock])

    def _yaw_rate(self, d) -> float:
        if self.robot.planar:
            return 0.0
        local = d.qvel[3:6]  # a free joint's angular velocity, in the body frame
        return float(d.xmat[self._torso].reshape(3, 3)[2] @ local)

    def _sims(self) -> tuple[list, list]:
        return [self.model] * self.n_envs, self.datas

    def _reset_one(self, k: int) -> np.ndarray:
        """Standing pose plus a small perturbation from env k's own generator."""
        import mujoco

        d, rng = self.datas[k], self.rngs[k]
        mujoco.mj_resetData(self.model, d)
        d.qpos[:] = self._stand
        d.qpos[self._qadr] += rng.uniform(-INIT_NOISE, INIT_NOISE, self.action_dim)
        d.qvel[:] = rng.uniform(-INIT_NOISE, INIT_NOISE, self.model.nv)
        d.ctrl[:] = d.qpos[self._qadr]  # the servos start by holding the pose they are in
        mujoco.mj_forward(self.model, d)
        self._start_x[k] = d.xpos[self._torso, 0]
        self._spin[k] = 0.0
        return self._observe(d, 0)

    def distance(self, k: int) -> float:
        """How far env k's torso has moved forward (world x) since its reset [m]."""
        return float(self.datas[k].xpos[self._torso, 0] - self._start_x[k])

    def spin_cost(self, k: int) -> float:
        """What spinning has cost env k's return since its reset (≥ 0)."""
        return float(self._spin[k])

    def _actions(self, actions: np.ndarray) -> np.ndarray:
        """The servos' set-points (n, action_dim) for set-point offsets `actions` [units of
        ACTION_SCALE] (see module doc)."""
        targets = self._pose + np.asarray(actions) * ACTION_SCALE
        if self.gait is not None:
            targets = targets + self.gait.offsets(self.steps * self.dt)
        return np.clip(targets, self._lo, self._hi)

    def _step_one(self, k: int, target: np.ndarray) -> tuple:
        import mujoco

        d = self.datas[k]
        d.ctrl[:] = target
        mujoco.mj_step(self.model, d, nstep=self._skip)
        fallen = d.xpos[self._torso, 2] < self.robot.fall_height
        if fallen:
            return self._observe(d, self.steps[k] + 1), self.fall_penalty, fallen, \
                d.actuator_force
        spin = SPIN_COST * self._yaw_rate(d) ** 2
        self._spin[k] += self.reward_factor * spin
        reward = self.reward_factor * (self.alive_bonus + d.sensordata[self._vel_adr] - spin)
        return self._observe(d, self.steps[k] + 1), reward, fallen, d.actuator_force
