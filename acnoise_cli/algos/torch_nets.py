"""B agents' actor and critic as one stacked torch tensor; batched matmuls serve all seeds.

The layout is `mlp.Layout`'s: one flat row of parameters per agent, W1 (in × 2H) shared by
the actor's first H hidden units and the critic's last H. Every operation is a batched
matmul or elementwise, so agent k's numbers never depend on which other agents share the
batch (bit for bit on the CPU; the tests check it). The gradients are written out by hand:
at these sizes autograd's bookkeeping costs more than the arithmetic.

States come with a constant 1 appended, x̃ = [s, 1] (B, N, in + 1): W1 and b1 lie next to
each other in the flat row, so [W1; b1] is one (in + 1) × 2H view and the first layer is
one matmul, without a separate bias add over every hidden unit.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import functools

import numpy as np
import torch

from .mlp import Layout


class TorchNets:
    """g(s) = W2aᵀ tanh(·)_a + b2a and V(s) = w2cᵀ tanh(·)_c + b2c for B agents at once."""

    def __init__(self, layout: Layout, params: np.ndarray, device: torch.device):
        self.layout = layout
        self.params = torch.tensor(params, dtype=torch.float32, device=device)
        _, _, self.w2a, self.b2a, self.w2c, self.b2c = layout.views(self.params)
        self.w1b = self._first_layer(self.params)
        self._direction = torch.zeros_like(self.params)
        self._d = layout.views(self._direction)
        self._d_w1b = self._first_layer(self._direction)
        self._heads_buffer = torch.zeros(params.shape[0], 2 * layout.n_hidden,
                                         layout.n_out + 1, device=device)

    def _first_layer(self, flat: torch.Tensor) -> torch.Tensor:
        """[W1; b1] (B, in + 1, 2H) as a view into flat (B, size)."""
        rows, width = self.layout.n_in + 1, 2 * self.layout.n_hidden
        return flat[:, : rows * width].view(flat.shape[0], rows, width)

    def _heads(self) -> torch.Tensor:
        """(B, 2H, out + 1): W2a over the actor's hidden units, w2c over the critic's, 0
        elsewhere. One matmul computes both heads, and it never has a single output column:
        torch computes those (gemv) differently for one agent than for several."""
        h, n_out = self.layout.n_hidden, self.layout.n_out
        heads = self._heads_buffer
        heads[:, :h, :n_out] = self.w2a
        heads[:, h:, n_out] = self.w2c
        return heads

    def forward(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """(g (B, N, out), V (B, N), hidden (B, N, 2H)) at states x̃ (B, N, in + 1)."""
        n_out = self.layout.n_out
        hidden = torch.tanh_(torch.bmm(x, self.w1b))
        out = torch.bmm(hidden, self._heads())
        return out[..., :n_out] + self.b2a[:, None], out[..., n_out] + self.b2c, hidden

    def direction(self, x: torch.Tensor, hidden: torch.Tensor, du: torch.Tensor,
                  dv: torch.Tensor) -> torch.Tensor:
        """(B, size): Σ_n [du·∂g/∂θ, dv·∂V/∂w] at the forward pass (x̃, hidden), for
        du (B, N, out) and dv (B, N). A shared buffer, overwritten by the next call."""
        h, n_out = self.layout.n_hidden, self.layout.n_out
        _, _, w2a, b2a, w2c, b2c = self._d
        out_grad = torch.cat([du, dv[..., None]], dim=2)  # (B, N, out + 1)
        heads_grad = torch.bmm(hidden.transpose(1, 2), out_grad)
        w2a.copy_(heads_grad[:, :h, :n_out])
        w2c.copy_(heads_grad[:, h:, n_out])
        b2a.copy_(du.sum(dim=1))
        b2c.copy_(dv.sum(dim=1, keepdim=True))
        back = torch.bmm(out_grad, self._heads().transpose(1, 2))
        back.mul_(1 - hidden * hidden)
        self._d_w1b.copy_(torch.bmm(x.transpose(1, 2), back))
        return self._direction

    def flat(self) -> np.ndarray:
        """(B, size) every agent's parameters, as float64."""
        return self.params.cpu().double().numpy()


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
