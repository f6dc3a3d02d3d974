"""Checkpoints of a batch trainer: when to write them, and resuming from the newest good one."""

from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path

from acnoise_cli.core.errors import UserError
from acnoise_cli.store import snapshot
from acnoise_cli.store.results import SeedRun
from acnoise_cli.train.trainer import BatchTrainer

_NO_LIMIT = 1 << 62


@dataclass(frozen=True)
class CheckpointRule:
    """Where and when to checkpoint: at a multiple of `every` batch steps (0: never), once
    at least `seconds` of training have passed since the last checkpoint (or the start)."""

    path: Path | None = None
    every: int = 0
    seconds: float = 0.0

    def limit(self, steps: int) -> int:
        """How many steps may run before the next multiple of `every`."""
        return self.every - steps % self.every if self.path and self.every else _NO_LIMIT

    def due(self, steps: int, since_last: float) -> bool:
        return bool(self.path and self.every and steps % self.every == 0
                    and since_last >= self.seconds)


NO_CHECKPOINTS = CheckpointRule()


@dataclass(frozen=True)
class Snapshot:
    """A checkpoint as loaded: where from, and snapshot.load's (arrays, plain, extra)."""

    path: Path
    arrays: dict
    plain: dict
    extra: dict


def newest_good_checkpoint(path: Path, seeds: list[int]) -> Snapshot | None:
    """The checkpoint at path, or the previous one if that is damaged; None if neither is
    usable. A damaged file is said on one line (stderr), with what happens instead."""
    damaged = []
    for candidate in (path, snapshot.previous(path)):
        if not candidate.exists():
            continue
        try:
            loaded = Snapshot(candidate, *snapshot.load(candidate))
        except snapshot.CorruptSnapshot as err:
            damaged.append(f"{candidate.name} is {err}" if "unreadable" in str(err)
                           else f"{candidate.name}: {err}")
            continue
        if damaged:
            _say(f"{path.parent}: {'; '.join(damaged)}; resuming from {candidate.name}")
        return loaded
    if damaged:
        _say(f"{path.parent}: {'; '.join(damaged)}; no good checkpoint left, so seeds "
             f"{', '.join(map(str, seeds))} start over")
    return None


def _say(line: str) -> None:
    print(f"acnoise: {line}", file=sys.stderr)


def resume(trainer: BatchTrainer, loaded: Snapshot, runs: list[SeedRun] | None) -> None:
    """Continue from a checkpoint: restore all state, drop episode rows logged after it."""
    checkpoint, arrays, plain, extra = loaded.path, loaded.arrays, loaded.plain, loaded.extra
    if extra.get("seeds") != trainer.seeds:
        raise UserError(f"checkpoint {checkpoint} is for seeds {extra.get('seeds')}, "
                        f"not {trainer.seeds}; delete it to start over")
    try:
        snapshot.restore(trainer.checkpointed(), arrays, plain)
    except (AttributeError, KeyError, IndexError, ValueError) as err:
        raise UserError(f"checkpoint {checkpoint} does not fit this version of acnoise "
                        f"({type(err).__name__}: {err}); delete it to start over") from None
    if runs is not None:
        for run, n_rows in zip(runs, trainer.stats.finished, strict=True):
            run.truncate_episodes(int(n_rows))


def save(rule: CheckpointRule, trainer: BatchTrainer, seeds: list[int]) -> None:
    snapshot.save(rule.path, trainer.checkpointed(),
                  {"seeds": seeds, "extendable": trainer.extendable})
