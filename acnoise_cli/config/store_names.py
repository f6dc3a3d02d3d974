"""A run's directory name in the results store: task, policy, dt and a hash of its config.

The hash covers everything that changes the numbers (not seed, results_dir or device), so
the same command finds the same directory again; keys added later stay out of it while they
hold the value that earlier runs had, so older stores keep their names.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

from omegaconf import DictConfig, OmegaConf

# Keys that don't change a run's numbers, so they stay out of its identity hash.
_NOT_IDENTITY = ("seed", "seeds", "results_dir", "device", "experiment", "profile", "arm",
                 "batch_size", "checkpoint_every", "checkpoint_seconds", "curve_statistic",
                 "curve_x", "eval_episodes", "progress_every_s", "logger")
# Keys added later that change nothing while null: out of the hash then, so that stores
# written before they existed keep their run names (and resume, and are reused).
_IDENTITY_IF_SET = (("policy", "correlation_time_s"), ("policy", "power"))
# algo.density replaced ACER's condition_on_noise (false in every earlier run): while it is
# the paper's `marginal`, the hash sees what it saw before. White noise has no state to
# condition on, and both densities give its runs the same numbers bit for bit
# (tests/test_conditional.py), so its arms under either density are one run, trained once.
_DEFAULT_DENSITY = "marginal"
_STATELESS_NOISE = "white"
_DEFAULT_SCORE = "state"

def config_hash(cfg: DictConfig, episodes: int | None) -> str:
    """8 hex digits identifying everything that changes a run's numbers, budget included
    (None: every budget alike, see `lineage_hash`)."""
    data = OmegaConf.to_container(cfg, resolve=True)
    for key in _NOT_IDENTITY:
        data.pop(key, None)
    for group, key in _IDENTITY_IF_SET:
        if data.get(group, {}).get(key, "set") is None:
            del data[group][key]
    algo = data.get("algo", {})
    stateless = data.get("policy", {}).get("kind") == _STATELESS_NOISE
    unconditioned = stateless or algo.get("density", _DEFAULT_DENSITY) == _DEFAULT_DENSITY
    # algo.pathwise and the actor-critic's algo.score came later, true and "state" in every
    # earlier run; neither means anything without a state, nor pathwise with score=history.
    if algo.get("score") == _DEFAULT_SCORE or unconditioned:
        algo.pop("score", None)
    if algo.get("pathwise") is True or unconditioned or "score" in algo:
        algo.pop("pathwise", None)
    if "density" in algo and unconditioned:
        del algo["density"]
        if algo.get("name") == "acer":
            algo["condition_on_noise"] = False
    data["episodes"] = episodes  # whether it came from the profile or was given directly
    return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()[:8]


def lineage_hash(cfg: DictConfig) -> str:
    """config_hash without the budget: runs that differ only in their episodes share it, and
    the same seeds take the same path through their common episodes (the budget only says
    when to stop), so a longer run can go on from a shorter one's end."""
    return config_hash(cfg, None)


def config_dir(root: Path, cfg: DictConfig, dt: float, episodes: int) -> Path:
    """The directory of one configuration (all its seeds) under the results root."""
    name = f"{cfg.task.name}-{cfg.policy.name}-dt{dt:g}-{config_hash(cfg, episodes)}"
    return Path(root) / "runs" / name
