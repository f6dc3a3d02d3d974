"""Position-servo walkers (task=walker, walker_gait, humanoid, bioloid, bioloid_gait): servos,
gait, δ, resume."""

import sys
from pathlib import Path

import numpy as np
import pytest
from omegaconf import OmegaConf

from acnoise_cli.config.compose import compose_config
from acnoise_cli.config.effective import effective_setup
from acnoise_cli.config.specs import resolve, task_spec
from acnoise_cli.core.errors import UserError
from acnoise_cli.envs import make_batch_env
from acnoise_cli.envs.mujoco.servo import ACTION_SCALE, SATURATION_ERROR, ServoWalkerBatch
from acnoise_cli.train.jobs import run_batch


def _walker_gait():
    """The reference gait of conf/task/walker_gait.yaml, as plain values."""
    return OmegaConf.to_container(compose_config(["task=walker_gait"]).task.env.gait)


def _walker(dt=0.03, n=1, duration=1.2, **kwargs):
    rngs = [np.random.default_rng(k) for k in range(n)]
    return ServoWalkerBatch("walker", dt, rngs, duration=duration, reward_factor=dt / 0.03,
                            **kwargs)


def test_every_motor_became_a_torque_limited_position_servo():
    env = _walker()
    m = env.model
    assert m.nu == 6 and (m.actuator_biastype == 1).all()  # mjBIAS_AFFINE: a PD servo
    np.testing.assert_array_equal(env.force_limit, [100, 50, 20, 100, 50, 20])  # the gears
    np.testing.assert_array_equal(m.actuator_gainprm[:, 0], env.force_limit / SATURATION_ERROR)
    np.testing.assert_array_equal(m.actuator_forcerange[:, 1], env.force_limit)
    assert (m.actuator_biasprm[:, 2] < 0).all()  # −kv: damped
    env.reset()
    for _ in range(20):
        env.step(np.full((1, 6), 1.0))  # far set-points
        assert (np.abs(env.applied_force) <= env.force_limit + 1e-9).all()


def test_a_servo_moves_its_joint_to_the_set_point():
    env = _walker()
    env.reset()
    hip = env._qadr[0]
    start = env.datas[0].qpos[hip]
    action = np.zeros((1, 6))
    action[0, 0] = 0.3  # right hip set-point 0.3 rad from the standing pose
    target = env._pose[0] + 0.3 * ACTION_SCALE
    for _ in range(5):  # 0.15 s: more than halfway there, and no overshoot
        env.step(action)
        assert env.datas[0].qpos[hip] < target
    assert abs(env.datas[0].qpos[hip] - target) < 0.5 * abs(target - start)


def test_the_same_set_points_give_the_same_motion_at_any_control_step():
    coarse, fine = _walker(0.03), _walker(0.015)
    coarse.reset(), fine.reset()
    actions = np.random.default_rng(2).normal(0.0, 0.1, (20, 1, 6))
    for a in actions:
        coarse.step(a)
        fine.step(a), fine.step(a)  # the same set-point held for two steps of half the length
        np.testing.assert_array_equal(coarse.datas[0].qpos, fine.datas[0].qpos)


def test_rewards_scale_with_dt_and_falling_ends_the_episode():
    coarse, fine = _walker(0.03, duration=6.0), _walker(0.015, duration=6.0)
    coarse.reset(), fine.reset()
    assert (coarse.max_steps, fine.max_steps) == (200, 400)
    _, r_coarse, _, _ = coarse.step(np.zeros((1, 6)))
    _, r_fine, _, _ = fine.step(np.zeros((1, 6)))
    # Standing still at the start: reward ≈ the alive bonus × δ/0.03.
    assert abs(r_coarse[0] - 1.0) < 0.1 and abs(r_fine[0] - 0.5) < 0.05
    noise = np.random.default_rng(3)
    for _ in range(199):  # pushed by set-point noise, the walker topples before the time limit
        _, _, term, trunc = coarse.step(noise.normal(0.0, 0.1, (1, 6)))
        if term[0]:
            break
    assert term[0] and not trunc[0]


def test_bad_dt_and_robot_are_clear_errors():
    with pytest.raises(ValueError, match="nearest valid: dt=0.0275 or dt=0.03"):
        _walker(0.029)
    with pytest.raises(ValueError,
                       match="robot='biped' is unknown; valid: walker, humanoid, bioloid"):
        ServoWalkerBatch("biped", 0.03, [np.random.default_rng(0)], 1.2, 1.0)


