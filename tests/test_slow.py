"""Slow tier (`pytest -m slow`): learning and the cluster launcher, for real."""

import json

import numpy as np
import pandas as pd
import pytest

from acnoise_cli.analysis.aggregate import bootstrap_ci, episodes_to_threshold, final_scores
from acnoise_cli.config.specs import resolve
from acnoise_cli.store.load import load, load_evaluations

pytestmark = pytest.mark.slow


def test_reproduce_through_hydras_submitit_local_launcher(cli_process, tmp_path):
    """The SLURM path, run here with submitit's local executor: same store, same summary."""
    code, _, err = cli_process("reproduce", "fig3b", "profile=smoke", "seeds=2",
                       "hydra/launcher=submitit_local", f"results_dir={tmp_path}")
    assert code == 0, err
    manifest = json.loads((tmp_path / "fig3b" / "figure.json").read_text())
    assert set(manifest["panels"]["fig3b"]) == {"white", "autocorrelated"}
    summary = pd.read_csv(tmp_path / "fig3b" / "summary.csv")
    assert (summary["n_seeds"] == 2).all()
    assert list((tmp_path / ".hydra").glob("*/.submitit"))  # it really went through submitit


THRESHOLD = 100.0  # of 200: the pole held up (cos θ ≈ 1) for well over half of the 20 s


def _require(condition: bool, what: str) -> None:
    """A precondition: it fails the test outright (pytest.fail), so an xfail(raises=
    AssertionError) never takes a crash or a broken path for the expected failure."""
    if not condition:
        pytest.fail(f"precondition: {what}")


def _final(root, dt):
    frame = load(root)
    runs = frame[frame["dt"] == dt] if not frame.empty else frame
    _require(not runs.empty and (runs["status"] == "finished").all()
             and runs["seed"].nunique() == 10, f"10 finished seeds at dt={dt} in {root}")
    finals = final_scores(runs)
    est, low, high = bootstrap_ci(finals[:, None], "mean", np.random.default_rng(0))
    return finals, est[0], low[0], high[0]


def test_coarse_white_noise_swings_up_and_balances_in_4000_episodes(cli, tmp_path):
    """Paper's first row (δ = 0.1, σ = 2, M = 1), 4000 episodes × 10 seeds: ~30 s here.

    The mean over seeds, and its CI's lower end above 0. Not vacuous: at 1000 episodes
    the mean is still below 0; and a seed that falls into one of the basins (pushing off
    the track within a second, or holding the pole still) costs the mean ~30.
    """
    code, _, err = cli("train", "policy=white", "dt=0.1", "episodes=4000",
                       f"results_dir={tmp_path}")
    assert code == 0, err
    finals, mean, low, high = _final(tmp_path, 0.1)
    assert mean >= THRESHOLD and low > 0, (mean, low, high, finals)


# Beyond pyproject's 600 s default: about twice each test's time on this 2-core machine, so
# a slow run is not cut short into a failure (or, before raises=, into the xfail).
@pytest.mark.timeout(3600)
@pytest.mark.xfail(strict=True, raises=AssertionError, reason=(
    "measured gap from the paper (issue #3): at seeds 0-9 both arms swing up and balance, "
    "but the fine arm ends lower (seeds 130-176, white's 170-179): fine 165.2 [155.8, 171.7] "
    "vs white 177.3 [175.5, 178.4]; with 30 seeds per arm the CIs overlap (docs/results.md)"))
def test_fine_step_reaches_the_same_final_performance_on_the_paper_profile(cli, tmp_path):
    """Paper's second row, derived (δ = 0.01, M = 10, ...), against the first: ~23 minutes.

    Strict xfail on an AssertionError only: it records the measured gap, and turns red once
    the claim holds (then drop the mark). The run and both arms' swing-up are preconditions
    (pytest.fail), so a crash or a broken paper-profile path is a failure, never the
    expected one.
    """
    code, _, err = cli("reproduce", "fig3b", "profile=paper", f"results_dir={tmp_path}")
    _require(code == 0, f"reproduce exits 0 (got {code}: {err[-300:]})")
    _, white, w_low, w_high = _final(tmp_path, 0.1)
    _, fine, f_low, f_high = _final(tmp_path, 0.01)
    _require(white >= THRESHOLD and fine >= THRESHOLD, f"both arms swing up ({white}, {fine})")
    assert f_low <= w_high and w_low <= f_high  # 95 % CIs overlap: same final performance


