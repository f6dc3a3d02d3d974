"""The composed Hydra config, resolved once into the typed specs of `core.specs`.

Everything a run reads from conf/ is validated and converted here; the layers below get
only the specs (and never import omegaconf).
"""

from __future__ import annotations

from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from acnoise_cli.config.effective import (
    budget_episodes,
    effective_setup,
    progress_interval,
    seed_list,
)
from acnoise_cli.config.store_names import config_dir, lineage_hash
from acnoise_cli.core.checks import whole
from acnoise_cli.core.errors import UserError
from acnoise_cli.core.specs import (
    AlgoSpec,
    BudgetSpec,
    Effective,
    RunSpec,
    StoreSpec,
    TaskSpec,
)
from acnoise_cli.train.tracking import check_logger

# Algo keys that are not the agent's own options: effective values (config.effective) and
# the density, which selects the noise view the trainer builds (algos.conditioning).
_NOT_OPTIONS = ("name", "gamma", "lam", "actor_lr", "critic_lr", "density")
DENSITIES = ("marginal", "conditional")


def _plain(node):
    """An OmegaConf node as plain Python values (None stays None)."""
    return OmegaConf.to_container(node, resolve=True) if OmegaConf.is_config(node) else node


def task_spec(task: DictConfig) -> TaskSpec:
    """conf/task's settings as a TaskSpec; the env factory checks what its task needs."""
    env = task.get("env") or {}
    scale = task.get("obs_scale")
    return TaskSpec(
        name=str(task.name), duration=env.get("duration"),
        obs_scale=None if scale is None else tuple(float(x) for x in scale),
        physics_dt=env.get("physics_dt"), terminal_penalty=env.get("terminal_penalty"),
        robot=env.get("robot"), alive_bonus=env.get("alive_bonus"),
        fall_penalty=env.get("fall_penalty"), gait=_plain(env.get("gait")),
        env_id=task.get("env_id") or None, domain=task.get("domain") or None,
        suite_task=task.get("task") or None)


def algo_spec(cfg: DictConfig) -> AlgoSpec:
    density = cfg.algo.get("density", "marginal")
    if density not in DENSITIES:
        raise UserError(f"algo.density={density!r} is invalid; valid: {', '.join(DENSITIES)}")
    options = {k: _plain(v) for k, v in cfg.algo.items() if k not in _NOT_OPTIONS}
    return AlgoSpec(name=str(cfg.algo.name), options=options, density=density,
                    device=str(cfg.get("device", "cpu")))


def budget_spec(cfg: DictConfig) -> BudgetSpec:
    return BudgetSpec(
        seeds=tuple(seed_list(cfg)), episodes=budget_episodes(cfg),
        eval_episodes=whole("eval_episodes", cfg.get("eval_episodes", 0), minimum=0),
        batch_size=int(cfg.get("batch_size") or 0) or None,
        checkpoint_every=int(cfg.get("checkpoint_every") or 0),
        checkpoint_seconds=float(cfg.get("checkpoint_seconds") or 0.0),
        progress_every_s=progress_interval(cfg))


def saved_config(cfg: DictConfig, eff: Effective, episodes: int) -> DictConfig:
    """cfg plus an `effective` node: the values the run uses, and where each came from."""
    s = eff.setup
    values = {"dt": s.dt, "gamma": s.gamma, "lam": s.lam, "reward_factor": s.reward_factor,
              "actor_lr": s.actor_lr, "critic_lr": s.critic_lr, "M": s.M, "sigma": s.sigma,
              "power": eff.power, "episodes": episodes}
    out = OmegaConf.create(OmegaConf.to_container(cfg, resolve=True))  # plain, not struct
    out.effective, out.effective_sources = values, dict(eff.sources)
    return out


def _config_texts(cfg: DictConfig, eff: Effective, budget: BudgetSpec) -> dict[int, str]:
    saved = saved_config(cfg, eff, budget.episodes)
    texts = {}
    for seed in budget.seeds:
        saved.seed = seed
        texts[seed] = OmegaConf.to_yaml(saved, resolve=True)
    return texts


def resolve(cfg: DictConfig) -> RunSpec:
    """The run `cfg` describes, as specs; bad values raise UserError (nothing is built)."""
    eff = effective_setup(cfg)
    budget = budget_spec(cfg)
    root = Path(cfg.results_dir)
    store = StoreSpec(root=root, path=config_dir(root, cfg, eff.setup.dt, budget.episodes),
                      logger=check_logger(cfg.get("logger", "none")),
                      config_yaml=_config_texts(cfg, eff, budget), lineage=lineage_hash(cfg))
    return RunSpec(label=f"{cfg.task.name} {cfg.policy.name} dt={eff.setup.dt:g}",
                   task=task_spec(cfg.task), noise=eff.noise, algo=algo_spec(cfg),
                   budget=budget, store=store, effective=eff)
