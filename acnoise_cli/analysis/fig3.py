"""Fig. 3 from the store: learning curves with CI bands, summary.csv and summary.md.

Reads only figure.json and the runs it names, so it can be redrawn at any time.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from acnoise_cli.analysis.aggregate import (
    bootstrap_ci,
    episodes_to_threshold,
    final_by_seed,
    final_scores,
    late_rise,
    learning_curve,
    paired_difference,
    seed_matrix,
    summarize,
    tenth_gain,
)
from acnoise_cli.core.columns import (
    SMOOTHNESS_COLUMNS,
    SMOOTHNESS_PANEL,
    SPIN_COLUMN,
    TEMPERATURE_PANEL,
)
from acnoise_cli.core.errors import UserError
from acnoise_cli.store.files import atomic_write_text
from acnoise_cli.store.load import load_config_dir, load_evaluations, load_seed_dirs, read_config
from acnoise_cli.store.results import BASELINE

CURVE_STATISTICS = ("mean", "iqm")
CURVE_AXES = ("episode", "sim_time_s")
# Fewer episodes per seed than this, and the last 10 % (the final return) is one episode
# and the last 20 % (whether the curve still rises) two: too few to judge.
MIN_EPISODES_TO_JUDGE = 20
# A curve has flattened when, with 95 % confidence, its last 20 % of episodes add less than
# this share of what it gained from its first 10 % to its last.
FLAT_SHARE = 0.1


def arm_path(store: dict | str) -> Path:
    """An arm's store directory, from its manifest entry."""
    return Path(store if isinstance(store, str) else store["path"])


def arm_runs(store: dict | str) -> tuple[pd.DataFrame, list[int]]:
    """(episodes of the arm's seeds, seeds it names that the store lacks).

    Only the seeds the command asked for: the store may hold more of the same
    configuration (an earlier, larger run). A bare path (manifests before seeds were
    recorded) means every seed stored.
    """
    base = arm_path(store)
    if isinstance(store, str):
        return load_config_dir(base), []
    present = [s for s in store["seeds"] if (base / f"seed{s}").is_dir()]
    missing = sorted(set(store["seeds"]) - set(present))
    return load_seed_dirs([base / f"seed{s}" for s in present]), missing


def panel_data(panel: str, arms: dict[str, dict | str], meta: dict, statistic: str = "mean",
               seed: int = 0) -> tuple[dict, pd.DataFrame]:
    """(curves per arm, summary rows) of one panel, judged by its manifest entry `meta`
    (threshold, block, ...); diverged seeds are counted, not averaged."""
    rng = np.random.default_rng(seed)
    eval_rng = np.random.default_rng([seed, 1])  # its own: the other CIs stay as before
    judge_rng = np.random.default_rng([seed, 2])  # likewise for the verdict's statistics
    gain_rng = np.random.default_rng([seed, 3])  # and for the first-to-last gain's CI
    spin_rng = np.random.default_rng([seed, 4])  # and for the spin cost's
    hits_rng = np.random.default_rng([seed, 5])  # and for the episodes to threshold
    curves, rows, finals, temps, spins, hits = {}, [], {}, {}, {}, {}
    for arm, store in arms.items():
        ok, missing = arm_runs(store)
        bad = set(missing)
        if not ok.empty:
            bad |= set(ok.loc[ok["status"] != "finished", "seed"])
            ok = ok[ok["status"] == "finished"]
        bad = sorted(bad)
        if ok.empty:  # a row only where some seed was asked for (and none finished)
            if bad:
                rows.append({"panel": panel, "arm": arm, "n_seeds": 0, "excluded_seeds": str(bad)})
            continue
        curves[arm] = {value: learning_curve(ok, rng, block=meta["block"], value=value,
                                             statistic=statistic)
                       for value in ("return", SMOOTHNESS_PANEL)}
        threshold = float("nan") if meta["threshold"] is None else meta["threshold"]
        summary = summarize(ok, rng, threshold, meta["block"], meta["threshold_of"])
        finals[arm] = final_by_seed(ok)
        if meta["threshold"] is not None:
            hits[arm] = hits_by_seed(ok, meta)
        if meta["servo_health"] and ok[TEMPERATURE_PANEL].notna().all():
            curves[arm][TEMPERATURE_PANEL] = learning_curve(
                ok, rng, block=meta["block"], value=TEMPERATURE_PANEL, statistic=statistic)
            temps[arm] = final_by_seed(ok, value=TEMPERATURE_PANEL)
        if meta["servo_health"] and _spins(ok):
            spins[arm] = final_by_seed(ok, value=SPIN_COLUMN)
        seed_dirs = [arm_path(store) / f"seed{s}" for s in sorted(set(ok["seed"]))]
        rows.append({"panel": panel, "arm": arm, "threshold_of": meta["threshold_of"],
                     **_arm_row(ok, summary, bad, rng),
                     **_noise_free(load_evaluations(seed_dirs), eval_rng),
                     **(_against_primitive(seed_dirs, eval_rng) if meta["servo_health"] else {}),
                     **late_rise(ok, judge_rng), **tenth_gain(ok, gain_rng)})
    table = pd.DataFrame(rows)
    if {"white", "autocorrelated"} <= set(finals):  # the same numbers on both arms' rows
        paired = paired_difference(finals["autocorrelated"], finals["white"], judge_rng)
        table = table.assign(**paired)
    if {"white", "autocorrelated"} <= set(temps):
        paired = paired_difference(temps["autocorrelated"], temps["white"], judge_rng)
        table = table.assign(**{f"temp_{k}": v for k, v in paired.items()})
    if {"white", "autocorrelated"} <= set(spins):
        table = _with_spin_cost(table, spins, spin_rng)
    if {"white", "autocorrelated"} <= set(hits):
        paired = paired_hits(hits["autocorrelated"], hits["white"], hits_rng)
        table = table.assign(**{f"hits_{k}": v for k, v in paired.items()})
    return curves, table


