"""DeepMind Control Suite tasks through the thin adapter: δ, rewards, resume, seeds."""

import pytest

from acnoise_cli.config.compose import compose_config
from acnoise_cli.config.effective import effective_setup
from acnoise_cli.config.specs import resolve
from acnoise_cli.train.jobs import run_batch


@pytest.mark.parametrize("task", ["dmc_cartpole_swingup", "dmc_cheetah_run"])
def test_trains_and_seed_k_of_a_batch_equals_seed_k_alone(task):
    cfg = compose_config([f"task={task}", "policy=white", "task.env.duration=0.4"])
    eff = effective_setup(cfg)
    batch = run_batch(resolve(cfg), [3, 4], episodes=2)
    alone = run_batch(resolve(cfg), [4], episodes=2)
    assert batch.returns[1] == alone.returns[0] and len(batch.returns[0]) == 2
    assert all(0.0 <= r <= 0.4 / eff.setup.dt * eff.setup.reward_factor + 1e-9
               for rs in batch.returns for r in rs)  # dm rewards are in [0, 1] per step


def test_control_timestep_must_divide(cli, tmp_path):
    code, _, err = cli("train", "task=dmc_cartpole_swingup", "policy=white", "dt=0.015",
                       f"results_dir={tmp_path}")
    assert code == 2 and "integer multiple of physics timestep" in err


def test_resume_is_bit_identical(assert_resume_is_bit_identical):
    assert_resume_is_bit_identical(["task=dmc_cartpole_swingup", "task.env.duration=0.5",
                                    "dt=0.05"], steps=13)
