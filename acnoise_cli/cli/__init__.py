"""The `acnoise` command line (Typer). Commands parse arguments and delegate; no logic here."""

from __future__ import annotations

import os
import sys

# acnoise never renders; without this, MuJoCo/dm_control look for a display and warn.
os.environ.setdefault("MUJOCO_GL", "disable")
from pathlib import Path
from typing import Annotated

import typer
from omegaconf import OmegaConf
from typer.exceptions import TyperException

from acnoise_cli.core.errors import UserError

app = typer.Typer(
    name="acnoise",
    help="Smooth, time-step-aware exploration: RL policies with autocorrelated noise "
    "(Wawrzyński, IJMLC 2015). Settings are Hydra overrides such as task=cartpole dt=0.01.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode="markdown",
)

Overrides = Annotated[
    list[str] | None,
    typer.Argument(help="Hydra overrides, e.g. task=cartpole dt=0.01 policy=white",
                   show_default=False),
]


@app.command(
    "train",
    context_settings={"allow_extra_args": True, "ignore_unknown_options": True},
)
def train_cmd(ctx: typer.Context) -> None:
    """Train one configuration for all its seeds (batched) and store the results.

    Then plays each seed's policy mean without noise `eval_episodes` times (default 10;
    eval.csv). Takes Hydra overrides; Hydra's own flags work too (`-m` sweeps,
    `hydra/launcher=...`, `--cfg job`).

    Examples:

    * `acnoise train task=cartpole dt=0.01` — the paper's fine setting: M 10, γ .995, ...

    * `acnoise train policy=white dt=0.1 profile=paper` — the paper's reference row

    * `acnoise train seeds=[0,1,2] episodes=50`

    * `acnoise train -m dt=0.1,0.05,0.02` — a sweep, one configuration per dt
    """
    from acnoise_cli.config.hydra_app import run_under_hydra
    from acnoise_cli.experiments.panels import arm_config, plan

    args = list(ctx.args)
    # The arm's own config is checked too (arm=NAME): it can fail where the base one does not.
    run_under_hydra(_train_job, args, prog="acnoise train",
                    validate=lambda cfg: plan(arm_config(cfg, args)))


def _train_job(cfg) -> None:
    """One Hydra job: train the configuration (or, with arm=..., the experiment's arm)."""
    from acnoise_cli.cli.console import console, summary_table, training_progress
    from acnoise_cli.experiments.panels import arm_config, plan
    from acnoise_cli.train.jobs import train

    job = plan(arm_config(cfg))
    with training_progress(job.label, len(job.seeds) * job.episodes,
                           interval_s=job.budget.progress_every_s) as on_episodes:
        outcome = train(job, progress=on_episodes)
    console.print(summary_table(outcome))


@app.command("reproduce")
def reproduce_cmd(
    figure: Annotated[str | None, typer.Argument(
        help="fig3, or one panel: fig3a, fig3b, fig3c, fig3c_gait", show_default=False)] = None,
    overrides: Overrides = None,
    list_: Annotated[bool, typer.Option("--list", help="Name the figures and panels.")] = False,
    workers: Annotated[int | None, typer.Option(
        help="Parallel worker processes (default: the cores, at most one per seed; "
             "long arms are split by seeds over them)")] = None,
    name: Annotated[str | None, typer.Option(
        help="The figure's directory under results_dir (default: FIGURE), to keep figures "
             "of other settings beside it")] = None,
    until_flat: Annotated[str | None, typer.Option(
        "--until-flat", help="One panel: run it again with twice the episodes, going on "
                             "from the last run's end, until these arms' curves have "
                             "flattened by summary.md's rule: all, or arms joined by "
                             "commas (each round's summary kept as summary-E-episodes.md, "
                             "its verdict in until-flat.md)",
        show_default=False)] = None,
    max_episodes: Annotated[int | None, typer.Option(
        help="With --until-flat: the most episodes per seed a round may have (default: 8× "
             "the first round's)", show_default=False)] = None,
) -> None:
    """Reproduce the paper's Fig. 3: train each panel's arms, then draw and judge them.

    Writes `RESULTS_DIR/FIGURE/FIGURE.png` and `.pdf`, `summary.csv` and `summary.md` (the
    paper's claim per panel and what the measured numbers say). Finished runs in the store
    are reused; interrupted ones resume from their last checkpoint; a run with more episodes
    than a finished one of the same settings goes on from its end.

    Examples:

    * `acnoise reproduce fig3` — all panels, quick profile

    * `acnoise reproduce fig3a episodes=300`, after `episodes=100` — goes on from episode 100

    * `acnoise reproduce fig3b profile=paper` — Cart-Pole at the paper's scale

    * `acnoise reproduce fig3c task=walker` — Fig. 3c on the planar walker

    * `acnoise reproduce fig3c_gait` — its arms on the walker with a reference gait

    * `acnoise reproduce fig3b profile=smoke results_dir=/tmp/r`

    * `acnoise reproduce fig3a algo.density=conditional --name fig3a-conditional` — learning
      that knows its noise, beside results/fig3a (`acnoise compare` the two)

    * `acnoise reproduce fig3a profile=paper episodes=300 --until-flat white` — 300, 600,
      1200, … episodes until the white arm's curve is flat (at most 2400)

    * `acnoise reproduce --list` (with overrides: the algorithm and density they give)
    """
    from acnoise_cli.cli.reproduce import list_figures, reproduce, reproduce_until_flat

    if list_ or figure is None:
        # `--list key=value`: the first override lands in the FIGURE argument's place.
        given = [figure] if figure is not None and "=" in figure else []
        typer.echo(list_figures(given + list(overrides or [])))
        return
    if max_episodes is not None and until_flat is None:
        raise UserError(f"--max-episodes {max_episodes}: only with --until-flat")
    if until_flat is None:
        paths = reproduce(figure, list(overrides or []), workers, _train_job, name)
    else:
        paths = reproduce_until_flat(figure, list(overrides or []), workers, _train_job, name,
                                     until_flat, max_episodes)
    for path in paths:
        typer.echo(str(path))


