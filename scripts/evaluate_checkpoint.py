"""A panel's arms played without noise from their newest good checkpoint, mid-run.

`reproduce` evaluates an arm (the policy mean without noise, and a task's motion primitive
alone) only once every seed has finished. This does the same for a run still going, or
interrupted: it restores each arm's newest good checkpoint in memory, plays every seed
`--eval-episodes` times with `train.evaluation.evaluate` and `open_loop` (a seed that had
already finished is played as its last training episode left it), and prints forward
speed, falls and the trained policy minus the primitive alone, paired by seed (95 %
bootstrap CI). The store is only read.

    python scripts/evaluate_checkpoint.py fig3c --episodes 1000 --results-dir results
"""

from __future__ import annotations

import argparse

import numpy as np

from acnoise_cli.analysis.aggregate import bootstrap_ci
from acnoise_cli.config.compose import compose_config
from acnoise_cli.config.specs import resolve
from acnoise_cli.experiments.panels import arm_overrides
from acnoise_cli.train.checkpoints import newest_good_checkpoint, resume
from acnoise_cli.train.evaluation import evaluate, open_loop
from acnoise_cli.train.jobs import checkpoint_path
from acnoise_cli.train.trainer import BatchTrainer


def _ci(values: np.ndarray) -> str:
    est, low, high = bootstrap_ci(values[:, None], "mean", np.random.default_rng(0))
    return f"{est[0]:+.4f} [{low[0]:+.4f}, {high[0]:+.4f}]"


def _per_seed(rows: list[list[dict]], key: str) -> np.ndarray:
    return np.array([np.mean([row[key] for row in seed]) for seed in rows], float)


def evaluate_arm(panel: str, arm: str, episodes: int, results_dir: str, n_eval: int) -> str:
    """One line: the arm's noise-free speed and falls against its primitive alone."""
    spec = resolve(compose_config([*arm_overrides(panel, arm, []), f"episodes={episodes}",
                                   f"results_dir={results_dir}"]))
    seeds = spec.seeds
    loaded = newest_good_checkpoint(checkpoint_path(spec.store.path, seeds), seeds)
    if loaded is None:
        return f"{arm}: no checkpoint under {spec.store.path}"
    trainer = BatchTrainer(spec, seeds, episodes)
    resume(trainer, loaded, None)
    done = trainer.stats.finished
    trainer.loop.status = ["finished"] * len(seeds)  # in memory only: play() plays these
    trained, alone = evaluate(trainer, n_eval), open_loop(trainer, n_eval)
    line = (f"{arm} ({spec.store.path.name}), {int(min(done))}–{int(max(done))} episodes "
            f"per seed: without noise {_per_seed(trained, 'forward_speed').mean():.4f} m/s, "
            f"falls {_per_seed(trained, 'terminated').mean():.0%}")
    if alone is None:
        return line
    speed = _per_seed(trained, "forward_speed") - _per_seed(alone, "forward_speed")
    base = _per_seed(alone, "forward_speed").mean()
    return (f"{line}; the primitive alone {base:.4f} m/s, falls "
            f"{_per_seed(alone, 'terminated').mean():.0%}; trained − primitive, paired "
            f"{_ci(speed)} m/s ({100 * speed.mean() / base:+.1f} %)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("panel")
    ap.add_argument("--episodes", type=int, required=True, help="the runs' episodes per seed")
    ap.add_argument("--results-dir", required=True)
    ap.add_argument("--eval-episodes", type=int, default=10)
    args = ap.parse_args()
    for arm in compose_config([f"experiment={args.panel}"]).experiment.arms:
        print(evaluate_arm(args.panel, arm, args.episodes, args.results_dir,
                           args.eval_episodes), flush=True)


if __name__ == "__main__":
    main()
