"""The classic actor-critic with eligibility traces (paper Sec. V-C; Wawrzyński 2009).

For B independent agents at once (one per seed), at every step:

    TD error     d = r + γ V(s') [not past a terminal state] − V(s)
    critic       e_v ← γλ e_v + ∇_w V(s);                 w ← w + β^v d e_v
    actor        e_θ ← γλ e_θ + ∇_θ log N(a; g(s), σ²I);   θ ← θ + β^θ d e_θ

with ∇_θ log N(a; g, σ²I) = Σ_j (a_j − g_j)/σ² ∇_θ g_j. The policy density is the marginal
N(g(s), σ²I) whatever the noise process (paper Sec. III-B), so every noise kind plugs in
unchanged. Traces restart at every episode start.

`algo.density=conditional` (`algos.conditioning`, docs/conditional.md): the last inputs are the
noise's state, read by the critic only; the density is the action's law given that state,
and the actor also follows the pathwise term γ ∂V(s', z')/∂g, since the next noise state z'
moves with the policy mean. With `score=history` it takes instead the score of the action
given the episode's history, the noise state as the current weights recover it from the
episode's actions: exact without the critic's slope, and no pathwise term.
"""

from __future__ import annotations

import numpy as np

from acnoise_cli.algos import mlp_kernels as kernels
from acnoise_cli.algos.mlp import ActorCriticNets, Layout, f64, init_params
from acnoise_cli.core.checks import require
from acnoise_cli.core.noise import StateFilter
from acnoise_cli.core.timescale import Setup

SCORES = ("state", "history")