def hits_by_seed(runs: pd.DataFrame, meta: dict) -> pd.Series:
    """Per seed, the first episode whose block mean reaches the panel's threshold (NaN: never)."""
    hits = episodes_to_threshold(runs, meta["threshold"], meta["block"], meta["threshold_of"])
    return pd.Series(hits, index=seed_matrix(runs).columns)


def paired_hits(a: pd.Series, b: pd.Series, rng: np.random.Generator) -> dict[str, float]:
    """Episodes to threshold, a − b, over the seeds that reached it on both sides (a seed
    that never did has no episode count to pair)."""
    both = a.dropna().index.intersection(b.dropna().index)
    return paired_difference(a[both], b[both], rng)


def _spins(runs: pd.DataFrame) -> bool:
    """Whether the runs logged a spin cost (stores from before it hold NaN; the planar
    walker's is 0 throughout)."""
    cost = runs.get(SPIN_COLUMN)
    return cost is not None and bool(cost.notna().all() and (cost > 0).any())


def _with_spin_cost(table: pd.DataFrame, spins: dict[str, pd.Series],
                    rng: np.random.Generator) -> pd.DataFrame:
    """Each arm's spin cost per episode over the last 10 % (mean over seeds, 95 % CI), and
    autocorrelated − white paired by seed (the same on both rows)."""
    columns = [SPIN_COLUMN, f"{SPIN_COLUMN}_low", f"{SPIN_COLUMN}_high"]
    per_arm = {arm: [float(x[0]) for x in bootstrap_ci(per_seed.to_numpy()[:, None], "mean", rng)]
               for arm, per_seed in spins.items()}
    table = table.join(pd.DataFrame.from_dict(per_arm, orient="index", columns=columns),
                       on="arm")
    paired = paired_difference(spins["autocorrelated"], spins["white"], rng)
    return table.assign(**{f"spin_{k}": v for k, v in paired.items()})


def _arm_row(ok: pd.DataFrame, summary: dict, bad: list[int], rng: np.random.Generator
             ) -> dict:
    """An arm's settings, summary, share of falls at the end, and smoothness."""
    first = ok.iloc[0]
    falls = final_scores(ok.assign(terminated=ok["terminated"].astype(float)), value="terminated")
    return {"dt": first["dt"], "M": first["M"], "sigma": first["sigma"], "power": first["power"],
            **summary, "final_terminated": float(falls.mean()),
            "episodes": int(ok["episode"].max()), "excluded_seeds": str(bad),
            **_smoothness(ok, rng)}


