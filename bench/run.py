"""Speed of acnoise's batched actor-critic beside peers, measured side by side in one process.

    make bench            # or: .venv/bin/python bench/run.py [--quick]

Rows (all on Cart-Pole Swing-Up at δ = 0.01, the paper's fine setting):
- the environment alone, 10 envs batched, random forces;
- acnoise training (act + env step + actor-critic update + logging) for B = 1, 10, 32 seeds
  in one process, counted in agent-steps/s (one agent-step = one env step of one seed),
  through the compiled many-steps loop (acnoise_cli/train/fused_loop.py) that training uses here,
  and at B = 10 also through the generic one-call-per-step path, for comparison;
- Stable-Baselines3 A2C on the same environment (gymnasium form, one env), env-steps/s;
- one torch forward + backward of the same tiny MLP at batch 1, to show why the learner is
  written as compiled CPU loops (numba) over stacked weights rather than torch.
Then Half-Cheetah at δ = 0.02: the raw env, acnoise's ACER at Fig. 3a's preset (B = 1 and
10 seeds; per env step one update of 256 replayed windows per seed, the authors' intensity)
and SB3's SAC at its defaults (one gradient step of 256 transitions per env step), with
ACER's windows and replayed steps per second beside them; then ACER's autocorrelated arm
under each `algo.density`, for what the conditional density costs.
Ratios are against the SB3 peer from the same run, never against stored numbers.
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("MUJOCO_GL", "disable")

import numpy as np  # noqa: E402

from acnoise_cli.config.compose import compose_config
from acnoise_cli.config.specs import DENSITIES, resolve
from acnoise_cli.envs.cartpole import CartPoleSwingUpBatch, CartPoleSwingUpEnv
from acnoise_cli.envs.mujoco.gym import quiet_known_mujoco_warnings
from acnoise_cli.experiments.panels import arm_overrides
from acnoise_cli.train.jobs import run_batch
from acnoise_cli.train.trainer import BatchTrainer

DT = 0.01


def best_of(fn, repeats: int) -> float:
    """The best rate over `repeats` calls of fn() -> rate (the least disturbed measurement)."""
    return max(fn() for _ in range(repeats))


def env_alone(n_envs: int = 10, steps: int = 20_000) -> float:
    env = CartPoleSwingUpBatch(n_envs, DT, rngs=np.random.default_rng(0))
    forces = np.random.default_rng(1).normal(0.0, 2.0, (steps, n_envs))
    env.reset()
    start = time.perf_counter()
    for f in forces:
        _, _, term, trunc = env.step(f)
        if (done := term | trunc).any():
            env.reset(done)
    return steps * n_envs / (time.perf_counter() - start)


def acnoise_training(n_seeds: int, episodes: int) -> float:
    cfg = compose_config([f"dt={DT}", "policy=autocorrelated"])
    out = run_batch(resolve(cfg), list(range(n_seeds)), episodes)
    return out.agent_steps / out.wall_s


def acnoise_generic_step(n_seeds: int, episodes: int) -> float:
    """The same training through the generic one-step-per-call path (fused_loop off)."""
    cfg = compose_config([f"dt={DT}", "policy=autocorrelated"])
    trainer = BatchTrainer(resolve(cfg), list(range(n_seeds)), episodes,
                           fused=False)
    start = time.perf_counter()
    while trainer.running:
        trainer.step()
    return trainer.loop.steps * n_seeds / (time.perf_counter() - start)


def sb3_a2c(steps: int) -> float:
    import torch
    from stable_baselines3 import A2C

    torch.set_num_threads(1)  # tiny nets: threads only add overhead (and match acnoise's one core)
    model = A2C("MlpPolicy", CartPoleSwingUpEnv(DT), n_steps=5, device="cpu", seed=0, verbose=0)
    model.learn(total_timesteps=500)  # warm-up: first calls allocate
    start = time.perf_counter()
    model.learn(total_timesteps=steps, reset_num_timesteps=False)
    return steps / (time.perf_counter() - start)


def cheetah_env_alone(steps: int = 4000) -> float:
    import gymnasium as gym

    env = gym.make("HalfCheetah-v5", frame_skip=2).unwrapped
    env.reset(seed=0)
    actions = np.random.default_rng(0).uniform(-1, 1, (steps, 6))
    start = time.perf_counter()
    for a in actions:
        env.step(a)
    return steps / (time.perf_counter() - start)


def acer_cheetah(n_seeds: int, steps_per_seed: int, warmup: int = 1000, arm: str = "white",
                 overrides: tuple[str, ...] = ()) -> tuple[float, float]:
    """(agent-steps/s, windows replayed/s) of ACER on one arm of Fig. 3a as it trains, timed
    after its first `warmup` steps (learning starts there; the memory then holds more than a
    window)."""
    import torch

    torch.set_num_threads(1)  # one core, as SAC's row and each of reproduce's workers
    # arm_overrides, not `arm=` itself: compose_config alone ignores `arm=` (the CLI applies it).
    cfg = compose_config(arm_overrides("fig3a", arm, ["eval_episodes=0", *overrides]))
    trainer = BatchTrainer(resolve(cfg), list(range(n_seeds)), 10**6)
    for _ in range(warmup):
        trainer.step()
    updates = trainer.agent.updates
    start = time.perf_counter()
    for _ in range(steps_per_seed):
        trainer.step()
    wall = time.perf_counter() - start
    windows = (trainer.agent.updates - updates) * trainer.agent.windows_per_update * n_seeds
    return steps_per_seed * n_seeds / wall, windows / wall


def sb3_sac_cheetah(steps: int) -> float:
    import gymnasium as gym
    import torch
    from stable_baselines3 import SAC

    torch.set_num_threads(1)
    env = gym.make("HalfCheetah-v5", frame_skip=2)
    # SAC's defaults (one gradient step of a 256-transition batch per env step), learning
    # from the 100th step so that the timed steps all learn.
    model = SAC("MlpPolicy", env, learning_starts=100, device="cpu", seed=0, verbose=0)
    model.learn(total_timesteps=200)
    start = time.perf_counter()
    model.learn(total_timesteps=steps, reset_num_timesteps=False)
    return steps / (time.perf_counter() - start)


def torch_update_us(repeats: int = 2000) -> float:
    import torch

    torch.set_num_threads(1)
    net = torch.nn.Sequential(torch.nn.Linear(5, 40), torch.nn.Tanh(), torch.nn.Linear(40, 1))
    opt = torch.optim.SGD(net.parameters(), lr=1e-3)
    x = torch.randn(1, 5)
    start = time.perf_counter()
    for _ in range(repeats):
        opt.zero_grad()
        net(x).sum().backward()
        opt.step()
    return (time.perf_counter() - start) / repeats * 1e6


def print_table(title: str, rows: list[tuple[str, float, str]], peer: str, peer_rate: float):
    print(f"\n{title}\n")
    print(f"{'what':32} {'rate':>12}  {'unit':14} {'× ' + peer:>10}")
    for name, rate, unit in rows:
        print(f"{name:32} {rate:12,.0f}  {unit:14} {rate / peer_rate:10.1f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer steps (a rough look)")
    args = parser.parse_args()
    quiet_known_mujoco_warnings()  # the SAC and env-alone rows make HalfCheetah-v5 directly
    scale = 0.25 if args.quick else 1.0
    reps = 2 if args.quick else 3
    rows = [("env alone, 10 envs", best_of(lambda: env_alone(steps=int(20_000 * scale)), reps),
             "env-steps/s")]
    for b, eps in ((1, 6), (10, 3), (32, 2)):
        rate = best_of(lambda b=b, eps=eps: acnoise_training(b, max(1, int(eps * scale))), reps)
        rows.append((f"acnoise actor-critic, B={b}", rate, "agent-steps/s"))
    rate = best_of(lambda: acnoise_generic_step(10, max(1, int(3 * scale))), reps)
    rows.append(("  same, generic step path, B=10", rate, "agent-steps/s"))
    a2c = best_of(lambda: sb3_a2c(int(4_000 * scale)), reps)
    rows.append(("SB3 A2C, 1 env", a2c, "env-steps/s"))
    print_table(f"Cart-Pole Swing-Up, dt={DT}; best of {reps} runs each", rows, "SB3 A2C", a2c)
    print(f"\ntorch MLP 5-40-1 forward+backward+SGD step at batch 1: {torch_update_us():.0f} µs")

    sac = sb3_sac_cheetah(int(1000 * scale))
    rows = [("HalfCheetah-v5 env alone", cheetah_env_alone(int(4000 * scale)), "env-steps/s")]
    replay = []
    for b in (1, 10):
        rate, windows = acer_cheetah(b, int(400 * scale))
        rows.append((f"acnoise ACER (fig3a), B={b}", rate, "agent-steps/s"))
        replay.append((f"B={b}", windows))
    for density in DENSITIES:  # the autocorrelated arm (MA(3)): what the conditional costs
        rate, windows = acer_cheetah(10, int(400 * scale), arm="autocorrelated",
                                     overrides=(f"algo.density={density}",))
        rows.append((f"  autocorrelated, {density}", rate, "agent-steps/s"))
        replay.append((f"B=10, autocorrelated, {density}", windows))
    rows.append(("SB3 SAC (defaults), 1 env", sac, "env-steps/s"))
    print_table("Half-Cheetah, dt=0.02 (frame_skip 2), one update per env step", rows,
                "SB3 SAC", sac)
    for label, windows in replay:
        print(f"ACER {label}: {windows:,.0f} windows replayed/s")


if __name__ == "__main__":
    main()
