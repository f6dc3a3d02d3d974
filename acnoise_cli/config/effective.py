"""The one place that turns a composed config into the effective values of a run.

The task file holds the paper's reference setup; `effective_setup` rescales it to the
requested dt (timescale.rescale) and lets any explicit value in the policy or algo group
win, remembering for every value where it came from.
"""

from __future__ import annotations

import math
from dataclasses import fields, replace

from omegaconf import DictConfig, OmegaConf

from acnoise_cli.core import noise as noise_mod
from acnoise_cli.core.checks import number, whole
from acnoise_cli.core.errors import UserError
from acnoise_cli.core.specs import Effective, NoiseSpec
from acnoise_cli.core.timescale import NOISE_RULES, RescaleError, Setup, rescale


def progress_interval(cfg: DictConfig) -> float:
    """Seconds between plain progress lines off a terminal (progress_every_s > 0)."""
    return number("progress_every_s", cfg.get("progress_every_s", 60.0), minimum=0)


# --- effective setup -------------------------------------------------------------------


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
        return params
    return {name: p.get(name) for name in noise_mod.NOISE_KINDS[kind].parameters}


def _noise_spec(cfg: DictConfig, setup: Setup) -> tuple[str, dict[str, float]]:
    """(kind, parameters) for noise.make_noise, σ and shape aside."""
    kind = cfg.policy.kind
    if kind not in noise_mod.NOISE_KINDS:
        valid = ", ".join(noise_mod.NOISE_KINDS)
        raise UserError(f"policy.kind={kind!r} is unknown; valid: {valid}")
    params = noise_mod.NOISE_KINDS[kind].params_at(_noise_params(cfg, setup.dt), setup.dt)
    if kind == "moving_average":
        params["M"] = setup.M
    return kind, params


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
    kind, params = _noise_spec(cfg, setup)
    try:  # the class checks its own parameters
        unit = noise_mod.NOISE_KINDS[kind].unit_power(params, dt)
    except ValueError as err:
        raise UserError(f"policy.{err}") from None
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
    # float(): a kind's correlation sum may be a numpy scalar, which omegaconf cannot store.
    return Effective(setup=setup, power=float(setup.sigma**2 * unit), sources=sources,
                     correlation_time_s=float(unit), noise=NoiseSpec(kind, setup.sigma, params))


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
