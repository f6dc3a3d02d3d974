"""Is the critic's slope along the noise state the true one? (issue 15, the pathwise term)

Under `algo.density=conditional` the actor's step has a pathwise term, γ·B·∂V(s', z')/∂z'
(docs/conditional.md), taken from the critic. This checks that slope against one measured
without the critic. From a trained Cart-Pole actor-critic run (its checkpoint), at states its
policy visits (fresh episodes, steps `--at`), it compares

    critic:  (V(s, z + hB) − V(s, z − hB)) / 2h
    true:    the same difference of Monte-Carlo discounted returns: the policy, with its
             noise, run from (s, z ± hB) with common random numbers, `--rollouts` pairs,
             `--horizon` steps (past the episode's time limit: the critic ignores it too)

B moves the newest ζ of the MA(M) state by h = `--h` × its std. Cart-Pole only (its state
can be set). Usage:

    python scripts/critic_slope_check.py RESULTS_DIR/runs/cartpole-autocorrelated-dt0.01-…
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from omegaconf import OmegaConf
from scipy.stats import spearmanr

from acnoise_cli.config.specs import resolve
from acnoise_cli.envs.cartpole import CartPoleSwingUpBatch
from acnoise_cli.train.checkpoints import newest_good_checkpoint, resume
from acnoise_cli.train.trainer import BatchTrainer


def load_trainer(run: Path) -> tuple[BatchTrainer, object]:
    cfg = OmegaConf.load(run / "seed0" / "config.yaml")
    if cfg.task.name != "cartpole" or cfg.algo.density != "conditional" \
            or cfg.policy.kind != "moving_average" or cfg.algo.get("squash_mean", False):
        raise SystemExit(f"{run}: expected Cart-Pole, MA noise, the conditional density and a "
                         "linear mean")
    seeds = list(range(int(cfg.seed), int(cfg.seed) + int(cfg.seeds)))
    trainer = BatchTrainer(resolve(cfg), seeds, 10**9, fused=False)
    (checkpoint,) = run.glob("checkpoint-*.npz")
    resume(trainer, newest_good_checkpoint(checkpoint, seeds), None)
    return trainer, cfg


def agent_inputs(trainer: BatchTrainer, obs: np.ndarray, past: np.ndarray) -> np.ndarray:
    """The agent's inputs: scaled observations (rows, 5) and the past ζ (rows, M−1, 1) ÷ std."""
    features = past.reshape(len(obs), -1) / trainer.noise.fresh_std()
    return np.concatenate([obs * trainer.obs_scale, features], axis=1)


def visit(trainer: BatchTrainer, at: list[int]) -> dict[int, tuple]:
    """(env state, obs, past ζ oldest first (n, M−1, 1), still on the track (n,)) of every
    seed at steps `at` of fresh episodes played by the policy with its noise, no learning."""
    env, noise, nets = trainer.env, trainer.noise, trainer.agent.nets
    obs, noise_std, points = env.reset(), noise.fresh_std(), {}
    noise.reset()
    up = np.ones(len(obs), bool)
    for step in range(1, max(at) + 1):
        features, _ = noise.state()
        mean = nets.forward(np.concatenate([obs * trainer.obs_scale, features], axis=1))[0]
        obs, _, terminated, _ = env.step(mean + noise.sample())
        up &= ~terminated  # a cart off the track: every rollout ends at once, slope 0
        if step in at:
            past = noise.state()[0] * noise_std
            points[step] = (env.state, obs.copy(), past.reshape(len(obs), -1, 1), up.copy())
    return points


