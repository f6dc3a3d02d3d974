"""A run with more episodes than a finished run of the same configuration goes on from its
end (train.jobs.shorter_run) and gives the numbers of a run started afresh."""

import json

import pandas as pd
import pytest

from acnoise_cli.store import snapshot

ACER = ["algo=acer", "dt=0.1", "algo.memory=500", "algo.learning_starts=50",
        "algo.batch_windows=8"]
FUSED = ["profile=smoke"]  # the actor-critic on Cart-Pole: the fused loop
BIOLOID = ["experiment=fig3c", "policy=autocorrelated", "policy.M=3", "dt=0.03",
           "policy.sigma=0.035", "task.env.duration=0.6", "algo.learning_starts=20",
           "algo.actor_warmup_steps=0", "algo.memory=500", "algo.batch_windows=8"]


def _train(cli, root, overrides, episodes):
    code, _, err = cli("train", *overrides, "seeds=3", f"episodes={episodes}",
                       "eval_episodes=2", f"results_dir={root}")
    assert code == 0, err
    (run,) = [p for p in (root / "runs").iterdir()
              if json.loads((p / "seed0" / "meta.json").read_text())["episodes"] == episodes]
    return run


@pytest.mark.parametrize("overrides, goes_on", [(ACER, True), (BIOLOID, True), (FUSED, False)],
                         ids=["acer", "bioloid", "fused"])
def test_a_longer_run_goes_on_from_a_shorter_ones_end_with_the_numbers_of_a_fresh_one(
        cli, tmp_path, overrides, goes_on):
    """ACER goes on from the 3-episode run; the fused Cart-Pole loop, which cannot
    (BatchTrainer.extendable), starts afresh. The numbers are a fresh run's either way.
    On Cart-Pole the seeds' episodes differ in length, so some finish first and run on; the
    Bioloid's 0.6 s episodes all last their 20 steps (a servo env's state goes on)."""
    fresh = _train(cli, tmp_path / "fresh", overrides, 6)
    short = _train(cli, tmp_path / "grown", overrides, 3)
    (end,) = short.glob("checkpoint-*.npz")
    _, plain, extra = snapshot.load(end)
    assert extra["extendable"] == goes_on
    if overrides is ACER:  # seeds that finished first ran on, unlogged: episodes kept
        assert any(plain["loop.beyond"]) and not all(plain["loop.beyond"])
    grown = _train(cli, tmp_path / "grown", overrides, 6)
    for seed in range(3):
        meta = json.loads((grown / f"seed{seed}" / "meta.json").read_text())
        assert meta.get("extends") == (short.name if goes_on else None)
        assert meta["status"] == "finished"
        for name in ("episodes.csv", "eval.csv"):
            a = pd.read_csv(fresh / f"seed{seed}" / name)
            b = pd.read_csv(grown / f"seed{seed}" / name)
            assert len(a) == (6 if name == "episodes.csv" else 2)
            pd.testing.assert_frame_equal(a, b)


def test_no_shorter_run_to_go_on_from_when_the_configuration_differs(cli, tmp_path):
    _train(cli, tmp_path, ACER, 3)
    other = _train(cli, tmp_path, [*ACER, "algo.batch_windows=4"], 6)
    assert "extends" not in json.loads((other / "seed0" / "meta.json").read_text())


def test_a_shorter_run_whose_early_seeds_ran_past_the_new_budget_is_not_gone_on_from(
        cli, tmp_path):
    """From 3 episodes to 4: a seed that finished first and ran a 4th episode unlogged in the
    3-episode run ended it without its state being kept, so that run cannot be gone on
    from; the 4-episode run starts afresh, with a fresh run's numbers."""
    short = _train(cli, tmp_path / "grown", ACER, 3)
    (end,) = short.glob("checkpoint-*.npz")
    assert max(map(len, snapshot.load(end)[1]["loop.beyond"])) >= 1  # what makes it so
    grown = _train(cli, tmp_path / "grown", ACER, 4)
    fresh = _train(cli, tmp_path / "fresh", ACER, 4)
    assert "extends" not in json.loads((grown / "seed0" / "meta.json").read_text())
    for seed in range(3):
        pd.testing.assert_frame_equal(pd.read_csv(fresh / f"seed{seed}" / "episodes.csv"),
                                      pd.read_csv(grown / f"seed{seed}" / "episodes.csv"))
