"""Actor-Critic with Experience Replay (ACER; Wawrzyński 2009, Wawrzyński & Tanwani 2013).

B agents, each with its own replay memory of past steps that keeps the policy mean under
which every action was taken. At each environment step an agent acts, stores the step,
and makes `updates_per_step` updates; each samples a start i from its memory, follows the
stored trajectory for up to `window` steps (not past an episode's end), and forms

    ρ_j = min(π_θ(a_j|s_j) / π_old(a_j|s_j), b)          truncated density ratios
    d_j = r_j + γ V(s_{j+1}) [not past a terminal] − V(s_j)
    D_i = Σ_k (γλ)^k (Π_{j=i+1}^{i+k} ρ_j) d_{i+k}
    θ ← θ + β^θ ρ_i D_i ∇_θ log π_θ(a_i|s_i),   w ← w + β^v ρ_i D_i ∇_w V(s_i)

(ρ_i in the update may have its own bound, `start_truncation`; by default b as the traces.)

`optimizer=adam` replaces the plain steps β ρ_i D_i ∇ by Adam's (Kingma & Ba 2015) on the
same ascent directions, per agent and parameter: each weight moves by about β times the
sign-consistency of its recent directions, whatever their scale. The paper's ref. [5]
computes its step sizes autonomously; with plain steps the right β depends on 1/σ² and the
reward scale (README: what one step moves on the gait walker).

The density is N(g(s), σ²I) whatever the noise process (paper Sec. III-B). For
autocorrelated noise this is the marginal law of each action: it ignores that ξ_t is
correlated with ξ_{t−1}, …, so the ratios treat consecutive actions of a stored trajectory
as independent draws, as the paper does; and that s_t already shows the effect of ξ_{t−1},
which shares M − 1 of its terms with ξ_t, so a critic V(s) errs in ways correlated with ξ_t
(README: Algorithms). `algo.condition_on_noise` (`..conditioning`) gives the critic the
noise's state and the density ξ_t's law given it, through the two constructor options
below; the learner itself is unchanged.
"""

from __future__ import annotations

import numpy as np

from ..timescale import Setup
from .mlp import ActorCriticNets, Layout, init_params

_OUT_SCALE = 0.1  # output weights ~ U(±0.1/√H): the critic's, and the actor's by default


class _Uniforms:
    """U[0, 1) draws, one stream per agent, fetched in blocks (all agents draw together)."""

    def __init__(self, rngs: list[np.random.Generator], block: int = 1024):
        self._rngs, self._block = rngs, block
        self._buf = np.empty((len(rngs), block))
        self._pos = block

    def next(self) -> np.ndarray:
        if self._pos == self._block:
            for k, rng in enumerate(self._rngs):
                self._buf[k] = rng.random(self._block)
            self._pos = 0
        self._pos += 1
        return self._buf[:, self._pos - 1]


_OPTIMIZERS = ("sgd", "adam")


class _Adam:
    """Adam's normalised directions m̂ / (√v̂ + ε), one moment pair per agent and parameter."""

    def __init__(self, shape: tuple[int, int], beta1: float = 0.9, beta2: float = 0.999,
                 eps: float = 1e-8):
        self.m, self.v = np.zeros(shape), np.zeros(shape)
        self.t = 0
        self._b1, self._b2, self._eps = beta1, beta2, eps

    def normalised(self, direction: np.ndarray) -> np.ndarray:
        self.t += 1
        self.m *= self._b1
        self.m += (1 - self._b1) * direction
        self.v *= self._b2
        self.v += (1 - self._b2) * direction * direction
        m_hat = self.m / (1 - self._b1**self.t)
        v_hat = self.v / (1 - self._b2**self.t)
        return m_hat / (np.sqrt(v_hat) + self._eps)


def _actor_weights_from_last_inputs(layout: Layout, count: int) -> np.ndarray:
    """(size,) True at the actor's W1 weights from the last `count` inputs."""
    mask = np.zeros((1, layout.size), bool)
    if count:
        layout.views(mask)[0][0, layout.n_in - count:, : layout.n_hidden] = True
    return mask[0]