def test_a_zero_gait_moves_the_robot_exactly_as_no_gait():
    zero = {"period": 1.0, "amplitude": [0.0] * 6, "offset": [0.0] * 6, "phase": [0.25] * 6}
    plain, gaited = _walker(n=2), _walker(n=2, gait=zero)
    assert (plain.obs_dim, gaited.obs_dim) == (18, 20)  # + sin, cos of the phase
    obs_p, obs_g = plain.reset(), gaited.reset()
    np.testing.assert_array_equal(obs_p, obs_g[:, :18])
    actions = np.random.default_rng(5).normal(0.0, 0.05, (30, 2, 6))
    for a in actions:
        obs_p, r_p, term_p, trunc_p = plain.step(a)
        obs_g, r_g, term_g, trunc_g = gaited.step(a)
        np.testing.assert_array_equal(obs_p, obs_g[:, :18])
        np.testing.assert_array_equal(r_p, r_g)
        for dp, dg in zip(plain.datas, gaited.datas, strict=True):
            np.testing.assert_array_equal(dp.qpos, dg.qpos)
            np.testing.assert_array_equal(dp.ctrl, dg.ctrl)


def test_the_gait_set_point_and_phase_inputs_follow_the_formula():
    gait = _walker_gait()
    env = _walker(dt=0.03, n=1, duration=12.0, gait=gait)
    T = gait["period"]
    amp, off, ph = (np.array(gait[k]) for k in ("amplitude", "offset", "phase"))
    obs = env.reset()
    np.testing.assert_allclose(obs[0, -2:], [0.0, 1.0])  # phase 0 at the episode's start
    rng = np.random.default_rng(7)
    for k in range(60):
        a = rng.normal(0.0, 0.05, (1, 6))
        t = k * 0.03  # the time at the start of step k: its set-point is held for the step
        expected = np.clip(env._pose + off + amp * np.sin(2 * np.pi * (t / T + ph)) + a[0],
                           env._lo, env._hi)
        obs, _, _, _ = env.step(a)
        np.testing.assert_allclose(env.datas[0].ctrl, expected, rtol=0, atol=1e-12)
        angle = 2 * np.pi * (k + 1) * 0.03 / T  # the phase of the next step's set-point
        np.testing.assert_allclose(obs[0, -2:], [np.sin(angle), np.cos(angle)], atol=1e-12)
    # The legs move half a period apart; the knees only bend (clipped at straight).
    np.testing.assert_allclose(ph[3:] - ph[:3], 0.5, atol=1e-12)
    assert env._hi[1] == 0.0 and off[1] + amp[1] > 0


def _gait_played_open_loop(task: str, steps: int | None = None):
    """(config, forward speed [m/s] per start) of the task's gait alone, a zero correction,
    from 3 starts for `steps` control steps (None: the whole episode); no start may fall."""
    cfg = compose_config([f"task={task}"])
    env = make_batch_env(task_spec(cfg.task), effective_setup(cfg).setup,
                         [np.random.default_rng(k) for k in range(3)])
    env.reset()
    steps = env.max_steps if steps is None else steps
    for _ in range(steps):
        _, _, term, _ = env.step(np.zeros((3, env.action_dim)))
        assert not term.any()
    return cfg, np.array([env.distance(k) for k in range(3)]) / (steps * env.dt)


def test_the_gait_played_open_loop_walks_forward():
    cfg, speed = _gait_played_open_loop("walker_gait", steps=200)  # 6 s
    assert cfg.task.name == "walker" and len(cfg.task.obs_scale) == 20
    assert (speed > 0.5).all()  # measured: ~0.77 m/s


def test_bad_gaits_are_clear_errors():
    setup = effective_setup(compose_config(["task=walker_gait"])).setup
    rng = [np.random.default_rng(0)]
    for override, message in [
            ("task.env.gait.amplitude=[0.1,0.1]", "gait.amplitude has 2 entries; the robot "
                                                   "has 6 servos"),
            ("task.env.gait.period=0", "gait.period=0 is invalid"),
            ("+task.env.gait.speed=1", "gait has keys")]:
        cfg = compose_config(["task=walker_gait", override])
        with pytest.raises(UserError, match=message):
            make_batch_env(task_spec(cfg.task), setup, rng)


def test_the_humanoid_stands_with_a_zero_action():
    # Its servos hold the standing pose (soles on the floor, centre of mass over the ankles):
    # no drop at reset, no fall in 12 s. Measured over 10 seeds: the torso stays within
    # 1.2 mm of its reset height (1.2846 m) and tilts < 0.05 rad; the old pose dropped from
    # 1.5 m and toppled below 0.9 m in ~2 s. 5 mm and 0.1 rad leave room for float rounding
    # elsewhere and catch both.
    env = ServoWalkerBatch("humanoid", 0.03, [np.random.default_rng(k) for k in range(3)],
                           duration=12.0, reward_factor=1.0)
    obs = env.reset()
    start = obs[:, 0].copy()  # torso height at reset
    np.testing.assert_allclose(start, 1.284, atol=0.005)
    for _ in range(env.max_steps):
        obs, _, term, trunc = env.step(np.zeros((3, 21)))
        assert not term.any()
        np.testing.assert_allclose(obs[:, 0], start, atol=0.005)
        assert (obs[:, 3] > np.cos(0.1)).all()  # the torso's up axis stays near vertical
    assert trunc.all()