def _episodes_to_100(root, algo):
    """Per seed (10), the first 10-episode block whose mean return reaches 100 (inf: never)."""
    frame = load(root)
    runs = frame[frame["algo"] == algo]
    assert (runs["status"] == "finished").all() and runs["seed"].nunique() == 10
    return np.nan_to_num(episodes_to_threshold(runs, THRESHOLD), nan=np.inf), final_scores(runs)


ACER_CARTPOLE = ["algo=acer", "policy=white", "dt=0.1", "episodes=500", "algo.actor_lr=3e-4",
                 "algo.critic_lr=3e-3", "eval_episodes=0"]


@pytest.mark.timeout(5400)
def test_acer_learns_cart_pole_in_a_third_of_the_actor_critics_episodes(cli, tmp_path):
    """ACER (its authors' replay intensity; Adam, actor 3e-4, critic 3e-3) against the
    classic actor-critic, δ = 0.1, white, 10 seeds each: the median episode at which a
    seed's 10-episode mean first reaches 100 is at most a third of the actor-critic's, and
    ACER's final return (500 episodes) is no lower than the actor-critic's at its own
    plateau (4000 episodes), by the CIs. ~40 minutes here."""
    code, _, err = cli("train", *ACER_CARTPOLE, f"results_dir={tmp_path}")
    assert code == 0, err
    code, _, err = cli("train", "algo=actor_critic", "policy=white", "dt=0.1",
                       "episodes=4000", "eval_episodes=0", f"results_dir={tmp_path}")
    assert code == 0, err
    acer_hits, acer_finals = _episodes_to_100(tmp_path, "acer")
    ac_hits, ac_finals = _episodes_to_100(tmp_path, "actor_critic")
    assert np.median(acer_hits) <= np.median(ac_hits) / 3, (acer_hits, ac_hits)
    assert _ci(acer_finals)[2] >= _ci(ac_finals)[1], (acer_finals, ac_finals)


def _ci(values):
    est, low, high = bootstrap_ci(np.asarray(values)[:, None], "mean", np.random.default_rng(0))
    return est[0], low[0], high[0]


def _noise_only_returns(arm_overrides, episodes):
    """Per seed: mean return of the initial policy with learning off (its noise alone)."""
    from acnoise_cli.config.compose import compose_config
    from acnoise_cli.train.jobs import run_batch

    cfg = compose_config([*arm_overrides, "algo.updates_per_step=0"])
    out = run_batch(resolve(cfg), list(range(10)), episodes)
    return [float(np.mean(r)) for r in out.returns]


@pytest.mark.timeout(3600)
@pytest.mark.parametrize("arm", ["white", "autocorrelated"])
def test_half_cheetah_both_arms_learn_to_run_in_50_episodes(cli, tmp_path, arm):
    """Fig. 3a's arms (ACER, δ = 0.02), 50 episodes × 10 seeds: ~25 minutes per arm here.

    'Clearly above a random policy': the trained arm's 95 % CI lies wholly above the CI of
    the same initial policy with learning switched off (whose return is its noise's cost),
    and wholly above 0, where running forward starts to pay for the control cost.
    """
    from acnoise_cli.experiments.panels import arm_overrides

    overrides = arm_overrides("fig3a", arm, [])
    code, _, err = cli("train", *overrides, "episodes=50", f"results_dir={tmp_path}")
    assert code == 0, err
    frame = load(tmp_path)
    assert (frame["status"] == "finished").all() and frame["seed"].nunique() == 10
    trained = _ci(final_scores(frame))
    untrained = _ci(_noise_only_returns(overrides, episodes=5))
    assert trained[1] > untrained[2] and trained[1] > 0, (trained, untrained)


