"""Running a panel's arms: in worker processes on this machine, or as jobs of a Hydra launcher.

Arms run in parallel worker processes (seeds batched inside each); a long arm is split by
seeds over several, and seeds are independent, so the numbers do not depend on the split.
"""

from __future__ import annotations

import math
import multiprocessing as mp
import os
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from acnoise_cli.algos.torch_nets import device_memory_bytes, resolve_device
from acnoise_cli.core.errors import UserError
from acnoise_cli.core.specs import RunSpec
from acnoise_cli.train.jobs import split_seeds, train


def uses_hydra_launcher(overrides: list[str]) -> bool:
    """True when the user picked a Hydra launcher (e.g. submitit_slurm) for the arms."""
    return any(o.lstrip("+").startswith(("hydra/launcher=", "hydra.launcher.")) for o in overrides)


def run_arms_with_hydra(panel, overrides: list[str], job) -> None:
    """Launch the panel's arms as one Hydra multirun (one `job(cfg)` per arm) on the chosen
    launcher."""
    from acnoise_cli.config.hydra_app import run_under_hydra

    user = [o for o in overrides if not o.startswith(("arm=", "experiment="))]
    args = ["-m", f"experiment={panel.name}", f"arm={','.join(panel.arms)}", *user]
    run_under_hydra(job, args, prog="acnoise reproduce")


class _WorkerProgress:
    """A worker's progress callback: batched into one message per `interval` seconds.

    A message per finished batch of episodes kept the parent and the queue's manager
    process busy enough (~20 % of a core each) to slow the training on a 2-core machine.
    """

    def __init__(self, label: str, queue, parent_pid: int, interval: float = 0.5):
        self.label, self.queue, self.parent_pid, self.interval = label, queue, parent_pid, interval
        self.count = self.scored = 0
        self.total = 0.0
        self.last = time.monotonic()

    def __call__(self, count: int, mean_return: float) -> None:
        # A worker whose `reproduce` was killed would train on unseen; its checkpoint keeps
        # the work for the next run.
        if os.getppid() != self.parent_pid:
            raise SystemExit(f"{self.label}: the reproduce process is gone; stopping")
        if not math.isfinite(mean_return):  # episodes found done (reused): a message of their
            self.flush()                    # own, or the parent would time them as trained
            self._put(count, float("nan"))
            return
        self.count += count
        self.total += count * mean_return
        self.scored += count
        if time.monotonic() - self.last >= self.interval:
            self.flush()

    def start(self) -> None:
        """Tell the parent this piece starts now (no episodes): its ETA clock for the arm."""
        self._put(0, float("nan"))

    def _put(self, count: int, mean_return: float) -> None:
        if self.queue is not None:
            self.queue.put((self.label, count, mean_return))

    def flush(self) -> None:
        if self.count:
            self._put(self.count, self.total / self.scored)
        self.count = self.scored = 0
        self.total = 0.0
        self.last = time.monotonic()


def _train_arm(job: RunSpec, queue, parent_pid: int) -> None:
    import torch

    # One worker per core: torch's own threads would contend with the other workers.
    torch.set_num_threads(1)
    report = _WorkerProgress(job.label, queue, parent_pid)
    report.start()
    train(job, progress=report)
    report.flush()


# Rough CPU cost of one agent-step per algorithm, relative to the compiled Cart-Pole
# actor-critic (~10 µs at δ = 0.01; ACER on Half-Cheetah and the humanoid, one update of
# 256 windows per step at B = 10: ~3–4 ms per agent-step; `make reproduce`'s arms in
# docs/results.md): only used to split and order the work, never in a result.
STEP_COST = {"actor_critic": 1.0, "acer": 300.0}


def expected_cost(job: RunSpec) -> float:
    """An arm's expected CPU cost: agent-steps × its algorithm's relative cost per step."""
    duration = job.task.duration or 1.0
    steps = len(job.seeds) * job.episodes * duration / job.effective.setup.dt
    return steps * STEP_COST.get(job.algo.name, 1.0)


