"""The results store: one directory per (configuration, seed), and what each seed holds.

    RESULTS_DIR/runs/<task>-<policy>-dt<dt>-<hash>/seed<k>/
        config.yaml    the resolved configuration (with the effective values)
        meta.json      command, seed, git commit, versions, host, start/end, status
        episodes.csv   one row per finished episode, appended and flushed as it goes
        eval.csv       after training: episodes of the policy mean without noise (same columns)
        baseline.csv   tasks with a motion primitive: its episodes alone, without noise (same)

The directory's name is the config's (config.store_names); writes are atomic (store.files),
seeds are locked per process (store.locks), and store.load reads it all back into pandas.
"""

from __future__ import annotations

import csv
import functools
import io
import json
import platform
import socket
import subprocess
import sys
from datetime import UTC, datetime
from importlib import metadata
from pathlib import Path

import pandas as pd

from acnoise_cli.core.columns import EPISODE_COLUMNS
from acnoise_cli.store.files import atomic_write_text

EVALUATION = "eval.csv"  # the trained policy mean, without noise
BASELINE = "baseline.csv"  # the task's motion primitive alone (a zero correction), without noise
_VERSIONED = ("acnoise", "numpy", "torch", "gymnasium", "mujoco", "hydra-core", "pandas")


# Once per process, at its first run: a commit made while it trains (the code it runs is
# what it loaded) does not relabel its later runs.
@functools.cache
def _git_state() -> dict[str, object]:
    repo = Path(__file__).resolve().parents[2]
    try:
        commit = subprocess.run(["git", "-C", str(repo), "rev-parse", "HEAD"], capture_output=True,
                                text=True, timeout=10).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(repo), "status", "--porcelain", "-uno"],
                               capture_output=True, text=True, timeout=10).stdout.strip() != ""
    except (OSError, subprocess.SubprocessError):
        return {"git_commit": None, "git_dirty": None}
    return {"git_commit": commit or None, "git_dirty": dirty if commit else None}


def _versions() -> dict[str, str | None]:
    out: dict[str, str | None] = {}
    for name in _VERSIONED:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = None
    return out


def now() -> str:
    return datetime.now(UTC).isoformat(timespec="seconds")


def new_meta(seed: int) -> dict[str, object]:
    """The run context saved beside the data: how to make these numbers again."""
    return {"command": sys.argv, "seed": seed, **_git_state(), "versions": _versions(),
            "python": platform.python_version(), "host": socket.gethostname(),
            "start": now(), "end": None, "status": "running"}


class SeedRun:
    """One seed's directory: its config, meta and episode log.

    tracker: optionally, a factory (seed_dir, first_episode) -> object with log(row) and
    close(), which also gets every episode row appended (train.tracking).
    """

    def __init__(self, path: Path, tracker=None):
        self.path = Path(path)
        self._episodes = None
        self._writer = None
        self._tracker_factory, self._tracker = tracker, None

    @property
    def meta_path(self) -> Path:
        return self.path / "meta.json"

    def read_meta(self) -> dict:
        return json.loads(self.meta_path.read_text())

    def write_meta(self, meta: dict) -> None:
        atomic_write_text(self.meta_path, json.dumps(meta, indent=2, default=str) + "\n")

    def start(self, config_yaml: str, meta: dict) -> None:
        """Fresh run: config.yaml, meta.json, and an episode log with just its header."""
        self.path.mkdir(parents=True, exist_ok=True)
        atomic_write_text(self.path / "config.yaml", config_yaml)
        self.write_meta(meta)
        atomic_write_text(self.path / "episodes.csv", ",".join(EPISODE_COLUMNS) + "\n")

    def is_complete(self) -> bool:
        """Finished or diverged: a final outcome that a re-run must not recompute."""
        try:
            return self.read_meta().get("status") in ("finished", "diverged")
        except (OSError, ValueError):
            return False

    def returns(self) -> list[float]:
        return pd.read_csv(self.path / "episodes.csv")["return"].tolist()

    def mark_resumed(self) -> None:
        meta = self.read_meta()
        meta.setdefault("resumed", []).append(now())
        meta.update(status="running", command=sys.argv)
        self.write_meta(meta)

    def finish(self, status: str, detail: str | None) -> None:
        meta = self.read_meta()
        meta.update(status=status, detail=detail, end=now())
        self.write_meta(meta)

    def truncate_episodes(self, n_rows: int) -> None:
        """Keep the header and the first n_rows episode rows (those a checkpoint covers)."""
        path = self.path / "episodes.csv"
        lines = path.read_text().splitlines(keepends=True)
        atomic_write_text(path, "".join(lines[: 1 + n_rows]))

    def write_evaluation(self, rows: list[dict], name: str = EVALUATION) -> None:
        """eval.csv: the noise-free episodes played after training (train.evaluation); or, with
        name=BASELINE, the motion primitive's alone."""
        text = io.StringIO()
        writer = csv.writer(text)  # formatted as episodes.csv's rows
        writer.writerow(EPISODE_COLUMNS)
        writer.writerows([row[c] for c in EPISODE_COLUMNS] for row in rows)
        atomic_write_text(self.path / name, text.getvalue())

    def evaluation(self, name: str = EVALUATION) -> list[dict]:
        """eval.csv's (or baseline.csv's) rows; none if this seed has no such file."""
        path = self.path / name
        return pd.read_csv(path).to_dict("records") if path.exists() else []

    def append_episode(self, row: dict) -> None:
        if self._writer is None:
            path = self.path / "episodes.csv"
            with open(path, newline="") as log:
                self._columns = next(csv.reader(log))  # an older log keeps its own header
            self._episodes = open(path, "a", newline="")  # noqa: SIM115
            self._writer = csv.writer(self._episodes)
        self._writer.writerow([row[c] for c in self._columns])
        self._episodes.flush()
        if self._tracker_factory is not None:
            if self._tracker is None:
                self._tracker = self._tracker_factory(self.path, row["episode"])
            self._tracker.log({c: row[c] for c in EPISODE_COLUMNS})

    def close(self) -> None:
        if self._episodes is not None:
            self._episodes.close()
            self._episodes = self._writer = None
        if self._tracker is not None:
            self._tracker.close()
            self._tracker = None
