"""ACER's history score under a moving average (`algo.score=history`): the trace
C·Z_t = C·∂z_t/∂θ, recorded as the steps are taken and replayed with each window's start.

Given the episode so far, the law of a_t is N(g(s_t) + C·z_t(θ), q), with z_t(θ) the noise
state that the weights recover from the episode's actions (docs/conditional.md). Its score
is (ζ_t/q)(∇g(s_t) + C·Z_t), and Z_{t+1} = A Z_t − B(∇g(s_t) + C·Z_t), zero at the episode's
start. Under AR(1) and OU noise C·Z_t is −α ∇g(s_{t−1}), one step back, which ACER computes
afresh (`BatchedACER._history_push`). Under a moving average it reaches back to the episode's
start, so a replayed window would need ∇g at every step before it. Instead each step stores
C·Z_t as the agent had it when it took the step, in a form small enough to keep:

For the actor g_o(s) = Σ_j W2[j, o] h_j + b2[o], h = tanh(W1ᵀ x̃), u = 1 − h²,

    ∂g_o/∂W1[r, j] = W2[j, o] · (x̃ ⊗ u)[r, j],    ∂g_o/∂W2[j, o] = h_j,    ∂g_o/∂b2[o] = 1,

so with W2 taken out, every output shares one feature vector φ(s) = [x̃ ⊗ u, h, 1], and the
recursion runs on features: Y_{t+1} = A Y_t − B(φ(s_t) + C·Y_t), Y (S, F) per agent. A step
stores C·Y_t (F floats: (inputs the actor reads + 1) × H + H + 1); a replayed start's push
on θ multiplies it by its score and by the current W2 (`TorchNets.add_along_trace`).

Exact on-policy. Off it, the stored features are those of the weights the step was taken
under (W2 excepted), wrong by as much as the policy has changed since, as the recorded start
state of a moving average is (docs/conditional.md, "What is not exact").
"""

from __future__ import annotations

import numpy as np
import torch

from acnoise_cli.core.noise import StateFilter


class HistoryTrace:
    """Y of B agents, advanced one step per stored step, cleared at an episode's start."""

    def __init__(self, noise_filter: StateFilter, transition: tuple[torch.Tensor, torch.Tensor],
                 n_agents: int, n_in: int, hidden: int, critic_only_inputs: int):
        """noise_filter with tensor B, C, and its transition A z = z[source] · coef as the
        tensors (source, coef), all on the learner's device; n_in inputs (the critic-only
        ones last, which the actor does not read: their weights never move, so the trace
        leaves them out)."""
        self._filter, (self._source, self._coef) = noise_filter, transition
        self._layout = (n_in, hidden, critic_only_inputs)
        device = self._coef.device
        read = n_in - critic_only_inputs
        # Rows of [W1; b1] the actor reads: its inputs, then the constant 1.
        self.rows = torch.cat([torch.arange(read), torch.tensor([n_in])]).to(device)
        self.width = len(self.rows) * hidden + hidden + 1
        self.state = torch.zeros(n_agents, noise_filter.size, self.width, device=device)

    def blank(self, n_agents: int) -> HistoryTrace:
        """A trace of the same noise and actor for n_agents, each at an episode's start (to run
        the recursion again along stored steps: scripts/history_trace_check.py)."""
        return HistoryTrace(self._filter, (self._source, self._coef), n_agents, *self._layout)

    def features(self, x: torch.Tensor, hidden: torch.Tensor) -> torch.Tensor:
        """φ (B, F) at inputs x̃ (B, in + 1) and the actor's hidden units (B, H)."""
        outer = x[:, self.rows, None] * (1 - hidden * hidden)[:, None, :]
        return torch.cat([outer.flatten(1), hidden, torch.ones_like(hidden[:, :1])], dim=1)

    def record(self, x: torch.Tensor, hidden: torch.Tensor) -> torch.Tensor:
        """C·Y_t (B, F) for the step taken at x̃ (B, in + 1) with the actor's hidden units
        (B, H); then Y moves on past it."""
        f = self._filter
        # Elementwise, as every sum here: a seed's numbers do not depend on its batch.
        carried = (self.state * f.C[None, :, None]).sum(1)
        step = self.features(x, hidden) + carried
        self.state = self.state[:, self._source] * self._coef[:, None] - \
            f.B[:, None] * step[:, None, :]
        return carried

    def clear(self, mask: np.ndarray) -> None:
        """The agents in mask (B,) start an episode: z no longer depends on θ."""
        self.state[torch.as_tensor(mask, device=self.state.device)] = 0.0
