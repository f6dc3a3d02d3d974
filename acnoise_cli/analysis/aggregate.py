"""Learning curves across seeds: mean (or IQM) with bootstrap CIs, and summary tables.

Pure functions over DataFrames from results.load(). Every bootstrap takes an explicit
np.random.Generator, so the same store always gives the same intervals.

Smoothing: each seed's returns are averaged over consecutive blocks of `block` episodes
(the curve's points are block means), then the statistic and its 95 % CI are taken
across seeds at every point.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy import stats

CONFIDENCE = 0.95
N_RESAMPLES = 2000


def iqm(scores: np.ndarray, axis: int = 0) -> np.ndarray:
    """Interquartile mean along axis: the mean of the middle 50 % (25 % trimmed each side)."""
    return stats.trim_mean(scores, 0.25, axis=axis)


def _statistic(name: str):
    if name == "mean":
        return np.mean
    if name == "iqm":
        return iqm
    raise ValueError(f"statistic={name!r} is unknown; valid: mean, iqm")


def bootstrap_ci(scores: np.ndarray, statistic: str, rng: np.random.Generator,
                 reps: int = N_RESAMPLES) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(estimate, low, high) per column of scores (n_seeds, n_points); percentile bootstrap.

    With one seed there is no spread to resample: low = high = the estimate.
    """
    fn = _statistic(statistic)
    estimate = fn(scores, axis=0)
    if scores.shape[0] < 2:
        return estimate, estimate.copy(), estimate.copy()
    res = stats.bootstrap((scores,), fn, n_resamples=reps, confidence_level=CONFIDENCE,
                          method="percentile", axis=0, vectorized=True, random_state=rng)
    low, high = res.confidence_interval
    # Constant columns (every seed equal) give NaN bounds: the interval is the point itself.
    return estimate, np.where(np.isnan(low), estimate, low), np.where(np.isnan(high), estimate,
                                                                         high)


def seed_matrix(runs: pd.DataFrame, value: str = "return") -> pd.DataFrame:
    """(episode × seed) table of one configuration's values, episodes every seed reached."""
    table = runs.pivot_table(index="episode", columns="seed", values=value)
    return table.dropna()


def block_means(table: pd.DataFrame, block: int) -> pd.DataFrame:
    """Consecutive-block means of each column; the index becomes the block's last episode."""
    n = len(table) // block * block
    if n == 0:
        return table
    blocks = table.iloc[:n].to_numpy().reshape(-1, block, table.shape[1]).mean(axis=1)
    return pd.DataFrame(blocks, index=table.index[block - 1: n: block], columns=table.columns)


def learning_curve(runs: pd.DataFrame, rng: np.random.Generator, block: int = 10,
                   statistic: str = "mean", value: str = "return") -> pd.DataFrame:
    """episode, sim_time_s, estimate, low, high, n_seeds: one configuration's curve."""
    table = block_means(seed_matrix(runs, value), block)
    est, low, high = bootstrap_ci(table.to_numpy().T, statistic, rng)
    sim_time = runs.groupby("episode")["sim_time_s"].mean().reindex(table.index)
    return pd.DataFrame({"episode": table.index, "sim_time_s": sim_time.to_numpy(),
                         "estimate": est, "low": low, "high": high,
                         "n_seeds": table.shape[1]})


def final_scores(runs: pd.DataFrame, fraction: float = 0.1, value: str = "return") -> np.ndarray:
    """Per seed: mean value over the last `fraction` of the episodes (at least one)."""
    table = seed_matrix(runs, value)
    tail = max(1, int(round(len(table) * fraction)))
    return table.iloc[-tail:].mean(axis=0).to_numpy()


def final_by_seed(runs: pd.DataFrame, fraction: float = 0.1, value: str = "return"
                  ) -> pd.Series:
    """final_scores indexed by seed (for pairing two arms' seeds)."""
    return pd.Series(final_scores(runs, fraction, value), index=seed_matrix(runs).columns)