def _smoothness(runs: pd.DataFrame, rng: np.random.Generator) -> dict[str, float]:
    """Each smoothness metric over the last 10 % of episodes: mean over seeds and 95 % CI."""
    out = {}
    for col in SMOOTHNESS_COLUMNS:
        scores = final_scores(runs, value=col)
        if not np.isfinite(scores).all():  # a store written before the column existed
            out |= {col: np.nan, f"{col}_low": np.nan, f"{col}_high": np.nan}
            continue
        est, low, high = bootstrap_ci(scores[:, None], "mean", rng)
        out |= {col: float(est[0]), f"{col}_low": float(low[0]), f"{col}_high": float(high[0])}
    return out


def _noise_free(evals: pd.DataFrame, rng: np.random.Generator) -> dict[str, float]:
    """The evaluation episodes' return (mean over seeds of each seed's mean, 95 % CI) and
    the share of them ended by termination; NaN where no seed was evaluated."""
    if evals.empty:
        return {"eval_seeds": 0, "eval_return": np.nan, "eval_low": np.nan,
                "eval_high": np.nan, "eval_terminated": np.nan}
    per_seed = evals.groupby("seed")["return"].mean().to_numpy()
    est, low, high = bootstrap_ci(per_seed[:, None], "mean", rng)
    return {"eval_seeds": len(per_seed), "eval_return": float(est[0]),
            "eval_low": float(low[0]), "eval_high": float(high[0]),
            "eval_terminated": float(evals["terminated"].astype(float).mean())}


def _against_primitive(seed_dirs: list[Path], rng: np.random.Generator) -> dict[str, float]:
    """The motion primitive alone (baseline.csv) against the trained policy mean (eval.csv),
    both without noise: forward speed and falls, and the paired per-seed speed difference."""
    evals, base = load_evaluations(seed_dirs), load_evaluations(seed_dirs, BASELINE)
    if evals.empty or base.empty or not {"forward_speed"} <= set(evals) & set(base):
        return {}
    speed = {name: frame.groupby("seed")["forward_speed"].mean()
             for name, frame in (("eval", evals), ("base", base))}
    paired = paired_difference(speed["eval"], speed["base"], rng)
    return {"eval_speed": float(speed["eval"].mean()), "base_speed": float(speed["base"].mean()),
            "base_terminated": float(base["terminated"].astype(float).mean()),
            **{f"speed_{k}": v for k, v in paired.items()}}


def _primitive_line(row) -> str:
    """How the trained policy mean walks against the primitive alone (both without noise)."""
    gain = row["eval_speed"] / row["base_speed"] - 1 if row["base_speed"] > 0 else np.nan
    return (f"; forward speed {row['eval_speed']:.3f} m/s against the motion primitive "
            f"alone {row['base_speed']:.3f} m/s ({100 * gain:+.0f} %; paired difference "
            f"{row['speed_diff']:+.3f} [{row['speed_diff_low']:+.3f}, "
            f"{row['speed_diff_high']:+.3f}] m/s), which falls in "
            f"{100 * row['base_terminated']:.1f} % of its episodes")


def _arm_line(arm: str, row) -> str:
    """One arm's share of final episodes that terminated, and its noise-free evaluation."""
    line = f"{arm}: {100 * row['final_terminated']:.1f} % of the last 10 % of episodes ended "\
           "by termination (a fall, on the walkers)"
    if row["eval_seeds"]:
        line += (f"; without noise (the policy mean, learning off; {int(row['eval_seeds'])} "
                 f"seeds) return {row['eval_return']:.1f} [{row['eval_low']:.1f}, "
                 f"{row['eval_high']:.1f}], {100 * row['eval_terminated']:.1f} % terminated")
        if np.isfinite(row.get("speed_diff", np.nan)):
            line += _primitive_line(row)
    return line + "."


