"""Cart-Pole Swing-Up whose control step δ (``dt``) is a parameter (paper Sec. V-C).

A pole hangs from a cart on a bounded track; pushing the cart must swing the pole up and keep
it upright.  The physics is integrated with a fixed inner step ``physics_dt`` (RK4) that does
not depend on ``dt``: a control step holds the force for ``dt / physics_dt`` substeps, so two
control steps δ see the very same continuous-time system, only sampled differently.

Equations (Florian 2007, "Correct equations for the dynamics of the cart-pole system",
re-derived here from Newton–Euler for a uniform pole; Barto, Sutton & Anderson 1983 is the
special case without the normal-force terms)::

    θ̈ · l(4/3 − m cosθ (cosθ − μc·sgn ẋ · sinθ)/M)
        = g sinθ − μp θ̇/(m l) − cosθ · [F + m l θ̇² (sinθ + μc·sgn ẋ · cosθ)]/M + μc·sgn ẋ · g cosθ
    ẍ   = [F + m l (θ̇² sinθ − θ̈ cosθ) − μc N sgn ẋ] / M,
    N   = M g − m l (θ̈ sinθ + θ̇² cosθ)          (the track's normal force on the cart)

with M = mc + m, θ the pole angle from upright (positive when the pole leans towards +x),
l the pole's half-length and F the force on the cart along +x.  We take sgn(N ẋ) = sgn ẋ, i.e.
the cart stays pressed onto the track (N > 0); N < 0 needs θ̇² cosθ + θ̈ sinθ > M g/(m l)
≈ 216 s⁻², and even then only the direction of a ~0.005 N friction force would be wrong.

Constants (SI units).  "Barto" = Barto, Sutton & Anderson 1983; Doya 2000 and Wawrzyński 2009
(the paper's [8]) build their swing-up on that cart-pole, but their exact values were not checked
against their texts here::

    name               value    source
    GRAVITY            9.8      Barto (m/s²)
    CART_MASS          1.0      Barto (kg)
    POLE_MASS          0.1      Barto (kg)
    POLE_HALF_LENGTH   0.5      Barto: l is half the pole's length (m)
    CART_FRICTION      5e-4     Barto's μc value, used as Florian's dimensionless Coulomb
                                coefficient (it multiplies the normal force N ≈ 10.8 N): chosen
    POLE_FRICTION      2e-6     Barto's μp (N·m·s), viscous friction at the pivot
    FORCE_LIMIT        10.0     Barto's ±10 N push; the usual swing-up bound |F| ≤ 10 N
    TRACK_LIMIT        2.4      Barto: |x| ≤ 2.4 m
    TERMINAL_PENALTY   -60.0    chosen (see below)
    REFERENCE_DT       0.1      the paper, Sec. V-C: δ = 0.1 s is the reference control step
    DEFAULT_PHYSICS_DT 0.01     chosen: RK4 then keeps energy to ~1e-7 m g l over 10 s
    DEFAULT_DURATION   20.0     chosen: 200 steps at δ = 0.1 s (a swing-up takes a few seconds)
    INIT_NOISE         0.05     chosen: half-width of the uniform initial perturbation

Actions are forces in newtons, clipped to ±FORCE_LIMIT (never rejected: exploration noise may
exceed the box).  The paper's σ = 2 is then 20 % of the force range: large enough that each
0.1 s action visibly changes the cart's velocity (σ δ / M ≈ 0.18 m/s), small enough that the
policy's mean still decides where the cart goes.

Episode: the pole starts hanging down, θ = π, with x, ẋ, θ − π, θ̇ each drawn uniformly from
±INIT_NOISE by the environment's own np.random.Generator.  The per-step reward is
``reward_factor · cos θ`` at the step's end (1 upright, −1 hanging); ``reward_factor`` defaults
to dt / REFERENCE_DT (paper eq. 30) so equal behaviour earns equal return at every δ.  The
cart leaving the track (|x| > TRACK_LIMIT at the end of any physics substep) terminates the
episode; that step's reward is TERMINAL_PENALTY, never scaled.  −60 is well below −1/(1 − γ) =
−20, the worst discounted value of staying on track at the paper's γ = 0.95 for δ = 0.1 (and at
γ' = 0.995 for δ = 0.01 with rewards × 0.1), so crashing never pays off as an escape from the
hanging position's negative rewards (why not −30: docs/tasks.md).  (Undiscounted, a crash
at once, −60, still beats hanging for a whole episode, −200.)  After round(duration/dt)
steps the episode is truncated,
not terminated.

Observation (float64): [x, ẋ, sin θ, cos θ, θ̇].  ``state`` holds the raw [x, ẋ, θ, θ̇]; θ is
not wrapped (it keeps counting full turns); use sin/cos.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import gymnasium as gym
import numpy as np

from acnoise_cli.core.checks import number, whole, whole_multiple
from acnoise_cli.core.seeding import row_generators
from acnoise_cli.envs import cartpole_kernels as kernels
from acnoise_cli.envs.base import BatchEnv

GRAVITY = 9.8
CART_MASS = 1.0
POLE_MASS = 0.1
POLE_HALF_LENGTH = 0.5
CART_FRICTION = 5e-4
POLE_FRICTION = 2e-6
FORCE_LIMIT = 10.0
TRACK_LIMIT = 2.4
TERMINAL_PENALTY = -60.0
REFERENCE_DT = 0.1
DEFAULT_PHYSICS_DT = 0.01
DEFAULT_DURATION = 20.0
INIT_NOISE = 0.05

OBS_DIM = 5
ACTION_DIM = 1

_TOTAL_MASS = CART_MASS + POLE_MASS
POLE_ML = POLE_MASS * POLE_HALF_LENGTH  # m l: the force F enters the kernels as F / (m l)


# ----------------------------------------------------------------------------- physics


def physics_constants(friction: bool) -> np.ndarray:
    """(a, b_a, g_a, mup_a, mu_c, g): the equations' constants divided through by a = m l / M."""
    a = POLE_ML / _TOTAL_MASS
    mu_c = CART_FRICTION if friction else 0.0
    mu_p = POLE_FRICTION if friction else 0.0
    return np.array([a, 4.0 * POLE_HALF_LENGTH / 3.0 / a, GRAVITY / a, mu_p / POLE_ML / a,
                     mu_c, GRAVITY])


