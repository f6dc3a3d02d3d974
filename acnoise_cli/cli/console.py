"""Rich terminal output of training: a progress bar with ETA and recent return, a summary."""

from __future__ import annotations

import time
from collections import deque
from contextlib import contextmanager
from typing import TYPE_CHECKING

import numpy as np
from rich import box
from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn
from rich.table import Table

if TYPE_CHECKING:  # only for annotations: check-theory must not load the training stack
    from acnoise_cli.train.jobs import TrainOutcome


console = Console(stderr=True)


@contextmanager
def training_progress(label: str, total: int, window: int = 20, interval_s: float = 60.0):
    """Yields an on_episodes(count, mean_return) callback for train.jobs.train: one bar."""
    with parallel_progress([label], [total], window, interval_s) as on_labelled:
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
def parallel_progress(labels: list[str], totals: list[int], window: int = 20,
                      interval_s: float = 60.0):
    """Yields on_episodes(label, count, mean_return): one live bar per label on a terminal;
    elsewhere (CI logs, SLURM .out files) a plain line per label every interval_s seconds."""
    recent = {label: deque(maxlen=window) for label in labels}

    def recent_return(label: str) -> str:
        return f"{np.mean(recent[label]):.1f}" if recent[label] else "–"

    def remember(label: str, count: int, mean_return: float) -> None:
        if np.isfinite(mean_return):
            recent[label].extend([mean_return] * count)

    if not console.is_terminal:
        with _plain_progress(labels, totals, recent_return, interval_s) as advance:
            def on_plain(label: str, count: int, mean_return: float) -> None:
                remember(label, count, mean_return)
                advance(label, count, reused=not np.isfinite(mean_return))

            yield on_plain
        return
    with _progress_bar() as bar:
        tasks = {label: bar.add_task(label, total=total, ret="–")
                 for label, total in zip(labels, totals, strict=True)}

        def on_episodes(label: str, count: int, mean_return: float) -> None:
            remember(label, count, mean_return)
            task = tasks[label]
            if np.isfinite(mean_return):
                bar.update(task, advance=count, ret=recent_return(label))
                return
            # Episodes found done in a checkpoint (one per resumed piece of an arm, whenever
            # that piece starts): counted, but the rate behind the ETA starts afresh.
            done = next(t.completed for t in bar.tasks if t.id == task)
            bar.reset(task, completed=done + count, ret=recent_return(label))

        yield on_episodes


RATE_WINDOW_S = 900.0  # the plain ETA's rate: over the last 15 minutes, once a run is that long


@contextmanager
def _plain_progress(labels, totals, recent_return, interval_s: float):
    """advance(label, count, reused); prints 'label: done/total episodes, ETA, recent return' lines
    for every label at most every interval_s seconds, and once more at the end.

    A label's rate is timed from its first message: from then if that is a start (count 0,
    a worker beginning the arm, which may have waited for a core), else from the start; and
    once it has run longer than RATE_WINDOW_S, over that last stretch only, since episodes
    can grow much longer as a policy learns (a robot that stops falling)."""
    done, reused_so_far = dict.fromkeys(labels, 0), dict.fromkeys(labels, 0)
    goal = dict(zip(labels, totals, strict=True))
    start = time.monotonic()
    last, began = [start], {}
    # Per label, (time, episodes trained here) at each report: where the recent rate starts.
    marks = {label: deque() for label in labels}

    def recent_rate(label: str, now: float) -> float:
        trained = done[label] - reused_so_far[label]  # found done: no time in this run
        points = marks[label]
        points.append((now, trained))
        while len(points) > 1 and now - points[1][0] >= RATE_WINDOW_S:
            points.popleft()
        then, before = points[0] if now - points[0][0] >= RATE_WINDOW_S else \
            (began.get(label, start), 0)
        return (trained - before) / (now - then) if now > then else 0.0

    def report() -> None:
        now = time.monotonic()
        for label in labels:
            rate = recent_rate(label, now)
            eta = (f"{_clock((goal[label] - done[label]) / rate)}" if rate > 0
                   else "–") if done[label] < goal[label] else "done"
            console.print(f"{label}: {done[label]}/{goal[label]} episodes, ETA {eta}, "
                          f"recent return {recent_return(label)}", highlight=False,
                          soft_wrap=True)
        last[0] = time.monotonic()

    def advance(label: str, count: int, reused: bool = False) -> None:
        began.setdefault(label, time.monotonic() if count == 0 else start)
        done[label] += count
        reused_so_far[label] += count * reused
        if time.monotonic() - last[0] >= interval_s:
            report()

    yield advance
    report()