@app.command("plot")
def plot_cmd(
    path: Annotated[Path, typer.Argument(help="A figure directory, e.g. results/fig3")],
    statistic: Annotated[str | None, typer.Option(
        help="Across seeds: mean or iqm (default: as when the figure was made)")] = None,
    x: Annotated[str | None, typer.Option(
        help="x-axis: episode or sim_time_s (default: as when the figure was made)")] = None,
) -> None:
    """Redraw a figure and its summaries from the results store, without training.

    Examples:

    * `acnoise plot results/fig3b`

    * `acnoise plot results/fig3 --statistic iqm --x sim_time_s`
    """
    from acnoise_cli.analysis.fig3 import render

    manifest = _read_figure(path, writable=True)
    for out in render(path, statistic, x, manifest):
        typer.echo(str(out))


def _read_figure(path: Path, writable: bool = False) -> dict:
    """A figure directory's manifest (checked writable first, for a redraw), or one line
    saying what `path` should be."""
    import json

    from acnoise_cli.experiments.panels import complete_manifest
    from acnoise_cli.store.files import check_writable

    if not (path / "figure.json").is_file():
        raise UserError(f"{path} has no figure.json; give a directory that "
                        "`acnoise reproduce` wrote, e.g. results/fig3")
    if writable:
        check_writable(path, "path")
    try:
        manifest = json.loads((path / "figure.json").read_text())
        if not isinstance(manifest, dict) or not {"figure", "panels", "missing"} <= set(manifest):
            raise ValueError("no figure, panels and missing")
    except ValueError as err:  # JSONDecodeError included
        raise UserError(f"{path / 'figure.json'} is not one that `acnoise reproduce` "
                        f"writes ({err})") from None
    return complete_manifest(manifest)


@app.command("compare")
def compare_cmd(
    a: Annotated[Path, typer.Argument(help="Figure directory A, e.g. results/fig3b")],
    b: Annotated[Path, typer.Argument(help="Figure directory B, e.g. results/fig3b-conditional")],
    out: Annotated[Path | None, typer.Option(
        help="Also write the comparison to this markdown file")] = None,
) -> None:
    """Compare two figures' runs arm by arm, seeds paired: B − A in final return and in
    episodes to the threshold, with 95 % bootstrap CIs.

    Example, the conditional density against the paper's marginal one on Fig. 3b:

    * `acnoise reproduce fig3b`

    * `acnoise reproduce fig3b algo.density=conditional --name fig3b-conditional`

    * `acnoise compare results/fig3b results/fig3b-conditional`
    """
    from acnoise_cli.analysis.compare import compare_figures
    from acnoise_cli.store.files import atomic_write_text, check_writable

    manifests = _read_figure(a), _read_figure(b)
    if out is not None:
        if out.suffix != ".md":
            raise UserError(f"--out {out} must end in .md (the comparison is markdown)")
        check_writable(out.parent, "--out's directory")
    text = compare_figures(*manifests, labels=(str(a), str(b)))
    typer.echo(text)
    if out is not None:
        atomic_write_text(out, text)


