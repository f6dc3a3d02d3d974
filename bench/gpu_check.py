"""ACER on a GPU: the same numbers as on the CPU (to float tolerance), and how fast.

    .venv/bin/python bench/gpu_check.py [--device cuda] [--steps 300]

1. Agreement: ACER agents (Half-Cheetah sizes: 17 inputs, 6 actions, Fig. 3a's replay
   settings) are fed the same synthetic steps on the CPU and on the device; after every
   step their weights must agree to float32 tolerance. Seed 4 of a batch of 3 must agree
   with seed 4 alone on the device too. Each of `CASES` is checked: the marginal density
   under white noise, and the conditional density under MA(3) (the state score and the
   history score, whose stored trace has its own tensors) and AR(1) (the history score).
2. Speed: replay updates per second at B = 10 on each device, after the memory holds 2000
   steps.
Without a visible GPU it says so and exits 0: CI and this project's machines are CPU-only.
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np
import torch

from acnoise_cli.algos.acer import BatchedACER
from acnoise_cli.algos.conditioning import NoiseConditioning
from acnoise_cli.core.noise import make_noise
from acnoise_cli.core.timescale import Setup

SETUP = Setup(dt=0.02, gamma=0.99, lam=0.9, sigma=0.5, M=1, actor_lr=1e-4, critic_lr=1e-3)
OBS, ACTIONS = 17, 6


def conditional(kind: str, score: str, **params) -> dict:
    """The options `algo.density=conditional` gives ACER under `kind` noise (its state's
    inputs then come from the synthetic stream like every other input)."""
    noise = make_noise(kind, SETUP.sigma, (1, ACTIONS), [np.random.default_rng(0)], **params)
    return {"score": score, **NoiseConditioning(noise).agent_options()}


CASES = {
    "white, marginal": {},
    "MA(3), conditional, state score": conditional("moving_average", "state", M=3),
    "MA(3), conditional, history score": conditional("moving_average", "history", M=3),
    "AR(1), conditional, history score": conditional("ar1", "history", alpha=0.6),
}


def make(seeds: list[int], device: str, options: dict | None = None) -> BatchedACER:
    """ACER agents on `device`; the memory holds every step fed here (a history trace per
    step under a moving average makes Fig. 3a's 10⁵ steps cost ~1 GB at B = 3)."""
    options = {"memory": 10_000, **(options or {})}
    extra = options.get("critic_only_inputs", 0)
    return BatchedACER(OBS + extra, ACTIONS, SETUP, [np.random.default_rng(s) for s in seeds],
                       action_bound=1.0, learning_starts=100, device=device, **options)


def feed(agents: list[tuple[BatchedACER, slice]], steps: int, check) -> None:
    """The same synthetic stream to every agent (each takes its rows), check() after each."""
    rng = np.random.default_rng(0)
    n = max(s.stop for _, s in agents)
    width = agents[0][0].nets.layout.n_in
    obs = rng.normal(size=(n, width))
    for t in range(steps):
        noise = 0.5 * rng.normal(size=(n, ACTIONS))
        nxt, reward = rng.normal(size=(n, width)), rng.normal(size=n)
        for agent, rows in agents:
            action = agent.act(obs[rows], noise[rows])
            agent.learn(action, reward[rows], nxt[rows], np.zeros(rows.stop - rows.start, bool))
            if t % 50 == 49:
                agent.start_episodes(np.ones(rows.stop - rows.start, bool))
        check(t)
        obs = nxt


def agreement(device: str, steps: int, options: dict | None = None) -> float:
    """The largest weight difference, CPU against `device` and seed 4 in a batch of 3
    against seed 4 alone on `device`, over `steps` steps of ACER with `options`."""
    cpu, gpu = make([3, 4, 5], "cpu", options), make([3, 4, 5], device, options)
    gpu_alone = make([4], device, options)
    worst = [0.0]

    def check(t: int) -> None:
        a, b = cpu.nets.flat(), gpu.nets.flat()
        c = gpu_alone.nets.flat()
        worst[0] = max(worst[0], float(np.abs(a - b).max()), float(np.abs(b[1:2] - c).max()))

    feed([(cpu, slice(0, 3)), (gpu, slice(0, 3)), (gpu_alone, slice(1, 2))], steps, check)
    return worst[0]


def updates_per_second(device: str, seconds: float = 5.0) -> float:
    agent = make(list(range(10)), device)
    feed([(agent, slice(0, 10))], 2000, lambda t: None)
    if device.startswith("cuda"):
        torch.cuda.synchronize()
    start, count = time.perf_counter(), 0
    while time.perf_counter() - start < seconds:
        agent._update()
        count += 1
    if device.startswith("cuda"):
        torch.cuda.synchronize()
    return count / (time.perf_counter() - start)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--device", default="cuda")
    parser.add_argument("--steps", type=int, default=300)
    args = parser.parse_args()
    if not torch.cuda.is_available():
        print("no CUDA device is visible to torch: nothing to check here (CPU-only machine)")
        return 0
    print(f"largest weight difference, CPU vs {args.device} and batch vs alone, over "
          f"{args.steps} steps:")
    diffs = {name: agreement(args.device, args.steps, options) for name, options in CASES.items()}
    for name, diff in diffs.items():
        print(f"  {name}: {diff:.2e}")
    rates = {d: updates_per_second(d) for d in ("cpu", args.device)}
    for d, rate in rates.items():
        print(f"{d}: {rate:,.1f} updates/s at B = 10 (256 windows each)")
    return 0 if max(diffs.values()) < 1e-3 else 1


if __name__ == "__main__":
    sys.exit(main())
