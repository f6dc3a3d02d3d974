"""Half-Cheetah with δ through frame_skip: validation, reward scaling, batch independence."""

import numpy as np
import pytest

from acnoise_cli.config.compose import compose_config
from acnoise_cli.config.effective import effective_setup
from acnoise_cli.config.specs import resolve
from acnoise_cli.envs.mujoco.gym import GymBatch, frame_skip_for
from acnoise_cli.train.jobs import run_batch


def test_frame_skip_from_dt_and_bad_dt():
    assert frame_skip_for(0.02) == 2 and frame_skip_for(0.05) == 5
    with pytest.raises(ValueError, match="nearest valid: dt=0.02 or dt=0.03"):
        frame_skip_for(0.025)


def test_rewards_scale_with_the_factor_and_episodes_last_the_duration():
    a, b = (GymBatch("HalfCheetah-v5", 0.02, [np.random.default_rng(0)], duration=0.2,
                     reward_factor=f) for f in (1.0, 0.5))
    a.reset(), b.reset()
    actions = np.random.default_rng(1).uniform(-1, 1, (10, 1, 6))
    for t, act in enumerate(actions):
        (_, ra, _, ta), (_, rb, _, tb) = a.step(act), b.step(act)
        np.testing.assert_allclose(rb, 0.5 * ra, rtol=1e-12)
        assert ta[0] == (t == 9) and tb[0] == (t == 9)
    assert np.abs(a.applied_force).max() > 0


def test_distance_is_the_bodys_travel_since_the_reset():
    env = GymBatch("HalfCheetah-v5", 0.02, [np.random.default_rng(0)], duration=1.0,
                   reward_factor=1.0)
    actions = np.random.default_rng(2).uniform(-1, 1, (2, 10, 1, 6))
    for episode in actions:  # the second starts from 0 again
        env.reset()
        start = env.envs[0].data.qpos[0]  # the root's slide along x
        for act in episode:
            env.step(act)
        travel = env.envs[0].data.qpos[0] - start
        assert abs(travel) > 1e-3 and env.distance(0) == pytest.approx(travel, rel=1e-9)


def test_train_half_cheetah_smoke_and_seed_independence():
    cfg = compose_config(["task=half_cheetah", "policy=white", "episodes=1"])
    eff = effective_setup(cfg)
    assert (eff.setup.dt, eff.setup.sigma) == (0.02, 0.5)
    cfg = compose_config(["task=half_cheetah", "policy=white", "task.env.duration=0.4"])
    batch = run_batch(resolve(cfg), [3, 4], episodes=2)
    alone = run_batch(resolve(cfg), [4], episodes=2)
    assert batch.returns[1] == alone.returns[0] and len(batch.returns[0]) == 2


def test_a_dt_the_physics_step_does_not_divide_is_a_clear_error(cli, tmp_path):
    code, _, err = cli("train", "task=half_cheetah", "policy=white", "dt=0.025",
                       f"results_dir={tmp_path}")
    assert code == 2 and "nearest valid: dt=0.02 or dt=0.03" in err
    assert not (tmp_path / "runs").exists()


@pytest.mark.parametrize("algo", ["actor_critic", "acer"])  # acer: the replay memory too
def test_resume_from_a_checkpoint_is_bit_identical(assert_resume_is_bit_identical, algo):
    assert_resume_is_bit_identical(["task=half_cheetah", f"algo={algo}", "policy=autocorrelated",
                                    "policy.M=3", "task.env.duration=0.4"], steps=25)


def test_the_settotalmass_notice_is_dropped_and_other_warnings_still_shown():
    """In a new process: MuJoCo prints the notice at the first model a process compiles."""
    import subprocess
    import sys

    script = ("import numpy as np, mujoco\n"
              "from acnoise_cli.envs.mujoco.gym import GymBatch\n"
              "GymBatch('HalfCheetah-v5', 0.02, [np.random.default_rng(0)], 1.0, 1.0)\n"
              "mujoco.get_mju_user_warning()('something else went wrong')\n")
    err = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         timeout=120, check=True).stderr
    assert "settotalmass" not in err and "WARNING: something else went wrong" in err
