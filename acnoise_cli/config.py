"""Hydra composition of conf/ and the one place that turns a config into effective values.

The task file holds the paper's reference setup; `effective_setup` rescales it to the
requested dt (timescale.rescale) and lets any explicit value in the policy or algo group
win, remembering for every value where it came from.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field, fields, replace
from pathlib import Path

import numpy as np
from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from hydra.errors import HydraException, OverrideParseException
from omegaconf import DictConfig, OmegaConf
from omegaconf.errors import OmegaConfBaseException

from . import noise as noise_mod
from .errors import UserError
from .timescale import NOISE_RULES, RescaleError, Setup, rescale

GROUPS = ("task", "policy", "algo", "experiment", "profile")


def conf_dir() -> Path:
    """conf/ at the repository root, or wherever ACNOISE_CONF points."""
    env = os.environ.get("ACNOISE_CONF")
    path = Path(env) if env else Path(__file__).resolve().parent.parent / "conf"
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
    """Compose conf/<config_name>.yaml with Hydra overrides; bad ones raise UserError."""
    overrides = list(overrides or [])
    try:
        if GlobalHydra.instance().is_initialized():  # inside a Hydra job: same conf/ loaded
            return compose(config_name=config_name, overrides=overrides)
        with initialize_config_dir(str(conf_dir()), version_base="1.3", job_name="acnoise"):
            return compose(config_name=config_name, overrides=overrides)
    except OverrideParseException as err:
        raise UserError(f"cannot parse overrides {overrides}: {str(err).splitlines()[0]}") from None
    except (HydraException, OmegaConfBaseException) as err:
        raise UserError(_explain_compose_error(err, overrides)) from None


# --- validation of single values -------------------------------------------------------


def number(name: str, value: object, *, minimum: float | None = None, strict: bool = True,
           allow_none: bool = False) -> float | None:
    """`value` as a finite float, else a UserError naming it and the valid range."""
    if value is None and allow_none:
        return None
    bound = "" if minimum is None else f" {'>' if strict else '≥'} {minimum:g}"
    valid = f"expected a number{bound}"
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise UserError(f"{name}={value!r} is not a number; {valid}")
    x = float(value)
    too_small = minimum is not None and (x <= minimum if strict else x < minimum)
    if not math.isfinite(x) or too_small:
        raise UserError(f"{name}={value!r} is invalid; {valid}")
    return x


def whole(name: str, value: object, *, minimum: int = 1, allow_none: bool = False) -> int | None:
    """`value` as an int ≥ minimum, else a UserError."""
    if value is None and allow_none:
        return None
    if isinstance(value, bool) or not isinstance(value, int | float) or int(value) != value:
        raise UserError(f"{name}={value!r} is not a whole number; expected an integer ≥ {minimum}")
    if value < minimum:
        raise UserError(f"{name}={value!r} is invalid; expected an integer ≥ {minimum}")
    return int(value)


def progress_interval(cfg: DictConfig) -> float:
    """Seconds between plain progress lines off a terminal (progress_every_s > 0)."""
    return number("progress_every_s", cfg.get("progress_every_s", 60.0), minimum=0)


# --- effective setup -------------------------------------------------------------------


@dataclass(frozen=True)
class Effective:
    """The values a run uses at its dt, with where each came from."""

    setup: Setup
    power: float
    sources: dict[str, str]
    correlation_time_s: float = float("nan")  # τ = δ Σ_k ρ_k, so power = σ²τ
    noise_params: dict = field(default_factory=dict)  # kind-specific: alpha, theta, beta, ...


_EQUATION = {"gamma": "eq. 28", "lam": "eq. 29", "reward_factor": "eq. 30",
             "actor_lr": "eq. 31", "critic_lr": "eq. 31", "M": "eq. 32"}
# Effective values that a policy or algo preset may set explicitly, and where.
_EXPLICIT_KEYS = {"sigma": "policy", "M": "policy", "gamma": "algo", "lam": "algo",
                  "actor_lr": "algo", "critic_lr": "algo"}


def reference_setup(cfg: DictConfig) -> Setup:
    """The task's reference setup (the paper's table row), validated."""
    ref = cfg.task.reference
    where = f"task.reference ({cfg.task.name})"
    if ref.dt is None:
        raise UserError(f"task={cfg.task.name} needs task.reference.dt: the control step (s) "
                        "that its σ, γ, λ and step sizes are meant for, e.g. the env's own")
    return Setup(
        dt=number(f"{where}.dt", ref.dt, minimum=0),
        gamma=number(f"{where}.gamma", ref.gamma, minimum=0, strict=False),
        lam=number(f"{where}.lam", ref.lam, minimum=0, strict=False),
        sigma=number(f"{where}.sigma", ref.sigma, minimum=0, strict=False),
        M=whole(f"{where}.M", ref.M),
        actor_lr=number(f"{where}.actor_lr", ref.actor_lr, minimum=0, allow_none=True),
        critic_lr=number(f"{where}.critic_lr", ref.critic_lr, minimum=0, allow_none=True),
    )


def target_dt(cfg: DictConfig) -> float:
    """The requested control step: top-level dt, or the task's reference δ when null."""
    return number("dt", cfg.task.reference.dt if cfg.dt is None else cfg.dt, minimum=0)