def paired_difference(a: pd.Series, b: pd.Series, rng: np.random.Generator
                      ) -> dict[str, float]:
    """Mean over seeds of a − b, seeds paired by index (those in both), with a 95 %
    bootstrap CI over the pairs: diff, diff_low, diff_high, n_pairs."""
    common = a.index.intersection(b.index)
    if common.empty:
        return {"diff": np.nan, "diff_low": np.nan, "diff_high": np.nan, "n_pairs": 0}
    est, low, high = bootstrap_ci((a[common] - b[common]).to_numpy()[:, None], "mean", rng)
    return {"diff": float(est[0]), "diff_low": float(low[0]), "diff_high": float(high[0]),
            "n_pairs": len(common)}


def late_rise(runs: pd.DataFrame, rng: np.random.Generator, fraction: float = 0.2
              ) -> dict[str, float]:
    """Whether a curve still rises at its end. Per seed, the change of return across its
    last `fraction` of episodes (the least-squares slope there × their count), and the gain
    from its first 10 % of episodes to its last 10 %; each as a mean over seeds, the change
    with a 95 % bootstrap CI: rise, rise_low, rise_high, gain."""
    table = seed_matrix(runs)
    width = int(round(len(table) * fraction))
    if width < 2:
        return {"rise": np.nan, "rise_low": np.nan, "rise_high": np.nan, "gain": np.nan}
    last = table.iloc[-width:].to_numpy()
    x = np.arange(width) - (width - 1) / 2
    change = width * (x @ (last - last.mean(axis=0))) / (x @ x)
    est, low, high = bootstrap_ci(change[:, None], "mean", rng)
    return {"rise": float(est[0]), "rise_low": float(low[0]), "rise_high": float(high[0]),
            "gain": float(_tenth_gains(table).mean())}


def tenth_gain(runs: pd.DataFrame, rng: np.random.Generator) -> dict[str, float]:
    """Whether a curve declined: per seed, its mean return over the last 10 % of episodes
    minus its mean over the first 10 %; the mean over seeds with a 95 % bootstrap CI
    (gain, gain_low, gain_high). A CI wholly below 0 says the seeds end lower than they
    began."""
    est, low, high = bootstrap_ci(_tenth_gains(seed_matrix(runs))[:, None], "mean", rng)
    return {"gain": float(est[0]), "gain_low": float(low[0]), "gain_high": float(high[0])}


def _tenth_gains(table: pd.DataFrame) -> np.ndarray:
    """Per seed (a column of seed_matrix): last 10 % of episodes' mean − first 10 %'s."""
    tenth = max(1, int(round(len(table) * 0.1)))
    return (table.iloc[-tenth:].mean(axis=0) - table.iloc[:tenth].mean(axis=0)).to_numpy()


def episodes_to_threshold(runs: pd.DataFrame, threshold: float, block: int = 10,
                          value: str = "return") -> np.ndarray:
    """Per seed: the first episode whose block mean of `value` (returns unless told)
    reaches threshold (NaN: never)."""
    table = block_means(seed_matrix(runs, value), block)
    out = []
    for seed in table.columns:
        hit = table.index[table[seed].to_numpy() >= threshold]
        out.append(float(hit[0]) if len(hit) else np.nan)
    return np.array(out)


def summarize(runs: pd.DataFrame, rng: np.random.Generator, threshold: float,
              block: int = 10, threshold_of: str = "return") -> dict[str, float]:
    """Final return mean with 95 % CI, and episodes until `threshold_of` (a log column)
    reaches threshold, for one configuration."""
    finals = final_scores(runs)
    est, low, high = bootstrap_ci(finals[:, None], "mean", rng)
    hits = episodes_to_threshold(runs, threshold, block, threshold_of)
    reached = hits[~np.isnan(hits)]
    return {"n_seeds": len(finals), "final_return": float(est[0]),
            "final_low": float(low[0]), "final_high": float(high[0]),
            "threshold": threshold, "seeds_reaching": len(reached),
            "episodes_to_threshold": float(np.median(reached)) if len(reached) else np.nan}
