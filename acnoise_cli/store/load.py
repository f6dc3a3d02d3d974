"""The store read back: episodes of many seeds as one pandas table, with their config keys."""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from acnoise_cli.core.columns import EPISODE_COLUMNS, LATER_COLUMNS
from acnoise_cli.store.results import EVALUATION, SeedRun


class _ConfigLoader(yaml.SafeLoader):
    """YAML as omegaconf writes and reads it: 1e-05 is a float, as in YAML 1.2."""


_ConfigLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?(?:[eE][-+]?[0-9]+)$"), list("-+0123456789"))


def read_config(path: Path) -> dict:
    """A seed's config.yaml as plain values."""
    return yaml.load(Path(path).read_text(), Loader=_ConfigLoader)


def _run_rows(seed_dir: Path) -> pd.DataFrame:
    """One seed's episodes with its config keys as columns."""
    episodes = pd.read_csv(seed_dir / "episodes.csv")
    missing = [c for c in EPISODE_COLUMNS if c not in episodes.columns]
    if set(missing) - set(LATER_COLUMNS):
        raise ValueError(f"episodes.csv lacks columns {missing}")
    partial = episodes.isna().any(axis=1)
    if partial.any():  # a line cut short by a kill mid-write
        print(f"acnoise: {seed_dir}: ignoring {int(partial.sum())} partial episode rows",
              file=sys.stderr)
        episodes = episodes[~partial]
    episodes = episodes.assign(**{c: np.nan for c in missing})
    cfg = read_config(seed_dir / "config.yaml")
    meta = json.loads((seed_dir / "meta.json").read_text())
    eff = cfg.get("effective", {})
    keys = {"run": seed_dir.parent.name, "task": cfg["task"]["name"],
            "policy": cfg["policy"]["name"], "algo": cfg["algo"]["name"],
            "seed": meta["seed"], "status": meta["status"],
            **{k: eff.get(k) for k in ("dt", "M", "sigma", "gamma", "lam", "power")}}
    return episodes.assign(**keys)


def load_evaluations(seed_dirs: list[Path], name: str = EVALUATION) -> pd.DataFrame:
    """The noise-free episodes (eval.csv, or baseline.csv) of those seeds that have them,
    with a seed column."""
    runs = [SeedRun(d) for d in seed_dirs]
    frames = [pd.DataFrame(rows).assign(seed=run.read_meta()["seed"])
              for run in runs if (rows := run.evaluation(name))]
    return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()


def load(root: Path) -> pd.DataFrame:
    """Every episode of every run under root, with the config keys as columns.

    Unreadable or partial runs are reported on stderr by name and skipped.
    """
    return load_seed_dirs(sorted(Path(root).glob("runs/*/seed*")))


def load_config_dir(path: Path) -> pd.DataFrame:
    """Every episode of one configuration's seeds (a directory under RESULTS_DIR/runs)."""
    return load_seed_dirs(sorted(Path(path).glob("seed*")))


def load_seed_dirs(seed_dirs: list[Path]) -> pd.DataFrame:
    """The episodes of the given seed directories; bad ones reported on stderr and skipped."""
    frames = []
    for seed_dir in seed_dirs:
        try:
            frames.append(_run_rows(seed_dir))
        except (OSError, ValueError, KeyError, pd.errors.ParserError) as err:
            print(f"acnoise: skipping {seed_dir}: {err}", file=sys.stderr)
    return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()
