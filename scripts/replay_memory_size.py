"""ACER's replay memory per arm at each experiment's preset: how many bytes its rings hold.

The rings are allocated whole when the agent is built, and a checkpoint carries them. Under
`algo.score=history` with a moving average each step also keeps its history trace
(`algos/acer_trace.py`), which is most of the memory. Nothing is trained.

Usage (the autocorrelated arm of each panel, 10 seeds, as shipped and under the history score):

    python scripts/replay_memory_size.py --experiments fig3a,fig3c,fig3c_gait
"""

from __future__ import annotations

import argparse

from acnoise_cli.config.compose import compose_config
from acnoise_cli.config.specs import resolve
from acnoise_cli.experiments.panels import arm_overrides
from acnoise_cli.train.trainer import BatchTrainer

VARIANTS = {"as shipped": [], "history score": ["algo.density=conditional", "algo.score=history"]}


def memory_row(experiment: str, arm: str, seeds: int, overrides: list[str]) -> tuple[int, int]:
    """(steps per seed the memory holds, bytes of `seeds` seeds' rings), from one seed's
    (each seed's ring is the same size)."""
    cfg = compose_config(arm_overrides(experiment, arm, ["eval_episodes=0", *overrides]))
    mem = BatchTrainer(resolve(cfg), [0], 1).agent.mem
    return mem.capacity, seeds * mem.nbytes


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--experiments", default="fig3a,fig3c,fig3c_gait")
    parser.add_argument("--arm", default="autocorrelated")
    parser.add_argument("--seeds", type=int, default=10)
    args = parser.parse_args()
    print(f"{'experiment':12s} {'variant':14s} {'steps/seed':>10s} {'GiB':>7s}")
    for experiment in args.experiments.split(","):
        for label, overrides in VARIANTS.items():
            capacity, nbytes = memory_row(experiment, args.arm, args.seeds, overrides)
            print(f"{experiment:12s} {label:14s} {capacity:10d} {nbytes / 2**30:7.3f}")


if __name__ == "__main__":
    main()
