"""Replay memories of B agents (one ring each) and minibatches of windows drawn from them.

Every agent stores one step per environment step, so all rings share one write position.
A window is a run of consecutive stored steps from a random start: its length is drawn
(fixed, or Geometric(1 − λ) + 1 as ACER's authors draw it), capped, and cut at the end of
the start's episode and at the newest step. A minibatch of n windows per agent is laid out
ragged, window after window, in `Windows`' (B, N) slots (N: the largest agent's total), so
the networks evaluate only the steps that are used.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from acnoise_cli.algos.torch_nets import device_memory_bytes

_OPEN = np.iinfo(np.int64).max  # episode_last of a step whose episode has not ended yet


@dataclass(frozen=True)
class Windows:
    """n windows per agent, ragged in N slots. Slot tensors are (B, N), window ones (B, n)."""

    pos: torch.Tensor      # ring position of each slot's step (padding: 0)
    window: torch.Tensor   # which of the agent's windows the slot belongs to (padding: 0)
    offset: torch.Tensor   # k: the slot's place in its window, 0 at the start
    valid: torch.Tensor    # False on padding
    last: torch.Tensor     # True on the last slot of each window
    start: torch.Tensor    # (B, n) ring position of each window's first step
    final: torch.Tensor    # (B, n) ring position of each window's last step
    first_slot: torch.Tensor  # (B, n) slot index of each window's first step
    lengths: np.ndarray    # (B, n) steps in each window
    continues: torch.Tensor  # (B, n) the step before the start is stored, of the same episode


def check_fits(n_agents: int, capacity: int, step_bytes: int, device: torch.device) -> None:
    """ValueError, naming the largest memory that fits, where `n_agents` rings of `capacity`
    steps of `step_bytes` each need more than the device's whole memory (a run that cannot
    be trained there)."""
    total = device_memory_bytes(device)
    need = n_agents * capacity * step_bytes
    if total is not None and need > total:
        raise ValueError(
            f"memory={capacity}: the replay memory of {n_agents} seed(s) trained together "
            f"needs {need / 2**30:.1f} GiB, more than the {total / 2**30:.1f} GiB of this "
            f"{device.type} device; valid here: memory ≤ {total // (n_agents * step_bytes)}, "
            "or fewer seeds per batch (batch_size)")


class ReplayMemory:
    """B rings of `capacity` steps: x̃ = [obs, 1] (the networks' input), action, the squared
    distance ‖a − μ‖² to the policy mean it was taken under, reward, terminal (packed in one
    tensor, so one gather fetches a step; optionally μ too), and [next_obs, 1]; plus, per
    step, the absolute index of its episode's last step, and optionally a trace row."""

    def __init__(self, n_agents: int, capacity: int, obs_dim: int, action_dim: int,
                 device: torch.device, keep_means: bool = False, trace_width: int = 0):
        """keep_means: also store the policy mean μ itself (a conditional density needs it);
        trace_width: floats of a per-step trace kept apart from the packed steps (ACER's
        history score under a moving average), 0 for none."""
        b, cap, i, o = n_agents, capacity, obs_dim, action_dim
        self.step_bytes = self.bytes_per_step(i, o, keep_means, trace_width)
        check_fits(b, cap, self.step_bytes, device)  # before torch.zeros writes every page
        self.columns = {"x": slice(0, i + 1), "action": slice(i + 1, i + 1 + o),
                        "old_sq": i + 1 + o, "reward": i + 2 + o, "terminal": i + 3 + o}
        if keep_means:
            self.columns["mean"] = slice(i + 4 + o, i + 4 + 2 * o)
        self._keep_means = keep_means
        self.steps = torch.zeros(b, cap, i + 4 + o + o * keep_means, device=device)
        self.next_obs = torch.zeros(b, cap, i + 1, device=device)
        self.trace = torch.zeros(b, cap, trace_width, device=device) if trace_width else None
        self.episode_last = np.full((b, cap), _OPEN, dtype=np.int64)
        self.episode_first = np.zeros(b, dtype=np.int64)  # absolute index of each episode start
        self.stored = 0  # steps stored since the start (absolute index of the next one)
        self.capacity, self.device = cap, device
        self._row_base = torch.arange(b, device=device)[:, None] * cap

    @property
    def size(self) -> int:
        return min(self.stored, self.capacity)

    @staticmethod
    def bytes_per_step(obs_dim: int, action_dim: int, keep_means: bool, trace_width: int) -> int:
        """Bytes one agent's ring holds per step: the packed step, [next_obs, 1] and the trace
        row (float32), and its episode's last index (int64)."""
        floats = (obs_dim + 4 + action_dim * (1 + keep_means)) + (obs_dim + 1) + trace_width
        return 4 * floats + 8

    @property
    def nbytes(self) -> int:
        """Bytes the rings hold, allocated up front: what a run's memory and its checkpoints
        carry at this capacity."""
        tensors = [t for t in (self.steps, self.next_obs, self.trace) if t is not None]
        return sum(t.numel() * t.element_size() for t in tensors) + self.episode_last.nbytes

    def add(self, x: torch.Tensor, action: torch.Tensor, mean: torch.Tensor,
            reward: torch.Tensor, terminal: torch.Tensor, next_x: torch.Tensor,
            trace: torch.Tensor | None = None) -> None:
        """Store one step of every agent (each argument (B, ...); x, next_x with their 1;
        trace (B, trace_width) where the memory keeps one)."""
        pos = self.stored % self.capacity
        old_sq = ((action - mean) ** 2).sum(dim=1, keepdim=True)
        fields = [x, action, old_sq, reward[:, None], terminal[:, None].float()]
        self.steps[:, pos] = torch.cat(fields + [mean] * self._keep_means, dim=1)
        self.next_obs[:, pos] = next_x
        if self.trace is not None:
            self.trace[:, pos] = trace
        self.episode_last[:, pos] = _OPEN
        self.stored += 1

    def end_episodes(self, mask: np.ndarray) -> None:
        """The newest step of the agents in mask (B,) ended their episode."""
        last = self.stored - 1
        for k in np.flatnonzero(mask):
            first = max(int(self.episode_first[k]), self.stored - self.capacity)
            self.episode_last[k, np.arange(first, self.stored) % self.capacity] = last
            self.episode_first[k] = self.stored

    def gather(self, pos: torch.Tensor, next_obs: bool = False, trace: bool = False
               ) -> torch.Tensor:
        """Packed steps (or [next_obs, 1], or trace rows) at ring positions pos (B, N):
        (B, N, width)."""
        source = self.trace if trace else self.next_obs if next_obs else self.steps
        flat = source.reshape(-1, source.shape[-1])
        return flat.index_select(0, (self._row_base + pos).reshape(-1)).reshape(
            *pos.shape, -1)

    def field(self, packed: torch.Tensor, name: str) -> torch.Tensor:
        """One field of gathered packed steps; terminal as bool."""
        value = packed[..., self.columns[name]]
        return value > 0.5 if name == "terminal" else value

    def windows(self, uniforms: np.ndarray, cap: int, lam: float | None) -> Windows:
        """Windows from uniforms (B, 2n) in [0, 1): the first n pick starts, the rest
        lengths (Geometric(1 − lam) + 1 if lam is given, else `cap`), capped at `cap`."""
        n = uniforms.shape[1] // 2
        size, oldest = self.size, self.stored - self.size
        start = oldest + np.minimum((uniforms[:, :n] * size).astype(np.int64), size - 1)
        lengths = np.full(start.shape, cap, dtype=np.int64) if lam is None else \
            np.minimum(geometric(uniforms[:, n:], lam) + 1, cap)
        last = np.take_along_axis(self.episode_last, start % self.capacity, axis=1)
        last = np.minimum(last, self.stored - 1)  # an open episode: up to the newest step
        lengths = np.minimum(lengths, last - start + 1)
        before = start - 1  # the same episode's unless it ended there (or is gone)
        ended = np.take_along_axis(self.episode_last, before % self.capacity, axis=1)
        return self._layout(start, lengths, (before >= oldest) & (ended != before))

    def _layout(self, start: np.ndarray, lengths: np.ndarray, continues: np.ndarray
                ) -> Windows:
        """Ragged slots for windows start (B, n), lengths (B, n)."""
        b, n = start.shape
        counts = lengths.sum(axis=1)
        width = int(counts.max())
        flat_len = lengths.ravel()
        owner = np.repeat(np.arange(b * n), flat_len)          # window (global id) per slot
        first = np.cumsum(flat_len) - flat_len                  # its first slot, globally
        agent = owner // n
        slot = np.arange(owner.size) - (np.cumsum(counts) - counts)[agent]
        offset = np.arange(owner.size) - first[owner]
        # Per slot: ring position, window, offset k, valid, last (one array: one transfer).
        slots = np.zeros((5, b, width), dtype=np.int64)
        slots[:, agent, slot] = np.stack([(start.ravel()[owner] + offset) % self.capacity,
                                          owner % n, offset, np.ones_like(offset),
                                          offset == flat_len[owner] - 1])
        per_window = np.stack([start % self.capacity, (start + lengths - 1) % self.capacity,
                               first.reshape(b, n) - (np.cumsum(counts) - counts)[:, None]])
        slots, per_window = (torch.as_tensor(a, device=self.device) for a in (slots, per_window))
        return Windows(pos=slots[0], window=slots[1], offset=slots[2], valid=slots[3] > 0,
                       last=slots[4] > 0, start=per_window[0], final=per_window[1],
                       first_slot=per_window[2], lengths=lengths,
                       continues=torch.as_tensor(continues, device=self.device))

    def state(self) -> tuple[dict[str, np.ndarray], dict]:
        arrays = {"mem_steps": self.steps.cpu().numpy().copy(),
                  "mem_next_obs": self.next_obs.cpu().numpy().copy(),
                  "mem_episode_last": self.episode_last.copy(),
                  "mem_episode_first": self.episode_first.copy()}
        if self.trace is not None:
            arrays["mem_trace"] = self.trace.cpu().numpy().copy()
        return arrays, {"stored": self.stored}

    def restore(self, arrays: dict[str, np.ndarray], plain: dict) -> None:
        self.steps.copy_(torch.as_tensor(arrays["mem_steps"]))
        self.next_obs.copy_(torch.as_tensor(arrays["mem_next_obs"]))
        if self.trace is not None:
            self.trace.copy_(torch.as_tensor(arrays["mem_trace"]))
        self.episode_last[...] = arrays["mem_episode_last"]
        self.episode_first[...] = arrays["mem_episode_first"]
        self.stored = int(plain["stored"])


def geometric(uniforms: np.ndarray, lam: float) -> np.ndarray:
    """Geometric(1 − lam) draws on {1, 2, …} by inversion of uniforms in [0, 1):
    P(G = g) = lam^(g−1) (1 − lam)."""
    if lam <= 0:
        return np.ones(uniforms.shape, dtype=np.int64)
    g = np.ceil(np.log1p(-uniforms) / np.log(lam))
    return np.maximum(g, 1).astype(np.int64)