def test_the_bioloid_is_eighteen_ax12_servos_and_stands_with_a_zero_action():
    # 1.71 kg in all (assets/bioloid.xml); every servo's torque limit is the AX-12A's 1.5 N·m.
    # Held in its crouch, the torso stays within 5 mm of its reset height and upright for the
    # 12 s (measured over 5 seeds: it sinks 0.6 mm).
    env = ServoWalkerBatch("bioloid", 0.03, [np.random.default_rng(k) for k in range(3)],
                           duration=12.0, reward_factor=1.0)
    assert env.model.nu == 18 and env.model.body_mass.sum() == pytest.approx(1.71)
    np.testing.assert_array_equal(env.force_limit, 1.5)
    obs = env.reset()
    start = obs[:, 0].copy()
    np.testing.assert_allclose(start, 0.271, atol=0.002)
    for _ in range(env.max_steps):
        obs, _, term, trunc = env.step(np.zeros((3, 18)))
        assert not term.any()
        np.testing.assert_allclose(obs[:, 0], start, atol=0.005)
        assert (obs[:, 3] > np.cos(0.1)).all()
    assert trunc.all()


def _bioloid_gait_script():
    """scripts/bioloid_gait.py, imported (it imports its neighbour search_humanoid_gait)."""
    sys.path.insert(0, str(Path(__file__).parents[1] / "scripts"))
    try:
        import bioloid_gait
    finally:
        sys.path.pop(0)
    return bioloid_gait


def test_the_bioloid_gait_is_the_scripts_four_numbers():
    script = _bioloid_gait_script()
    committed = OmegaConf.to_container(compose_config(["task=bioloid_gait"]).task.env.gait)
    assert committed == script.gait_config(**script.CHOSEN)


def test_the_bioloid_gait_played_open_loop_walks_forward():
    # The primitive alone from 3 starts, 12 s: no fall, forward at over 0.03 m/s (measured
    # by the script over 10 other starts: 0.055 m/s, none falling).
    cfg, speed = _gait_played_open_loop("bioloid_gait")
    assert cfg.task.name == "bioloid" and len(cfg.task.obs_scale) == 48
    assert (speed > 0.03).all(), speed


def test_an_episodes_return_splits_exactly_into_speed_spin_and_fall():
    """return = Σ factor · (alive + subtree speed) − spin_cost + fall_penalty · fell, with
    spin_cost = Σ factor · SPIN_COST · yaw rate², summed here independently of the env."""
    from acnoise_cli.envs.mujoco.servo import SPIN_COST

    dt, n = 0.015, 3  # reward factor 0.5
    env = ServoWalkerBatch("bioloid", dt, [np.random.default_rng(k) for k in range(n)],
                           duration=3.0, reward_factor=dt / 0.03, alive_bonus=0.2,
                           fall_penalty=-50.0)
    env.reset()
    rng = np.random.default_rng(5)
    ret, speed, spin, ended = np.zeros(n), np.zeros(n), np.zeros(n), []
    while len(ended) < 4:  # noise large enough that most episodes fall
        _, reward, term, trunc = env.step(rng.normal(0.0, 0.3, (n, 18)))
        for k in range(n):
            ret[k] += reward[k]
            if not term[k]:
                d = env.datas[k]
                v, yaw = d.sensordata[env._vel_adr], env._yaw_rate(d)
                # The reward as written before spin_cost was logged, bit for bit.
                assert reward[k] == env.reward_factor * (0.2 + v - SPIN_COST * yaw ** 2)
                speed[k] += env.reward_factor * (0.2 + v)
                spin[k] += env.reward_factor * SPIN_COST * yaw ** 2
            if term[k] or trunc[k]:
                assert env.spin_cost(k) == pytest.approx(spin[k], rel=1e-12, abs=1e-15)
                assert ret[k] == pytest.approx(speed[k] - env.spin_cost(k) - 50.0 * term[k],
                                               rel=1e-12, abs=1e-12)
                ended.append((bool(term[k]), env.spin_cost(k)))
                ret[k] = speed[k] = spin[k] = 0.0
        if (term | trunc).any():
            env.reset(term | trunc)
            assert all(env.spin_cost(k) == 0.0 for k in np.flatnonzero(term | trunc))
    assert any(fell for fell, _ in ended) and all(cost > 0 for _, cost in ended)