def _explicit_values(cfg: DictConfig) -> dict[str, float | int]:
    """Effective values set in the policy or algo group (non-null), validated."""
    out: dict[str, float | int] = {}
    for key, group in _EXPLICIT_KEYS.items():
        value = cfg[group].get(key)
        if value is None:
            continue
        name = f"{group}.{key}"
        if key == "M":
            out[key] = whole(name, value)
        elif key in ("gamma", "lam"):
            x = number(name, value, minimum=0, strict=False)
            if x >= 1:
                raise UserError(f"{name}={value!r} is invalid; expected 0 ≤ {key} < 1")
            out[key] = x
        else:
            out[key] = number(name, value, minimum=0, strict=key != "sigma")
    return out


def _physical_noise(cfg: DictConfig, dt: float) -> tuple[float | None, float | None]:
    """(policy.correlation_time_s, policy.power), validated; None where not set."""
    p, kind = cfg.policy, cfg.policy.kind
    tau = number("policy.correlation_time_s", p.get("correlation_time_s"), minimum=0,
                  allow_none=True)
    power = number("policy.power", p.get("power"), minimum=0, allow_none=True)
    if tau is not None:
        if kind not in noise_mod.CORRELATED_KINDS:
            raise UserError(f"policy.correlation_time_s is for "
                            f"{', '.join(noise_mod.CORRELATED_KINDS)} noise, not {kind}")
        if p.get("M") is not None:
            raise UserError("policy.M and policy.correlation_time_s both set; set one")
        if tau < dt:
            raise UserError(f"policy.correlation_time_s={tau:g} is below dt={dt:g}; "
                            "expected a correlation time ≥ one step")
    if power is not None and p.get("sigma") is not None:
        raise UserError("policy.sigma and policy.power both set; set one")
    return tau, power


def _whole_M(tau: float, dt: float, round_M: bool) -> int:
    """M = τ/δ, by the whole-number rule of eq. 32: exact, or rounded if round_M."""
    m = tau / dt
    nearest = max(1, round(m))
    if abs(m - nearest) > 1e-9 * m and not round_M:
        raise UserError(f"policy.correlation_time_s={tau:g} at dt={dt:g} gives M={m:g}, not a "
                        f"whole number; nearest valid: correlation_time_s={nearest * dt:g}, "
                        "or policy.round_M=true")
    return nearest


def _noise_params(cfg: DictConfig, dt: float) -> dict[str, float]:
    """Kind-specific constructor parameters of the policy's noise (beyond σ and shape)."""
    p, kind = cfg.policy, cfg.policy.kind
    tau = p.get("correlation_time_s")
    if tau is not None and kind in ("ou", "ar1"):
        try:
            params = noise_mod.params_for_correlation_time(kind, float(tau), dt)
        except ValueError as err:
            raise UserError(f"policy.correlation_time_s={tau:g}: {err}") from None
        return {**params, "dt": dt} if kind == "ou" else params
    if kind == "ou":
        return {"theta": number("policy.theta", p.theta, minimum=0), "dt": dt}
    if kind == "ar1":
        alpha = number("policy.alpha", p.alpha, minimum=0, strict=False)
        if alpha >= 1:
            raise UserError(f"policy.alpha={p.alpha!r} is invalid; expected 0 ≤ alpha < 1")
        return {"alpha": alpha}
    if kind == "colored":
        return {"beta": number("policy.beta", p.beta, minimum=0, strict=False),
                "horizon": whole("policy.horizon", p.horizon, minimum=2)}
    return {}


def noise_spec(cfg: DictConfig, setup: Setup) -> tuple[str, dict[str, float]]:
    """(kind, parameters) for noise.make_noise, σ and shape aside."""
    kind = cfg.policy.kind
    if kind not in noise_mod.NOISE_KINDS:
        valid = ", ".join(noise_mod.NOISE_KINDS)
        raise UserError(f"policy.kind={kind!r} is unknown; valid: {valid}")
    params = _noise_params(cfg, setup.dt)
    if kind == "moving_average":
        params["M"] = setup.M
    return kind, params


def _noise_power(kind: str, params: dict[str, float], sigma: float, dt: float) -> float:
    # Power is a property of the process, not of its draws: any generator serves the probe.
    probe = noise_mod.make_noise(kind, 1.0, (1, 1), np.random.default_rng(0), **params)
    return sigma**2 * probe.power(dt)


