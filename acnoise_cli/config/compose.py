"""Hydra composition of conf/: presets, overrides, and one-line errors for bad ones."""

from __future__ import annotations

import os
from pathlib import Path

from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from hydra.errors import HydraException, OverrideParseException
from omegaconf import DictConfig
from omegaconf.errors import OmegaConfBaseException

from acnoise_cli.config.algo_defaults import with_concrete_score
from acnoise_cli.core.errors import UserError

GROUPS = ("task", "policy", "algo", "experiment", "profile")


def conf_dir() -> Path:
    """conf/ at the repository root, or wherever ACNOISE_CONF points."""
    env = os.environ.get("ACNOISE_CONF")
    path = Path(env) if env else Path(__file__).resolve().parents[2] / "conf"
    if not (path / "config.yaml").is_file():
        raise UserError(f"config directory {path} has no config.yaml; set ACNOISE_CONF to conf/")
    return path


def group_options(group: str) -> list[str]:
    """The presets of a config group, e.g. group_options("task") -> ["cartpole", ...]."""
    return sorted(p.stem for p in (conf_dir() / group).glob("*.yaml"))


def _explain_compose_error(err: Exception, overrides: list[str]) -> str:
    """One line for a Hydra composition error: which value, and what would be valid."""
    for item in overrides:
        key, _, value = item.lstrip("+~").partition("=")
        if key in GROUPS and value and value not in group_options(key) and value != "null":
            return f"{key}={value} is unknown; valid {key} values: {', '.join(group_options(key))}"
    text = str(err).strip()
    if "not in struct" in text or "Could not override" in text:
        bad = text.split("'")[1] if "'" in text else text.splitlines()[0]
        return f"unknown setting '{bad}'; see `acnoise config` for the valid keys"
    return text.splitlines()[0] if text else type(err).__name__


def compose_config(overrides: list[str] | None = None, config_name: str = "config") -> DictConfig:
    """Compose conf/<config_name>.yaml with Hydra overrides; bad ones raise UserError.

    `arm=NAME` is only recorded (cfg.arm), not applied: `experiments.panels.arm_config` or
    `arm_overrides` turn it into the arm's own settings. ACER's algo.score=auto comes back
    as what it means for this run (config.algo_defaults)."""
    overrides = list(overrides or [])
    try:
        if GlobalHydra.instance().is_initialized():  # inside a Hydra job: same conf/ loaded
            cfg = compose(config_name=config_name, overrides=overrides)
        else:
            with initialize_config_dir(str(conf_dir()), version_base="1.3", job_name="acnoise"):
                cfg = compose(config_name=config_name, overrides=overrides)
    except OverrideParseException as err:
        raise UserError(f"cannot parse overrides {overrides}: {str(err).splitlines()[0]}") from None
    except (HydraException, OmegaConfBaseException) as err:
        raise UserError(_explain_compose_error(err, overrides)) from None
    return with_concrete_score(cfg)