def _clock(seconds: float) -> str:
    """h:mm:ss."""
    whole = int(round(seconds))
    return f"{whole // 3600}:{whole % 3600 // 60:02d}:{whole % 60:02d}"


def runs_table(root, width: int = 80) -> Table:
    """One row per configuration directory: task, noise, δ, M, σ, seeds done, episodes done,
    and the run's id (the hash ending its directory name). One line per run within `width`
    columns: only the task and noise names shrink, cut with an ellipsis, never folded."""
    from pathlib import Path

    columns = ("task", "noise", "δ", "M", "σ", "seeds", "episodes", "id")
    rows = [_run_row(d) for d in sorted(Path(root).glob("runs/*"))]
    widths = [max([len(col), *(len(row[k]) for row in rows)]) for k, col in enumerate(columns)]
    # Two spaces between columns; what the six fixed columns leave goes to the two names.
    spare = width - 2 * (len(columns) - 1) - sum(widths[2:]) - 2
    name_widths = _share(widths[:2], max(spare, 8))
    table = Table(title=f"runs in {root}", box=box.SIMPLE_HEAD, pad_edge=False,
                  collapse_padding=True)
    for k, col in enumerate(columns):
        table.add_column(col, justify="right" if col in ("δ", "M", "σ", "episodes") else "left",
                         no_wrap=True, overflow="ellipsis",
                         width=name_widths[k] if k < 2 else widths[k])
    for row in rows:
        table.add_row(*row)
    return table


def _share(wanted: list[int], room: int) -> list[int]:
    """Widths for columns that want `wanted` within `room`: each its want if all fit, else
    the narrow ones theirs and the rest an equal share of what is left."""
    out = list(wanted)
    while sum(out) > room:
        widest = max(range(len(out)), key=out.__getitem__)
        out[widest] -= 1
    return out


def _run_row(config_dir) -> tuple[str, ...]:
    import json

    import yaml

    statuses, done, cfg = [], [], {}
    for seed_dir in sorted(config_dir.glob("seed*")):
        try:
            statuses.append(json.loads((seed_dir / "meta.json").read_text())["status"])
            cfg = yaml.safe_load((seed_dir / "config.yaml").read_text())
            done.append(len((seed_dir / "episodes.csv").read_text().splitlines()) - 1)
        except (OSError, ValueError, KeyError, TypeError):
            statuses.append("unreadable")
    eff = cfg.get("effective", {})
    return (cfg.get("task", {}).get("name", "?"), cfg.get("policy", {}).get("name", "?"),
            *(f"{eff.get(k, '')}" for k in ("dt", "M", "sigma")), _seed_counts(statuses),
            _episode_range(done, eff.get("episodes", "?")), config_dir.name.rsplit("-", 1)[-1])


def _seed_counts(statuses: list[str]) -> str:
    """'7/10 done', plus any seed neither finished nor running: '6/10 done, 1 diverged'."""
    others = sorted(set(statuses) - {"finished", "running"})
    return ", ".join([f"{statuses.count('finished')}/{len(statuses)} done",
                      *(f"{statuses.count(s)} {s}" for s in others)])


def _episode_range(done: list[int], goal: object) -> str:
    """Episodes done per seed of the goal: '50/50', or '156–182/200' when seeds differ."""
    if not done:
        return f"0/{goal}"
    low, high = min(done), max(done)
    return f"{low}/{goal}" if low == high else f"{low}–{high}/{goal}"