@pytest.mark.timeout(7200)
def test_walker_learns_to_stay_up_longer_on_the_quick_profile(cli, tmp_path):
    """Fig. 3c's white arm on `task=walker` (servos, δ = 0.03), 200 episodes: ~30 min at
    ACER's replay intensity (estimated; not yet run with this ACER).

    Not yet walking (forward speed stays ~0): this checks the part that is learned, that
    episodes last longer than the untrained policy's (which falls within ~3 s under its
    noise). The trained arm's 95 % CI of final episode length lies above the untrained one's.
    Measured with Fig. 3c's Adam steps: 293 [253, 335] against 91 [76, 106]; with plain
    steps (actor 5e-5) the seeds split into those that stand and those that fall sooner than
    untrained (211 [106, 318]), and this failed.
    """
    arm = "white"
    from acnoise_cli.config.compose import compose_config
    from acnoise_cli.experiments.panels import arm_overrides
    from acnoise_cli.train.trainer import BatchTrainer

    # Fig. 3c's Adam steps as they were when this was measured, before the preset moved to
    # the Bioloid's gait and took fig3c_gait's slower actor and its warm-up.
    overrides = arm_overrides("fig3c", arm, ["task=walker", "algo.actor_lr=1e-5",
                                             "algo.actor_warmup_steps=0"])
    code, _, err = cli("train", *overrides, "profile=quick", f"results_dir={tmp_path}")
    assert code == 0, err
    frame = load(tmp_path)
    assert (frame["status"] == "finished").all() and frame["seed"].nunique() == 10
    trained = _ci(final_scores(frame, value="length"))
    cfg = compose_config([*overrides, "algo.updates_per_step=0"])
    untrained = BatchTrainer(resolve(cfg), list(range(10)), episodes=5)
    lengths = [[] for _ in range(10)]
    while untrained.running:
        untrained.step(lambda k, row: lengths[k].append(row["length"]))
    baseline = _ci([np.mean(x) for x in lengths])
    assert trained[1] > baseline[2], (trained, baseline)


@pytest.mark.timeout(7200)
@pytest.mark.parametrize("arm", ["white", "autocorrelated"])
def test_gait_walker_still_walks_after_training_regression_guard(cli, tmp_path, arm):
    """A regression guard, not a learning test: `fig3c_gait`'s arms (walker + reference
    gait, δ = 0.03), 200 episodes: 15–17 min each here (docs/results.md, 2026-12-21).

    The trained policy mean, played without noise after training (10 episodes per seed),
    walks the whole 12 s in every episode of every seed, forward at over 0.5 m/s (per
    step the reward is the alive bonus + forward speed, so speed = return / length − bonus).
    Measured at the preset's critic step 1e-2 (same seeds, `reproduce fig3c_gait`): 0 of 100
    falling in both arms, 0.759 and 0.812 m/s. The untrained policy does this too (the gait
    alone walks 0.767 m/s): this guards that the learned correction keeps it so, which a
    slower critic did not (1e-3: 32 of 100 falling in the autocorrelated arm).
    """
    from acnoise_cli.config.compose import compose_config
    from acnoise_cli.experiments.panels import arm_overrides

    bonus = compose_config(["experiment=fig3c_gait"]).task.env.alive_bonus

    code, _, err = cli("train", *arm_overrides("fig3c_gait", arm, []), "profile=quick",
                       f"results_dir={tmp_path}")
    assert code == 0, err
    evals = load_evaluations(sorted(tmp_path.glob("runs/*/seed*")))
    assert evals.groupby("seed").size().tolist() == [10] * 10
    assert not evals["terminated"].any() and (evals["length"] == 400).all()
    speed = (evals["return"] / evals["length"] - bonus).groupby(evals["seed"]).mean()
    assert (speed > 0.5).all(), speed.tolist()


@pytest.mark.timeout(7200)
@pytest.mark.parametrize("arm", ["white", "autocorrelated"])
def test_bioloid_learns_on_its_gait_on_the_quick_profile(cli, tmp_path, arm):
    """Fig. 3c's arms (the Bioloid-sized humanoid on its reference gait, δ = 0.03), 200
    episodes: both arms took 785 s side by side here (docs/results.md, 2026-12-21).

    The actor starts after the critic's first 20k steps, about episode 150 while the robot
    still falls under its noise in most episodes. This checks that learning starts: the
    return's gain, the last 10 % of each seed's episodes minus its first 10 %, has a 95 % CI
    above 0. Measured (`reproduce fig3c`, same seeds): white +4.9 [+1.8, +7.7],
    autocorrelated +5.6 [+1.4, +10.1].
    """
    from acnoise_cli.analysis.aggregate import tenth_gain
    from acnoise_cli.experiments.panels import arm_overrides

    code, _, err = cli("train", *arm_overrides("fig3c", arm, []), "profile=quick",
                       f"results_dir={tmp_path}")
    assert code == 0, err
    frame = load(tmp_path)
    assert (frame["status"] == "finished").all() and frame["seed"].nunique() == 10
    gain = tenth_gain(frame, np.random.default_rng(0))
    assert gain["gain_low"] > 0, gain