def effective_setup(cfg: DictConfig) -> Effective:
    """The setup a run uses: reference rescaled to dt, explicit values winning (recorded)."""
    ref = reference_setup(cfg)
    dt = target_dt(cfg)
    rule = cfg.policy.noise_rule
    if rule not in NOISE_RULES:
        raise UserError(f"policy.noise_rule={rule!r} is unknown; valid: {', '.join(NOISE_RULES)}")
    explicit = _explicit_values(cfg)
    tau, power = _physical_noise(cfg, dt)
    if tau is not None and cfg.policy.kind == "moving_average":
        explicit["M"] = _whole_M(tau, dt, bool(cfg.policy.round_M))
    if "M" in explicit and cfg.policy.kind == "white" and explicit["M"] != 1:
        raise UserError(f"policy.M={explicit['M']} is invalid for white noise; expected M=1")
    # An explicit M replaces eq. 32, so a non-integer M' must not reject the dt.
    rescale_rule = "none" if "M" in explicit and rule == "M" else rule
    try:
        derived = rescale(ref, dt, noise_rule=rescale_rule, round_M=bool(cfg.policy.round_M))
    except RescaleError as err:
        raise UserError(str(err)) from None
    sources = _derived_sources(ref, dt, rule, derived)
    setup = replace(derived, **explicit)
    for key in explicit:
        sources[key] = f"set in config ({_EXPLICIT_KEYS[key]}.{key})"
    if tau is not None and cfg.policy.kind == "moving_average":
        sources["M"] = f"policy.correlation_time_s={tau:g} / dt={dt:g}"
    kind, params = noise_spec(cfg, setup)
    unit = _noise_power(kind, params, 1.0, dt)
    if power is not None:
        setup = replace(setup, sigma=math.sqrt(power / unit))
        sources["sigma"] = f"from policy.power={power:g}: σ = √(power / τ)"
    elif cfg.policy.match_power and "sigma" not in explicit:
        setup = replace(setup, sigma=math.sqrt(ref.power / unit))
        sources["sigma"] = f"matches the reference power σ²δM = {ref.power:g}"
    if kind != "moving_average":
        sources["M"] = f"not used by {kind} noise"
    sources["correlation_time_s"] = ("τ = δ Σ_k ρ_k" if tau is None else
                                     "policy.correlation_time_s (τ = δ Σ_k ρ_k)")
    for name in set(params) - {"M", "dt"}:
        sources[name] = (f"from policy.correlation_time_s={tau:g} at dt={dt:g}"
                         if tau is not None and name in ("alpha", "theta") else f"policy.{name}")
    sources["power"] = f"of {kind} noise with σ={setup.sigma:g} at dt={dt:g}"
    return Effective(setup=setup, power=setup.sigma**2 * unit, sources=sources,
                     correlation_time_s=unit, noise_params={k: v for k, v in params.items()
                                                            if k not in ("M", "dt")})


def _derived_sources(ref: Setup, dt: float, rule: str, derived: Setup) -> dict[str, str]:
    at = f"δ={ref.dt:g} → dt={dt:g}"
    sources = {"dt": "top-level dt" if dt != ref.dt else "task reference δ"}
    for f in fields(Setup):
        key = f.name
        if key == "dt":
            continue
        if key in _EQUATION:
            sources[key] = f"derived ({_EQUATION[key]}, {at})"
        else:
            sources[key] = "task reference"
    if rule != "M":
        sources["M"] = "task reference (M not rescaled: policy.noise_rule=" + rule + ")"
    if rule == "sigma":
        sources["sigma"] = f"derived (σ'² = σ²δ/δ', {at})"
    for key in ("actor_lr", "critic_lr"):
        if getattr(derived, key) is None:
            sources[key] = "set by the algorithm (the task gives no step size)"
    return sources


def seed_list(cfg: DictConfig) -> list[int]:
    """The seeds of a run: `seeds` consecutive from `seed`, or an explicit list."""
    seeds = cfg.seeds
    if OmegaConf.is_list(seeds) or isinstance(seeds, list | tuple):
        out = [whole("seeds[]", s, minimum=0) for s in seeds]
        if not out or len(set(out)) != len(out):
            raise UserError(f"seeds={list(seeds)} is invalid; expected distinct integers ≥ 0")
        return out
    start = whole("seed", cfg.seed, minimum=0)
    return list(range(start, start + whole("seeds", seeds)))


def budget_episodes(cfg: DictConfig) -> int:
    """Episodes per seed: explicit `episodes`, else the profile's budget for the task."""
    if cfg.episodes is not None:
        return whole("episodes", cfg.episodes)
    per_task = cfg.profile.episodes
    if cfg.task.name not in per_task:
        raise UserError(f"profile={cfg.profile.name} has no budget for task={cfg.task.name}; "
                        f"set episodes=N")
    return whole(f"profile.episodes.{cfg.task.name}", per_task[cfg.task.name])
