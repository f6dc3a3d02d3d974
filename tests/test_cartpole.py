"""Cart-Pole Swing-Up: physics, dt-independence, episode rules, batching and gymnasium API."""

from __future__ import annotations

import math
import subprocess
import sys
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from scipy.integrate import solve_ivp

from acnoise_cli import CARTPOLE_ENV_ID, register_envs
from acnoise_cli.envs import cartpole as cp

ML = cp.POLE_MASS * cp.POLE_HALF_LENGTH
TOTAL_MASS = cp.CART_MASS + cp.POLE_MASS
MGL = ML * cp.GRAVITY  # energy scale m g l ≈ 0.49 J


def _batch(dt: float = 0.1, n: int = 1, seed: int = 0, **kw) -> cp.CartPoleSwingUpBatch:
    """A reset batch env whose k-th env draws from default_rng(seed + k)."""
    env = cp.CartPoleSwingUpBatch(
        n, dt, rngs=[np.random.default_rng(seed + k) for k in range(n)], **kw
    )
    env.reset()
    return env


def _force_signal(n_coarse: int, amplitude: float = 3.0) -> np.ndarray:
    """A fixed force [N] per 0.1 s interval (n_coarse,): a 2 s-period cosine that swings the pole.

    Sampled at interval midpoints so that the held signal has no net impulse (the cart stays
    within about ±1.3 m) while resonance still swings the pole over the top.
    """
    midpoints = 0.1 * (np.arange(n_coarse) + 0.5)
    return amplitude * np.cos(2.0 * np.pi * midpoints / 2.0)


