"""The `reproduce` command's flow: plan panels, train arms in parallel, render, report."""

from __future__ import annotations

import shutil
from collections.abc import Callable
from pathlib import Path

import pandas as pd

from acnoise_cli.analysis.fig3 import learner_text, not_flat, render
from acnoise_cli.cli.console import console, parallel_progress
from acnoise_cli.config.compose import compose_config, group_options
from acnoise_cli.config.effective import progress_interval
from acnoise_cli.core.errors import UserError
from acnoise_cli.experiments.panels import (
    FIGURES,
    build_panel,
    missing_parts,
    panel_names,
    trainable,
    write_manifest,
)
from acnoise_cli.experiments.schedule import (
    check_workers_fit,
    default_workers,
    run_arms,
    run_arms_with_hydra,
    uses_hydra_launcher,
)
from acnoise_cli.store.files import check_writable
from acnoise_cli.store.results import now


def list_figures(overrides: list[str] | None = None) -> str:
    """The figures and panels, each with its algorithm and density under `overrides`. An
    override that some panels' learner lacks (the actor-critic's algo.score on an ACER
    panel) is named on those panels; one that no panel takes is bad input."""
    lines = ["Figures and panels (acnoise reproduce NAME):"]
    for figure, panels in FIGURES.items():
        lines.append(f"  {figure}: {', '.join(panels)}")
    errors = []
    for panel in group_options("experiment"):
        try:
            cfg = compose_config([f"experiment={panel}", *(overrides or [])])
        except UserError as err:
            errors.append(err)
            lines.append(f"  {panel}: not under these overrides: {err}")
            continue
        missing = missing_parts(panel)
        ready = "ready" if not missing else f"not yet: {'; '.join(missing)}"
        learner = learner_text(cfg.algo)
        lines.append(f"  {panel}: {cfg.experiment.title} ({learner}) — {ready}")
    if len(errors) == len(group_options("experiment")):
        raise errors[0]
    return "\n".join(lines)


def figure_dir_name(name: str | None, target: str) -> str:
    """The figure's directory under results_dir: `name`, a plain directory name, or target."""
    if name is None:
        return target
    if not name or name in (".", "..", "runs") or "/" in name or "\\" in name:
        raise UserError(f"--name {name!r}: give a plain directory name such as "
                        f"{target}-conditional (not empty, '.', '..', 'runs', or a path)")
    return name


def reproduce(target: str, overrides: list[str], workers: int | None, arm_job,
              name: str | None = None) -> list[Path]:
    """Run target's panels that can run, say which cannot, and render what there is, into
    results_dir/name (default: results_dir/target).

    arm_job(cfg): what a Hydra launcher runs per arm (the `train` command's job)."""
    out_name = figure_dir_name(name, target)
    names = panel_names(target)
    runnable = [n for n in names if trainable(n)]
    missing = [n for n in names if n not in runnable]
    for name in missing:
        console.print(f"[yellow]{name}: skipped — {'; '.join(missing_parts(name))}[/yellow]")
    panels = [build_panel(n, overrides) for n in runnable]  # validates before any training
    jobs = [(p.name, arm, job) for p in panels for arm, job in p.arms.items()]
    # A panel's own config: an override only its algorithm knows (algo.optimizer=...) is valid.
    top = panels[0].cfg if panels else compose_config(overrides)
    results_dir = Path(top.results_dir)
    out_dir = results_dir / out_name
    launched = uses_hydra_launcher(overrides)  # e.g. a SLURM cluster: Hydra runs the arms as jobs
    n_workers = workers or default_workers(sum(len(j.seeds) for _, _, j in jobs))
    if not launched:
        check_workers_fit([j for _, _, j in jobs], n_workers,
                          {j.store.path: p.replay_bytes[arm] for p in panels
                           for arm, j in p.arms.items()})
    check_writable(out_dir)  # before any training, not after it
    if launched:
        for panel in panels:
            run_arms_with_hydra(panel, overrides, arm_job)
    else:
        with parallel_progress([j.label for _, _, j in jobs],
                               [len(j.seeds) * j.episodes for _, _, j in jobs],
                               interval_s=progress_interval(top)) as progress:
            run_arms([j for _, _, j in jobs], n_workers, progress)
    layout: dict[str, dict[str, dict]] = {}
    for panel, arm, spec in jobs:  # the store path follows from the config alone
        layout.setdefault(panel, {})[arm] = {"path": str(spec.store.path), "seeds": spec.seeds}
    write_manifest(out_dir, target, layout, missing, top.curve_statistic, top.curve_x)
    return render(out_dir)


