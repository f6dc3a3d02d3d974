"""Running a command under Hydra's own command line, so -m sweeps, launchers and --cfg work."""

from __future__ import annotations

import sys
from collections.abc import Callable

import hydra
from omegaconf import DictConfig

from acnoise_cli.config.algo_defaults import with_concrete_score
from acnoise_cli.config.compose import compose_config, conf_dir
from acnoise_cli.core.errors import UserError


def _plain_overrides(args: list[str]) -> list[str] | None:
    """The overrides to check up front, or None when Hydra's own flags are in play."""
    if any(a.startswith("-") for a in args):
        return None  # -m, --cfg, --help, ...: Hydra parses and reports these itself
    return args


def run_under_hydra(task: Callable[[DictConfig], None], args: list[str], prog: str,
                    validate: Callable[[DictConfig], None] | None = None) -> None:
    """Call task(cfg) once per Hydra job; UserErrors come back out as UserError (exit 2)."""
    plain = _plain_overrides(args)
    if plain is not None and validate is not None:
        validate(compose_config(plain))  # one-line errors before Hydra touches results_dir
    errors: list[UserError] = []

    @hydra.main(config_path=str(conf_dir()), config_name="config", version_base="1.3")
    def _job(cfg: DictConfig) -> None:
        try:
            task(with_concrete_score(cfg))  # as compose_config returns its configs
        except UserError as err:  # Hydra would print a traceback hint and exit 1
            errors.append(err)

    saved = sys.argv
    sys.argv = [prog, *args]
    try:
        _job()
    finally:
        sys.argv = saved
    if errors:
        raise errors[0]
