"""Is the critic's slope along the noise state the true one? (issue 15, the pathwise term)

Under `algo.density=conditional` the actor's step has a pathwise term, γ·B·∂V(s', z')/∂z'
(docs/conditional.md), taken from the critic. This checks that slope against one measured
without the critic. From a trained run (its checkpoint: either learner, MA noise, Cart-Pole
or a MuJoCo task), at states its policy visits (fresh episodes, steps `--at`), it compares

    critic:  (V(s, z + hB) − V(s, z − hB)) / 2h
    true:    the same difference of Monte-Carlo discounted returns: the policy, with its
             noise, run from (s, z ± hB) with common random numbers, `--rollouts` pairs,
             `--horizon` steps (past the episode's time limit: the critic ignores it too)

B moves the newest ζ of the MA(M) state by h = `--h` × its std, along a random unit
direction in action space (drawn per seed and state; +1 with one action). `--units-only`
prints instead the share of the critic's hidden units that are saturated there; it takes a
run of any noise and density. `--pushes N` (an ACER run under the exact conditional form,
any noise) compares instead, over N minibatches drawn from the run's memory, the actor's
parameter directions from the score part and from the pathwise part alone: their norms,
and their mean cosine between minibatches (about 0 for noise that averages out, near 1 for
a push that repeats). Usage:

    python scripts/critic_slope_check.py RESULTS_DIR/runs/cartpole-autocorrelated-dt0.01-…
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np
import torch
from omegaconf import OmegaConf
from scipy.stats import spearmanr

from acnoise_cli.config.specs import resolve
from acnoise_cli.envs import make_batch_env
from acnoise_cli.train.checkpoints import newest_good_checkpoint, resume
from acnoise_cli.train.trainer import BatchTrainer


def load_trainer(run: Path, slopes: bool) -> tuple[BatchTrainer, object]:
    """The run's trainer at its checkpoint, and its task's spec. Slopes along the noise
    state need one the critic sees: MA noise under the conditional density."""
    cfg = OmegaConf.load(run / "seed0" / "config.yaml")
    if slopes and (cfg.algo.density != "conditional" or cfg.policy.kind != "moving_average"
                   or cfg.algo.get("squash_mean", False)):
        raise SystemExit(f"{run}: expected MA noise, the conditional density and a linear mean")
    seeds = list(range(int(cfg.seed), int(cfg.seed) + int(cfg.seeds)))
    spec = resolve(cfg)
    trainer = BatchTrainer(spec, seeds, 10**9, fused=False)
    (checkpoint,) = run.glob("checkpoint-*.npz")
    resume(trainer, newest_good_checkpoint(checkpoint, seeds), None)
    return trainer, spec.task


class Learner:
    """The trained agent's mean and value on numpy inputs, whichever learner it is."""

    def __init__(self, trainer: BatchTrainer):
        self.nets, self.scale, self._view = (trainer.agent.nets, trainer.obs_scale,
                                             trainer.noise_view)
        self.conditional = self._view.extra_inputs > 0
        self.std = trainer.noise.fresh_std() if self.conditional else None
        self._torch = hasattr(self.nets, "actor_mean")  # ACER (torch_nets), else mlp's

    def agent_inputs(self, obs: np.ndarray) -> np.ndarray:
        """What the agent sees now, as the trainer builds it: scaled observations, and
        the noise's state if it conditions on it."""
        return self._view.inputs(obs * self.scale)[0]

    def inputs(self, obs: np.ndarray, past: np.ndarray) -> np.ndarray:
        """Scaled observations (rows, obs) and the past ζ (rows, M−1, D) ÷ their std."""
        return np.concatenate([obs * self.scale, past.reshape(len(obs), -1) / self.std], axis=1)

    def mean(self, x: np.ndarray) -> np.ndarray:
        """g (n, N, D) at inputs x (n, N, in), agent k's weights on row k."""
        if not self._torch:
            return self.nets.forward_many(x)[0]
        return self.nets.actor_mean(_with_one(x)).double().numpy()

    def saturated(self, x: np.ndarray) -> np.ndarray:
        """Per agent, the share of the critic's hidden units at |preactivation| ≥ 9, where
        the float32 tanh is exactly ±1 and V has no slope, at inputs x (n, in)."""
        n_in, h = self.nets.layout.n_in, self.nets.layout.n_hidden
        if self._torch:
            pre = torch.bmm(_with_one(x[:, None]), self.nets.first[..., h:])[:, 0].numpy()
        else:
            w1, b1 = self.nets.layout.views(self.nets.params)[:2]
            pre = np.einsum("ni,nih->nh", x[:, :n_in], w1[..., h:]) + b1[:, h:]
        return np.mean(np.abs(pre) >= 9.0, axis=1)

    def value(self, x: np.ndarray) -> np.ndarray:
        """V (n,) at inputs x (n, in)."""
        if not self._torch:
            return self.nets.value(x)
        return self.nets.value(_with_one(x[:, None]))[:, 0].double().numpy()