def _verdict(table: pd.DataFrame) -> list[str]:
    """Plain statements of what the measured numbers say about the paper's claim."""
    if table.empty:
        return ["Not judged: no readable runs in the store."]
    if not {"white", "autocorrelated"} <= set(table["arm"]) or table["n_seeds"].min() == 0:
        return ["Not judged: an arm has no finished seeds."]
    w = table.set_index("arm").loc["white"]
    a = table.set_index("arm").loc["autocorrelated"]
    lines = [f"Final return: white {w['final_return']:.1f} [{w['final_low']:.1f}, "
             f"{w['final_high']:.1f}], autocorrelated {a['final_return']:.1f} "
             f"[{a['final_low']:.1f}, {a['final_high']:.1f}] (95 % bootstrap CI over seeds).",
             f"Paired difference, autocorrelated − white ({int(w['n_pairs'])} seeds paired by "
             f"index): {w['diff']:.1f} [{w['diff_low']:.1f}, {w['diff_high']:.1f}].",
             final_verdict(w, a), _gain_line(w, a)]
    lines.append(f"Mean ‖a_t − a_{{t−1}}‖² per step, last 10 %: white "
                 f"{_with_ci(w, 'mean_sq_action_increment')}, autocorrelated "
                 f"{_with_ci(a, 'mean_sq_action_increment')} (smaller: smoother control).")
    lines += [_arm_line("White", w), _arm_line("Autocorrelated", a)]
    if "temp_diff" in table and np.isfinite(w["temp_diff"]):
        lines.append(_temperature_line(w, a))
    if "spin_diff" in table and np.isfinite(w["spin_diff"]):
        lines.append(_spin_line(w, a))
    ew, ea = w["episodes_to_threshold"], a["episodes_to_threshold"]
    if not np.isfinite(w["threshold"]):
        lines.append("Episodes to threshold: not computed (this panel sets no threshold).")
        return lines
    what = threshold_name(w["threshold_of"])
    lines.append(f"Episodes to {what} {w['threshold']:g} (median over seeds that reached it): "
                 f"white {ew:g} ({int(w['seeds_reaching'])}/{int(w['n_seeds'])} seeds), "
                 f"autocorrelated {ea:g} ({int(a['seeds_reaching'])}/{int(a['n_seeds'])}).")
    if np.isfinite(ew) and np.isfinite(ea) and ew > 0:
        lines.append(f"Autocorrelated / white episodes to threshold: {ea / ew:.2f}.")
    if w.get("hits_n_pairs", 0) > 0:
        lines.append(_hits_line(w))
    return lines


def _hits_line(row) -> str:
    return (f"Paired difference of episodes to threshold, autocorrelated − white "
            f"({int(row['hits_n_pairs'])} seeds that reached it in both arms): "
            f"{row['hits_diff']:+.0f} [{row['hits_diff_low']:+.0f}, {row['hits_diff_high']:+.0f}].")


def _with_ci(row, column: str) -> str:
    """A mean and, where the row has one, its 95 % CI, to three significant digits."""
    text = f"{row[column]:#.3g}"  # '#': 0.100, not 0.1, beside 0.102
    low, high = row.get(f"{column}_low", np.nan), row.get(f"{column}_high", np.nan)
    return text + (f" [{low:#.3g}, {high:#.3g}]" if np.isfinite(low) and np.isfinite(high)
                   else "")


def _gain_line(w, a) -> str:
    """Each arm's last 10 % of episodes against its first 10 %: did it decline?"""
    arms = (("white", w), ("autocorrelated", a))
    gains = [f"{name} {row['gain']:+.1f} [{row['gain_low']:+.1f}, {row['gain_high']:+.1f}]"
             for name, row in arms]
    declined = [name for name, row in arms if row["gain_high"] < 0]
    verdict = (f"declined (CI below 0): {', '.join(declined)}" if declined
               else "no arm's CI lies below 0")
    return (f"Last 10 % of episodes minus the first 10 %, per seed (95 % bootstrap CI): "
            f"{'; '.join(gains)}; {verdict}.")


def _temperature_line(w, a) -> str:
    """How much cooler (or hotter) the autocorrelated arm's hottest servo runs."""
    diff = f"{w['temp_diff']:+.2f} [{w['temp_diff_low']:+.2f}, {w['temp_diff_high']:+.2f}]"
    return (f"Servo temperature (AX-12 model; hottest servo's peak rise per episode, last "
            f"10 %): white {w['temp_rise_peak']:.2f} K [{w['temp_rise_peak_low']:.2f}, "
            f"{w['temp_rise_peak_high']:.2f}], autocorrelated {a['temp_rise_peak']:.2f} K "
            f"[{a['temp_rise_peak_low']:.2f}, {a['temp_rise_peak_high']:.2f}]; paired "
            f"difference, autocorrelated − white: {diff} K (negative: cooler).")