def _run_signal(dt: float, forces: np.ndarray, **kw) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Hold each 0.1 s force for 0.1/dt steps; return states (T+1, 4), rewards (T,), cos θ (T,)."""
    env = _batch(dt, seed=7, **kw)
    repeat = round(0.1 / dt)
    states, rewards, cos = [env.state[0]], [], []
    for f in np.repeat(forces, repeat):
        obs, reward, terminated, _ = env.step(np.array([[f]]))
        assert not terminated[0], "the test signal must keep the cart on the track"
        states.append(env.state[0])
        rewards.append(reward[0])
        cos.append(obs[0, 3])
    return np.array(states), np.array(rewards), np.array(cos)


# ----------------------------------------------------------------------------- physics


def test_energy_is_conserved_without_force_and_friction():
    # RK4's global error is O((ωh)^4) with ω ≈ 4 rad/s, h = 0.01 s: ~1e-7·m g l over 10 s was
    # measured; 1e-6·m g l leaves room for platform differences yet fails for any real bug
    # (a wrong term changes E by O(m g l)).  Friction then shows energy is not trivially kept.
    tolerance = 1e-6 * MGL
    start = [[0.0, 0.1, 1.0, 0.5]]  # pole at 1 rad, cart and pole moving
    free = _batch(0.01, friction=False, duration=10.0)
    rubbing = _batch(0.01, friction=True, duration=10.0)
    for env in (free, rubbing):
        env.set_state(start)
    e0 = free.energy()[0]
    drift, thetas = [], []
    for _ in range(free.max_steps):
        free.step(np.zeros((1, 1)))
        rubbing.step(np.zeros((1, 1)))
        drift.append(free.energy()[0] - e0)
        thetas.append(free.state[0, 2])
    assert np.ptp(thetas) > 1.0  # the pole really swung: conservation is not vacuous
    assert np.max(np.abs(drift)) < tolerance
    # Coulomb + pivot friction dissipate ~5e-3 J here, far above the tolerance.
    assert rubbing.energy()[0] < e0 - 1e3 * tolerance


def test_accelerations_satisfy_newton_euler_with_friction():
    rng = np.random.default_rng(3)
    n = 50
    state = rng.normal(size=(n, 4)) * [1.0, 2.0, 3.0, 3.0]  # [x, ẋ, θ, θ̇]
    force = rng.uniform(-10.0, 10.0, n)
    xdd, thdd = cp.CartPolePhysics(n, 0.01, friction=True).accelerations(state, force).T
    _, xd, th, thd = state.T
    m, ml, M, g = cp.POLE_MASS, ML, TOTAL_MASS, cp.GRAVITY
    s, c = np.sin(th), np.cos(th)
    normal = M * g - ml * (thdd * s + thd**2 * c)  # vertical balance of cart + pole
    assert np.all(normal > 0)  # the regime the equations assume
    horizontal = (
        M * xdd + ml * (thdd * c - thd**2 * s) - force + cp.CART_FRICTION * normal * np.sign(xd)
    )
    pivot = (
        (4 / 3) * ml * cp.POLE_HALF_LENGTH * thdd - ml * (g * s - c * xdd) + cp.POLE_FRICTION * thd
    )
    assert np.max(np.abs(horizontal)) < 1e-12 * M * g
    assert np.max(np.abs(pivot)) < 1e-12 * m * g


def _newton_euler_rhs(_t: float, y: np.ndarray, force: float) -> list[float]:
    """d/dt [x, ẋ, θ, θ̇] without friction, from solving the Newton–Euler balances directly."""
    _, xd, th, thd = y
    s, c = np.sin(th), np.cos(th)
    lhs = np.array([[TOTAL_MASS, ML * c], [c, 4 / 3 * cp.POLE_HALF_LENGTH]])
    rhs = np.array([force + ML * thd**2 * s, cp.GRAVITY * s])
    xdd, thdd = np.linalg.solve(lhs, rhs)
    return [xd, xdd, thd, thdd]


def test_rk4_matches_a_high_accuracy_reference_solution():
    # Energy conservation cannot see a time-scaling error (e.g. wrong RK4 weights); an
    # independent adaptive 8th-order solution can.  RK4 at h = 0.01 s was measured ~6e-8
    # off after 2 s; a 1e-3 relative error in any weight gives ~1e-4.
    forces = _force_signal(20)
    env = _batch(0.1, seed=7, friction=False)
    reference = env.state[0]
    for f in forces:
        env.step(np.array([f]))
        sol = solve_ivp(
            _newton_euler_rhs,
            (0.0, 0.1),
            reference,
            args=(f,),
            method="DOP853",
            rtol=1e-12,
            atol=1e-12,
        )
        reference = sol.y[:, -1]
    assert np.ptp(forces) > 1.0 and abs(reference[2] - math.pi) > 0.1  # it moved
    np.testing.assert_allclose(env.state[0], reference, rtol=0, atol=1e-6)


def test_coarse_and_fine_control_steps_give_the_same_trajectory():
    forces = _force_signal(50)  # 5 s
    coarse, _, _ = _run_signal(0.1, forces)
    fine, _, _ = _run_signal(0.01, forces)
    assert coarse.shape == (51, 4) and fine.shape == (501, 4)
    assert np.ptp(coarse[:, 0]) > 0.1 and np.ptp(coarse[:, 2]) > 0.5  # non-trivial motion
    np.testing.assert_allclose(fine[::10], coarse, rtol=0, atol=1e-12)


def test_actions_are_clipped_not_rejected():
    outside, at_limit = _batch(seed=1), _batch(seed=1)
    outside.step(np.array([[100.0]]))
    at_limit.step(np.array([[cp.FORCE_LIMIT]]))
    np.testing.assert_array_equal(outside.state, at_limit.state)
    assert outside.state[0, 1] > 0.5  # 10 N for 0.1 s gives the cart ≈ 0.9 m/s: it acted
    outside.step(np.array([-1e3]))
    at_limit.step(np.array([-cp.FORCE_LIMIT]))
    np.testing.assert_array_equal(outside.state, at_limit.state)


# ----------------------------------------------------------------------------- episodes


def test_reset_hangs_the_pole_down_with_a_small_perturbation():
    env = _batch(0.1, n=4)
    state = env.state
    assert np.all(np.abs(state[:, [0, 1, 3]]) <= cp.INIT_NOISE)
    assert np.all(np.abs(state[:, 2] - math.pi) <= cp.INIT_NOISE)
    assert np.ptp(state[:, 0]) > 0  # envs got different draws
    _, reward, _, _ = env.step(np.zeros(4))
    np.testing.assert_allclose(reward, -1.0, atol=0.01)


@pytest.mark.parametrize("dt", [0.1, 0.05, 0.01])
def test_episode_truncates_exactly_at_duration_over_dt(dt):
    env = _batch(dt, n=3)
    assert env.max_steps == round(20.0 / dt)
    for step in range(1, env.max_steps + 1):
        _, _, terminated, truncated = env.step(np.zeros((3, 1)))
        assert not terminated.any()
        assert truncated.all() == (step == env.max_steps) and truncated.any() == truncated.all()
    assert env.steps.tolist() == [env.max_steps] * 3
    env.reset(np.array([True, False, True]))
    assert env.steps.tolist() == [0, env.max_steps, 0]


def _crash(dt: float, reward_factor: float | None) -> tuple[int, list[float], list[float]]:
    """Push at +20 N (clipped to 10) until the cart leaves the track: steps, rewards, cos θ."""
    env = _batch(dt, seed=2, reward_factor=reward_factor)
    rewards, cos = [], []
    for step in range(1, env.max_steps + 1):
        obs, reward, terminated, truncated = env.step(np.array([20.0]))
        rewards.append(reward[0])
        cos.append(obs[0, 3])
        if terminated[0]:
            assert not truncated[0] and obs[0, 0] > cp.TRACK_LIMIT
            return step, rewards, cos
    raise AssertionError("the cart never left the track")


@pytest.mark.parametrize("reward_factor", [None, 5.0])
def test_leaving_the_track_terminates_with_the_unscaled_penalty(reward_factor):
    fine_steps, fine_rewards, fine_cos = _crash(0.01, reward_factor)
    coarse_steps, coarse_rewards, coarse_cos = _crash(0.1, reward_factor)
    for rewards, cos, dt in ((fine_rewards, fine_cos, 0.01), (coarse_rewards, coarse_cos, 0.1)):
        factor = dt / cp.REFERENCE_DT if reward_factor is None else reward_factor
        assert rewards[-1] == cp.TERMINAL_PENALTY
        np.testing.assert_allclose(rewards[:-1], factor * np.array(cos[:-1]), rtol=1e-15)
    # The track is checked at every physics substep, so the crash falls in the same 0.1 s.
    assert coarse_steps == math.ceil(fine_steps / 10)
    assert 5 <= coarse_steps <= 10  # x = ½ (F/M) t² reaches 2.4 m at t ≈ 0.73 s


def test_the_terminal_penalty_is_a_setting():
    env = cp.CartPoleSwingUpBatch(1, 0.1, terminal_penalty=-25.0, rngs=np.random.default_rng(0))
    env.reset()
    for _ in range(env.max_steps):
        _, reward, terminated, _ = env.step(np.array([20.0]))
        if terminated[0]:
            break
    assert terminated[0] and reward[0] == -25.0


def test_same_behaviour_earns_the_same_return_at_every_dt():
    forces = _force_signal(200)  # the whole 20 s episode
    states, coarse_rewards, coarse_cos = _run_signal(0.1, forces)
    _, fine_rewards, fine_cos = _run_signal(0.01, forces)
    np.testing.assert_allclose(coarse_rewards, coarse_cos, rtol=1e-15)  # factor 0.1/0.1
    np.testing.assert_allclose(fine_rewards, 0.1 * fine_cos, rtol=1e-15)  # factor 0.01/0.1
    assert np.ptp(fine_cos) > 1.5  # the pole swings over the top: equality is not trivial
    difference = coarse_rewards.sum() - fine_rewards.sum()
    assert abs(difference) < 0.01 * 200  # within 1 % of the return's range [-200, 200]
    # Both returns are right-endpoint sums of ∫cos θ dt / 0.1 (the states agree at the coarse
    # instants), so Euler–Maclaurin predicts their difference from r = cos θ at the ends:
    # (δ − δ')/2·Δr + (δ² − δ'²)/12·Δṙ, divided by 0.1.  The next terms are O(δ³); measured
    # residual 7e-4 against a difference of 0.18.
    r = np.cos(states[[0, -1], 2])
    r_dot = -np.sin(states[[0, -1], 2]) * states[[0, -1], 3]
    predicted = (0.09 / 2 * np.diff(r)[0] + (0.01 - 0.0001) / 12 * np.diff(r_dot)[0]) / 0.1
    assert abs(difference - predicted) < 0.005
    assert abs(difference) > 0.05  # the prediction is checked on a real, non-zero difference


def test_explicit_reward_factor_overrides_the_default():
    env = _batch(0.01, reward_factor=0.25)
    obs, reward, _, _ = env.step(np.zeros(1))
    assert env.reward_factor == 0.25
    np.testing.assert_allclose(reward, 0.25 * obs[:, 3], rtol=1e-15)
    assert _batch(0.01).reward_factor == pytest.approx(0.1, rel=1e-15)


# ----------------------------------------------------------------------------- batching


def _rollout(
    env: cp.CartPoleSwingUpBatch, forces: np.ndarray, column: int | None
) -> tuple[np.ndarray, int]:
    """Obs (T, n, 5) and crash count under forces (T, 5); resets done envs, and env 2 at t=100."""
    obs_log, crashes = [], 0
    for t, row in enumerate(forces):
        action = row if column is None else row[column : column + 1]
        obs, _, terminated, truncated = env.step(action)
        done = terminated | truncated
        crashes += int(terminated.sum())
        if t == 100:  # a mid-episode partial reset must touch env 2 only
            done = done | (np.arange(5) == 2 if column is None else np.array([column == 2]))
        if done.any():
            obs = np.where(done[:, None], env.reset(done), obs)
        obs_log.append(obs)
    return np.array(obs_log), crashes


@pytest.mark.parametrize("spawn", [False, True])
def test_each_batched_env_matches_the_same_env_alone(spawn):
    forces = np.random.default_rng(9).normal(0.0, 8.0, size=(300, 5))  # crashes some envs
    if spawn:
        batch_rngs = np.random.default_rng(42)
        solo_rngs = np.random.default_rng(42).spawn(5)
    else:
        batch_rngs = [np.random.default_rng(100 + k) for k in range(5)]
        solo_rngs = [np.random.default_rng(100 + k) for k in range(5)]
    batch = cp.CartPoleSwingUpBatch(5, 0.05, duration=5.0, rngs=batch_rngs)
    first = batch.reset()[None]
    rollout, crashes = _rollout(batch, forces, None)
    together = np.concatenate([first, rollout])
    assert crashes > 0  # resets after crashes and time limits are both exercised
    for k in range(5):
        solo = cp.CartPoleSwingUpBatch(1, 0.05, duration=5.0, rngs=[solo_rngs[k]])
        first = solo.reset()[None]
        alone = np.concatenate([first, _rollout(solo, forces, k)[0]])
        # Not bit-exact only because SIMD sin/cos may round differently for other lengths.
        np.testing.assert_allclose(together[:, k], alone[:, 0], rtol=0, atol=1e-12)
    assert np.ptp(together[0, :, 0]) > 0  # the envs really start differently


# ----------------------------------------------------------------------------- gymnasium


def test_importing_the_package_registers_the_env_for_gymnasiums_module_prefix():
    """gym.make("module:id") imports module and expects that to register id."""
    code = ("import gymnasium as gym; "
            "env = gym.make('acnoise_cli:acnoise/CartPoleSwingUp-v0', dt=0.01); "
            "print(env.unwrapped.dt, env.reset(seed=0)[0].shape)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120, check=True).stdout
    assert out.split() == ["0.01", "(5,)"]


@pytest.mark.parametrize("dt, max_steps", [(0.1, 200), (0.01, 2000)])
def test_gymnasium_make_and_check_env(dt, max_steps):
    register_envs()  # idempotent: the package's import already did it
    env = gym.make(CARTPOLE_ENV_ID, dt=dt)
    assert env.spec.max_episode_steps is None
    assert env.unwrapped.dt == dt and env.unwrapped.max_steps == max_steps
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped)
    # The only complaints allowed: unbounded velocities and the action space being in newtons.
    expected = ("infinity", "symmetric and normalized")
    unexpected = [str(w.message) for w in caught if not any(e in str(w.message) for e in expected)]
    assert unexpected == []
    first, _ = env.reset(seed=3)
    again, _ = env.reset(seed=3)
    np.testing.assert_array_equal(first, again)
    assert first.shape == (5,) and first.dtype == np.float64
    steps, terminated, truncated = 0, False, False
    while not (terminated or truncated):
        obs, reward, terminated, truncated, info = env.step(np.zeros(1, dtype=np.float64))
        steps += 1
    assert (steps, terminated, truncated) == (max_steps, False, True)
    assert reward == pytest.approx(dt / 0.1 * obs[3], rel=1e-15) and info == {}  # eq. 30


# ----------------------------------------------------------------------------- validation


@pytest.mark.parametrize(
    ("kwargs", "fragment"),
    [
        ({"dt": 0.0}, "dt=0.0"),
        ({"dt": -0.1}, "dt=-0.1"),
        ({"dt": float("nan")}, "dt=nan"),
        (
            {"dt": 0.015},
            "dt=0.015 is not a whole multiple of physics_dt=0.01; nearest valid: "
            "dt=0.01 or dt=0.02",
        ),
        ({"dt": 0.005}, "nearest valid: dt=0.01"),
        ({"physics_dt": 0.0}, "physics_dt=0.0"),
        ({"dt": 0.1, "duration": 20.05}, "duration=20.05 is not a whole multiple of dt=0.1"),
        ({"duration": -1.0}, "duration=-1.0"),
        ({"reward_factor": -1.0}, "reward_factor=-1.0"),
        ({"terminal_penalty": float("inf")}, "terminal_penalty=inf is invalid"),
        ({"n_envs": 0}, "n_envs=0"),
        ({"n_envs": 2.5}, "n_envs=2.5"),
        ({"rngs": [np.random.default_rng(0)] * 2}, "rngs=2"),
        ({"rngs": [0, 1, 2]}, "rngs[0] has type int"),
    ],
)
def test_bad_constructor_arguments_raise_one_line_errors(kwargs, fragment):
    args = {"n_envs": 3, "rngs": np.random.default_rng(0), **kwargs}
    with pytest.raises(ValueError) as info:
        cp.CartPoleSwingUpBatch(**args)
    assert fragment in str(info.value)
    assert "\n" not in str(info.value)


def test_bad_env_arguments_and_actions_raise_one_line_errors():
    with pytest.raises(ValueError, match=r"^dt=0.03 is not a whole multiple") as info:
        cp.CartPoleSwingUpEnv(dt=0.03, physics_dt=0.02)
    assert "nearest valid: dt=0.02 or dt=0.04" in str(info.value)
    with pytest.raises(ValueError, match="render_mode='human'"):
        cp.CartPoleSwingUpEnv(render_mode="human")
    env = _batch(n=2)
    with pytest.raises(ValueError, match=r"actions shape \(3,\) is invalid; expected \(2, 1\)"):
        env.step(np.zeros(3))
    with pytest.raises(ValueError, match=r"mask shape \(3,\)"):
        env.reset(np.ones(3, dtype=bool))
