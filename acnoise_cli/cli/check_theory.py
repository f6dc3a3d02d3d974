"""Running `check-theory`: compute, print the table, write CSVs and the figure."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
from omegaconf import DictConfig
from rich.markup import escape
from rich.table import Table

from acnoise_cli.analysis.theory import (
    cartpole_checks,
    correlation_time_checks,
    family_judged,
    noise_checks,
)
from acnoise_cli.cli.console import console
from acnoise_cli.core.checks import number, whole
from acnoise_cli.core.errors import UserError
from acnoise_cli.store.files import atomic_write_text, check_writable


def _settings(cfg: DictConfig) -> dict:
    dts = [number("dts[]", d, minimum=0) for d in cfg.dts]
    ref = number("reference_dt", cfg.reference_dt, minimum=0)
    if ref not in dts:
        raise UserError(f"reference_dt={ref:g} must be one of dts={dts}")
    for dt in dts:
        if abs(ref / dt - round(ref / dt)) > 1e-9:
            raise UserError(f"dts: {dt:g} does not divide reference_dt={ref:g}, so M' = δ/δ' "
                            "is not whole (eq. 32)")
    tau = number("correlation_time_s", cfg.correlation_time_s, minimum=0)
    for dt in dts:
        if tau < dt or abs(tau / dt - round(tau / dt)) > 1e-9:
            raise UserError(f"correlation_time_s={tau:g} must be a whole multiple of every dt "
                            f"(dt={dt:g}), for a whole moving-average M")
    return {"dts": dts, "ref_dt": ref, "tau_s": tau, "sigma": number("sigma", cfg.sigma, minimum=0),
            "horizon_s": number("horizon_s", cfg.horizon_s, minimum=0),
            "n_envs": whole("cartpole_envs", cfg.cartpole_envs, minimum=2),
            "seed": whole("seed", cfg.seed, minimum=0)}


def _table(rows: pd.DataFrame) -> Table:
    table = Table(title="paper formulas vs simulation (95 % CI)")
    for col in ("group", "quantity", "formula", "expected", "measured", "95 % CI", ""):
        table.add_column(col, justify="right" if col in ("expected", "measured") else "left")
    for r in rows.itertuples():
        table.add_row(escape(r.group), escape(r.quantity), escape(r.formula),
                      f"{r.expected:.4g}", f"{r.measured:.4g}",
                      f"[{r.ci_low:.4g}, {r.ci_high:.4g}]",
                      "[green]ok[/green]" if r.ok else "[red]FAIL[/red]")
    return table


def run_check_theory(cfg: DictConfig) -> bool:
    """Everything `acnoise check-theory` does; True when every formula holds."""
    from acnoise_cli.analysis.drawing import plot_conditional_variance, save_figure

    settings = _settings(cfg)
    out_dir = Path(cfg.results_dir) / "check-theory"
    check_writable(out_dir)
    checks = noise_checks(whole("noise_envs", cfg.noise_envs, minimum=2),
                          number("noise_dt", cfg.noise_dt, minimum=0), settings["seed"])
    checks += correlation_time_checks(settings["tau_s"], settings["dts"], seed=settings["seed"])
    cp_checks, variance = cartpole_checks(settings["dts"], settings["ref_dt"],
                                          settings["sigma"], settings["horizon_s"],
                                          settings["n_envs"], settings["seed"])
    rows = pd.DataFrame([c.row() for c in family_judged([*checks, *cp_checks])])
    console.print(_table(rows))
    atomic_write_text(out_dir / "checks.csv", rows.to_csv(index=False))
    atomic_write_text(out_dir / "cartpole_variance.csv", variance.to_csv(index=False))
    paths = save_figure(plot_conditional_variance(variance), out_dir / "cartpole_variance.png")
    for path in [out_dir / "checks.csv", out_dir / "cartpole_variance.csv", *paths]:
        print(path)
    failed = rows[~rows["ok"]]
    if len(failed):
        console.print(f"[red]{len(failed)} formula(s) missed their measurement[/red]")
    return failed.empty