def splits_freely(job: RunSpec) -> bool:
    """Whether the arm's seeds cost as much apart as batched: the compiled Cart-Pole loop
    steps each agent in its own iteration (train.fused_loop). ACER's torch updates batch the
    seeds (`make bench`: B = 10 replays over twice the windows per second of B = 1), so
    its arms stay whole."""
    return job.algo.name == "actor_critic" and job.task.name == "cartpole"


def schedule(jobs: list[RunSpec], workers: int) -> list[RunSpec]:
    """The arms as pieces for `workers` processes, the costliest first.

    With several workers, an arm that `splits_freely` is split seed by seed: its small
    pieces, started last, fill the cores that the long pieces leave idle. Any other arm is
    split only when it costs more than a worker's fair share (total / workers), into about
    cost / share slices of its seeds, so that one long arm does not leave the other cores
    idle. Seeds are independent, so the numbers do not depend on the split.
    """
    if workers <= 1:
        return sorted(jobs, key=expected_cost, reverse=True)
    share = sum(map(expected_cost, jobs)) / workers
    pieces = [piece for job in jobs for piece in split_seeds(job, _parts(job, share))]
    return sorted(pieces, key=expected_cost, reverse=True)


def _parts(job: RunSpec, share: float) -> int:
    if splits_freely(job):
        return len(job.seeds)
    return round(expected_cost(job) / share) if share else 1


def check_workers_fit(jobs: list[RunSpec], workers: int, replay_bytes: dict[Path, int]) -> None:
    """UserError, naming the most workers that fit, where the replay memories of the
    `workers` largest pieces, trained at once, need more than their device's whole memory.

    replay_bytes: per arm's store path, the bytes one seed's replay memory holds. Each arm
    alone was checked as it was planned; this checks the arms side by side, which would
    otherwise end with the OOM killer taking one worker mid-run. Which pieces overlap
    depends on when each ends, so the largest `workers` of them are assumed to.
    """
    by_device: dict[str, list[int]] = {}
    for piece in schedule(jobs, workers):
        by_device.setdefault(piece.algo.device, []).append(
            piece.batch * replay_bytes[piece.store.path])
    for name, sizes in by_device.items():
        sizes.sort(reverse=True)
        device = resolve_device(name)
        total = device_memory_bytes(device)
        need = sum(sizes[:workers])
        if total is None or need <= total:
            continue
        fit = max([k for k in range(1, workers) if sum(sizes[:k]) <= total], default=1)
        raise UserError(
            f"--workers {workers}: the replay memories of the arms trained at once need "
            f"{need / 2**30:.1f} GiB, more than the {total / 2**30:.1f} GiB of this "
            f"{device.type} device; valid here: --workers ≤ {fit}, or a smaller algo.memory")


def run_arms(jobs: list[RunSpec], workers: int, progress=None) -> None:
    """Train every arm, `workers` pieces at a time in separate processes (see `schedule`).

    The costliest pieces start first, so the last one to finish is not a long one started
    late. Progress is reported per arm label, whichever piece it comes from.
    """
    pieces = schedule(jobs, workers)
    if workers <= 1 or len(pieces) == 1:
        for piece in pieces:
            train(piece, progress=_labelled(progress, piece.label))
        return
    ctx = mp.get_context("spawn")  # a clean interpreter per worker; no state inherited by fork
    with ctx.Manager() as manager, ProcessPoolExecutor(workers, mp_context=ctx) as pool:
        queue = manager.Queue()
        futures = [pool.submit(_train_arm, piece, queue, os.getpid()) for piece in pieces]
        while not all(f.done() for f in futures):
            _drain(queue, progress, timeout=0.2)
        _drain(queue, progress, timeout=0)
        for future in futures:
            future.result()  # re-raises a worker's error


def _labelled(progress, label: str):
    if progress is None:
        return None
    return lambda count, mean_return: progress(label, count, mean_return)


def _drain(queue, progress, timeout: float) -> None:
    import queue as queue_mod

    try:
        while True:
            item = queue.get(timeout=timeout)
            if progress is not None:
                progress(*item)
            timeout = 0
    except queue_mod.Empty:
        return


def default_workers(n_seeds: int) -> int:
    """One worker per core, but no more than there are seeds to give them."""
    return max(1, min(n_seeds, os.cpu_count() or 1))