@app.command("runs")
def runs_cmd(
    results_dir: Annotated[Path, typer.Argument(help="The results store.")] = Path("results"),
) -> None:
    """List the runs in a results store: status, progress and key parameters.

    Example: `acnoise runs results`
    """
    from acnoise_cli.cli.console import console, runs_table

    if not (results_dir / "runs").is_dir():
        raise UserError(f"{results_dir} holds no runs (no {results_dir / 'runs'} directory); "
                        "give the results_dir that `acnoise train` or `reproduce` wrote")
    console.print(runs_table(results_dir, console.width))


@app.command("check-theory")
def check_theory_cmd(overrides: Overrides = None) -> None:
    """Measure the paper's formulas by simulation and print them beside each other with CIs.

    Noise: stationary variance, lag differences (eq. 8), zero correlation beyond M, power
    (eq. 15), for every noise kind. Cart-Pole: V[s(τ+Δ) | s(τ)] at δ = 0.1 … 0.01 with
    equal-power noise (constant, eq. 27) and white noise of unchanged σ (shrinks ∝ δ).
    Writes `RESULTS_DIR/check-theory/` (checks.csv, cartpole_variance.csv, a .png and .pdf);
    exits 1 if a formula misses its measurement beyond the CI.

    Examples: `acnoise check-theory`, `acnoise check-theory cartpole_envs=10000 horizon_s=2`
    """
    from acnoise_cli.cli.check_theory import run_check_theory
    from acnoise_cli.config.compose import compose_config

    cfg = compose_config(overrides, config_name="check_theory")
    if not run_check_theory(cfg):
        raise typer.Exit(1)


@app.command("config")
def config_cmd(overrides: Overrides = None) -> None:
    """Print the resolved configuration, with the effective values derived for dt.

    Examples:

    * `acnoise config` — the defaults (Cart-Pole, autocorrelated noise, quick profile)

    * `acnoise config task=cartpole dt=0.01` — γ .995, λ .95, β .0003, M 10 (paper, Sec. V-C)

    * `acnoise config policy=white dt=0.01 policy.noise_rule=sigma` — white noise, power kept by σ

    * `acnoise config experiment=fig3a arm=autocorrelated` — one arm of a panel, as it trains
    """
    from acnoise_cli.cli.config_report import effective_yaml
    from acnoise_cli.config.compose import compose_config
    from acnoise_cli.experiments.panels import arm_config

    cfg = arm_config(compose_config(overrides), list(overrides or []))
    typer.echo(OmegaConf.to_yaml(cfg, resolve=True) + effective_yaml(cfg), nl=False)


@app.command("plot-noise")
def plot_noise_cmd(
    overrides: Overrides = None,
    out: Annotated[
        Path | None,
        typer.Option(help="PNG path; the PDF and CSV go beside it. "
                     "Default: RESULTS_DIR/fig1/fig1.png"),
    ] = None,
) -> None:
    """Draw the paper's Fig. 1: runs of ξ_t with different (δ, M, σ) and equal power.

    Writes PNG, PDF and the plotted series as CSV, and prints their paths.

    Examples:

    * `acnoise plot-noise` — P = 0.02 as in the paper

    * `acnoise plot-noise power=0.05 duration=3 --out /tmp/fig1.png`

    * `acnoise plot-noise 'autocorrelated=[{dt:0.01,M:5},{dt:0.005,M:40}]'`
    """
    from acnoise_cli.analysis.fig1 import write_fig1
    from acnoise_cli.config.compose import compose_config
    from acnoise_cli.store.files import check_writable

    cfg = compose_config(overrides, config_name="plot_noise")
    target = out if out is not None else Path(cfg.results_dir) / "fig1" / "fig1.png"
    if target.suffix.lower() not in (".png", ""):
        raise UserError(f"--out {target} must end in .png (the PDF and CSV are written beside it)")
    if out is not None:
        check_writable(target.parent, "--out's directory")
    else:
        check_writable(Path(cfg.results_dir))
    for path in write_fig1(cfg, target.with_suffix(".png")):
        typer.echo(str(path))


def main(argv: list[str] | None = None) -> None:
    """Entry point: bad input becomes one line on stderr and exit code 2, never a traceback."""
    try:
        app(args=argv, standalone_mode=False)
    except UserError as err:
        typer.echo(f"acnoise: error: {err}", err=True)
        sys.exit(err.exit_code)
    except typer.Exit as err:
        sys.exit(err.exit_code)
    except typer.Abort:
        typer.echo("acnoise: aborted", err=True)
        sys.exit(130)
    except TyperException as err:  # usage errors arrive here in non-standalone mode
        show = getattr(err, "show", None)
        if show is None:
            raise
        show()
        sys.exit(getattr(err, "exit_code", 2))

