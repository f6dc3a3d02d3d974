"""ACER's stored history trace under a moving average: how stale, and how large (issue 15)

Under `algo.score=history` and MA(M) noise each step stores C·Y_t, the trace of the noise
state's dependence on the actor's weights, as the actor had it when it took the step
(`algos/acer_trace.py`). This trains an autocorrelated arm under that score and, after
given episodes, takes stored episodes (the one just finished, and some before it) and runs
the same recursion along their stored inputs under the current weights. By step within the
episode it prints the medians over agents and steps of

    relerr   ‖stored − fresh‖ / ‖fresh‖    how far the stored trace is off-policy
    cos      cosine(stored, fresh)
    size     ‖fresh C·Y_t‖ / ‖φ(s_t)‖       the trace beside the step's own term in the
                                          score (ζ_t/q)(∇g(s_t) + C·Z_t), W2 factored out

Usage (each experiment's autocorrelated arm, conditional density, history score):

    python scripts/history_trace_check.py --experiment fig3a --at 2,5,10,20 --seeds 3
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import torch

from acnoise_cli.algos.replay import _OPEN
from acnoise_cli.config.compose import compose_config
from acnoise_cli.config.specs import resolve
from acnoise_cli.experiments.panels import arm_config
from acnoise_cli.train.trainer import BatchTrainer

STEP_BUCKETS = [(0, 50), (50, 150), (150, 400), (400, 1000)]


def fresh_trace(agent, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """(C·Y_t, φ(s_t)), each (B, T, F), under the current weights along stored inputs x
    (B, T, in + 1) of whole episodes from their first step."""
    trace, hidden_units = agent._trace.blank(agent.n_agents), agent.nets.layout.n_hidden
    hidden = torch.tanh(torch.bmm(x, agent.nets.first[..., :hidden_units]))
    carried = [trace.record(x[:, t], hidden[:, t]) for t in range(x.shape[1])]
    phi = trace.features(x.flatten(0, 1), hidden.flatten(0, 1)).view(*x.shape[:2], -1)
    return torch.stack(carried, 1), phi


def episode_positions(mem, agent: int, ago: int) -> np.ndarray | None:
    """Ring positions, in order, of the stored episode `ago` episodes before the newest
    ended one of `agent`, or None if the memory holds no such whole episode."""
    last = mem.episode_last[agent]
    ends = np.unique(last[last != _OPEN])
    if len(ends) <= ago:
        return None
    end = ends[-1 - ago]
    pos = np.flatnonzero(last == end)
    oldest = mem.stored - mem.capacity  # the oldest absolute index the ring still holds
    if oldest > 0 and end + 1 - len(pos) <= oldest:  # its start may have been overwritten
        return None
    return pos[np.argsort((pos - (end + 1 - len(pos))) % mem.capacity)]


def compare(agent, ago: int) -> str | None:
    mem = agent.mem
    rows = [episode_positions(mem, k, ago) for k in range(agent.n_agents)]
    if any(r is None for r in rows):
        return None
    length = min(len(r) for r in rows)
    pos = torch.as_tensor(np.stack([r[:length] for r in rows]))
    x = mem.gather(pos)[..., mem.columns["x"]]
    stored = mem.gather(pos, trace=True)
    fresh, phi = fresh_trace(agent, x)
    relerr = (stored - fresh).norm(dim=-1) / fresh.norm(dim=-1).clamp_min(1e-12)
    cos = torch.nn.functional.cosine_similarity(stored, fresh, dim=-1)
    size = fresh.norm(dim=-1) / phi.norm(dim=-1)
    parts = [f"ago {ago:2d} T {length:4d}"]
    for lo, hi in STEP_BUCKETS:
        if lo < length:
            s = slice(lo, min(hi, length))
            parts.append(f"[{lo},{min(hi, length)}): relerr {relerr[:, s].median():.3f} cos "
                         f"{cos[:, s].median():+.2f} size {size[:, s].median():.2f}")
    return "  ".join(parts)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--experiment", default="fig3a")
    parser.add_argument("--at", default="2,5,10,20", help="episodes to check after")
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--ago", default="0,2,5", help="which stored episodes, 0 the newest")
    args = parser.parse_args()
    checks = sorted(int(v) for v in args.at.split(","))
    overrides = [f"experiment={args.experiment}", "arm=autocorrelated",
                 "algo.density=conditional", "algo.score=history"]
    spec = resolve(arm_config(compose_config(overrides), overrides))
    trainer = BatchTrainer(spec, list(range(args.seeds)), checks[-1] + 1)
    if trainer.agent._trace is None:
        raise SystemExit(f"{args.experiment}'s autocorrelated arm keeps no stored trace "
                         "(ACER under a moving average only)")
    start, done = time.perf_counter(), 0
    with np.errstate(over="ignore", invalid="ignore"):
        while trainer.running and done < checks[-1]:
            trainer.step()
            # Episodes every agent has finished: checked at the step the last one ends.
            now = min(len(r) for r in trainer.loop.returns)
            if now > done and now in checks:
                print(f"after {now} episodes ({time.perf_counter() - start:.0f} s), mean "
                      f"return of the last: "
                      f"{np.mean([r[now - 1] for r in trainer.loop.returns]):.1f}", flush=True)
                for ago in (int(v) for v in args.ago.split(",")):
                    line = compare(trainer.agent, ago)
                    print(f"  {line}" if line else f"  ago {ago}: not in memory", flush=True)
            done = now


if __name__ == "__main__":
    main()
