"""Actor-Critic with Experience Replay (ACER; Wawrzyński 2009, Wawrzyński & Tanwani 2013),
run as its authors run it (their code: the public repository lychanl/acerac).

B agents, each with its own replay memory that keeps the policy mean under which every
action was taken. Per environment step an agent stores the step and makes
`updates_per_step` updates (a fraction: one update every 1/x steps). Each update draws a
minibatch of n windows per agent: a uniform start i, a length K (Geometric(1 − λ) + 1 by
default, or fixed), cut at the episode's end and the newest step. For each window

    ρ_j   = π_θ(a_j|s_j) / π_old(a_j|s_j)                density ratios
    c_k   = min(Π_{j=i}^{i+k} ρ_j, b)   or b·tanh(Π/b)     the product truncated, start included
    d_k   = r + γ V(s') [not past a terminal] − V(s)       at step i + k
    D     = Σ_{k<K} w_k c_k d_k,   w_k = γ^k (geometric lengths) or (γλ)^k (fixed lengths)

and the minibatch's mean ascent directions D ∇_θ log π_θ(a_i|s_i) and D ∇_w V(s_i), less
the gradient of a penalty `bound_penalty` · Σ max(0, |g| − bound)² that keeps the mean inside
the action bounds. Steps are Adam's by default (each weight moves by about its step size,
whatever the scale of 1/σ² or of the rewards); `optimizer=sgd` takes plain steps β · direction.

Random lengths with weights γ^k replace the (γλ)^k of fixed windows: a step k ≥ 1 is in a
window with probability λ^(k−1), so both weigh far steps alike, and the geometric form
spends no work on steps whose weight is small.

The density is N(g(s), σ²I) whatever the noise process (paper Sec. III-B): the marginal law
of each action. For autocorrelated noise it ignores that ξ_t shares terms with ξ_{t−1},
whose effect s_t already shows (docs/algorithms.md). `critic_only_inputs`, `density_sigma`
and `noise_filter` serve `algo.density=conditional` (`algos.conditioning`, docs/conditional.md):
the law of a window's actions given the noise state before it, and the pathwise term.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import torch

from acnoise_cli.algos.acer_conditional import ConditionalDensity
from acnoise_cli.algos.acer_trace import HistoryTrace
from acnoise_cli.algos.mlp import Layout, init_params
from acnoise_cli.algos.replay import ReplayMemory, Windows
from acnoise_cli.algos.torch_nets import Adam, TorchNets, keep_freed_memory, resolve_device
from acnoise_cli.core.checks import require
from acnoise_cli.core.noise import StateFilter
from acnoise_cli.core.timescale import Setup

_OUT_SCALE = 0.1  # output weights ~ U(±0.1/√H): the critic's, and the actor's by default
_OPTIMIZERS = ("adam", "sgd")
_LENGTHS = ("geometric", "fixed")
_TRUNCATIONS = ("hard", "soft")
_SCORES = ("state", "history")


def _validate(memory, window, batch_windows, updates_per_step, truncation, truncation_kind,
              window_lengths, optimizer, bound_penalty, learning_starts, actor_out_init,
              actor_warmup_steps, lam) -> None:
    require(window >= 1 and memory >= window,
           f"window={window}, memory={memory}: expected 1 ≤ window ≤ memory")
    require(batch_windows >= 1, f"batch_windows={batch_windows}: expected ≥ 1")
    require(updates_per_step >= 0 and math.isfinite(updates_per_step),
           f"updates_per_step={updates_per_step}: expected a finite number ≥ 0")
    require(truncation > 0 and math.isfinite(truncation),
           f"truncation={truncation}: expected a finite number > 0")
    for name, value, valid in (("truncation_kind", truncation_kind, _TRUNCATIONS),
                               ("window_lengths", window_lengths, _LENGTHS),
                               ("optimizer", optimizer, _OPTIMIZERS)):
        require(value in valid, f"{name}={value!r} is invalid; valid: {', '.join(valid)}")
    require(bound_penalty >= 0, f"bound_penalty={bound_penalty}: expected ≥ 0")
    require(learning_starts >= 0 and actor_warmup_steps >= 0 and actor_out_init >= 0,
           f"learning_starts={learning_starts}, actor_warmup_steps={actor_warmup_steps}, "
           f"actor_out_init={actor_out_init}: expected all ≥ 0")
    require(window_lengths == "fixed" or 0 <= lam < 1,
           f"window_lengths=geometric needs 0 ≤ λ < 1 (λ = {lam})")


class BatchedACER(ConditionalDensity):
    """B agents' actor g(s; θ) and critic V(s; w), learning from their own replay memories."""

    def __init__(self, obs_dim: int, action_dim: int, setup: Setup,
                 rngs: list[np.random.Generator], hidden: int = 40,
                 action_bound: float | None = None, memory: int = 100_000, window: int = 50,
                 window_lengths: str = "geometric", batch_windows: int = 256,
                 updates_per_step: float = 1.0, truncation: float = 2.0,
                 truncation_kind: str = "hard", optimizer: str = "adam",
                 bound_penalty: float = 1e-3, learning_starts: int = 1000,
                 actor_out_init: float = _OUT_SCALE, actor_warmup_steps: int = 0,
                 critic_only_inputs: int = 0, density_sigma: float | None = None,
                 noise_filter: StateFilter | None = None, pathwise: bool = True,
                 score: str = "state", device: str = "cpu"):
        """critic_only_inputs: the last n of obs_dim inputs feed only the critic (the actor's
        weights from them stay 0); density_sigma: the std of N(g(s), ·) in the ratios and the
        score, σ by default; noise_filter: the law of motion of the noise state that those
        inputs show, for the conditional density (all three set by the trainer for
        `algo.density=conditional`, `algos.conditioning`); pathwise=False leaves out the
        conditional density's pathwise term (an ablation, docs/conditional.md);
        score=history scores a window's start given the episode so far, with no pathwise
        term: under AR(1) and OU noise through its re-estimated start state, under a moving
        average through the trace C·Z stored with the step (`acer_trace`)."""
        if setup.actor_lr is None or setup.critic_lr is None:
            raise ValueError("acer needs actor_lr and critic_lr (the task gives none)")
        _validate(memory, window, batch_windows, updates_per_step, truncation, truncation_kind,
                  window_lengths, optimizer, bound_penalty, learning_starts, actor_out_init,
                  actor_warmup_steps, setup.lam)
        require(0 <= critic_only_inputs <= obs_dim,
               f"critic_only_inputs={critic_only_inputs}: expected 0 … {obs_dim}")
        self.setup, self.n_agents = setup, len(rngs)
        self.device = resolve_device(device)
        keep_freed_memory()
        init_rngs, self._rngs = zip(*(rng.spawn(2) for rng in rngs), strict=True)
        layout = Layout(obs_dim, hidden, action_dim)
        params = init_params(layout, list(init_rngs), out_scale=_OUT_SCALE)
        # The actor's output weights as drawn, rescaled to ±actor_out_init/√H (the same draws
        # whatever the scale): 0 gives g(s) = 0 exactly, no correction of a reference gait.
        layout.views(params)[2][...] *= actor_out_init / _OUT_SCALE
        self.nets = TorchNets(layout, params, self.device)
        self._lr, self._critic_lr = self._step_sizes(critic_only_inputs)
        self._filter = self._conditional(noise_filter, critic_only_inputs, action_dim)
        require(isinstance(pathwise, bool), f"pathwise={pathwise!r}: expected true or false")
        require(score in _SCORES, f"score={score!r} is invalid; valid: {', '.join(_SCORES)}")
        self._history = score == "history" and self._filter is not None
        self._with_pathwise = pathwise and not self._history
        # ∂ζ_i/∂g(s_{i−1}) where a window does not start its episode (score=history, AR(1)
        # and OU); under a moving average the trace C·Z that each step stores (acer_trace).
        restart = self._history and self._restart
        self._history_gain = float(self._filter.C @ self._filter.B) if restart else 0.0
        self._trace = HistoryTrace(self._filter, self._transition, self.n_agents, obs_dim,
                                   hidden, critic_only_inputs) \
            if self._history and not restart else None
        self._state_inputs = slice(obs_dim - critic_only_inputs, obs_dim)
        self.mem = ReplayMemory(self.n_agents, memory, obs_dim, action_dim, self.device,
                                keep_means=self._filter is not None,
                                trace_width=0 if self._trace is None else self._trace.width)
        self._adam = Adam(self.nets.params.shape, self.device) if optimizer == "adam" else None
        sigma = setup.sigma if density_sigma is None else density_sigma
        self._inv_var = 1.0 / sigma**2 if sigma > 0 else 0.0
        self._bound, self._penalty = action_bound, bound_penalty
        self._cap, self._n = int(window), int(batch_windows)
        self._lam_lengths = setup.lam if window_lengths == "geometric" else None
        discount = setup.gamma if window_lengths == "geometric" else setup.gamma * setup.lam
        self._powers = discount ** torch.arange(window, dtype=torch.float64, device=self.device)
        self._b, self._soft = float(truncation), truncation_kind == "soft"
        self._rate, self._credit = float(updates_per_step), 0.0
        self._starts, self._warmup = int(learning_starts), int(actor_warmup_steps)
        self.updates = 0
        self._obs = self._mean = self._hidden = None

    def _step_sizes(self, critic_only_inputs: int) -> tuple[torch.Tensor, torch.Tensor]:
        """Per-weight step sizes: of every weight, and of the critic's alone (the actor's 0).
        The actor's weights from critic-only inputs are set to 0 and get step size 0, so g(s)
        ignores those inputs for good."""
        blind = self._weights_from_last_inputs(critic_only_inputs)
        self.nets.params[:, torch.as_tensor(blind)] = 0.0
        actor, critic_lr = self.nets.actor_mask(), self.setup.critic_lr

        def sizes(actor_lr: float) -> torch.Tensor:
            return torch.tensor(np.where(blind, 0.0, np.where(actor, actor_lr, critic_lr)),
                                dtype=torch.float32, device=self.device)

        return sizes(self.setup.actor_lr), sizes(0.0)

    def _weights_from_last_inputs(self, count: int) -> np.ndarray:
        """(size,) True at the actor's W1 weights from the last `count` inputs."""
        mask = torch.zeros(1, self.nets.size, dtype=torch.bool)
        if count:
            n_in, h = self.nets.layout.n_in, self.nets.layout.n_hidden
            self.nets.named(mask)["w1"][:, n_in - count:, :h] = True
        return mask[0].numpy()

    @property
    def windows_per_update(self) -> int:
        """Windows each agent replays per update."""
        return self._n

    # --- acting and storing -------------------------------------------------------------

    def _tensor(self, a: np.ndarray) -> torch.Tensor:
        return torch.as_tensor(np.asarray(a), dtype=torch.float32, device=self.device)

    def _input(self, obs: np.ndarray) -> torch.Tensor:
        """x̃ = [obs, 1] (B, in + 1): the networks' input (torch_nets)."""
        x = self._tensor(obs)
        return torch.cat([x, torch.ones_like(x[:, :1])], dim=1)

    def act(self, obs: np.ndarray, noise: np.ndarray) -> np.ndarray:
        """Actions g(s) + ξ for every agent: obs (B, obs_dim), noise (B, action_dim)."""
        self._obs = self._input(obs)
        self._mean, _, hidden = self.nets.forward(self._obs[:, None])
        self._mean, self._hidden = self._mean[:, 0], hidden[:, 0, :self.nets.layout.n_hidden]
        return self._mean.cpu().double().numpy() + noise

    def learn(self, action: np.ndarray, reward: np.ndarray, next_obs: np.ndarray,
              terminated: np.ndarray) -> np.ndarray:
        """Store the step, make the replay updates; returns this step's TD errors (B,)."""
        nxt, r = self._input(next_obs), self._tensor(reward)
        term = torch.as_tensor(np.asarray(terminated), device=self.device)
        v = self.nets.forward(torch.stack([self._obs, nxt], dim=1))[1]
        td = r + self.setup.gamma * torch.where(term, 0.0, v[:, 1]) - v[:, 0]
        trace = None if self._trace is None else self._trace.record(self._obs, self._hidden)
        self.mem.add(self._obs, self._tensor(action), self._mean, r, term, nxt, trace)
        self._credit += self._rate
        while self._credit >= 1.0:
            self._credit -= 1.0
            if self.mem.stored >= max(self._starts, 1):
                self._update()
        return td.cpu().double().numpy()

    def start_episodes(self, mask: np.ndarray) -> None:
        """The last stored step of these agents ended an episode: windows stop there."""
        if self.mem.stored:
            self.mem.end_episodes(mask)
        if self._trace is not None:
            self._trace.clear(mask)

    # --- the update ---------------------------------------------------------------------

    def draw_windows(self) -> Windows:
        uniforms = np.stack([rng.random(2 * self._n) for rng in self._rngs])
        return self.mem.windows(uniforms, self._cap, self._lam_lengths)

    def _update(self) -> None:
        win = self.draw_windows()
        D, conditioned = self._correction_terms(win)
        direction = self.ascent(win, D, conditioned)
        lr = self._critic_lr if self.mem.stored <= self._warmup else self._lr
        if self._adam is not None:
            self._adam.step(self.nets.params, direction, lr)
        else:
            self.nets.params.addcmul_(direction, lr)
        self.updates += 1

    def correction(self, win: Windows) -> torch.Tensor:
        """D (B, n) of each window: Σ_k w_k c_k d_k, as in the module docstring."""
        return self._correction_terms(win)[0]

    def _correction_terms(self, win: Windows) -> tuple[torch.Tensor, SimpleNamespace | None]:
        """(D (B, n), and for the conditional density what the actor's direction adds: the
        pathwise part at each window start (B, n, out), and the error of the re-estimated
        start state (`_start_error`, or None); None for the marginal density)."""
        mem, gamma = self.mem, self.setup.gamma
        seen = self.replayed(win)
        v, v_final = seen.v, self.nets.forward(seen.x_final)[1]
        # The step after a slot is the next slot, except after a window's last step.
        v_next = torch.where(win.last, v_final.gather(1, win.window),
                             torch.cat([v[:, 1:], v[:, :1]], dim=1))
        terminal = mem.field(seen.steps, "terminal")
        d = mem.field(seen.steps, "reward") + gamma * torch.where(terminal, 0.0, v_next) - v
        c = self._truncated_products(seen.log_ratio.double() * win.valid, win)
        terms = torch.where(win.valid, self._powers[win.offset] * c * d.double(), 0.0)
        D = torch.zeros(win.start.shape, dtype=torch.float64, device=self.device)
        D = D.scatter_add_(1, win.window, terms).float()
        if self._filter is None:
            return D, None
        pathwise = self._pathwise(win, seen.x, seen.x_final, c.float(), terminal) \
            if self._with_pathwise else None
        return D, SimpleNamespace(pathwise=pathwise, start=seen.start)

    def replayed(self, win: Windows) -> SimpleNamespace:
        """The windows' steps as the current policy sees them: packed `steps` (B, N, ·),
        inputs x (B, N, in + 1) and x_final (B, n, in + 1) after each window's last step,
        V (B, N) at x, and log ρ (B, N) of each slot. Under the conditional density the
        inputs' noise state is that which the current means would have left, from the
        recorded one at the window's start (for AR(1) and OU, from the step before it:
        `start`), and ρ is the ratio of the laws given those states."""
        mem = self.mem
        steps = mem.gather(win.pos)
        x, x_final = mem.field(steps, "x").contiguous(), mem.gather(win.final, next_obs=True)
        start = None
        if self._filter is None:
            mean, v, _ = self.nets.forward(x)
        else:
            # The actor does not read the noise state, so g comes from the recorded inputs and
            # V from the shifted ones: each half of the network once.
            mean = self.nets.actor_mean(x)
            start = self._start_error(win) if self._restart else None
            err, err_final = self._state_errors(win, mem.field(steps, "mean") - mean, start)
            x, x_final = self._shift_state(x, err), self._shift_state(x_final, err_final)
            v = self.nets.value(x)
        diff = mem.field(steps, "action") - mean
        if self._filter is not None:
            diff = diff - torch.einsum("s,bnso->bno", self._filter.C, err)
        log_ratio = 0.5 * self._inv_var * (mem.field(steps, "old_sq") - (diff * diff).sum(-1))
        return SimpleNamespace(steps=steps, x=x, x_final=x_final, v=v, log_ratio=log_ratio,
                               start=start)

    def _truncated_products(self, log_ratio: torch.Tensor, win: Windows) -> torch.Tensor:
        """c (B, N): each slot's product of ratios from its window's start, truncated."""
        running = torch.cumsum(log_ratio, dim=1)
        before = (running - log_ratio).gather(1, win.first_slot)  # Σ over earlier windows
        product = torch.exp(torch.clamp(running - before.gather(1, win.window), max=50.0))
        if self._soft:
            return self._b * torch.tanh(product / self._b)
        return torch.clamp(product, max=self._b)

    def ascent(self, win: Windows, D: torch.Tensor,
               conditioned: SimpleNamespace | None = None) -> torch.Tensor:
        """(B, size): per agent, the minibatch's mean ascent direction of
        D·(log π(a_i|s_i) + V(s_i)) less the bound penalty, over every parameter; under the
        conditional density (`_correction_terms`) at the window's start state, and plus the
        pathwise part along ∂g(s_i)/∂θ."""
        push = self.actor_pushes(win, D, conditioned)
        du = push.score if push.pathwise is None else push.score + push.pathwise
        if push.penalty is not None:
            du = du - push.penalty
        x, hidden, weight = push.x0, push.hidden, push.weight
        if push.before is not None:  # score=history: g(s_{i−1}) too, through the start state
            x, hidden = torch.cat([x, push.before.x], 1), torch.cat([hidden, push.before.hidden], 1)
            du, weight = torch.cat([du, push.before.du], 1), torch.cat(
                [weight, torch.zeros_like(weight)], 1)
        direction = self.nets.direction(x, hidden, du, weight)
        if self._trace is None:
            return direction
        # score=history under a moving average: g before the start, through the stored C·Z
        return self.nets.add_along_trace(self.mem.gather(win.start, trace=True),
                                         self._trace.rows, push.score)

    def actor_pushes(self, win: Windows, D: torch.Tensor,
                     conditioned: SimpleNamespace | None = None) -> SimpleNamespace:
        """The parts of `ascent`'s push on g at each window start (B, n, out), each ÷ n:
        `score` (D times the score), `pathwise` and the bound `penalty` (None where there
        is none); with the starts' inputs `x0`, hidden units and the critic's `weight` D/n,
        as `nets.direction` takes them; and under score=history with AR(1) or OU noise
        `before`, the push on g at the step before each start (`_history_push`; else None;
        under a moving average `ascent` adds the stored trace's part)."""
        steps = self.mem.gather(win.start)
        x0, action0 = self.mem.field(steps, "x").contiguous(), self.mem.field(steps, "action")
        start = None if conditioned is None else conditioned.start
        if start is not None:  # the critic's inputs at the start, as in `replayed`
            x0 = self._shift_state(x0, start)
        g, _, hidden = self.nets.forward(x0)
        weight = D / D.shape[1]
        innovation = action0 - g
        if start is not None:
            innovation = innovation - torch.einsum("s,bnso->bno", self._filter.C, start)
        pathwise = None if conditioned is None or conditioned.pathwise is None else \
            conditioned.pathwise / D.shape[1]
        penalty = None
        if self._bound is not None and self._penalty:
            excess = torch.relu(g.abs() - self._bound) * torch.sign(g)
            penalty = (2 * self._penalty / D.shape[1]) * excess
        score = weight[..., None] * innovation * self._inv_var
        before = self._history_push(win, score) if self._history_gain else None
        return SimpleNamespace(x0=x0, hidden=hidden, weight=weight, pathwise=pathwise,
                               score=score, penalty=penalty, before=before)

    def _history_push(self, win: Windows, score: torch.Tensor) -> SimpleNamespace:
        """score=history: the push on g(s_{i−1}) of the start's score given the episode, the
        start state ξ_{i−1} = a_{i−1} − g(s_{i−1}) recovered under θ (AR(1), OU), with the
        inputs and hidden units of step i − 1 (`direction`'s rows). ∂ζ_i/∂g(s_{i−1}) = C·B
        where the window does not start its episode, so the push is −(C·B) times the start's."""
        before = self.mem.gather((win.start - 1) % self.mem.capacity)
        x = self.mem.field(before, "x").contiguous()
        _, _, hidden = self.nets.forward(x)
        return SimpleNamespace(x=x, hidden=hidden,
                               du=-self._history_gain * score * win.continues[..., None])

    # --- checkpoints --------------------------------------------------------------------

    def snapshot_state(self) -> tuple[dict[str, np.ndarray], dict]:
        arrays, plain = self.mem.state()
        arrays["params"] = self.nets.params.cpu().numpy().copy()
        if self._adam is not None:
            arrays["adam_m"] = self._adam.m.cpu().numpy().copy()
            arrays["adam_v"] = self._adam.v.cpu().numpy().copy()
            plain["adam_t"] = self._adam.t
        if self._trace is not None:
            arrays["history_trace"] = self._trace.state.cpu().numpy().copy()
        plain.update(credit=self._credit, updates=self.updates,
                     rngs=[rng.bit_generator.state for rng in self._rngs])
        return arrays, plain

    def restore_state(self, arrays: dict[str, np.ndarray], plain: dict) -> None:
        self.mem.restore(arrays, plain)
        self.nets.params.copy_(torch.as_tensor(arrays["params"]))
        if self._adam is not None:
            self._adam.m.copy_(torch.as_tensor(arrays["adam_m"]))
            self._adam.v.copy_(torch.as_tensor(arrays["adam_v"]))
            self._adam.t = int(plain["adam_t"])
        if self._trace is not None:
            self._trace.state.copy_(torch.as_tensor(arrays["history_trace"]))
        self._credit, self.updates = float(plain["credit"]), int(plain["updates"])
        for rng, state in zip(self._rngs, plain["rngs"], strict=True):
            rng.bit_generator.state = state