def returns_from(trainer, cfg, state, obs, past, rollouts, horizon, rng) -> np.ndarray:
    """Discounted returns (n, len(past variants), rollouts): `past` (n, V, M−1, 1) holds V
    noise states per seed; every variant sees the same fresh ζ (common random numbers)."""
    n, variants = past.shape[:2]
    setup, noise_std = trainer.agent.setup, trainer.noise.fresh_std()
    rows = n * variants * rollouts
    sim = CartPoleSwingUpBatch(rows, setup.dt, physics_dt=cfg.task.env.physics_dt,
                               duration=1e9, terminal_penalty=cfg.task.env.terminal_penalty,
                               rngs=np.random.default_rng(0))
    sim.set_state(np.repeat(state, variants * rollouts, axis=0))
    obs = np.repeat(obs, variants * rollouts, axis=0)
    past = np.repeat(past, rollouts, axis=1).reshape(rows, *past.shape[2:])
    total, discount, alive = np.zeros(rows), 1.0, np.ones(rows, bool)
    for _ in range(horizon):
        zeta = rng.normal(0, noise_std, (n, 1, rollouts, 1))
        zeta = np.broadcast_to(zeta, (n, variants, rollouts, 1)).reshape(rows, 1)
        inputs = agent_inputs(trainer, obs, past)
        mean = trainer.agent.nets.forward_many(inputs.reshape(n, -1, inputs.shape[1]))[0]
        action = mean.reshape(rows, 1) + past.sum(axis=1) + zeta
        past = np.concatenate([past[:, 1:], zeta[:, None]], axis=1)
        obs, reward, terminated, _ = sim.step(action)
        total += np.where(alive, discount * reward, 0.0)
        alive &= ~terminated
        discount *= setup.gamma
        if not alive.any():
            break
    return total.reshape(n, variants, rollouts)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path)
    parser.add_argument("--rollouts", type=int, default=128)
    parser.add_argument("--horizon", type=int, default=1500)
    parser.add_argument("--h", type=float, default=0.3, help="the bump, in ζ's std")
    parser.add_argument("--at", default="50,100,150,200,300,400,600,800,1000,1500")
    parser.add_argument("--seed", type=int, default=12345)
    args = parser.parse_args()
    trainer, cfg = load_trainer(args.run)
    nets = trainer.agent.nets
    h, rng = args.h * trainer.noise.fresh_std(), np.random.default_rng(args.seed)
    print(f"{args.run.name}: episodes done {trainer.stats.finished.tolist()}, "
          f"γ {trainer.agent.setup.gamma}, h {h:.4f}")
    critic, true, error, kept, values = [], [], [], [], []
    steps = sorted(map(int, args.at.split(",")))
    for step, (state, obs, past, up) in visit(trainer, steps).items():
        bump = np.zeros_like(past)
        bump[:, -1] = h
        up_bump, down_bump = (agent_inputs(trainer, obs, p) for p in (past + bump, past - bump))
        critic.append((nets.value(up_bump) - nets.value(down_bump)) / (2 * h))
        rollouts = returns_from(trainer, cfg, state, obs, np.stack([past + bump, past - bump], 1),
                                args.rollouts, args.horizon, rng)
        pairs = (rollouts[:, 0] - rollouts[:, 1]) / (2 * h)
        true.append(pairs.mean(axis=1))
        error.append(pairs.std(axis=1, ddof=1) / np.sqrt(args.rollouts))
        kept.append(up)
        values.append((nets.value(agent_inputs(trainer, obs, past)), rollouts.mean(axis=(1, 2))))
        print(f"step {step:5d}  critic {np.array2string(critic[-1], precision=3)}\n"
              f"{'':11} true   {np.array2string(true[-1], precision=3)} "
              f"(± {np.array2string(error[-1], precision=3)})")
    up = np.concatenate(kept)
    print(summary(*(np.concatenate(v)[up] for v in (critic, true, error))))
    value, returns = (np.concatenate(v)[up] for v in zip(*values, strict=True))
    print(f"the value itself: corr(V(s, z), Monte-Carlo return) "
          f"{np.corrcoef(value, returns)[0, 1]:.3f}; mean V {value.mean():.2f}, "
          f"mean return {returns.mean():.2f}")


def summary(critic: np.ndarray, true: np.ndarray, error: np.ndarray) -> str:
    """One line: how well the critic's slopes follow the Monte-Carlo ones."""
    clear = np.abs(true) > 2 * error
    same_sign = np.mean(np.sign(critic[clear]) == np.sign(true[clear]))
    rms = {name: np.sqrt(np.mean(v**2)) for name, v in
           (("critic", critic), ("true", true), ("critic − true", critic - true))}
    return (f"{len(true)} states on the track: corr(critic, true) "
            f"{np.corrcoef(critic, true)[0, 1]:.3f}, rank corr {spearmanr(critic, true)[0]:.3f}; "
            f"same sign where |true| > 2 s.e.: {same_sign:.2f} of {clear.sum()}; RMS "
            + ", ".join(f"{k} {v:.3f}" for k, v in rms.items())
            + f" (mean s.e. {error.mean():.3f})")

if __name__ == "__main__":
    main()
