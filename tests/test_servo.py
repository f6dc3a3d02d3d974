"""Position-servo walkers (task=walker, task=humanoid): servos, δ, episodes, batching, resume."""

import numpy as np
import pytest

from acnoise_cli.config import compose_config, effective_setup
from acnoise_cli.envs.servo import ACTION_SCALE, SATURATION_ERROR, ServoWalkerBatch
from acnoise_cli.runner import run_batch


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
    with pytest.raises(ValueError, match="robot='biped' is unknown; valid: walker, humanoid"):
        ServoWalkerBatch("biped", 0.03, [np.random.default_rng(0)], 1.2, 1.0)


@pytest.mark.parametrize("task", ["walker", "humanoid"])
def test_train_smoke_and_seed_independence(task):
    cfg = compose_config([f"task={task}", "algo=acer", "policy=autocorrelated", "policy.M=3",
                          "task.env.duration=0.6"])
    eff = effective_setup(cfg)
    assert (eff.setup.dt, eff.setup.sigma) == (0.03, 0.05)
    batch = run_batch(cfg, eff, [3, 4], episodes=2)
    alone = run_batch(cfg, eff, [4], episodes=2)
    assert batch.returns[1] == alone.returns[0] and len(batch.returns[0]) == 2


def test_resume_from_a_checkpoint_is_bit_identical(assert_resume_is_bit_identical):
    assert_resume_is_bit_identical(["task=walker", "algo=acer", "policy=autocorrelated",
                                    "policy.M=3", "task.env.duration=0.6"], steps=25)