def _with_one(x: np.ndarray) -> torch.Tensor:
    t = torch.as_tensor(x, dtype=torch.float32)
    return torch.cat([t, torch.ones_like(t[..., :1])], dim=-1)


def clone(trainer: BatchTrainer, task, copies: int):
    """A new batch env whose rows k·copies … k·copies + copies − 1 are row k of the
    trainer's env, in the same state (time limits are not applied: it just steps on)."""
    env, rows = trainer.env, trainer.env.n_envs * copies
    sim = make_batch_env(task, trainer.agent.setup,
                         [np.random.default_rng(i) for i in range(rows)])
    if hasattr(env, "set_state"):  # Cart-Pole
        sim.set_state(np.repeat(env.state, copies, axis=0))
    else:  # MuJoCo: its checkpoint state, each row repeated
        arrays, plain = env.snapshot_state()
        sim.restore_state({key: np.repeat(a, copies, axis=0) for key, a in arrays.items()},
                          {"rngs": [r for r in plain["rngs"] for _ in range(copies)]})
    sim.steps[:] = np.repeat(env.steps, copies)
    return sim


def returns_from(trainer, task, learner, obs, past, rollouts, horizon, rng) -> np.ndarray:
    """Discounted returns (n, V, rollouts) from the env's current states, with the noise
    state `past` (n, V, M−1, D): V variants per seed; all see the same fresh ζ (common
    random numbers)."""
    n, variants, _, dim = past.shape
    rows = n * variants * rollouts
    sim = clone(trainer, task, variants * rollouts)
    obs = np.repeat(obs, variants * rollouts, axis=0)
    past = np.repeat(past, rollouts, axis=1).reshape(rows, *past.shape[2:])
    total, discount, alive = np.zeros(rows), 1.0, np.ones(rows, bool)
    for _ in range(horizon):
        zeta = rng.normal(0, learner.std, (n, 1, rollouts, dim))
        zeta = np.broadcast_to(zeta, (n, variants, rollouts, dim)).reshape(rows, dim)
        inputs = learner.inputs(obs, past)
        mean = learner.mean(inputs.reshape(n, -1, inputs.shape[1])).reshape(rows, dim)
        action = mean + past.sum(axis=1) + zeta
        past = np.concatenate([past[:, 1:], zeta[:, None]], axis=1)
        obs, reward, terminated, _ = sim.step(action)
        total += np.where(alive, discount * reward, 0.0)
        alive &= ~terminated
        discount *= trainer.agent.setup.gamma
        if not alive.any():
            break
    return total.reshape(n, variants, rollouts)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path)
    parser.add_argument("--rollouts", type=int, default=128)
    parser.add_argument("--horizon", type=int, default=None,
                        help="steps per rollout (default: until γ^steps < 5e-4)")
    parser.add_argument("--h", type=float, default=0.3, help="the bump, in ζ's std")
    parser.add_argument("--at", default="50,100,150,200,300,400,600,800,1000,1500")
    parser.add_argument("--seed", type=int, default=12345)
    parser.add_argument("--units-only", action="store_true",
                        help="only the share of saturated critic units at the visited states")
    parser.add_argument("--pushes", type=int, default=0, metavar="N",
                        help="only the actor's score and pathwise directions, N minibatches")
    args = parser.parse_args()
    trainer, task = load_trainer(args.run, slopes=not (args.units_only or args.pushes))
    if args.pushes:
        print_pushes(trainer, args.pushes)
        return
    learner, gamma = Learner(trainer), trainer.agent.setup.gamma
    steps = sorted(map(int, args.at.split(",")))
    print(f"{args.run.name}: episodes done {trainer.stats.finished.tolist()}, γ {gamma}")
    if args.units_only:
        shares = [learner.saturated(x)[up].mean() if up.any() else np.nan
                  for _, _, _, up, x in visit(trainer, learner, steps)]
        print("saturated critic units (|pre| ≥ 9), mean over seeds still up, per visited step:",
              np.round(shares, 3).tolist())
        return
    horizon = args.horizon or math.ceil(math.log(5e-4) / math.log(gamma))
    h, rng = args.h * learner.std, np.random.default_rng(args.seed)
    directions = np.random.default_rng(args.seed + 1)
    print(f"h {h:.4f}, horizon {horizon}")
    found = [measure(trainer, task, learner, point, h, directions, args.rollouts, horizon, rng)
             for point in visit(trainer, learner, steps)]
    critic, true, error, up, value, returns = (np.concatenate(v)
                                               for v in zip(*found, strict=True))
    print(summary(critic[up], true[up], error[up]))
    print(f"the value itself: corr(V(s, z), Monte-Carlo return) "
          f"{np.corrcoef(value[up], returns[up])[0, 1]:.3f}; mean V {value[up].mean():.2f}, "
          f"mean return {returns[up].mean():.2f}")


