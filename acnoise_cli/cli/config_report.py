"""Text renderings of resolved settings for the terminal (YAML with where-from comments)."""

from __future__ import annotations

from omegaconf import DictConfig

from acnoise_cli.config.effective import budget_episodes, effective_setup, seed_list

_ORDER = ("dt", "gamma", "lam", "reward_factor", "actor_lr", "critic_lr", "M", "sigma", "power")


def _fmt(value: object) -> str:
    return "null" if value is None else f"{value:.10g}" if isinstance(value, float) else str(value)


def effective_values(cfg: DictConfig) -> dict[str, tuple[object, str]]:
    """Every effective value of a run with its source: {name: (value, source)}."""
    eff = effective_setup(cfg)
    values = {key: (getattr(eff.setup, key, None), eff.sources.get(key, "")) for key in _ORDER}
    values["power"] = (eff.power, eff.sources["power"])
    values["correlation_time_s"] = (eff.correlation_time_s, eff.sources["correlation_time_s"])
    for name, value in eff.noise_params.items():
        values[name] = (value, eff.sources[name])
    episodes_from = "episodes" if cfg.episodes is not None else f"profile={cfg.profile.name}"
    values["episodes"] = (budget_episodes(cfg), f"per seed, from {episodes_from}")
    values["seeds"] = (seed_list(cfg), "seed, seeds")
    return values


def effective_yaml(cfg: DictConfig) -> str:
    """The `effective:` block that `acnoise config` appends, one commented line per value."""
    lines = ["effective:  # what a run uses at this dt; comments say where each value comes from"]
    for key, (value, source) in effective_values(cfg).items():
        text = f"[{', '.join(map(str, value))}]" if isinstance(value, list) else _fmt(value)
        lines.append(f"  {key + ':':<20}{text:<12} # {source}")
    return "\n".join(lines) + "\n"