class CartPolePhysics:
    """RK4 integration of the cart-pole ODE for n carts at once (compiled: cartpole_kernels).

    `y` (4, n) holds the rows x, θ, ẋ, θ̇.
    """

    def __init__(self, n: int, physics_dt: float, friction: bool = True):
        self.n = n
        self.h = physics_dt
        self.friction = bool(friction)
        self.y = np.zeros((4, n))
        self.constants = physics_constants(self.friction)

    def step(self, force: np.ndarray, n_sub: int, track_limit: float, penalty: float,
             reward_factor: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Clip force (n,) in place to ±FORCE_LIMIT, hold it n_sub substeps: obs, reward, term."""
        obs, reward = np.empty((self.n, OBS_DIM)), np.empty(self.n)
        terminated = np.empty(self.n, dtype=np.bool_)
        kernels.control_step(self.y, force, FORCE_LIMIT, 1.0 / POLE_ML, n_sub, self.h,
                             self.constants, track_limit, penalty, reward_factor, obs, reward,
                             terminated)
        return obs, reward, terminated

    def observe(self) -> np.ndarray:
        """Fresh observations (n, 5) [x, ẋ, sin θ, cos θ, θ̇] of the current state."""
        obs = np.empty((self.n, OBS_DIM))
        kernels.observe(self.y, obs)
        return obs

    def accelerations(self, state: np.ndarray, force: np.ndarray) -> np.ndarray:
        """(ẍ, θ̈) (n, 2) at states (n, 4) [x, ẋ, θ, θ̇] under forces (n,) — for checks."""
        y = np.ascontiguousarray(np.asarray(state, dtype=np.float64)[:, [0, 2, 1, 3]].T)
        out = np.empty((2, y.shape[1]))
        kernels.accelerations(y, np.asarray(force, dtype=np.float64) / POLE_ML, self.constants, out)
        return out.T.copy()

    def energy(self) -> np.ndarray:
        """Total mechanical energy (n,) [J]; potential zero at pivot height."""
        _, th, xd, thd = self.y
        c = np.cos(th)
        kinetic = 0.5 * _TOTAL_MASS * xd**2 + POLE_ML * c * xd * thd
        kinetic += (2.0 / 3.0) * POLE_ML * POLE_HALF_LENGTH * thd**2
        return kinetic + POLE_ML * GRAVITY * c


# ----------------------------------------------------------------------------- batch env


class CartPoleSwingUpBatch(BatchEnv):
    """n_envs independent Cart-Pole Swing-Ups stepped together (one compiled call per step).

    step() does not reset: an env that is done keeps its final observation and state until
    the caller passes it to reset(mask); stepping it anyway just continues the simulation.
    Its reset and step are vectorised over the carts rather than BatchEnv's loop of one env
    at a time: a Python call per cart would cost more than the compiled step itself.
    """

    def __init__(
        self,
        n_envs: int,
        dt: float = REFERENCE_DT,
        *,
        physics_dt: float = DEFAULT_PHYSICS_DT,
        duration: float = DEFAULT_DURATION,
        reward_factor: float | None = None,
        terminal_penalty: float = TERMINAL_PENALTY,
        friction: bool = True,
        rngs: np.random.Generator | Sequence[np.random.Generator],
    ):
        n_envs = whole("n_envs", n_envs)
        self.physics_dt = number("physics_dt", physics_dt, minimum=0)
        self.n_substeps = whole_multiple("dt", number("dt", dt, minimum=0), "physics_dt",
                                         self.physics_dt)
        super().__init__(row_generators(rngs, n_envs), dt, duration)
        self.duration = self.max_steps * self.dt
        if reward_factor is None:
            reward_factor = self.dt / REFERENCE_DT
        self.reward_factor = number("reward_factor", reward_factor, minimum=0)
        self.obs_dim, self.action_dim = OBS_DIM, ACTION_DIM
        self.force_limit, self.track_limit = FORCE_LIMIT, TRACK_LIMIT
        self.action_limit = FORCE_LIMIT  # the action is the force
        self.terminal_penalty = number("terminal_penalty", terminal_penalty)
        self.applied_force = np.zeros(n_envs)
        self.physics = CartPolePhysics(n_envs, self.physics_dt, friction)

    @property
    def state(self) -> np.ndarray:
        """Copy of the physical state (n_envs, 4): [x, ẋ, θ, θ̇], θ from upright, unwrapped."""
        return self.physics.y[[0, 2, 1, 3]].T.copy()

    def set_state(self, state: np.ndarray) -> None:
        """Overwrite the physical state with (n_envs, 4) [x, ẋ, θ, θ̇]; step counters stay."""
        state = np.asarray(state, dtype=np.float64)
        if state.shape != (self.n_envs, 4):
            raise ValueError(f"state shape {state.shape} is invalid; expected ({self.n_envs}, 4)")
        self.physics.y[:] = state[:, [0, 2, 1, 3]].T

    def energy(self) -> np.ndarray:
        """Total mechanical energy (n_envs,) [J] of the current state."""
        return self.physics.energy()

    def reset(self, mask: np.ndarray | None = None) -> np.ndarray:
        """Reset envs where mask (n_envs,) is True (all if None); return all obs (n_envs, 5)."""
        y = self.physics.y
        for k in self._rows(mask):
            # Each env draws only from its own generator: its starts do not depend on others.
            x, xd, dth, thd = self.rngs[k].uniform(-INIT_NOISE, INIT_NOISE, size=4)
            y[:, k] = (x, math.pi + dth, xd, thd)
            self.steps[k] = 0
        return self.physics.observe()

    def step(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Apply forces (n_envs, 1) or (n_envs,) [N] for dt; return obs, reward, term, trunc.

        Shapes: obs (n_envs, 5), reward (n_envs,) float, terminated/truncated (n_envs,) bool.
        Actions outside ±force_limit are clipped.  A crash takes precedence over the time
        limit: truncated is False where terminated is True.
        """
        force = np.asarray(actions, dtype=np.float64)
        if force.size != self.n_envs:
            raise ValueError(
                f"actions shape {force.shape} is invalid; expected ({self.n_envs}, 1) "
                f"or ({self.n_envs},)"
            )
        # A fresh copy: the compiled step clips it in place, and it is kept as applied_force.
        force = np.array(force.reshape(self.n_envs), dtype=np.float64)
        obs, reward, terminated = self.physics.step(force, self.n_substeps, TRACK_LIMIT,
                                                    self.terminal_penalty, self.reward_factor)
        self.applied_force = force  # what the actuator delivered (for load metrics)
        return obs, reward, terminated, self._count_step(terminated)


# ----------------------------------------------------------------------------- gymnasium env


class CartPoleSwingUpEnv(gym.Env):
    """The Cart-Pole Swing-Up as a single gymnasium env (a CartPoleSwingUpBatch of one)."""

    metadata = {"render_modes": []}

    def __init__(
        self,
        dt: float = REFERENCE_DT,
        *,
        physics_dt: float = DEFAULT_PHYSICS_DT,
        duration: float = DEFAULT_DURATION,
        reward_factor: float | None = None,
        terminal_penalty: float = TERMINAL_PENALTY,
        friction: bool = True,
        render_mode: str | None = None,
    ):
        if render_mode is not None:
            raise ValueError(f"render_mode={render_mode!r} is unsupported; valid: None")
        self.render_mode = None
        self.batch = CartPoleSwingUpBatch(
            1,
            dt,
            physics_dt=physics_dt,
            duration=duration,
            reward_factor=reward_factor,
            terminal_penalty=terminal_penalty,
            friction=friction,
            rngs=[np.random.default_rng()],  # replaced by self.np_random at every reset
        )
        self.dt, self.max_steps = self.batch.dt, self.batch.max_steps
        self.metadata = {"render_modes": [], "render_fps": 1.0 / self.dt}
        high = np.array([np.inf, np.inf, 1.0, 1.0, np.inf])
        self.observation_space = gym.spaces.Box(-high, high, dtype=np.float64)
        self.action_space = gym.spaces.Box(-FORCE_LIMIT, FORCE_LIMIT, (1,), dtype=np.float64)

    def reset(
        self, *, seed: int | None = None, options: dict | None = None
    ) -> tuple[np.ndarray, dict]:
        """Start an episode; seed (re)creates self.np_random, which draws the initial state."""
        super().reset(seed=seed)
        self.batch.rngs[0] = self.np_random
        return self.batch.reset()[0], {}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
        """Apply a force (1,) [N] for dt (clipped to ±FORCE_LIMIT)."""
        obs, reward, terminated, truncated = self.batch.step(action)
        return obs[0], float(reward[0]), bool(terminated[0]), bool(truncated[0]), {}