def _spin_line(w, a) -> str:
    """What spinning cost each arm's return, and how much of the return's gap that is."""
    arms = "; ".join(f"{name} {row[SPIN_COLUMN]:.1f} [{row[SPIN_COLUMN + '_low']:.1f}, "
                     f"{row[SPIN_COLUMN + '_high']:.1f}]"
                     for name, row in (("white", w), ("autocorrelated", a)))
    return (f"Spin cost per episode (the return's yaw-rate penalty, last 10 %): {arms}; "
            f"paired difference, autocorrelated − white: {w['spin_diff']:+.1f} "
            f"[{w['spin_diff_low']:+.1f}, {w['spin_diff_high']:+.1f}], so spinning less "
            f"accounts for {-w['spin_diff']:+.1f} of the final return's paired difference "
            f"{w['diff']:+.1f}.")


def has_flattened(row) -> bool:
    """Whether an arm's curve no longer rises: the 95 % CI of its last 20 %'s change lies
    below FLAT_SHARE of its first-to-last gain (a summary row: rise_high, gain)."""
    return bool(row["rise_high"] < FLAT_SHARE * max(row["gain"], 0.0))


def rise_text(name: str, row) -> str:
    """'white +1.0 [−8.2, +9.5] after a gain of +56.0': an arm's late change, in words."""
    return (f"{name} {row['rise']:+.1f} [{row['rise_low']:+.1f}, {row['rise_high']:+.1f}] "
            f"after a gain of {row['gain']:+.1f}")


def not_flat(table: pd.DataFrame, arms: list[str]) -> list[str]:
    """Of `arms` (each with a finished seed in `table`), why each that has not flattened by
    summary.md's rule has not (its late change, or too few episodes); empty when all have."""
    rows = table.set_index("arm")
    reasons = []
    for arm in arms:
        row = rows.loc[arm]
        if int(row["episodes"]) < MIN_EPISODES_TO_JUDGE:
            reasons.append(f"{arm}: {int(row['episodes'])} episodes per seed, fewer than "
                           f"the {MIN_EPISODES_TO_JUDGE} a flat curve is judged on")
        elif not has_flattened(row):
            reasons.append(rise_text(arm, row) + " over the last 20 %")
    return reasons


def final_verdict(w, a) -> str:
    """Whether the final returns differ, by the paired CI, once the curves have flattened.

    w, a: the white and autocorrelated arms' summary rows (episodes, rise, rise_low,
    rise_high, gain; and diff, diff_low, diff_high, the same on both).
    """
    episodes = min(int(w["episodes"]), int(a["episodes"]))
    if episodes < MIN_EPISODES_TO_JUDGE:
        return (f"Too few episodes to judge the final performance: {episodes} per seed "
                f"(at least {MIN_EPISODES_TO_JUDGE}, and curves that no longer rise).")
    rising = [rise_text(name, row) for name, row in (("white", w), ("autocorrelated", a))
              if not has_flattened(row)]
    if rising:
        return ("Too few episodes to judge the final performance: the curves have not "
                f"flattened. Change over the last 20 % of episodes: {'; '.join(rising)} "
                f"(flat: the CI's upper end below {FLAT_SHARE:.0%} of the gain).")
    if w["diff_low"] <= 0 <= w["diff_high"]:
        return ("The paired CI of the difference covers 0: no difference in final return "
                "is detected with these seeds.")
    better = "autocorrelated" if w["diff"] > 0 else "white"
    return f"The paired CI of the difference excludes 0: {better} ends higher."


