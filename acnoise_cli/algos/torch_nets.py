"""B agents' actor and critic as one stacked torch tensor; batched matmuls serve all seeds.

Actor g(s) and critic V(s) are one-hidden-layer tanh networks sharing one input matrix: the
first H hidden units are the actor's, the last H the critic's. Each agent's parameters are
one row of a (B, size) tensor holding two blocks, so the whole network is two matmuls:

    x̃ = [s, 1]                          (B, N, in + 1): states with a constant 1
    h = tanh(x̃ · [W1; b1])               [W1; b1]: (in + 1) × 2H
    [g, V] = h · Wh + bh                  Wh: 2H × (out + 1), the actor's W2a over its own
                                          units, the critic's w2c over its own, 0 elsewhere

The zero blocks of Wh never move (their direction is masked to 0). Wh has at least two
columns on purpose: a matmul with one output column takes another code path for one agent
than for several, and sums differently. So agent k's numbers never depend on which agents
share its batch: bit for bit on the CPU (the tests check it). The gradients are written out
by hand: at these sizes autograd's bookkeeping costs more than the arithmetic.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import functools
import os

import numpy as np
import torch

from acnoise_cli.algos.mlp import Layout
from acnoise_cli.algos.mlp_kernels import tanh32_inplace


def tanh_(z: torch.Tensor) -> torch.Tensor:
    """tanh of z in place: on the CPU by `mlp_kernels.tanh32_inplace` (why: its comment), on
    other devices, or where autograd follows z (tests), by torch's own."""
    if z.requires_grad:
        return torch.tanh(z)
    if z.device.type != "cpu" or z.dtype != torch.float32 or not z.is_contiguous():
        return torch.tanh_(z)
    tanh32_inplace(z.view(-1).numpy())
    return z


def _column_major(w: torch.Tensor) -> torch.Tensor:
    """w (B, k, m) as a copy stored column by column: a batched matmul by a narrow right-hand
    matrix (the heads: out + 1 columns) runs several times faster on the CPU laid out so."""
    return w.transpose(1, 2).contiguous().transpose(1, 2)


