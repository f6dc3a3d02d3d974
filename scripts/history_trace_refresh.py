"""Does refreshing ACER's stored MA(3) history trace change Fig. 3a? (issue 15; a diagnostic)

Fig. 3a's autocorrelated arm under `algo.density=conditional`, seeds 0…n−1, in one of:
    stored     algo.score=history, the trace stored with each step (what acnoise runs)
    refreshed  the same, but at every episode end every stored step's trace is recomputed
               under the current weights, so no stored trace is more than one episode old
    state      algo.score=state (what score=auto picks under a moving average)
The refresh assumes what Half-Cheetah gives: every episode 1000 steps, all seeds in
lockstep, and a memory that has not wrapped (50 episodes in 10⁵ steps). It is not a product
path. `CHECK=1` prints each refresh's median change per stored episode (0 after the first
episode, before any update: the recursion matches the stored one).

    python scripts/history_trace_refresh.py run MODE OUT.json [seeds] [episodes]
    python scripts/history_trace_refresh.py summary A.json B.json ...

summary: return per 10 episodes, final return (each seed's last 10 % of episodes), and the
paired differences (seeds by index), 95 % CIs by acnoise's own bootstrap
(`analysis.aggregate.bootstrap_ci`, as `summary.md` has them).
"""
from __future__ import annotations

import json
import os
import sys
import time

import numpy as np
import torch

from acnoise_cli.analysis.aggregate import bootstrap_ci
from acnoise_cli.config.compose import compose_config
from acnoise_cli.config.specs import resolve
from acnoise_cli.experiments.panels import arm_config
from acnoise_cli.train.trainer import BatchTrainer


def ci(v) -> str:
    est, low, high = bootstrap_ci(np.asarray(v, float)[:, None], "mean", np.random.default_rng(0))
    return f"{est[0]:+.1f} [{low[0]:+.1f}, {high[0]:+.1f}]"


def summary(paths: list[str]) -> None:
    arms = {}
    for path in paths:
        with open(path) as f:
            run = json.load(f)
        arms[run["mode"]] = run
    final = {}
    for m, a in arms.items():
        R = np.array(a["returns"], float)
        blocks = R.reshape(R.shape[0], -1, 10).mean(-1).mean(0)
        final[m] = R[:, -R.shape[1] // 10:].mean(1)
        print(f"{m}: status {set(a['status'])}, wall {a['wall_s']:.0f} s, "
              f"refresh {a['refresh_s']:.0f} s")
        print("  per 10 episodes:", np.round(blocks, 1))
        print("  final:", ci(final[m]), " per seed:", np.round(final[m], 0))
    names = list(final)
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            print(f"{b} - {a} (paired):", ci(final[b] - final[a]))


EPISODE = 1000  # Half-Cheetah's every episode
CHECK = os.environ.get("CHECK", "0") == "1"


def refresh(agent, seconds: list[float]) -> None:
    """Every stored step's C·Y_t recomputed under the current weights (whole aligned
    episodes; the memory has not wrapped)."""
    mem = agent.mem
    assert mem.stored % EPISODE == 0 and mem.stored <= mem.capacity, (mem.stored, mem.capacity)
    n, B, H = mem.stored // EPISODE, agent.n_agents, agent.nets.layout.n_hidden
    start = time.perf_counter()
    with torch.no_grad():
        x = mem.steps[:, :n * EPISODE, mem.columns["x"]].reshape(B * n, EPISODE, -1)
        hidden = torch.tanh(torch.bmm(x, agent.nets.first[..., :H].repeat_interleave(n, dim=0)))
        trace = agent._trace.blank(B * n)
        view = mem.trace[:, :n * EPISODE].view(B, n, EPISODE, -1)
        before = view.clone() if CHECK else None
        for t in range(EPISODE):
            view[:, :, t] = trace.record(x[:, t], hidden[:, t]).view(B, n, -1)
        if CHECK:
            err = (before - view).norm(dim=-1) / view.norm(dim=-1).clamp_min(1e-12)
            print(f"refresh after {n} episodes: median change per stored episode",
                  err.median(dim=-1).values.median(dim=0).values.numpy().round(3), flush=True)
    seconds[0] += time.perf_counter() - start


def run(mode: str, out: str, n_seeds: int = 10, episodes: int = 50) -> None:
    if mode not in ("stored", "refreshed", "state"):
        raise SystemExit(f"mode={mode}: expected stored, refreshed or state")
    overrides = ["experiment=fig3a", "arm=autocorrelated", "algo.density=conditional",
                 f"algo.score={'state' if mode == 'state' else 'history'}"]
    spec = resolve(arm_config(compose_config(overrides), overrides))
    trainer = BatchTrainer(spec, list(range(n_seeds)), episodes)
    agent, refresh_s = trainer.agent, [0.0]
    if mode == "refreshed":
        original = agent.start_episodes

        def start_episodes(mask: np.ndarray) -> None:
            original(mask)
            assert np.asarray(mask).all()  # all seeds in lockstep
            refresh(agent, refresh_s)

        agent.start_episodes = start_episodes
    start = time.perf_counter()
    with np.errstate(over="ignore", invalid="ignore"):
        while trainer.running:
            trainer.step()
    with open(out, "w") as f:
        json.dump({"mode": mode, "returns": trainer.loop.returns, "status": trainer.loop.status,
                   "wall_s": time.perf_counter() - start, "refresh_s": refresh_s[0]}, f)


if __name__ == "__main__":
    if sys.argv[1] == "summary":
        summary(sys.argv[2:])
    else:
        run(sys.argv[2], sys.argv[3], *(int(v) for v in sys.argv[4:6]))
