"""Aggregation across seeds: bootstrap CIs, IQM, thresholds, on synthetic runs."""

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from acnoise_cli.analysis.aggregate import (
    block_means,
    bootstrap_ci,
    episodes_to_threshold,
    final_scores,
    iqm,
    late_rise,
    learning_curve,
    paired_difference,
    summarize,
    tenth_gain,
)


def synthetic_runs(n_seeds=10, episodes=100, seed=0):
    """Returns that rise linearly from 0 to 100 over the episodes, plus seed-level noise."""
    rng = np.random.default_rng(seed)
    rows = []
    for s in range(n_seeds):
        offset = rng.normal(0, 5)
        for e in range(1, episodes + 1):
            rows.append({"seed": s, "episode": e, "sim_time_s": e * 20.0,
                         "return": e * 100 / episodes + offset})
    return pd.DataFrame(rows)


def test_iqm_trims_a_quarter_each_side():
    assert iqm(np.array([1.0, 2, 3, 4, 5, 6, 7, 1000])) == pytest.approx(4.5)


def test_bootstrap_ci_brackets_the_mean_and_is_reproducible():
    scores = np.random.default_rng(1).normal(3.0, 1.0, (20, 4))
    a = bootstrap_ci(scores, "mean", np.random.default_rng(7))
    b = bootstrap_ci(scores, "mean", np.random.default_rng(7))
    np.testing.assert_array_equal(a[1], b[1])
    est, low, high = a
    assert np.all(low < est) and np.all(est < high)
    # The percentile bootstrap of a mean of n = 20 resamples s/√n with s the plug-in sd
    # (ddof 0): its 95 % half-width is ≈ 1.96 s/√n. Its Monte Carlo error, from B = 2000
    # resamples: each 2.5 % quantile has sd √(p(1−p)/B)/φ(1.96) standard errors, so the
    # half-width's relative sd is that /(1.96 √2) ≈ 2.2 %. Four of them: rtol 4 sd ≈ 9 %,
    # where a 90 % CI (half-width × 0.84) is 16 % off.
    half = (high - low) / 2
    p, B = 0.025, 2000
    rel_sd = np.sqrt(p * (1 - p) / B) / stats.norm.pdf(1.96) / (1.96 * np.sqrt(2))
    expected = 1.96 * scores.std(axis=0, ddof=0) / np.sqrt(20)
    np.testing.assert_allclose(half, expected, rtol=4 * rel_sd)
    assert not np.allclose(half, 1.645 / 1.96 * expected, rtol=4 * rel_sd)  # a 90 % CI


def test_single_seed_and_constant_columns_give_degenerate_intervals():
    est, low, high = bootstrap_ci(np.ones((1, 3)), "mean", np.random.default_rng(0))
    assert (low == est).all() and (high == est).all()
    est, low, high = bootstrap_ci(np.ones((5, 3)), "iqm", np.random.default_rng(0))
    assert (low == 1).all() and (high == 1).all()


def test_learning_curve_block_means_and_final_scores():
    runs = synthetic_runs()
    curve = learning_curve(runs, np.random.default_rng(0), block=10)
    assert list(curve["episode"]) == list(range(10, 101, 10)) and (curve["n_seeds"] == 10).all()
    assert (curve["low"] <= curve["estimate"]).all() and (curve["estimate"] <= curve["high"]).all()
    assert np.all(np.diff(curve["estimate"]) > 0)
    finals = final_scores(runs)
    assert finals.shape == (10,)
    table = block_means(runs.pivot_table(index="episode", columns="seed", values="return"), 10)
    np.testing.assert_allclose(finals, table.iloc[-1].to_numpy())


def test_episodes_to_threshold_and_summary():
    runs = synthetic_runs(n_seeds=3)
    runs.loc[runs.seed == 2, "return"] = -1.0  # one seed never learns
    hits = episodes_to_threshold(runs, threshold=50.0, block=10)
    assert np.isnan(hits[2]) and np.all((hits[:2] >= 50) & (hits[:2] <= 70))
    s = summarize(runs, np.random.default_rng(0), threshold=50.0)
    assert s["seeds_reaching"] == 2 and s["n_seeds"] == 3
    assert s["final_low"] <= s["final_return"] <= s["final_high"]


def saturating_runs(n_seeds=10, episodes=200, offset=0.0, tau=10.0, seed=0):
    """Returns 100 (1 − e^(−episode/τ)) + offset, with noise per seed and per episode."""
    rng = np.random.default_rng(seed)
    e = np.arange(1, episodes + 1)
    rows = [pd.DataFrame({"seed": s, "episode": e, "sim_time_s": e * 20.0,
                          "return": 100 * (1 - np.exp(-e / tau)) + offset + rng.normal(0, 2)
                          + rng.normal(0, 5, episodes)}) for s in range(n_seeds)]
    return pd.concat(rows, ignore_index=True)


def test_late_rise_measures_a_rising_curve_and_a_flat_one():
    rising = late_rise(synthetic_runs(), np.random.default_rng(0))
    # 0 → 100 over 100 episodes: slope 1 per episode, × the last 20 % (20 episodes).
    assert rising["rise"] == pytest.approx(20) and rising["gain"] == pytest.approx(90)
    flat = late_rise(saturating_runs(), np.random.default_rng(0))
    assert flat["rise_low"] < 0 < flat["rise_high"] < 0.1 * flat["gain"]
    first_tenth = 100 * (1 - np.exp(-np.arange(1, 21) / 10)).mean()  # episodes 1-20 of 200
    # Episode noise (σ 5): the gain's sd is 5 √(2/20) / √10 = 0.5 over 20 episodes, 10 seeds.
    assert flat["gain"] == pytest.approx(100 - first_tenth, abs=3 * 0.5)


def test_tenth_gain_bootstraps_each_seeds_last_tenth_minus_its_first():
    runs = saturating_runs()  # 200 episodes: the tenths are episodes 1-20 and 181-200
    by_seed = runs.sort_values("episode").groupby("seed")["return"]
    gains = (by_seed.apply(lambda r: r.iloc[-20:].mean() - r.iloc[:20].mean())).to_numpy()
    out = tenth_gain(runs, np.random.default_rng(0))
    est, low, high = bootstrap_ci(gains[:, None], "mean", np.random.default_rng(0))
    assert (out["gain"], out["gain_low"], out["gain_high"]) == pytest.approx(
        (est[0], low[0], high[0]), rel=1e-12)
    assert out["gain"] == pytest.approx(late_rise(runs, np.random.default_rng(0))["gain"])
    # The same curve upside down declines: its CI lies below 0.
    declining = runs.assign(**{"return": -runs["return"]})
    assert tenth_gain(declining, np.random.default_rng(0))["gain_high"] < 0 < out["gain_low"]


def test_paired_difference_pairs_seeds_by_index():
    a = pd.Series([1.0, 2.0, 3.0, 10.0], index=[0, 1, 2, 7])
    b = pd.Series([0.0, 1.0, 2.0, 5.0], index=[0, 1, 2, 9])
    out = paired_difference(a, b, np.random.default_rng(0))
    assert out["n_pairs"] == 3 and out["diff"] == out["diff_low"] == out["diff_high"] == 1.0