def reproduce_until_flat(target: str, overrides: list[str], workers: int | None, arm_job,
                         name: str | None, arms: str, max_episodes: int | None) -> list[Path]:
    """`reproduce` one panel, then again with twice the episodes, each run going on from the
    last one's end, until the curves of `arms` ('all', or names joined by commas) have
    flattened by the rule summary.md judges final return by, or the next round would pass
    max_episodes (default: 8 × the first round's). Returns the last round's paths."""
    names = panel_names(target)
    if len(names) != 1:
        raise UserError(f"--until-flat judges one panel's curves, and {target} has "
                        f"{len(names)}: give one of {', '.join(names)}")
    panel = build_panel(names[0], overrides)  # validates before any training
    judged = judged_arms(arms, list(panel.arms))
    start = max(spec.episodes for spec in panel.arms.values())
    cap = 8 * start if max_episodes is None else max_episodes
    if cap < start:
        raise UserError(f"--max-episodes {cap}: fewer than the first round's {start} "
                        f"episodes per seed; give at least {start}")
    paths: list[Path] = []

    def run_round(episodes: int) -> pd.DataFrame:
        paths[:] = reproduce(target, [*overrides, f"episodes={episodes}"], workers, arm_job,
                             name)
        keep_round_summary(paths, episodes)
        return pd.read_csv(next(p for p in paths if p.name == "summary.csv"))

    def say(line: str) -> None:
        console.print(f"{target}: {line}", highlight=False, soft_wrap=True)
        log_round(paths[0].parent, line)

    grow_until_flat(run_round, start, cap, judged, say)
    return paths


def keep_round_summary(paths: list[Path], episodes: int) -> None:
    """A copy of the round's summary.md as summary-<episodes>-episodes.md beside it: the
    next round overwrites summary.md, and each round's reading is part of the result."""
    md = next(p for p in paths if p.name == "summary.md")
    shutil.copyfile(md, md.with_name(f"summary-{episodes}-episodes.md"))


def log_round(out_dir: Path, line: str) -> None:
    """Appends the round's verdict, dated, to out_dir/until-flat.md (a resumed search adds
    its rounds after the earlier ones)."""
    with (out_dir / "until-flat.md").open("a", encoding="utf-8") as log:
        log.write(f"- {now()}: {line}\n")


def judged_arms(arms: str, valid: list[str]) -> list[str]:
    """'all' → every arm of the panel; 'white,autocorrelated' → those, each checked."""
    chosen = valid if arms == "all" else [a.strip() for a in arms.split(",")]
    unknown = [a for a in chosen if a not in valid]
    if unknown:
        raise UserError(f"--until-flat {arms!r}: valid: all, or arms of this panel joined "
                        f"by commas ({', '.join(valid)})")
    return chosen


def grow_until_flat(run_round: Callable[[int], pd.DataFrame], start: int, cap: int,
                    arms: list[str], say: Callable[[str], None]) -> int:
    """Run rounds of start, 2 × start, … episodes per seed while some arm of `arms` still
    rises, and the next round stays within cap. Returns the last round's episodes."""
    episodes = start
    while True:
        table = run_round(episodes)
        seeds = table.set_index("arm")["n_seeds"] if not table.empty else pd.Series()
        lost = [a for a in arms if not seeds.get(a, 0)]
        if lost:  # more episodes cannot give an arm without a finished seed a curve
            say(f"stopped at {episodes} episodes per seed: no finished seed in "
                f"{', '.join(lost)}")
            return episodes
        reasons = not_flat(table, arms)
        if not reasons:
            say(f"{', '.join(arms)} flat at {episodes} episodes per seed")
            return episodes
        if 2 * episodes > cap:
            say(f"not flat at {episodes} episodes per seed, and {2 * episodes} would pass "
                f"--max-episodes {cap}: {'; '.join(reasons)}")
            return episodes
        say(f"not flat at {episodes} episodes per seed ({'; '.join(reasons)}); going on "
            f"to {2 * episodes}")
        episodes *= 2