def render(out_dir: Path, statistic: str | None = None, x: str | None = None,
           manifest: dict | None = None) -> list[Path]:
    """Draw out_dir/<figure>.png/.pdf, summary.csv, summary.md from out_dir/figure.json.

    statistic (mean or iqm across seeds) and x (episode or sim_time_s) default to what the
    manifest recorded when the figure was made.
    """
    from acnoise_cli.analysis.drawing import plot_fig3, save_figure

    if manifest is None:
        manifest = json.loads((out_dir / "figure.json").read_text())
    statistic = statistic or manifest.get("statistic", "mean")
    x = x or manifest.get("x", "episode")
    if statistic not in CURVE_STATISTICS or x not in CURVE_AXES:
        raise UserError(f"statistic={statistic}, x={x}: valid statistic: "
                        f"{', '.join(CURVE_STATISTICS)}; valid x: {', '.join(CURVE_AXES)}")
    metas = manifest["meta"]
    data = {p: panel_data(p, arms, metas[p], statistic) for p, arms in manifest["panels"].items()}
    table = pd.concat([t for _, t in data.values()], ignore_index=True) if data else pd.DataFrame()
    csv = out_dir / "summary.csv"
    atomic_write_text(csv, table.to_csv(index=False))
    md = out_dir / "summary.md"
    atomic_write_text(md, _markdown(manifest, data))
    order = [p for p in metas if p in data or p in manifest["missing"]]
    fig = plot_fig3({p: c for p, (c, _) in data.items()}, {p: metas[p]["title"] for p in order},
                    manifest["missing"], x, statistic, order)
    return [*save_figure(fig, out_dir / f"{manifest['figure']}.png"), csv, md]


def threshold_name(threshold_of: str) -> str:
    """'return', or a log column as words ('forward speed'): what a threshold is on."""
    return "return" if threshold_of == "return" else threshold_of.replace("_", " ")


def learner_text(algo) -> str:
    """'acer, density marginal' from an algo config (a mapping); under the conditional
    density ', history score' where algo.score=history takes it, else ', no pathwise term'
    where algo.pathwise=false drops it."""
    density = algo.get("density", "marginal")
    form = ""
    if density == "conditional" and algo.get("score", "state") == "history":
        form = ", history score"
    elif density == "conditional" and algo.get("pathwise", True) is False:
        form = ", no pathwise term"
    return f"{algo['name']}, density {density}{form}"


def learner(store: dict | str) -> str:
    """An arm's `learner_text`, from its stored config."""
    return config_learner(stored_config(store))


def config_learner(config: dict | None) -> str:
    """`learner_text` of a stored config; for a white arm, the learner alone (white noise
    has no state, so every density gives its numbers: the stored density is that of
    whichever run trained it first)."""
    if config is None:
        return "unknown (no stored config)"
    if is_white(config):
        return f"{config['algo']['name']}, white noise (the same under every density)"
    return learner_text(config["algo"])


def stored_config(store: dict | str) -> dict | None:
    """The stored config of an arm's first seed (None if it has none)."""
    configs = sorted(arm_path(store).glob("seed*/config.yaml"))
    return read_config(configs[0]) if configs else None


def is_white(config: dict | None) -> bool:
    return ((config or {}).get("policy") or {}).get("kind") == "white"


def panel_learners(stores: dict) -> str:
    """The panel's learner: that of its noisy arms where they agree (a white arm, trained
    under any density, serves every panel alike), else each arm's."""
    configs = {arm: stored_config(store) for arm, store in stores.items()}
    per_arm = {arm: config_learner(config) for arm, config in configs.items()}
    noisy = {per_arm[arm] for arm, config in configs.items() if not is_white(config)}
    if len(noisy) == 1:
        return noisy.pop()
    if len(set(per_arm.values())) == 1:
        return next(iter(per_arm.values()))
    return "; ".join(f"{arm} {text}" for arm, text in per_arm.items())


def _markdown(manifest: dict, data: dict) -> str:
    lines = [f"# {manifest['figure']}: measured against the paper's claims", ""]
    for panel, (_, table) in data.items():
        meta = manifest["meta"][panel]
        lines += [f"## {panel}: {meta['title']}", "", f"Paper: {meta['claim']}", ""]
        stores = manifest["panels"][panel]
        runs = "; ".join(f"{arm} `{arm_path(store).name}`" for arm, store in stores.items())
        lines += [f"Runs: {runs}", "", f"Learner: {panel_learners(stores)}.", ""]
        lines += [f"- {line}" for line in _verdict(table)]
        excluded = [f"{r.arm}: {r.excluded_seeds}" for r in table.itertuples()
                    if r.excluded_seeds not in ("[]", "")]
        if excluded:
            lines.append(f"- Excluded (diverged or unfinished) seeds: {'; '.join(excluded)}.")
        lines.append("")
    for panel in manifest["missing"]:
        needs = manifest["meta"][panel].get("missing_parts", [])
        lines += [f"## {panel}: not run", "", f"Missing: {'; '.join(needs)}.", ""]
    return "\n".join(lines)
