"""Rich terminal output of training: a progress bar with ETA and recent return, a summary."""

from __future__ import annotations

from collections import deque
from contextlib import contextmanager

import numpy as np
from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn
from rich.table import Table

from .runner import TrainOutcome

console = Console(stderr=True)


@contextmanager
def training_progress(label: str, total: int, window: int = 20):
    """Yields an on_episodes(count, mean_return) callback for runner.train: one bar."""
    with parallel_progress([label], [total], window) as on_labelled:
        yield lambda count, mean_return: on_labelled(label, count, mean_return)


def final_return(returns: list[float], fraction: float = 0.1) -> float:
    """Mean return over the last `fraction` of a seed's episodes (at least one)."""
    tail = max(1, int(round(len(returns) * fraction)))
    return float(np.mean(returns[-tail:])) if returns else float("nan")


def _eval_cells(rows: list[dict]) -> tuple[str, str]:
    if not rows:
        return "–", "–"
    ended = sum(bool(r["terminated"]) for r in rows)
    return f"{np.mean([r['return'] for r in rows]):.1f}", f"{ended}/{len(rows)}"


def summary_table(outcome: TrainOutcome) -> Table:
    """Per seed: status, episodes, final return (last 10 %), best return, and the
    noise-free evaluation's mean return and episodes ended by termination (e.g. a fall)."""
    s = outcome.effective.setup
    table = Table(title=f"{outcome.path}\nδ={s.dt:g}  σ={s.sigma:g}  M={s.M}  γ={s.gamma:g}  "
                        f"λ={s.lam:g}  power={outcome.effective.power:.3g}")
    for col in ("seed", "status", "episodes", "final return (last 10 %)", "best",
                "no-noise return", "terminated"):
        table.add_column(col, justify="right")
    finals = []
    for batch in outcome.batches:
        evals = batch.evaluation or [[] for _ in batch.seeds]
        for seed, rets, status, ev in zip(batch.seeds, batch.returns, batch.status, evals,
                                          strict=True):
            finals.append(final_return(rets))
            table.add_row(str(seed), status, str(len(rets)), f"{finals[-1]:.1f}",
                          f"{max(rets):.1f}" if rets else "–", *_eval_cells(ev))
    steps = sum(b.agent_steps for b in outcome.batches)
    wall = sum(b.wall_s for b in outcome.batches)
    learned = [f for f in finals if np.isfinite(f)]
    mean_final = f"{np.mean(learned):.1f}" if learned else "–"
    table.caption = (f"mean final return {mean_final} over {len(learned)} seeds; "
                     f"{steps:,} agent-steps in {wall:.1f} s ({steps / max(wall, 1e-9):,.0f}/s)")
    return table


def _progress_bar() -> Progress:
    return Progress(TextColumn("{task.description}"), BarColumn(),
                    TextColumn("{task.completed}/{task.total} episodes"),
                    TextColumn("return {task.fields[ret]}"), TimeElapsedColumn(),
                    TextColumn("ETA"), TimeRemainingColumn(), console=console)


@contextmanager
def parallel_progress(labels: list[str], totals: list[int], window: int = 20):
    """Yields on_episodes(label, count, mean_return) driving one bar per label."""
    recent = {label: deque(maxlen=window) for label in labels}
    with _progress_bar() as bar:
        tasks = {label: bar.add_task(label, total=total, ret="–")
                 for label, total in zip(labels, totals, strict=True)}

        def on_episodes(label: str, count: int, mean_return: float) -> None:
            if np.isfinite(mean_return):
                recent[label].extend([mean_return] * count)
            shown = f"{np.mean(recent[label]):.1f}" if recent[label] else "–"
            bar.update(tasks[label], advance=count, ret=shown)

        yield on_episodes


def runs_table(root) -> Table:
    """One row per configuration directory: status counts, episodes done, key parameters."""
    import json
    from pathlib import Path

    import yaml

    table = Table(title=f"runs in {root}")
    for col in ("run", "seeds", "status", "episodes", "dt", "M", "σ", "γ", "λ"):
        table.add_column(col, justify="left" if col in ("run", "status") else "right",
                         overflow="fold")
    for config_dir in sorted(Path(root).glob("runs/*")):
        seeds = sorted(config_dir.glob("seed*"))
        statuses, done = [], []
        eff = {}
        for seed_dir in seeds:
            try:
                statuses.append(json.loads((seed_dir / "meta.json").read_text())["status"])
                eff = yaml.safe_load((seed_dir / "config.yaml").read_text())["effective"]
                done.append(len((seed_dir / "episodes.csv").read_text().splitlines()) - 1)
            except (OSError, ValueError, KeyError, TypeError):
                statuses.append("unreadable")
        counts = ", ".join(f"{statuses.count(s)} {s}" for s in sorted(set(statuses)))
        goal = eff.get("episodes", "?")
        table.add_row(config_dir.name, str(len(seeds)), counts,
                      f"{min(done) if done else 0}–{max(done) if done else 0}/{goal}",
                      *(f"{eff.get(k, '')}" for k in ("dt", "M", "sigma", "gamma", "lam")))
    return table
