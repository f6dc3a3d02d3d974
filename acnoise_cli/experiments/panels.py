"""`acnoise reproduce`: the paper's Fig. 3 panels — train every arm, aggregate, draw, judge.

A panel is an experiment preset (conf/experiment/fig3*.yaml) whose `arms` are override
lists (the paper's table rows). Arms run in parallel worker processes (seeds batched inside
each); finished runs in the store are reused, interrupted ones resumed. Everything after
training reads only the store, so `acnoise plot` can redraw it later.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from omegaconf import DictConfig

from acnoise_cli.algos import ALGOS
from acnoise_cli.config.compose import compose_config, group_options
from acnoise_cli.config.specs import resolve
from acnoise_cli.core.errors import UserError
from acnoise_cli.core.specs import RunSpec
from acnoise_cli.envs import TASKS
from acnoise_cli.store.files import atomic_write_text, check_writable
from acnoise_cli.train.trainer import check_buildable

FIGURES = {"fig3": ("fig3a", "fig3b", "fig3c")}


def plan(cfg: DictConfig) -> RunSpec:
    """Check everything a run needs before anything is written; bad input raises UserError."""
    return planned(cfg)[0]


def planned(cfg: DictConfig) -> tuple[RunSpec, int]:
    """`plan`, and the bytes one seed's replay memory holds (0 on-policy)."""
    spec = resolve(cfg)
    replay_bytes = check_buildable(spec)
    check_writable(spec.store.root)
    return spec, replay_bytes


@dataclass(frozen=True)
class Panel:
    """One panel: its experiment config, a validated plan per arm, and the bytes one seed's
    replay memory holds per arm (what the arms run at once must fit together)."""

    name: str
    cfg: DictConfig
    arms: dict[str, RunSpec]
    replay_bytes: dict[str, int]


def panel_names(target: str) -> list[str]:
    """fig3 -> its panels; fig3b -> [fig3b]; anything else is a clear error."""
    panels = [p for p in group_options("experiment") if p.startswith("fig")]
    if target in FIGURES:
        return list(FIGURES[target])
    if target in panels:
        return [target]
    raise UserError(f"unknown figure {target!r}; valid: {', '.join([*FIGURES, *panels])}")


def missing_parts(panel: str) -> list[str]:
    """What the panel needs that acnoise does not have yet (empty: it can run)."""
    cfg = compose_config([f"experiment={panel}"])
    needs = []
    if cfg.task.name not in TASKS:
        needs.append(f"task={cfg.task.name} has no environment yet")
    algo = cfg.experiment.get("requires_algo")
    if algo is not None and algo not in ALGOS:
        needs.append(f"algo={algo} (the paper's algorithm for it) is not implemented yet")
    return needs


def panel_meta(panel: str) -> dict:
    """What figure.json records of a panel, so that drawing it needs only the store: its
    title, the paper's claim, how it is judged, and what it lacks if it cannot run."""
    exp = compose_config([f"experiment={panel}"]).experiment
    return {"title": exp.title, "claim": exp.claim,
            "threshold": None if exp.threshold is None else float(exp.threshold),
            "threshold_of": str(exp.get("threshold_of", "return")),
            "block": int(exp.get("block", 10)),
            "servo_health": bool(exp.get("servo_health", False)),
            "missing_parts": missing_parts(panel)}


def trainable(panel: str) -> bool:
    return not missing_parts(panel)


def arm_overrides(panel: str, arm: str, overrides: list[str]) -> list[str]:
    """The overrides that make one arm: the experiment, the arm's own, then the user's."""
    exp = compose_config([f"experiment={panel}"]).experiment
    if arm not in exp.arms:
        raise UserError(f"arm={arm} is not an arm of experiment={panel}; "
                        f"valid: {', '.join(exp.arms)}")
    user = [o for o in overrides if not o.startswith(("arm=", "experiment="))]
    return [f"experiment={panel}", *exp.arms[arm], *user]


def arm_config(cfg: DictConfig, overrides: list[str] | None = None) -> DictConfig:
    """cfg itself, or with `arm=NAME` the arm's full config (what a Hydra sweep job trains).

    overrides: those cfg was composed with; by default, the running Hydra job's.
    """
    if cfg.get("arm") is None:
        return cfg
    if cfg.get("experiment") is None:
        raise UserError(f"arm={cfg.arm} needs an experiment, e.g. experiment=fig3b arm={cfg.arm}")
    if overrides is None:
        from hydra.core.hydra_config import HydraConfig

        overrides = list(HydraConfig.get().overrides.task) if HydraConfig.initialized() else []
    return compose_config(arm_overrides(cfg.experiment.name, cfg.arm, overrides))


def build_panel(name: str, overrides: list[str]) -> Panel:
    """Compose the panel and each arm (the arm's overrides, then the user's), validated.

    A bad override is reported with the panel's name: with `fig3`, one panel may take an
    override that another's algorithm does not know.
    """
    try:
        cfg = compose_config([f"experiment={name}", *overrides])
        arms = {arm: planned(compose_config(arm_overrides(name, arm, overrides)))
                for arm in cfg.experiment.arms}
    except UserError as err:
        raise UserError(f"{name}: {err}") from None
    return Panel(name, cfg, {arm: spec for arm, (spec, _) in arms.items()},
                 {arm: replay for arm, (_, replay) in arms.items()})


def write_manifest(out_dir: Path, figure: str, panels: dict[str, dict[str, dict]],
                   missing: list[str], statistic: str = "mean", x: str = "episode") -> Path:
    """figure.json: per panel its store paths and seeds per arm, and what `panel_meta` says
    of it, in the figure's order (all that `acnoise plot` reads)."""
    path = out_dir / "figure.json"
    names = [n for n in panel_names(figure) if n in panels or n in missing]
    manifest = {"figure": figure, "panels": panels, "missing": missing,
                "meta": {n: panel_meta(n) for n in names}, "statistic": statistic, "x": x}
    atomic_write_text(path, json.dumps(manifest, indent=2) + "\n")
    return path


def complete_manifest(manifest: dict) -> dict:
    """A figure.json written before it recorded its panels' `meta`, completed from conf/."""
    if "meta" in manifest:
        return manifest
    names = [*manifest["panels"], *manifest["missing"]]
    return {**manifest, "meta": {n: panel_meta(n) for n in names}}
