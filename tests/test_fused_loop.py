"""The compiled many-steps loop (fused_loop) against the generic per-step path."""

import numpy as np
import pytest

from acnoise_cli.config.compose import compose_config
from acnoise_cli.config.specs import resolve
from acnoise_cli.train.trainer import BatchTrainer


def trainer(overrides, seeds=(0, 1, 2), episodes=4, fused=True):
    cfg = compose_config(list(overrides))
    return BatchTrainer(resolve(cfg), list(seeds), episodes, fused=fused)


def run(t, limit=1 << 30):
    while t.running:
        t.step(None, limit)
    return t


def run_steps(t, steps):
    while t.loop.steps < steps:
        t.step(None, steps - t.loop.steps)
    return t


@pytest.mark.parametrize("overrides", [["dt=0.1", "policy=white"],
                                       ["dt=0.02", "policy=autocorrelated"],
                                       ["dt=0.02", "policy=autocorrelated",
                                        "algo.density=conditional"],
                                       ["dt=0.02", "policy=autocorrelated",
                                        "algo.density=conditional", "algo.pathwise=false"],
                                       ["dt=0.02", "policy=autocorrelated",
                                        "algo.density=conditional", "algo.score=history"],
                                       ["dt=0.1", "policy=white", "algo.density=conditional"]])
def test_fused_and_generic_paths_give_the_same_numbers(overrides):
    fused, generic = run(trainer(overrides)), run(trainer(overrides, fused=False))
    assert fused._fused is not None and generic._fused is None
    assert fused.loop.returns == generic.loop.returns
    assert all(len(r) == 4 for r in fused.loop.returns)
    assert fused.loop.status == generic.loop.status == ["finished"] * 3
    # The generic path goes on stepping a finished agent and keeps its further episodes
    # (loop.beyond, for a longer run to go on from); the fused loop stops it.
    np.testing.assert_array_equal(fused.stats.finished, 4)
    assert fused.loop.beyond == [[], [], []]
    np.testing.assert_array_equal(generic.stats.finished, [4 + len(b) for b in generic.loop.beyond])
    # Weights mid-run, while every agent is still active (generic goes on stepping agents
    # that are done, fused leaves them as they finished).
    steps, long = 3 * fused.env.max_steps // 2, 1000
    a = run_steps(trainer(overrides, episodes=long), steps)
    b = run_steps(trainer(overrides, episodes=long, fused=False), steps)
    np.testing.assert_array_equal(a.agent.nets.params, b.agent.nets.params)
    np.testing.assert_array_equal(a.loop.obs, b.loop.obs)
    np.testing.assert_array_equal(a.stats.actions, b.stats.actions)


def test_divergence_is_caught_at_the_same_step_on_both_paths():
    overrides = ["dt=0.1", "policy=white", "algo.critic_lr=50", "algo.actor_lr=50"]
    fused, generic = run(trainer(overrides)), run(trainer(overrides, fused=False))
    assert all(s.startswith("diverged at episode") for s in fused.loop.status)
    assert fused.loop.status == generic.loop.status


def test_a_step_limit_is_never_overrun():
    t = trainer(["dt=0.01", "policy=autocorrelated"])  # 2000-step episodes: no event early
    finished = t.step(None, 7)
    assert t.loop.steps == 7 and finished == []
    np.testing.assert_array_equal(t.env.steps, 7)
    np.testing.assert_array_equal(t.stats.length, 7)


def test_the_loop_stops_at_each_episode_end():
    t = trainer(["dt=0.1", "policy=white"], seeds=(0,), episodes=3)
    finished = t.step(None, 10_000)
    assert len(finished) == 1 and t.loop.steps == t.stats.env_steps[0] <= 200


@pytest.mark.parametrize("overrides", [["policy=ou"], ["policy=pink"],
                                       ["algo.squash_mean=true"], ["task=dmc_cartpole_swingup"]])
def test_other_combinations_take_the_generic_path(overrides):
    assert trainer(overrides, seeds=(0,))._fused is None


@pytest.mark.parametrize("density", ["marginal", "conditional"])
def test_resume_is_bit_identical_on_the_fused_path(assert_resume_is_bit_identical, density):
    assert_resume_is_bit_identical(["dt=0.05", "policy=autocorrelated",
                                    f"algo.density={density}"], steps=150)
