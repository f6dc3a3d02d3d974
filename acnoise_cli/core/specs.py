"""Typed, frozen specifications of a run: what the layers below the config receive.

`config.specs.resolve` builds them once from the composed Hydra config; from there on no
module reads the config itself, so envs, algorithms and the trainer never see omegaconf.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path

from acnoise_cli.core.timescale import Setup


@dataclass(frozen=True)
class NoiseSpec:
    """The exploration noise: its kind, stationary σ and the kind's constructor parameters."""

    kind: str
    sigma: float
    params: dict  # e.g. {"M": 3}, {"alpha": 0.8}, {"theta": 5.0, "dt": 0.02}


@dataclass(frozen=True)
class Effective:
    """The values a run uses at its dt, with where each came from."""

    setup: Setup
    power: float
    sources: dict[str, str]
    correlation_time_s: float = float("nan")  # τ = δ Σ_k ρ_k, so power = σ²τ
    noise: NoiseSpec | None = None  # the process with σ and the constructor's parameters

    @property
    def noise_params(self) -> dict:
        """The kind's own parameters (alpha, theta, beta, ...), M and dt aside."""
        params = {} if self.noise is None else self.noise.params
        return {k: v for k, v in params.items() if k not in ("M", "dt")}


@dataclass(frozen=True)
class TaskSpec:
    """A task preset's environment settings (conf/task/*.yaml), as plain values."""

    name: str
    duration: float | None = None  # simulated seconds per episode
    obs_scale: tuple[float, ...] | None = None  # multiplies each observation
    physics_dt: float | None = None  # Cart-Pole's integration step
    terminal_penalty: float | None = None  # Cart-Pole's reward on leaving the track
    robot: str | None = None  # servo tasks: walker or humanoid
    alive_bonus: float | None = None
    fall_penalty: float | None = None
    gait: dict | None = None  # the servo tasks' reference gait (envs.mujoco.servo)
    env_id: str | None = None  # task=gym: a gymnasium MuJoCo id
    domain: str | None = None  # task=dmc: a dm_control suite domain ...
    suite_task: str | None = None  # ... and its task


@dataclass(frozen=True)
class AlgoSpec:
    """The learner: its name, its own constructor options, the density it uses, its device."""

    name: str
    options: dict
    density: str = "marginal"
    device: str = "cpu"


@dataclass(frozen=True)
class BudgetSpec:
    """How much to train and how to cut it into batches and checkpoints."""

    seeds: tuple[int, ...]
    episodes: int
    eval_episodes: int = 0
    batch_size: int | None = None  # seeds stepped together; None: all
    checkpoint_every: int = 0  # batch steps between checkpoints (0: none)
    checkpoint_seconds: float = 0.0
    progress_every_s: float = 60.0


@dataclass(frozen=True)
class StoreSpec:
    """Where a run lives and what its seed directories record."""

    root: Path  # results_dir
    path: Path  # root/runs/<task>-<policy>-dt<dt>-<hash>
    logger: str = "none"
    config_yaml: dict[int, str] = field(default_factory=dict)  # per seed: its config.yaml
    lineage: str = ""  # the config's hash without the budget (store_names.lineage_hash)


@dataclass(frozen=True)
class RunSpec:
    """One configuration × its seeds, validated: everything a training job needs."""

    label: str
    task: TaskSpec
    noise: NoiseSpec
    algo: AlgoSpec
    budget: BudgetSpec
    store: StoreSpec
    effective: Effective

    @property
    def seeds(self) -> list[int]:
        return list(self.budget.seeds)

    @property
    def episodes(self) -> int:
        return self.budget.episodes

    @property
    def batch(self) -> int:
        """Seeds trained together at most: batch_size, or all of them."""
        return min(self.budget.batch_size or len(self.seeds), len(self.seeds))

    def with_seeds(self, seeds: list[int]) -> RunSpec:
        """The same run restricted to some of its seeds (they share its store path)."""
        return replace(self, budget=replace(self.budget, seeds=tuple(seeds)))