class BatchedActorCritic:
    """B agents' actor g(s; θ) and critic V(s; w), learning online from their own steps."""

    def __init__(self, obs_dim: int, action_dim: int, setup: Setup,
                 rngs: list[np.random.Generator], hidden: int = 40,
                 action_bound: float | None = None, squash_mean: bool = False,
                 pullback: float = 1.0, critic_only_inputs: int = 0,
                 density_sigma: float | None = None, noise_filter: StateFilter | None = None,
                 pathwise: bool = True, score: str = "state", device: str = "cpu"):
        if device != "cpu":  # a compiled CPU loop: one 40-unit net per step gains nothing on a GPU
            raise ValueError(f"device={device}: the classic actor-critic runs on the cpu only; "
                             "valid: cpu (algo=acer runs on cuda too)")
        if setup.actor_lr is None or setup.critic_lr is None:
            raise ValueError("actor_critic needs actor_lr and critic_lr (the task gives none)")
        self.setup = setup
        self.n_agents = len(rngs)
        layout = Layout(obs_dim, hidden, action_dim)
        # Small output weights: the first policy is close to g ≡ 0 and V ≡ 0.
        self.nets = ActorCriticNets(layout, init_params(layout, list(rngs), out_scale=0.1))
        self.trace = np.zeros_like(self.nets.params)
        # The actor never reads the critic-only inputs: those weights are 0 and never move.
        blind = np.zeros((1, layout.size), bool)
        layout.views(blind)[0][:, obs_dim - critic_only_inputs:, :hidden] = True
        blind = blind[0]
        self.nets.params[:, blind] = 0.0
        actor = layout.actor_mask() & ~blind
        # Actor and critic share one flat row; each parameter gets its own step size.
        self._step_size = np.where(actor, setup.actor_lr, np.where(blind, 0.0, setup.critic_lr))
        self._actor_step = np.where(actor, setup.actor_lr, 0.0)
        self._decay = setup.gamma * setup.lam
        sigma = setup.sigma if density_sigma is None else density_sigma
        self._inv_var = 1.0 / sigma**2 if sigma > 0 else 0.0
        self._filter = noise_filter if noise_filter is not None and noise_filter.size else None
        require(isinstance(pathwise, bool), f"pathwise={pathwise!r}: expected true or false")
        require(score in SCORES, f"score={score!r} is invalid; valid: {', '.join(SCORES)}")
        # The history score needs no pathwise term: it carries g's effect on the state itself.
        self._history = score == "history" and self._filter is not None
        self._with_pathwise = pathwise and not self._history  # False alone: an ablation
        self._state_inputs = slice(obs_dim - critic_only_inputs, obs_dim)
        # Z = ∂z/∂θ on the actor's weights that move (not those from the noise state).
        self._moving = np.flatnonzero(self._actor_step > 0)
        self._z_grad = np.zeros((self.n_agents, self._filter.size if self._history else 0,
                                 action_dim, len(self._moving)))
        self._extra = np.zeros((self.n_agents, layout.size if self._history else 0))
        self._history_constants = self._build_history_constants()
        # Beyond the actuator range every action clips to the same force, the log-density
        # gradient carries no signal, and the actor can drift there for good (seen: agents
        # that push off the track every episode). Two remedies: squash_mean, g = b·tanh(z/b)
        # (but its gradient vanishes once saturated, another trap), or, by default, a linear
        # g with a pull-back step −pullback·β^θ·∇½‖g − clip(g)‖² whenever g leaves [−b, b].
        self._bound = action_bound
        self._squash = squash_mean and action_bound is not None
        self._pullback = pullback if action_bound is not None and not self._squash else 0.0
        self._pullback_step = self._pullback * self._actor_step
        self._obs = self._hidden = self._mean = self._value = self._squash_slope = None
        self._unit_slope = np.ones((self.n_agents, action_dim))

    def act(self, obs: np.ndarray, noise: np.ndarray) -> np.ndarray:
        """Actions g(s) + ξ for every agent: obs (B, obs_dim), noise (B, action_dim)."""
        raw, self._value, self._hidden = self.nets.forward(obs)
        if not self._squash:
            self._mean = raw
        else:
            squashed = np.tanh(raw / self._bound)
            self._mean = self._bound * squashed
            self._squash_slope = 1.0 - squashed * squashed
        self._obs = obs
        return self._mean + noise

    def learn(self, action: np.ndarray, reward: np.ndarray, next_obs: np.ndarray,
              terminated: np.ndarray) -> np.ndarray:
        """One update from (s, a, r, s') of the last `act`; returns the TD errors (B,)."""
        td = np.empty(self.n_agents)
        slope = self._unit_slope if self._squash_slope is None else self._squash_slope
        hidden_next = self.nets.critic_hidden(next_obs)  # for V(s') and the pathwise term
        pathwise = None if self._filter is None or not self._with_pathwise else \
            self.nets.gradient(self._obs, self._hidden,
                               self._pathwise(hidden_next, terminated) * slope).copy()
        gamma, decay, inv_var, step_size, bound, pullback_step = self.update_constants()
        if self._history:
            kernels.history_score_rows(
                self.nets.params, f64(self._obs), self._hidden, f64(action) - self._mean,
                inv_var, f64(slope), *self.history_constants(), *self.nets.dims, self._extra)
        kernels.actor_critic_update(
            self.nets.params, self.trace, self.nets.grad, f64(self._obs), self._hidden,
            self._mean, self._value, f64(action), f64(reward),
            self.nets.critic_value(hidden_next),
            np.ascontiguousarray(terminated, dtype=np.bool_), gamma, decay, inv_var, slope,
            step_size, bound, pullback_step, *self.nets.dims, self._extra, td)
        if pathwise is not None:  # the actor's part of it only
            self.nets.params += self._actor_step * pathwise
        return td

    def _pathwise(self, hidden_next: np.ndarray, terminated: np.ndarray) -> np.ndarray:
        """(B, out): γ ∂V(s', z')/∂g at the step just taken, from the critic's hidden units
        at s' (B, 1, H). The next noise state z' = A z + B (a − g(s) − C z) moves with the
        mean: ∂z'/∂g = −B."""
        first, b_vec, weight, _ = self.pathwise_constants()
        hidden_c = hidden_next[:, 0]
        du = np.empty((self.n_agents, self.nets.layout.n_out))
        kernels.state_slope_rows(self.nets.params, hidden_c, *self.nets.dims, first, b_vec,
                                 weight * ~np.asarray(terminated, bool), du)
        return du

    def pathwise_constants(self) -> tuple[int, np.ndarray, float, np.ndarray]:
        """(first noise-state input, B (S,), γ ÷ the state's scale, actor step per
        parameter): the pathwise term's fixed inputs, for this class and `fused_loop`.
        B is empty under the marginal density (no term; `fused_loop` reads the density from
        it), the weight 0 with pathwise=False."""
        if self._filter is None:
            return self.nets.layout.n_in, np.zeros(0), 0.0, self._actor_step
        weight = self.setup.gamma / self._filter.scale if self._with_pathwise else 0.0
        return (self._state_inputs.start, np.ascontiguousarray(self._filter.B, dtype=float),
                weight, self._actor_step)

    def history_constants(self) -> tuple[np.ndarray, ...]:
        """(Z (B, S, out, R), source, coef, B, C (S,), the R moving actor weights' indices):
        history_score_row's state and fixed inputs, for this class and `fused_loop`. S = 0
        unless score=history under the conditional density."""
        return self._history_constants

    def _build_history_constants(self) -> tuple[np.ndarray, ...]:
        if not self._history:
            empty = np.zeros(0)
            return (self._z_grad, np.zeros(0, np.int64), empty, empty, empty, self._moving)
        f = self._filter
        source, coef = f.sparse_transition()
        return (self._z_grad, np.ascontiguousarray(source, dtype=np.int64), f64(coef),
                f64(f.B), f64(f.C), self._moving)

    def update_constants(self) -> tuple[float, float, float, np.ndarray, float, np.ndarray]:
        """(γ, γλ, 1/σ², step size per parameter, pull-back bound (≤ 0: off), pull-back
        step per parameter): the update's fixed inputs, for this class and `fused_loop`."""
        bound = self._bound if self._pullback else -1.0
        return (self.setup.gamma, self._decay, self._inv_var, self._step_size, bound,
                self._pullback_step)

    @property
    def squashed(self) -> bool:
        """True when the mean is squashed, g = b·tanh(z/b), rather than linear."""
        return self._squash

    def start_episodes(self, mask: np.ndarray) -> None:
        """Clear the traces of agents whose next step starts a new episode (the noise state
        they start from is given, so its gradient too)."""
        self.trace[mask] = 0.0
        self._z_grad[mask] = 0.0

    def state(self) -> dict[str, np.ndarray]:
        """Everything that determines future numbers, as plain arrays (for checkpoints)."""
        arrays = {"params": self.nets.params, "trace": self.trace}
        if self._history:
            arrays["state_gradient"] = self._z_grad
        return arrays

    def load_state(self, state: dict[str, np.ndarray]) -> None:
        for key, target in self.state().items():
            target[...] = state[key]