class TorchNets:
    """g(s) = W2aᵀ tanh(·)_a + b2a and V(s) = w2cᵀ tanh(·)_c + b2c for B agents at once."""

    def __init__(self, layout: Layout, params: np.ndarray, device: torch.device):
        """params (B, layout.size): initial weights in `mlp.Layout`'s order."""
        i, h, o = layout.n_in, layout.n_hidden, layout.n_out
        self.layout, self.n_agents = layout, params.shape[0]
        self._shapes = ((i + 1, 2 * h), (2 * h, o + 1), (o + 1,))
        self.size = sum(int(np.prod(s)) for s in self._shapes)
        self.params = torch.zeros(self.n_agents, self.size, device=device)
        self.first, self.heads, self.head_bias = self._blocks(self.params)
        w1, b1, w2a, b2a, w2c, b2c = (torch.as_tensor(v, dtype=torch.float32)
                                      for v in layout.views(params))
        self.first[:, :i], self.first[:, i] = w1, b1
        self.heads[:, :h, :o], self.heads[:, h:, o] = w2a, w2c
        self.head_bias[:, :o], self.head_bias[:, o] = b2a, b2c[:, 0]
        self._direction = torch.zeros_like(self.params)
        self._d_first, self._d_heads, self._d_bias = self._blocks(self._direction)
        mask = torch.zeros(2 * h, o + 1, device=device)
        mask[:h, :o] = mask[h:, o] = 1.0
        self._heads_mask = mask

    def _blocks(self, flat: torch.Tensor) -> tuple[torch.Tensor, ...]:
        """([W1; b1], Wh, bh) as views into flat (B, size)."""
        out, start = [], 0
        for shape in self._shapes:
            count = int(np.prod(shape))
            out.append(flat[:, start:start + count].view(flat.shape[0], *shape))
            start += count
        return tuple(out)

    def named(self, flat: torch.Tensor | None = None) -> dict[str, torch.Tensor]:
        """Views of flat (default: the weights) by name: w1, b1, w2a, b2a, w2c, b2c."""
        first, heads, bias = self._blocks(self.params if flat is None else flat)
        i, h, o = self.layout.n_in, self.layout.n_hidden, self.layout.n_out
        return {"w1": first[:, :i], "b1": first[:, i], "w2a": heads[:, :h, :o],
                "w2c": heads[:, h:, o], "b2a": bias[:, :o], "b2c": bias[:, o]}

    def in_use(self) -> torch.Tensor:
        """(size,) True at every real parameter; False on Wh's zero blocks."""
        mask = torch.ones(1, self.size, device=self.params.device)
        self._blocks(mask)[1].mul_(self._heads_mask)
        return mask[0] > 0

    def actor_mask(self) -> np.ndarray:
        """(size,) True where a parameter is the actor's (its zero blocks included)."""
        mask = torch.zeros(1, self.size, dtype=torch.bool)
        first, heads, bias = self._blocks(mask)
        h, o = self.layout.n_hidden, self.layout.n_out
        first[..., :h] = heads[..., :h, :o] = bias[..., :o] = True
        return mask[0].numpy()

    def forward(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """(g (B, N, out), V (B, N), hidden (B, N, 2H)) at states x̃ (B, N, in + 1)."""
        hidden = tanh_(torch.bmm(x, self.first))
        out = torch.bmm(hidden, _column_major(self.heads)).add_(self.head_bias[:, None])
        return out[..., :-1], out[..., -1], hidden

    def actor_mean(self, x: torch.Tensor) -> torch.Tensor:
        """g (B, N, out) at states x̃ (B, N, in + 1): the actor's half of `forward` alone."""
        h, o = self.layout.n_hidden, self.layout.n_out
        hidden = tanh_(torch.bmm(x, self.first[..., :h]))
        # All out + 1 columns (the last is a zero block here): never a one-column matmul.
        return torch.bmm(hidden, _column_major(self.heads[:, :h]))[..., :o].add_(
            self.head_bias[:, None, :o])

    def value(self, x: torch.Tensor) -> torch.Tensor:
        """V (B, N) at states x̃ (B, N, in + 1): the critic's half of `forward` alone."""
        h = self.layout.n_hidden
        hidden = tanh_(torch.bmm(x, self.first[..., h:]))
        # Two columns (the first a zero block here): never a one-column matmul.
        return torch.bmm(hidden, _column_major(self.heads[:, h:, -2:]))[..., 1].add_(
            self.head_bias[:, None, -1])

    def value_input_gradient(self, x: torch.Tensor) -> torch.Tensor:
        """∂V/∂x̃ (B, N, in + 1) at states x̃ (B, N, in + 1)."""
        h = self.layout.n_hidden
        hidden = tanh_(torch.bmm(x, self.first[..., h:]))
        back = (1 - hidden * hidden).mul_(self.heads[:, None, h:, -1])
        return torch.bmm(back, self.first[..., h:].transpose(1, 2))

    def direction(self, x: torch.Tensor, hidden: torch.Tensor, du: torch.Tensor,
                  dv: torch.Tensor) -> torch.Tensor:
        """(B, size): Σ_n [du·∂g/∂θ, dv·∂V/∂w] at the forward pass (x̃, hidden), for
        du (B, N, out) and dv (B, N). A shared buffer, overwritten by the next call."""
        out_grad = torch.cat([du, dv[..., None]], dim=2)  # (B, N, out + 1)
        # The blocks are views into one row per agent: written with copy_ (a matmul's out=
        # would not write through a strided view).
        self._d_heads.copy_(torch.bmm(hidden.transpose(1, 2), out_grad).mul_(self._heads_mask))
        self._d_bias.copy_(out_grad.sum(dim=1))
        back = torch.bmm(out_grad, self.heads.transpose(1, 2))
        back.mul_(1 - hidden * hidden)
        self._d_first.copy_(torch.bmm(x.transpose(1, 2), back))
        return self._direction

    def add_along_trace(self, trace: torch.Tensor, rows: torch.Tensor, du: torch.Tensor
                        ) -> torch.Tensor:
        """Adds to `direction`'s last result Σ_n du·C·Z at each start n, from traces (B, n, F)
        laid out as `acer_trace.HistoryTrace` stores them (features of the [W1; b1] rows
        `rows`, of the actor's hidden units, and of b2), times the current W2. Elementwise
        sums: no matmul whose path could depend on the batch."""
        h, o = self.layout.n_hidden, self.layout.n_out
        b, n = du.shape[:2]
        r = len(rows)
        outer, units, one = trace[..., :r * h], trace[..., r * h:-1], trace[..., -1]
        w2 = self.heads[:, :h, :o]                                  # (B, H, out)
        back = (du[:, :, None, :] * w2[:, None]).sum(-1)            # (B, n, H)
        first = (outer.view(b, n, r, h) * back[:, :, None, :]).sum(1)  # (B, r, H)
        self._d_first[:, :, :h].index_add_(1, rows, first)
        self._d_heads[:, :h, :o] += (units[..., None] * du[:, :, None, :]).sum(1)
        self._d_bias[:, :o] += (one[..., None] * du).sum(1)
        return self._direction

    def flat(self) -> np.ndarray:
        """(B, size) every agent's parameters, as float64."""
        return self.params.cpu().double().numpy()

    def agent_params(self, k: int) -> np.ndarray:
        """A copy of agent k's parameters, as stored (float32)."""
        return self.params[k].cpu().numpy().copy()

    def set_agent_params(self, k: int, values: np.ndarray) -> None:
        self.params[k].copy_(torch.as_tensor(values, device=self.params.device))


class Adam:
    """Adam (Kingma & Ba 2015) on a (B, size) tensor: moments per agent and weight, so agents
    stay independent. `step` moves params by lr ⊙ m̂ / (√v̂ + ε) along the ascent direction."""

    def __init__(self, shape: torch.Size, device: torch.device, beta1: float = 0.9,
                 beta2: float = 0.999, eps: float = 1e-8):
        self.m = torch.zeros(shape, device=device)
        self.v = torch.zeros(shape, device=device)
        self.t = 0
        self.beta1, self.beta2, self.eps = beta1, beta2, eps

    def step(self, params: torch.Tensor, direction: torch.Tensor, lr: torch.Tensor) -> None:
        self.t += 1
        self.m.mul_(self.beta1).add_(direction, alpha=1 - self.beta1)
        self.v.mul_(self.beta2).addcmul_(direction, direction, value=1 - self.beta2)
        denom = (self.v / (1 - self.beta2**self.t)).sqrt_().add_(self.eps)
        params.addcdiv_(self.m * lr, denom, value=1 / (1 - self.beta1**self.t))


@functools.cache
def keep_freed_memory() -> None:
    """Let glibc's malloc keep freed blocks instead of handing each back to the OS.

    Every replay update allocates and frees tensors of a few MB. By default glibc serves
    those by mmap and returns them on free, so each update pays for fresh pages (measured:
    the same tanh 1-5 ms instead of ~1 ms). Raising its mmap and trim thresholds (mallopt)
    keeps them in the heap. Once per process; a no-op where the C library is not glibc.
    """
    name = ctypes.util.find_library("c")
    try:
        libc = ctypes.CDLL(name) if name else None
        mallopt = libc.mallopt if libc is not None else None
    except (OSError, AttributeError):
        return
    if mallopt is not None:
        M_TRIM_THRESHOLD, M_MMAP_THRESHOLD = -1, -3
        mallopt(M_MMAP_THRESHOLD, 1 << 25)  # 32 MB: glibc's largest on 64 bits
        mallopt(M_TRIM_THRESHOLD, 1 << 30)


def device_memory_bytes(device: torch.device) -> int | None:
    """The whole memory of `device` in bytes (the machine's RAM for the CPU); None where it
    cannot be read."""
    if device.type == "cuda":
        return torch.cuda.get_device_properties(device).total_memory
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):  # not a POSIX system that reports it
        return None


def resolve_device(name: str) -> torch.device:
    """torch.device for `name` ('cpu', 'cuda', 'cuda:N'); ValueError naming what is valid."""
    if name == "cpu":
        return torch.device("cpu")
    if name == "cuda" or (name.startswith("cuda:") and name[5:].isdigit()):
        if not torch.cuda.is_available():
            raise ValueError(f"device={name}: torch sees no CUDA device here; valid: cpu")
        index = int(name[5:]) if ":" in name else 0
        if index >= torch.cuda.device_count():
            raise ValueError(f"device={name}: only {torch.cuda.device_count()} CUDA "
                             "device(s) are visible")
        return torch.device(name)
    raise ValueError(f"device={name!r} is unknown; valid: cpu, cuda, cuda:N")
