"""Learner settings whose default depends on the rest of the config, made concrete once.

ACER's `algo.score` defaults to `auto`: under the conditional density, the history score
where ACER has it (noise whose state is the last step's noise alone: ar1, ou), else the
state score with its pathwise term (the only exact form ACER has for a moving average).
Why: on `fig3c_gait` and on Fig. 3a under AR(1) noise the state score learned worse
(docs/algorithms.md). The concrete value is what the store's name, the saved config and
every label see, so `auto` and the value it stands for name one run.
"""

from __future__ import annotations

from omegaconf import DictConfig

from acnoise_cli.core.noise import NOISE_KINDS

AUTO = "auto"


def acer_score(kind: str, density: str) -> str:
    """What ACER's score=auto means for noise of this kind under this density."""
    noise = NOISE_KINDS.get(kind)
    if density == "conditional" and noise is not None and noise.state_is_last_noise:
        return "history"
    return "state"


def with_concrete_score(cfg: DictConfig) -> DictConfig:
    """cfg, with ACER's algo.score=auto replaced in place by what it means for this run."""
    algo = cfg.get("algo")
    if algo is not None and algo.get("name") == "acer" and algo.get("score") == AUTO:
        algo.score = acer_score(str(cfg.policy.kind), str(algo.get("density", "marginal")))
    return cfg