class BatchedACER:
    """B agents' actor g(s; θ) and critic V(s; w), learning from their own replay memories."""

    def __init__(self, obs_dim: int, action_dim: int, setup: Setup,
                 rngs: list[np.random.Generator], hidden: int = 40,
                 action_bound: float | None = None, memory: int = 100_000, window: int = 10,
                 truncation: float = 5.0, updates_per_step: int = 1, squash_mean: bool = False,
                 pullback: float = 1.0, actor_out_init: float = _OUT_SCALE,
                 actor_warmup_steps: int = 0, start_truncation: float | None = None,
                 optimizer: str = "sgd", critic_only_inputs: int = 0,
                 density_sigma: float | None = None):
        """critic_only_inputs: the last n of obs_dim inputs feed only the critic (the actor's
        weights from them stay 0); density_sigma: the std of the density N(g(s), ·) in the
        ratios and the score, σ by default (both set by the runner for
        `condition_on_noise`)."""
        if squash_mean:
            raise ValueError("acer keeps the mean linear: squash_mean=true is not supported")
        if setup.actor_lr is None or setup.critic_lr is None:
            raise ValueError("acer needs actor_lr and critic_lr (the task gives none)")
        if memory < window or window < 1 or truncation <= 0 or updates_per_step < 0:
            raise ValueError(f"memory={memory}, window={window}, truncation={truncation}, "
                             f"updates_per_step={updates_per_step}: expected memory ≥ window "
                             "≥ 1, truncation > 0, updates_per_step ≥ 0")
        start_truncation = truncation if start_truncation is None else start_truncation
        if start_truncation <= 0:
            raise ValueError(f"start_truncation={start_truncation}: expected > 0")
        if actor_out_init < 0 or actor_warmup_steps < 0:
            raise ValueError(f"actor_out_init={actor_out_init}, actor_warmup_steps="
                             f"{actor_warmup_steps}: expected both ≥ 0")
        if optimizer not in _OPTIMIZERS:
            raise ValueError(f"optimizer={optimizer!r} is invalid; valid: {', '.join(_OPTIMIZERS)}")
        self.setup, self.n_agents = setup, len(rngs)
        init_rngs, sample_rngs = zip(*(rng.spawn(2) for rng in rngs), strict=True)
        layout = Layout(obs_dim, hidden, action_dim)
        params = init_params(layout, list(init_rngs), out_scale=_OUT_SCALE)
        # The actor's output weights as drawn, rescaled to ±actor_out_init/√H (the same draws
        # whatever the scale; ×1 by default): 0 gives g(s) = 0 exactly, no correction of a
        # reference gait at the start.
        if actor_out_init != _OUT_SCALE:
            layout.views(params)[2][...] *= actor_out_init / _OUT_SCALE
        if not 0 <= critic_only_inputs <= obs_dim:
            raise ValueError(f"critic_only_inputs={critic_only_inputs}: expected 0 … {obs_dim}")
        blind = _actor_weights_from_last_inputs(layout, critic_only_inputs)
        params[:, blind] = 0.0  # g(s) ignores those inputs, and no step ever changes that
        self.nets = ActorCriticNets(layout, params)
        actor = layout.actor_mask() & ~blind
        self._step_size = np.where(actor, setup.actor_lr, np.where(blind, 0.0, setup.critic_lr))
        self._critic_step = np.where(layout.actor_mask(), 0.0, setup.critic_lr)
        self._warmup, self.steps_stored = int(actor_warmup_steps), 0
        sigma = setup.sigma if density_sigma is None else density_sigma
        self._inv_var = 1.0 / sigma**2 if sigma > 0 else 0.0
        self._bound, self._K, self._b = action_bound, window, truncation
        self._b0 = start_truncation
        self._pullback = pullback
        self._pullback_step = pullback * np.where(actor, setup.actor_lr, 0.0)
        self._updates = updates_per_step
        self._adam = _Adam(params.shape) if optimizer == "adam" else None
        self._uniform = _Uniforms(list(sample_rngs))
        n, cap = self.n_agents, memory
        self.mem = {"obs": np.zeros((n, cap, obs_dim)), "next_obs": np.zeros((n, cap, obs_dim)),
                    "action": np.zeros((n, cap, action_dim)),
                    "mean": np.zeros((n, cap, action_dim)), "reward": np.zeros((n, cap)),
                    "terminal": np.zeros((n, cap), bool), "end": np.zeros((n, cap), bool)}
        self.head = self.size = 0  # all agents store one step per step: one ring position
        self._rows = np.arange(n)[:, None]
        self._offsets = np.arange(window)
        self._obs = self._mean = self._value = None

    def act(self, obs: np.ndarray, noise: np.ndarray) -> np.ndarray:
        """Actions g(s) + ξ for every agent: obs (B, obs_dim), noise (B, action_dim)."""
        self._mean, self._value, _ = self.nets.forward(obs)
        self._obs = obs
        return self._mean + noise

    def learn(self, action: np.ndarray, reward: np.ndarray, next_obs: np.ndarray,
              terminated: np.ndarray) -> np.ndarray:
        """Store the step, make the replay updates; returns this step's TD errors (B,)."""
        td = (reward + self.setup.gamma * np.where(terminated, 0.0, self.nets.value(next_obs))
              - self._value)
        m, h = self.mem, self.head
        m["obs"][:, h], m["next_obs"][:, h], m["action"][:, h] = self._obs, next_obs, action
        m["mean"][:, h], m["reward"][:, h], m["terminal"][:, h] = self._mean, reward, terminated
        m["end"][:, h] = terminated
        self.steps_stored += 1
        capacity = m["reward"].shape[1]
        self.head, self.size = (h + 1) % capacity, min(self.size + 1, capacity)
        for _ in range(self._updates):
            self._update()
        return td

    def start_episodes(self, mask: np.ndarray) -> None:
        """The last stored step of these agents ended an episode: windows stop there."""
        if self.size:
            self.mem["end"][mask, (self.head - 1) % self.mem["end"].shape[1]] = True

    def _window(self) -> tuple[np.ndarray, np.ndarray]:
        """Per agent a random stored start and its window: indices (B, K), alive mask (B, K)."""
        capacity = self.mem["end"].shape[1]
        start = np.minimum((self._uniform.next() * self.size).astype(int), self.size - 1)
        steps = start[:, None] + self._offsets
        idx = (self.head - self.size + steps) % capacity
        ended = self.mem["end"][self._rows, idx]
        # Step j is used if it exists and no earlier step of the window ended an episode.
        before = np.concatenate([np.zeros((self.n_agents, 1), bool), ended[:, :-1]], axis=1)
        alive = (steps < self.size) & (np.cumsum(before, axis=1) == 0)
        return idx, alive

    def _update(self) -> None:
        if self.size == 0:
            return
        scale, obs0, hidden0, g0, action0 = self.correction(*self._window())
        grad = self.nets.gradient(obs0, hidden0, (action0 - g0) * self._inv_var)
        # During the warm-up (the first actor_warmup_steps steps) only the critic learns.
        warming_up = self.steps_stored <= self._warmup
        step_size = self._critic_step if warming_up else self._step_size
        if self._adam is None:  # this order of products keeps plain steps' numbers as before
            self.nets.params += scale[:, None] * (step_size * grad)
        else:
            self.nets.params += step_size * self._adam.normalised(scale[:, None] * grad)
        if self._bound is not None and self._pullback and not warming_up:
            self.nets.pull_back(obs0, hidden0, g0, self._bound, self._pullback_step)

    def correction(self, idx: np.ndarray, alive: np.ndarray):
        """ρ_i D_i (B,) for windows idx (B, K), and the start's obs, hidden, mean, action."""
        m, K, gl = self.mem, self._K, self.setup.gamma * self.setup.lam
        obs, nxt = m["obs"][self._rows, idx], m["next_obs"][self._rows, idx]
        mean, value, hidden = self.nets.forward_many(np.concatenate([obs, nxt], axis=1))
        g, v, v_next = mean[:, :K], value[:, :K], value[:, K:]
        action = m["action"][self._rows, idx]
        log_ratio = 0.5 * self._inv_var * (((action - m["mean"][self._rows, idx]) ** 2).sum(-1)
                                           - ((action - g) ** 2).sum(-1))
        ratio = np.exp(np.minimum(log_ratio, 50.0))
        rho = np.minimum(ratio, self._b)
        d = (m["reward"][self._rows, idx]
             + self.setup.gamma * np.where(m["terminal"][self._rows, idx], 0.0, v_next) - v)
        weights = np.concatenate([np.ones((self.n_agents, 1)), gl * rho[:, 1:]], axis=1)
        D = (np.cumprod(weights, axis=1) * alive * d).sum(axis=1)
        return (np.minimum(ratio[:, 0], self._b0) * D, obs[:, 0], hidden[:, 0], g[:, 0],
                action[:, 0])