def test_a_checkpoint_from_before_the_spin_cost_still_restores():
    from acnoise_cli.store import snapshot

    env = ServoWalkerBatch("bioloid", 0.03, [np.random.default_rng(0)], duration=1.2,
                           reward_factor=1.0)
    env.reset()
    env.step(np.full((1, 18), 0.2))
    arrays, plain = snapshot.capture(env)
    older = {k: v for k, v in arrays.items() if k not in ("start_x", "spin")}
    assert len(older) == len(arrays) - 2
    fresh = ServoWalkerBatch("bioloid", 0.03, [np.random.default_rng(0)], duration=1.2,
                             reward_factor=1.0)
    snapshot.restore(fresh, older, plain)  # the episode in progress keeps the fresh values
    assert fresh.spin_cost(0) == 0.0 < env.spin_cost(0)
    np.testing.assert_array_equal(fresh.datas[0].qpos, env.datas[0].qpos)


@pytest.mark.parametrize("task, inputs", [("walker", 18), ("humanoid", 52), ("bioloid", 46)])
def test_walker_humanoid_and_bioloid_have_no_gait(task, inputs):
    cfg = compose_config([f"task={task}"])
    env = make_batch_env(task_spec(cfg.task), effective_setup(cfg).setup,
                         [np.random.default_rng(0)])
    assert env.gait is None and env.obs_dim == len(cfg.task.obs_scale) == inputs


@pytest.mark.parametrize("task", ["walker", "walker_gait", "humanoid", "bioloid_gait"])
def test_train_smoke_and_seed_independence(task):
    cfg = compose_config([f"task={task}", "algo=acer", "policy=autocorrelated", "policy.M=3",
                          "task.env.duration=0.6"])
    eff = effective_setup(cfg)
    assert (eff.setup.dt, eff.setup.sigma) == (0.03, 0.05)
    batch = run_batch(resolve(cfg), [3, 4], episodes=2)
    alone = run_batch(resolve(cfg), [4], episodes=2)
    assert batch.returns[1] == alone.returns[0] and len(batch.returns[0]) == 2


@pytest.mark.parametrize("task", ["walker", "walker_gait", "bioloid_gait"])
def test_resume_from_a_checkpoint_is_bit_identical(assert_resume_is_bit_identical, task):
    # 25 steps of 20-step episodes: the checkpoint falls 5 steps into an episode, mid-gait.
    assert_resume_is_bit_identical([f"task={task}", "algo=acer", "policy=autocorrelated",
                                    "policy.M=3", "task.env.duration=0.6"], steps=25)


def test_the_primitive_baseline_is_the_gait_alone_from_starts_of_its_own(tmp_path):
    """baseline.csv's episodes are the gait played with a zero correction from each seed's
    own [seed, 3] stream, whatever the training did before them."""
    from acnoise_cli.train.evaluation import open_loop
    from acnoise_cli.train.trainer import BatchTrainer

    cfg = compose_config(["task=walker_gait", "profile=smoke", "seeds=2", "eval_episodes=2"])
    spec = resolve(cfg)
    trainer = BatchTrainer(spec, [4, 7], episodes=2)
    while trainer.running:
        trainer.step()
    rows = open_loop(trainer, 2)
    gait = OmegaConf.to_container(cfg.task.env.gait)
    for k, seed in enumerate([4, 7]):
        alone = ServoWalkerBatch("walker", 0.03, [np.random.default_rng([seed, 3])],
                                 duration=cfg.task.env.duration, reward_factor=1.0,
                                 alive_bonus=cfg.task.env.alive_bonus,
                                 fall_penalty=cfg.task.env.fall_penalty, gait=gait)
        for row in rows[k]:
            alone.reset()
            total, done = 0.0, False
            while not done:
                _, reward, term, trunc = alone.step(np.zeros((1, 6)))
                total, done = total + reward[0], bool(term[0] or trunc[0])
            assert row["return"] == pytest.approx(total, rel=1e-12)
            assert row["forward_speed"] == pytest.approx(
                alone.distance(0) / (row["length"] * 0.03), rel=1e-12)
    assert 0.6 < rows[0][0]["forward_speed"] < 0.9  # the gait walks at ~0.77 m/s


def test_tasks_without_a_primitive_have_no_baseline():
    from acnoise_cli.train.evaluation import open_loop
    from acnoise_cli.train.trainer import BatchTrainer

    cfg = compose_config(["task=walker", "profile=smoke"])
    trainer = BatchTrainer(resolve(cfg), [0], episodes=1)
    assert open_loop(trainer, 1) is None
