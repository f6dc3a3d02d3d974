"""Training jobs: a run's seeds in batches, each logged to the store, checkpointed, resumed.

Finished seeds are skipped and interrupted ones resume, so the same job run again only does
what is left; a job may hold only some of a configuration's seeds (`split_seeds`). A job
with more episodes than a finished run of the same configuration and seeds in the same
store goes on from that run's last checkpoint instead of starting over (`shorter_run`):
the budget only says when to stop, so its numbers are those of a run started afresh.
"""

from __future__ import annotations

import shutil
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from acnoise_cli.core.errors import UserError
from acnoise_cli.core.specs import Effective, RunSpec
from acnoise_cli.store.locks import seed_locks
from acnoise_cli.store.results import BASELINE, SeedRun, new_meta
from acnoise_cli.train.checkpoints import (
    NO_CHECKPOINTS,
    CheckpointRule,
    Snapshot,
    newest_good_checkpoint,
    resume,
    save,
)
from acnoise_cli.train.evaluation import evaluate, open_loop
from acnoise_cli.train.tracking import episode_tracker
from acnoise_cli.train.trainer import BatchTrainer

ProgressFn = Callable[[int, float], None]  # (episodes just finished, their mean return)


@dataclass
class BatchOutcome:
    """What one batch of seeds did: per-seed returns and status, and how fast it ran."""

    seeds: list[int]
    returns: list[list[float]]
    status: list[str]
    agent_steps: int
    wall_s: float
    evaluation: list[list[dict]] | None = None  # per seed, noise-free episodes (train.evaluation)
    baseline: list[list[dict]] | None = None  # per seed, the motion primitive alone (likewise)


def run_batch(spec: RunSpec, seeds: list[int], episodes: int,
              runs: list[SeedRun] | None = None, progress: ProgressFn | None = None,
              checkpoints: CheckpointRule = NO_CHECKPOINTS,
              start_from: Snapshot | None = None) -> BatchOutcome:
    """Train len(seeds) agents together for `episodes` episodes each (from a loaded
    checkpoint if given), then play each finished one `eval_episodes` times without noise
    (as many as the spec's budget says)."""
    trainer = BatchTrainer(spec, seeds, episodes)
    log = None if runs is None else (lambda k, row: runs[k].append_episode(row))
    if start_from is not None:
        resume(trainer, start_from, runs)
        trainer.reopen(log)  # a shorter run's seeds go on to this budget
        if progress is not None:  # the checkpoint's episodes: done, not scored (NaN)
            progress(sum(map(len, trainer.loop.returns)), float("nan"))
    start = time.perf_counter()
    steps_before = trainer.loop.steps
    n_eval = spec.budget.eval_episodes
    # Overflow on the way to NaN is expected of a diverging agent: it is caught and reported.
    with np.errstate(over="ignore", invalid="ignore"):
        _loop(trainer, log, progress, checkpoints, seeds)
        if checkpoints.path and checkpoints.every:  # the end, for a longer run to go on from
            save(checkpoints, trainer, seeds)
        wall = time.perf_counter() - start
        evaluation = evaluate(trainer, n_eval) if n_eval else None
        baseline = open_loop(trainer, n_eval) if n_eval else None
    loop = trainer.loop
    return BatchOutcome(seeds, loop.returns, loop.status,
                        (loop.steps - steps_before) * len(seeds), wall, evaluation, baseline)


def _loop(trainer: BatchTrainer, log, progress, checkpoints: CheckpointRule, seeds) -> None:
    last = time.monotonic()
    while trainer.running:
        # Many steps per call where the loop is compiled, but never past a checkpoint step.
        finished = trainer.step(log, checkpoints.limit(trainer.loop.steps))
        if progress is not None and finished:
            progress(len(finished), float(np.mean(finished)))
        if checkpoints.due(trainer.loop.steps, time.monotonic() - last):
            save(checkpoints, trainer, seeds)
            last = time.monotonic()


@dataclass
class TrainOutcome:
    """All batches of one configuration, and where they were stored."""

    path: str
    effective: Effective
    episodes: int
    batches: list[BatchOutcome]


def _chunks(seeds: list[int], size: int) -> list[list[int]]:
    """Seed batches, formed from the full seed list so a re-run finds the same ones again."""
    return [seeds[i: i + size] for i in range(0, len(seeds), size)]


def checkpoint_path(base: Path, seeds: list[int]) -> Path:
    """Where a batch of seeds keeps its checkpoint in its run directory `base`."""
    return base / f"checkpoint-seeds{seeds[0]}-{seeds[-1]}-n{len(seeds)}.npz"


