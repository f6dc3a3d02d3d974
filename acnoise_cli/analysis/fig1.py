"""The paper's Fig. 1: runs of ξ_t with different (δ, M, σ) but the same power."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
from omegaconf import DictConfig

from acnoise_cli.core.checks import number, whole
from acnoise_cli.core.errors import UserError
from acnoise_cli.core.noise import noise_at_power

ROWS = ("white", "autocorrelated")


def _panel_specs(cfg: DictConfig) -> list[dict]:
    """Validated (row, dt, M) of every panel, in drawing order."""
    specs = []
    for row in ROWS:
        for i, item in enumerate(cfg[row]):
            dt = number(f"{row}[{i}].dt", item.get("dt"), minimum=0)
            M = 1 if row == "white" else whole(f"{row}[{i}].M", item.get("M"))
            specs.append({"row": row, "col": i, "dt": dt, "M": M})
    if not specs:
        raise UserError("plot-noise has no panels; give white=[{dt: ...}] or autocorrelated=[...]")
    return specs


def fig1_series(cfg: DictConfig) -> pd.DataFrame:
    """Long table of every panel's ξ_t: row, col, dt, M, sigma, power, step, t, xi."""
    power = number("power", cfg.power, minimum=0)
    duration = number("duration", cfg.duration, minimum=0)
    seeds = np.random.SeedSequence(whole("seed", cfg.seed, minimum=0))
    specs = _panel_specs(cfg)
    frames = []
    for spec, child in zip(specs, seeds.spawn(len(specs)), strict=True):
        kind = "white" if spec["M"] == 1 else "moving_average"
        params = {} if kind == "white" else {"M": spec["M"]}
        proc = noise_at_power(kind, power, spec["dt"], (1, 1), np.random.default_rng(child),
                              **params)
        steps = max(1, math.ceil(duration / spec["dt"] - 1e-9))
        xi = np.array([proc.sample()[0, 0] for _ in range(steps)])
        frames.append(pd.DataFrame({
            **spec, "sigma": proc.sigma, "power": proc.power(spec["dt"]),
            "step": np.arange(steps), "t": np.arange(steps) * spec["dt"], "xi": xi,
        }))
    return pd.concat(frames, ignore_index=True)


def write_fig1(cfg: DictConfig, out_png: Path) -> list[Path]:
    """Draw Fig. 1 to out_png and its .pdf, the plotted series to .csv; returns the paths."""
    from acnoise_cli.analysis.drawing import plot_fig1, save_figure

    series = fig1_series(cfg)
    out_png.parent.mkdir(parents=True, exist_ok=True)
    csv = out_png.with_suffix(".csv")
    series.to_csv(csv, index=False)
    return [*save_figure(plot_fig1(series), out_png), csv]
