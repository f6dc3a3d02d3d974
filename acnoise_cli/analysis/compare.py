"""Two figures' runs side by side: the same panels and arms under two settings (say
`algo.density=marginal` against `conditional`), seeds paired by index.

For each arm both figures ran: the final return and the episodes to the panel's threshold,
each as B − A with a 95 % paired bootstrap CI. Runs may still be going: each arm is
compared over the episodes that every seed of both sides has reached, so a longer run never
meets a shorter one's early episodes.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from acnoise_cli.analysis.aggregate import final_by_seed, paired_difference, summarize
from acnoise_cli.analysis.fig3 import (
    arm_runs,
    hits_by_seed,
    learner,
    paired_hits,
    threshold_name,
)
from acnoise_cli.core.errors import UserError


def comparable(runs: pd.DataFrame) -> pd.DataFrame:
    """An arm's seeds that did not diverge (finished ones, and ones still running)."""
    return runs if runs.empty else runs[runs["status"] != "diverged"]


def common_episodes(*arms: pd.DataFrame) -> int:
    """The most episodes that every seed of every arm given has reached."""
    return int(min(arm.groupby("seed")["episode"].max().min() for arm in arms))


def compare_arm(a: pd.DataFrame, b: pd.DataFrame, meta: dict, rng: np.random.Generator
                ) -> dict:
    """B − A for one arm over their common episodes: final return and episodes to threshold."""
    episodes = common_episodes(a, b)
    a, b = a[a["episode"] <= episodes], b[b["episode"] <= episodes]
    row = {"episodes": episodes}
    side_seed = int(rng.integers(2**63))  # one stream per side: equal runs, equal CIs
    threshold = np.nan if meta["threshold"] is None else meta["threshold"]
    for side, runs in (("a", a), ("b", b)):
        s = summarize(runs, np.random.default_rng(side_seed), threshold, meta["block"],
                      meta["threshold_of"])
        row |= {f"n_{side}": s["n_seeds"], f"final_{side}": s["final_return"],
                f"final_{side}_low": s["final_low"], f"final_{side}_high": s["final_high"],
                f"reach_{side}": s["seeds_reaching"], f"median_{side}": s["episodes_to_threshold"]}
    row |= {f"final_{k}": v for k, v in
            paired_difference(final_by_seed(b), final_by_seed(a), rng).items()}
    if meta["threshold"] is None:
        return row
    hits = {side: hits_by_seed(runs, meta) for side, runs in (("a", a), ("b", b))}
    return row | {f"hits_{k}": v for k, v in paired_hits(hits["b"], hits["a"], rng).items()}


def _final_line(arm: str, r: dict) -> str:
    return (f"{arm}, episodes 1–{r['episodes']}: final return A {r['final_a']:.1f} "
            f"[{r['final_a_low']:.1f}, {r['final_a_high']:.1f}], B {r['final_b']:.1f} "
            f"[{r['final_b_low']:.1f}, {r['final_b_high']:.1f}]; B − A {r['final_diff']:+.1f} "
            f"[{r['final_diff_low']:+.1f}, {r['final_diff_high']:+.1f}] "
            f"({r['final_n_pairs']} seeds paired).")


def _threshold_line(arm: str, r: dict, meta: dict) -> str:
    what = threshold_name(meta["threshold_of"])
    line = (f"{arm}: episodes to {what} {meta['threshold']:g}, median over seeds that reached "
            f"it: A {r['median_a']:g} ({r['reach_a']}/{r['n_a']}), B {r['median_b']:g} "
            f"({r['reach_b']}/{r['n_b']})")
    if r["hits_n_pairs"] == 0:
        return line + "; no seed reached it on both sides."
    return (line + f"; B − A over the {r['hits_n_pairs']} seeds that reached it on both sides: "
            f"{r['hits_diff']:+.0f} [{r['hits_diff_low']:+.0f}, {r['hits_diff_high']:+.0f}].")


def _ratio_line(rows: dict[str, dict]) -> str | None:
    """Autocorrelated over white episodes to threshold, on each side (the paper's Fig. 3b
    ratio), where both arms were compared and reached it."""
    if not {"white", "autocorrelated"} <= set(rows):
        return None
    w, c = rows["white"], rows["autocorrelated"]
    if "median_a" not in w:
        return None
    ratio = {s: c[f"median_{s}"] / w[f"median_{s}"] for s in ("a", "b")}
    if not all(np.isfinite(v) for v in ratio.values()):
        return None
    return (f"Autocorrelated / white episodes to threshold (medians): A {ratio['a']:.2f}, "
            f"B {ratio['b']:.2f}.")


def compare_figures(a: dict, b: dict, labels: tuple[str, str], seed: int = 0) -> str:
    """The comparison of two figure.json manifests, `a` and `b`, as markdown."""
    panels = [p for p in a["panels"] if p in b["panels"]]
    if not panels:
        raise UserError(f"{labels[0]} and {labels[1]} share no panel: A has "
                        f"{', '.join(a['panels']) or 'none'}, B has "
                        f"{', '.join(b['panels']) or 'none'}")
    rng = np.random.default_rng(seed)
    lines = ["# B against A", "", f"- A: `{labels[0]}`", f"- B: `{labels[1]}`", "",
             "Seeds paired by index; 95 % bootstrap CIs; diverged seeds left out; final "
             "return is the mean of each seed's last 10 % of the episodes compared.", ""]
    for panel in panels:
        meta, arms_a, arms_b = a["meta"][panel], a["panels"][panel], b["panels"][panel]
        lines += [f"## {panel}: {meta['title']}", ""]
        if meta.get("threshold") != b["meta"][panel].get("threshold"):
            lines += [f"Thresholds differ (A {meta.get('threshold')}, B "
                      f"{b['meta'][panel].get('threshold')}): A's is used.", ""]
        rows = {}
        for arm in [arm for arm in arms_a if arm in arms_b]:
            lines.append(f"- {arm}: A {learner(arms_a[arm])}, B {learner(arms_b[arm])}.")
            runs = [comparable(arm_runs(store)[0]) for store in (arms_a[arm], arms_b[arm])]
            if any(r.empty for r in runs):
                lines.append(f"- {arm}: not compared, a side has no seed with episodes.")
                continue
            rows[arm] = compare_arm(*runs, meta, rng)
            lines.append(f"- {_final_line(arm, rows[arm])}")
            if meta["threshold"] is not None:
                lines.append(f"- {_threshold_line(arm, rows[arm], meta)}")
        ratio = _ratio_line(rows)
        lines += [f"- {ratio}"] if ratio else []
        lines.append("")
    return "\n".join(lines)