def _train_chunk(job: RunSpec, base: Path, seeds: list[int], progress: ProgressFn | None
                 ) -> BatchOutcome:
    """One batch of seeds: skipped when finished, resumed when interrupted, else started."""
    tracker = episode_tracker(job.store.logger)
    runs = [SeedRun(base / f"seed{s}", tracker) for s in seeds]
    if all(run.is_complete() for run in runs):
        outcome = BatchOutcome(seeds, [run.returns() for run in runs],
                               [run.read_meta()["status"] for run in runs], 0, 0.0,
                               [run.evaluation() for run in runs],
                               [run.evaluation(BASELINE) for run in runs])
        if progress is not None:
            progress(sum(len(r) for r in outcome.returns), float("nan"))
        return outcome
    ckpt = checkpoint_path(base, seeds)
    start_from = newest_good_checkpoint(ckpt, seeds)
    shorter = shorter_run(job, seeds) if start_from is None else None
    for run, seed in zip(runs, seeds, strict=True):
        if start_from is not None and run.meta_path.exists():
            run.mark_resumed()
            continue
        meta = {**new_meta(seed), "lineage": job.store.lineage, "episodes": job.episodes}
        run.start(job.store.config_yaml[seed], meta | ({"extends": shorter.path.parent.name}
                                                       if shorter else {}))
        if shorter is not None:
            shutil.copyfile(shorter.path.parent / f"seed{seed}" / "episodes.csv",
                            run.path / "episodes.csv")
    start_from = start_from or shorter
    rule = CheckpointRule(ckpt, job.budget.checkpoint_every, job.budget.checkpoint_seconds)
    try:
        outcome = run_batch(job, seeds, job.episodes, runs, progress, checkpoints=rule,
                            start_from=start_from)
    finally:
        for run in runs:
            run.close()
    for k, (run, state) in enumerate(zip(runs, outcome.status, strict=True)):
        if outcome.evaluation and outcome.evaluation[k]:  # none for a diverged seed
            run.write_evaluation(outcome.evaluation[k])
        if outcome.baseline and outcome.baseline[k]:
            run.write_evaluation(outcome.baseline[k], BASELINE)
        run.finish("finished" if state == "finished" else "diverged",
                   None if state == "finished" else state)
    return outcome


def shorter_run(job: RunSpec, seeds: list[int]) -> Snapshot | None:
    """The checkpoint to go on from of the longest finished run in the same store with the
    same configuration and seed batch but fewer episodes; None if there is none. Only a
    checkpoint that keeps the episodes its finished seeds ran past their budget qualifies
    (`BatchTrainer.reopen`), and only if none of them reaches this job's budget."""
    candidates = []
    if not job.store.lineage or not job.store.path.parent.is_dir():
        return None
    for other in job.store.path.parent.iterdir():
        metas = [_read_meta(other / f"seed{s}") for s in seeds]
        episodes = metas[0].get("episodes")
        if other != job.store.path and isinstance(episodes, int) and episodes < job.episodes \
                and all(m.get("lineage") == job.store.lineage and m.get("status") == "finished"
                        and m.get("episodes") == episodes for m in metas):
            candidates.append((episodes, other))
    if not candidates:
        return None
    loaded = newest_good_checkpoint(checkpoint_path(max(candidates)[1], seeds), seeds)
    if loaded is None or not loaded.extra.get("extendable"):
        return None
    logged = loaded.plain.get("loop.returns", [])
    beyond = loaded.plain.get("loop.beyond", [])
    if any(len(r) + len(b) >= job.episodes for r, b in zip(logged, beyond, strict=True)):
        return None
    return loaded


def _read_meta(seed_dir: Path) -> dict:
    try:
        return SeedRun(seed_dir).read_meta()
    except (OSError, ValueError):
        return {}


def split_seeds(job: RunSpec, parts: int) -> list[RunSpec]:
    """The plan as `parts` plans over consecutive slices of its seeds (as even as possible).

    Agents never share data, so every seed's numbers are the same whichever slice trains
    it; the fused Cart-Pole loop is as fast per agent alone as in a batch of ten.
    """
    parts = max(1, min(parts, len(job.seeds)))
    bounds = [round(i * len(job.seeds) / parts) for i in range(parts + 1)]
    return [job.with_seeds(job.seeds[a:b]) for a, b in
            zip(bounds[:-1], bounds[1:], strict=True)]


def train(job: RunSpec, progress: ProgressFn | None = None) -> TrainOutcome:
    """Train every seed of a plan in batches; finished seeds are skipped, interrupted resumed.

    A plan may hold only some of a configuration's seeds (see `split_seeds`): they share
    its store path, and other processes may train the other seeds meanwhile.
    """
    base = job.store.path
    with seed_locks(base, job.seeds):
        try:
            outcomes = [_train_chunk(job, base, chunk, progress)
                        for chunk in _chunks(job.seeds, job.batch)]
        except OSError as err:  # e.g. the disk filled up mid-run
            raise UserError(f"writing to {base} failed: {err.strerror or err}; finished runs "
                            "are intact and the same command resumes the rest") from None
    return TrainOutcome(str(base), job.effective, job.episodes, outcomes)