def print_pushes(trainer: BatchTrainer, minibatches: int) -> None:
    """Per seed: the norms of the actor's directions from the score and the pathwise part
    of ACER's step, and their mean cosine between `minibatches` minibatches."""
    agent = trainer.agent
    if getattr(agent, "_with_pathwise", False) is not True or agent._filter is None:
        raise SystemExit("--pushes: expected ACER under the conditional density, pathwise on")
    print(f"episodes done {trainer.stats.finished.tolist()}")
    parts = {"score": [], "pathwise": []}
    for _ in range(minibatches):
        win = agent.draw_windows()
        D, conditioned = agent._correction_terms(win)
        push = agent.actor_pushes(win, D, conditioned)
        alone = torch.zeros_like(push.weight)  # the actor's part only
        for name in parts:
            parts[name].append(agent.nets.direction(push.x0, push.hidden, getattr(push, name),
                                                    alone).clone())
    show = lambda t, digits: np.array2string(t.double().numpy(), precision=digits)  # noqa: E731
    for name, found in parts.items():
        v = torch.stack(found)  # (minibatches, seeds, size)
        unit = v / v.norm(dim=-1, keepdim=True)
        cos = torch.einsum("rbs,qbs->brq", unit, unit)
        between = (cos.sum((1, 2)) - minibatches) / (minibatches * (minibatches - 1))
        print(f"{name:8s} norm {show(v.norm(dim=-1).mean(0), 1)}\n"
              f"{'':8s} cosine between minibatches {show(between, 3)}\n"
              f"{'':8s} norm of their mean {show(v.mean(0).norm(dim=-1), 1)}")


def visit(trainer: BatchTrainer, learner: Learner, at: list[int]):
    """Yield (step, obs, past ζ oldest first (n, M−1, D) or None, still up (n,), the
    agent's inputs) at steps `at` of fresh episodes played by the policy with its noise, no
    learning; the env stays there while the caller measures."""
    env, noise = trainer.env, trainer.noise
    obs = env.reset()
    noise.reset()
    x, up = learner.agent_inputs(obs), np.ones(len(obs), bool)
    for step in range(1, max(at) + 1):
        obs, _, terminated, _ = env.step(learner.mean(x[:, None])[:, 0] + noise.sample())
        x = learner.agent_inputs(obs)
        up &= ~terminated  # fallen, or off the track: every rollout ends at once, slope 0
        if step in at:
            past = (noise.state()[0].reshape(len(obs), -1, env.action_dim) * learner.std
                    if learner.conditional else None)
            yield step, obs.copy(), past, up.copy(), x


def measure(trainer, task, learner, point, h, directions, rollouts, horizon, rng) -> tuple:
    """(critic slope, Monte-Carlo slope, its s.e., up, V, mean return), each (n,), at one
    visited state of every seed."""
    step, obs, past, up, _ = point
    n, _, dim = past.shape
    unit = np.ones((n, dim)) if dim == 1 else directions.normal(size=(n, dim))
    bump = np.zeros_like(past)
    bump[:, -1] = h * unit / np.linalg.norm(unit, axis=1, keepdims=True)
    critic = (learner.value(learner.inputs(obs, past + bump))
              - learner.value(learner.inputs(obs, past - bump))) / (2 * h)
    found = returns_from(trainer, task, learner, obs, np.stack([past + bump, past - bump], 1),
                         rollouts, horizon, rng)
    pairs = (found[:, 0] - found[:, 1]) / (2 * h)
    true, error = pairs.mean(axis=1), pairs.std(axis=1, ddof=1) / np.sqrt(rollouts)
    print(f"step {step:5d}  critic {np.array2string(critic, precision=3)}\n"
          f"{'':11} true   {np.array2string(true, precision=3)} "
          f"(± {np.array2string(error, precision=3)})", flush=True)
    return (critic, true, error, up, learner.value(learner.inputs(obs, past)),
            found.mean(axis=(1, 2)))


def summary(critic: np.ndarray, true: np.ndarray, error: np.ndarray) -> str:
    """One line: how well the critic's slopes follow the Monte-Carlo ones."""
    clear = np.abs(true) > 2 * error
    same_sign = np.mean(np.sign(critic[clear]) == np.sign(true[clear]))
    rms = {name: np.sqrt(np.mean(v**2)) for name, v in
           (("critic", critic), ("true", true), ("critic − true", critic - true))}
    # The Monte-Carlo slopes carry their sampling noise: E[(x + e)²] = x² + s.e.²
    noise = np.mean(error**2)
    less_noise = {k: np.sqrt(max(rms[k] ** 2 - noise, 0.0)) for k in ("true", "critic − true")}
    return (f"{len(true)} states still up: corr(critic, true) "
            f"{np.corrcoef(critic, true)[0, 1]:.3f}, rank corr {spearmanr(critic, true)[0]:.3f}; "
            f"same sign where |true| > 2 s.e.: {same_sign:.2f} of {clear.sum()}; RMS "
            + ", ".join(f"{k} {v:.3f}" for k, v in rms.items())
            + f" (RMS s.e. {np.sqrt(noise):.3f}; less that noise: "
            + ", ".join(f"{k} {v:.3f}" for k, v in less_noise.items()) + ")")


if __name__ == "__main__":
    main()
