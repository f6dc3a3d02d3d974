"""B agents' actor and critic MLPs with stacked weights; the arithmetic is compiled (numba).

These serve the classic actor-critic, which learns from one state per agent per step (ACER,
which replays thousands of stored states per update, is torch: `torch_nets`). Why not
torch here: at these sizes (a few inputs, 40 hidden units, one state per agent per step)
the cost is per-call overhead, not arithmetic. One torch forward+backward costs ~130-170 µs
at batch 1, and a stacked-numpy formulation still needed ~40 array calls (~1 µs each) per
step; the compiled row loops in `mlp_kernels` serve all B agents in a few µs (bench/
measures the torch figure). Every operation is row-wise, so agent k's numbers do not depend
on which other agents share the batch.

Actor g(s) and critic V(s) are separate one-hidden-layer tanh networks sharing one input
matrix W1 (in, Ha + Hc), the first Ha columns the actor's. All parameters of an agent live
in one flat row, so eligibility traces and updates run over every weight in one loop.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from acnoise_cli.algos import mlp_kernels as kernels


@dataclass(frozen=True)
class Layout:
    """Where W1 (in×(Ha+Hc)), b1, W2a (Ha×out), b2a (out), w2c (Hc), b2c sit in a flat row."""

    n_in: int
    n_hidden: int  # per network: Ha = Hc
    n_out: int

    @property
    def shapes(self) -> tuple[tuple[int, ...], ...]:
        i, h, o = self.n_in, self.n_hidden, self.n_out
        return (i, 2 * h), (2 * h,), (h, o), (o,), (h,), (1,)

    @property
    def size(self) -> int:
        return int(sum(np.prod(s) for s in self.shapes))

    def views(self, flat: np.ndarray) -> tuple[np.ndarray, ...]:
        """(W1, b1, W2a, b2a, w2c, b2c), each (B, ...), as views into flat (B, size)."""
        cuts = np.cumsum([0, *(int(np.prod(s)) for s in self.shapes)])
        return tuple(flat[:, a:b].reshape(flat.shape[0], *shape)
                     for a, b, shape in zip(cuts[:-1], cuts[1:], self.shapes, strict=True))

    def actor_mask(self) -> np.ndarray:
        """(size,) True where a parameter belongs to the actor."""
        mask = np.zeros((1, self.size), bool)
        w1, b1, w2a, b2a, _, _ = self.views(mask)
        w1[..., : self.n_hidden] = b1[..., : self.n_hidden] = w2a[...] = b2a[...] = True
        return mask[0]


def init_params(layout: Layout, rngs: list[np.random.Generator], out_scale: float) -> np.ndarray:
    """(B, size): hidden weights ~ U(±1/√in), output ~ U(±out_scale/√H), biases 0."""
    flat = np.zeros((len(rngs), layout.size))
    w1, _, w2a, _, w2c, _ = layout.views(flat)
    for k, rng in enumerate(rngs):
        w1[k] = rng.uniform(-1, 1, w1.shape[1:]) / np.sqrt(layout.n_in)
        w2a[k] = rng.uniform(-1, 1, w2a.shape[1:]) * out_scale / np.sqrt(layout.n_hidden)
        w2c[k] = rng.uniform(-1, 1, w2c.shape[1:]) * out_scale / np.sqrt(layout.n_hidden)
    return flat


class ActorCriticNets:
    """g(s) = W2aᵀ tanh(·)_a + b2a and V(s) = w2cᵀ tanh(·)_c + b2c for B agents at once."""

    def __init__(self, layout: Layout, params: np.ndarray):
        self.layout = layout
        self.params = params
        self.grad = np.zeros_like(params)
        self.dims = (layout.n_in, layout.n_hidden, layout.n_out)

    def flat(self) -> np.ndarray:
        """(B, size) every agent's parameters in one row."""
        return self.params

    def agent_params(self, k: int) -> np.ndarray:
        """A copy of agent k's parameters."""
        return self.params[k].copy()

    def set_agent_params(self, k: int, values: np.ndarray) -> None:
        self.params[k] = values

    def forward(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(g (B, out), V (B,), hidden (B, 2H)) at states x (B, in)."""
        mean, value, hidden = self.forward_many(x[:, None, :])
        return mean[:, 0], value[:, 0], hidden[:, 0]

    def forward_many(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(g (B, N, out), V (B, N), hidden (B, N, 2H)) at N states per agent, x (B, N, in)."""
        (b, n, _), (_, h, n_out) = x.shape, self.dims
        hidden = self._hidden_units(x, 0, 2 * h)
        mean, value = np.empty((b, n, n_out)), np.empty((b, n))
        kernels.heads_rows(self.params, hidden, *self.dims, mean, value)
        return mean, value, hidden

    def value(self, x: np.ndarray) -> np.ndarray:
        """V (B,) at states x (B, in), computing only the critic's hidden units."""
        return self.critic_value(self.critic_hidden(x))

    def critic_hidden(self, x: np.ndarray) -> np.ndarray:
        """The critic's hidden units (B, 1, H) at states x (B, in)."""
        h = self.dims[1]
        return self._hidden_units(x[:, None, :], h, h)

    def critic_value(self, hidden_c: np.ndarray) -> np.ndarray:
        """V (B,) from the critic's hidden units (B, 1, H)."""
        value = np.empty((hidden_c.shape[0], 1))
        kernels.critic_head_rows(self.params, hidden_c, *self.dims, value)
        return value[:, 0]

    def _hidden_units(self, x: np.ndarray, first: int, width: int) -> np.ndarray:
        """tanh of hidden units first … first + width at states x (B, N, in): (B, N, width)."""
        out = np.empty((*x.shape[:2], width))
        kernels.preactivation_rows(self.params, f64(x), *self.dims, first, out)
        kernels.tanh_inplace(out.reshape(-1))  # the fused loop's tanh too, bit for bit
        return out

    def gradient(self, x: np.ndarray, hidden: np.ndarray, actor_out_grad: np.ndarray
                 ) -> np.ndarray:
        """Rows of [Σ_j u_j ∂g_j/∂θ, ∂V/∂w] at the forward pass (x, hidden), u = actor_out_grad.

        Actor and critic parameters are disjoint, so one flat row holds both gradients.
        The result is a shared buffer, overwritten by the next call.
        """
        kernels.gradient_rows(self.params, f64(x), f64(hidden), f64(actor_out_grad),
                              *self.dims, self.grad)
        return self.grad


def f64(a: np.ndarray) -> np.ndarray:
    """a as a C-contiguous float64 array (the compiled kernels' one signature)."""
    return np.ascontiguousarray(a, dtype=np.float64)
