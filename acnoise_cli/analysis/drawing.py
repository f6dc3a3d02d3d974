"""Figures. Each drawing function takes data (never runs anything) and returns its figure."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only; no display here or on a cluster node
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from acnoise_cli.core.columns import SMOOTHNESS_PANEL, TEMPERATURE_PANEL  # noqa: E402

# Okabe–Ito: distinguishable with the common colour-vision deficiencies.
PALETTE = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000")


def plot_noise_run(panel: pd.DataFrame, ax: plt.Axes, color: str) -> plt.Axes:
    """One run of ξ_t as the piecewise-constant signal the robot receives (eq. 10)."""
    first = panel.iloc[0]
    # Repeat the last value at the end of its hold so the final step is drawn too.
    t = np.append(panel["t"].to_numpy(), panel["t"].iloc[-1] + first["dt"])
    xi = np.append(panel["xi"].to_numpy(), panel["xi"].iloc[-1])
    ax.step(t, xi, where="post", color=color, linewidth=1.0)
    ax.axhline(0.0, color="0.6", linewidth=0.5)
    dt, M, sigma, power = (first[k] for k in ("dt", "M", "sigma", "power"))
    ax.set_title(f"δ={dt:g}, M={M:d}, σ={sigma:.3g}\nP={power:.3g}", fontsize=9)
    return ax


def plot_fig1(series: pd.DataFrame) -> plt.Figure:
    """Fig. 1: white-noise runs on top, autocorrelated below, all with the same power."""
    rows = [r for r in ("white", "autocorrelated") if (series["row"] == r).any()]
    n_cols = int(series.groupby("row")["col"].max().max()) + 1
    fig, axes = plt.subplots(len(rows), n_cols, figsize=(3.2 * n_cols, 2.4 * len(rows)),
                             sharex=True, sharey=True, squeeze=False, layout="constrained")
    for r, row in enumerate(rows):
        for c in range(n_cols):
            panel = series[(series["row"] == row) & (series["col"] == c)]
            if panel.empty:
                axes[r][c].set_visible(False)
                continue
            plot_noise_run(panel, axes[r][c], PALETTE[r])
        axes[r][0].set_ylabel(f"{row}\nξ_t")
    for ax in axes[-1]:
        ax.set_xlabel("time τ [s]")
    return fig


def save_figure(fig: plt.Figure, out_png: Path) -> list[Path]:
    """Write the figure as PNG and PDF beside each other; returns both paths."""
    paths = [out_png.with_suffix(".png"), out_png.with_suffix(".pdf")]
    for path in paths:
        fig.savefig(path, dpi=150)
    plt.close(fig)
    return paths


ARM_COLORS = {"white": PALETTE[0], "autocorrelated": PALETTE[1]}


def plot_learning_curve(curve: pd.DataFrame, ax: plt.Axes, label: str, color: str,
                        x: str = "episode") -> plt.Axes:
    """One configuration's curve across seeds with its 95 % CI band.

    A curve of one or two blocks (a short run: the quick profile's Half-Cheetah) is drawn as
    points with CI bars, since a line and a band through one point draw nothing."""
    few = len(curve) < 3
    ax.plot(curve[x], curve["estimate"], color=color, linewidth=1.4, marker="o" if few else None,
            markersize=4, label=f"{label} (n={int(curve['n_seeds'].iloc[0])})")
    if few:
        bars = [curve["estimate"] - curve["low"], curve["high"] - curve["estimate"]]
        ax.errorbar(curve[x], curve["estimate"], yerr=bars, fmt="none", color=color, capsize=3)
    else:
        ax.fill_between(curve[x], curve["low"], curve["high"], color=color, alpha=0.25,
                        linewidth=0)
    return ax


def plot_fig3(curves: dict[str, dict[str, dict[str, pd.DataFrame]]], titles: dict[str, str],
              missing: list[str], x: str = "episode", statistic: str = "mean",
              order: list[str] | None = None) -> plt.Figure:
    """Fig. 3 a/b/c side by side: learning curves on top, control smoothness below.

    curves[panel][arm] holds a "return" curve and a "mean_sq_action_increment" curve, and on
    panels with servo health a "temp_rise_peak" curve, drawn in a third row.
    """
    panels = list(order) if order is not None else [*curves, *missing]
    thermal = {p for p in panels for arm in curves.get(p, {}).values()
               if TEMPERATURE_PANEL in arm}
    rows = 3 if thermal else 2
    fig, axes = plt.subplots(rows, len(panels), figsize=(4.2 * len(panels), 3.1 * rows),
                             squeeze=False, layout="constrained", sharex="col")
    for col, panel in enumerate(panels):
        top, bottom = axes[0][col], axes[1][col]
        top.set_title(f"{panel}: {titles.get(panel, '')}", fontsize=10)
        if panel in missing:
            for ax in axes[:, col]:
                ax.text(0.5, 0.5, "not run:\nnot implemented yet", ha="center", va="center",
                        transform=ax.transAxes, color="0.4")
                ax.set_xticks([])
                ax.set_yticks([])
            continue
        for arm, arm_curves in curves[panel].items():
            color = ARM_COLORS.get(arm, PALETTE[2])
            plot_learning_curve(arm_curves["return"], top, arm, color, x)
            plot_learning_curve(arm_curves[SMOOTHNESS_PANEL], bottom, arm, color, x)
        top.set_ylabel(f"return ({statistic} over seeds, 95 % CI)")
        top.legend(fontsize=8, loc="lower right")
        bottom.set_yscale("log")
        bottom.set_ylabel("mean ‖a(t) − a(t−1)‖² per step")
        bottom.set_xlabel("episode" if x == "episode" else "simulated time [s]")
        if rows == 3:
            _plot_temperature(curves[panel] if panel in thermal else {}, axes[2][col], x)
            if panel in thermal:  # the x axis is labelled once, under the lowest row
                bottom.set_xlabel("")
            else:  # sharex hides all but the lowest row's ticks, and this column has no third
                bottom.xaxis.set_tick_params(labelbottom=True)
    return fig


def _plot_temperature(arm_curves: dict, ax: plt.Axes, x: str) -> None:
    """The hottest servo's peak temperature rise per episode (metrics.ServoThermal)."""
    if not arm_curves:
        ax.set_axis_off()
        return
    for arm, curves in arm_curves.items():
        plot_learning_curve(curves[TEMPERATURE_PANEL], ax, arm, ARM_COLORS.get(arm, PALETTE[2]), x)
    ax.set_ylabel("servo peak temperature rise [K]")
    ax.set_xlabel("episode" if x == "episode" else "simulated time [s]")


def plot_conditional_variance(table: pd.DataFrame) -> plt.Figure:
    """Eq. 27 on Cart-Pole: V[s(τ+Δ)|s(τ)] against δ, equal power vs white σ unchanged."""
    states = list(dict.fromkeys(table["state"]))
    fig, axes = plt.subplots(1, len(states), figsize=(3.2 * len(states), 3.0),
                             layout="constrained", squeeze=False)
    for ax, state in zip(axes[0], states, strict=True):
        for color, (setting, group) in zip(PALETTE, table[table["state"] == state].groupby(
                "setting", sort=False), strict=False):
            ax.errorbar(group["dt"], group["variance"], yerr=1.96 * group["se"], marker="o",
                        color=color, label=setting, capsize=3)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("δ [s]")
        ax.set_title(f"Var {state}", fontsize=10)
    axes[0][0].legend(fontsize=8)
    return fig
