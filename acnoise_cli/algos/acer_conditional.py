"""ACER's conditional density (`algo.density=conditional`): the law of a window's actions
given the noise state before it, and the pathwise term of the next state's dependence on g.

The derivation is in docs/conditional.md; `BatchedACER` mixes this in and uses it only where
the trainer hands it a noise filter (`algos.conditioning`).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import torch
from numba import njit

from acnoise_cli.algos.replay import Windows
from acnoise_cli.core.checks import require
from acnoise_cli.core.noise import StateFilter


@njit(cache=True)
def _window_state_errors(delta, lengths, source, coef, b_vec, c_vec, eps) -> None:
    """eps (W, steps + 1, S, out) ← the state errors of each window (BatchedACER.
    _state_errors), from delta (W, steps + 1, out) and the windows' lengths (W,)."""
    n_state, out = eps.shape[2], eps.shape[3]
    for w in range(delta.shape[0]):
        for k in range(lengths[w]):
            for o in range(out):
                e = delta[w, k, o]
                for s in range(n_state):
                    e -= c_vec[s] * eps[w, k, s, o]
                for s in range(n_state):
                    eps[w, k + 1, s, o] = eps[w, k, source[s], o] * coef[s] + b_vec[s] * e


class ConditionalDensity:
    """The conditional-density parts of BatchedACER (which sets device, nets, mem, setup,
    _filter, _state_inputs and _inv_var before they are used)."""

    def _conditional(self, noise_filter: StateFilter | None, state_inputs: int,
                     action_dim: int) -> StateFilter | None:
        """The noise filter with tensors on the learner's device, or None where there is no
        state to condition on."""
        if noise_filter is None or noise_filter.size == 0:
            return None
        require(noise_filter.size * action_dim == state_inputs,
               f"noise_filter has {noise_filter.size} state components per action dimension; "
               f"the critic's {state_inputs} extra inputs need {state_inputs / action_dim:g}")
        tensor = lambda a: torch.as_tensor(a, dtype=torch.float32, device=self.device)  # noqa: E731
        # A z = z[source] · coef keeps every window's arithmetic elementwise, its own
        # whatever shares the batch.
        A = np.asarray(noise_filter.A, dtype=float)
        source, coef = noise_filter.sparse_transition()
        self._transition = (torch.as_tensor(source, device=self.device), tensor(coef))
        # A = B Cᵀ: the state after a step is that step's noise alone (AR(1), OU), so one step
        # back recovers it under any means, as ACERAC re-estimates it. Not so for MA(M).
        self._restart = bool(np.allclose(A, np.outer(noise_filter.B, noise_filter.C)))
        return replace(noise_filter, A=tensor(A), B=tensor(noise_filter.B),
                       C=tensor(noise_filter.C))

    def _start_error(self, win: Windows) -> torch.Tensor:
        """For a state that is the last step's noise alone (A = B Cᵀ), each window's start
        state as the current means would have left it, less the recorded one:
        ε_0 = B (μ_old − g_θ) at the step before (B, n, S, out), 0 where the window starts its
        episode. A state, as ACERAC takes it: the actor is not moved through it, since the
        pathwise term of the step before already carries g's effect on it
        (docs/conditional.md)."""
        before = self.mem.gather((win.start - 1) % self.mem.capacity)
        g = self.nets.actor_mean(self.mem.field(before, "x").contiguous())
        delta = (self.mem.field(before, "mean") - g) * win.continues[..., None]
        return self._filter.B[:, None] * delta[..., None, :]

    def _state_errors(self, win: Windows, delta: torch.Tensor,
                      start_error: torch.Tensor | None = None) -> tuple[torch.Tensor, ...]:
        """z(θ) − z_old at every slot (B, N, S, out) and after each window's last step
        (B, n, S, out), from delta (B, N, out) = μ_old − g_θ at each slot and the error at
        each window's start, start_error (B, n, S, out; None: 0, the recorded state; see
        docs/conditional.md):

            e_k = Δ_k − C·ε_k,    ε_{k+1} = A ε_k + B e_k.

        A window's recursion is sequential: compiled on the CPU, a torch step over all
        windows at a time elsewhere. Each window's arithmetic is its own either way."""
        f, (b, n), out = self._filter, win.start.shape, delta.shape[-1]
        steps = int(win.lengths.max())
        rows = win.window + torch.arange(b, device=self.device)[:, None] * n
        dense = torch.zeros(b * n * (steps + 1), out, device=self.device)
        dense.index_add_(0, (rows * (steps + 1) + win.offset).ravel(),
                         (delta * win.valid[..., None]).reshape(-1, out))
        dense = dense.view(b * n, steps + 1, out)
        lengths = win.lengths.ravel()
        first = None if start_error is None else start_error.reshape(b * n, f.size, out)
        if self.device.type == "cpu":
            eps = torch.zeros(b * n, steps + 1, f.size, out)
            if first is not None:
                eps[:, 0] = first
            _window_state_errors(dense.numpy(), lengths, self._transition[0].numpy(),
                                 self._transition[1].numpy(), f.B.numpy(), f.C.numpy(),
                                 eps.numpy())
        else:
            eps = self._state_errors_stepwise(dense, lengths, first)
        eps = eps.view(b * n * (steps + 1), f.size, out)
        final = torch.as_tensor(lengths, device=self.device).view(b, n) + \
            (torch.arange(b * n, device=self.device) * (steps + 1)).view(b, n)
        return eps[rows * (steps + 1) + win.offset], eps[final]

    def _state_errors_stepwise(self, dense: torch.Tensor, lengths: np.ndarray,
                               first: torch.Tensor | None = None) -> torch.Tensor:
        """_state_errors' recursion as torch steps, each over the windows still that long
        (longest first): ε (W, steps + 1, S, out) from Δ (W, steps + 1, out) and ε_0
        (W, S, out; None: 0)."""
        f, (rows, width, out) = self._filter, dense.shape
        order = np.argsort(-lengths, kind="stable")
        still = (lengths[order][None] > np.arange(width - 1)[:, None]).sum(axis=1)
        back = torch.as_tensor(np.argsort(order, kind="stable"), device=self.device)
        dense = dense[torch.as_tensor(order, device=self.device)]
        eps = torch.zeros(rows, width, f.size, out, device=self.device)
        if first is not None:
            eps[:, 0] = first[torch.as_tensor(order, device=self.device)]
        source, coef = self._transition
        for k, m in enumerate(still.tolist()):
            now = eps[:m, k]
            e = dense[:m, k] - (now * f.C[:, None]).sum(1)
            eps[:m, k + 1] = now[:, source] * coef[:, None] + f.B[:, None] * e[:, None]
        return eps[back]

    def _shift_state(self, x: torch.Tensor, err: torch.Tensor) -> torch.Tensor:
        """Inputs x̃ with their noise-state features moved by err (…, S, out)."""
        shifted = x.clone()
        shifted[..., self._state_inputs] += err.flatten(-2) / self._filter.scale
        return shifted

    def _pathwise(self, win: Windows, x: torch.Tensor, x_final: torch.Tensor, c: torch.Tensor,
                  terminal: torch.Tensor) -> torch.Tensor:
        """(B, n, out): γ c_0 ∂V(s', z')/∂g at each window start. The next noise state
        z' = A z + B (a − g(s) − C z) moves with the policy mean: ∂z'/∂g = −B."""
        two = torch.as_tensor(win.lengths >= 2, device=self.device)
        second = x.gather(1, (win.first_slot + 1).clamp(max=x.shape[1] - 1)[..., None]
                          .expand(-1, -1, x.shape[-1]))
        x_next = torch.where(two[..., None], second, x_final)
        grad = self.nets.value_input_gradient(x_next)[..., self._state_inputs]
        grad = grad.unflatten(-1, (self._filter.size, -1))  # (B, n, S, out)
        alive = ~terminal.gather(1, win.first_slot)
        weight = self.setup.gamma * c.gather(1, win.first_slot) * alive / self._filter.scale
        return -weight[..., None] * torch.einsum("s,bnso->bno", self._filter.B, grad)
