"""`algo.density=conditional`: the noise's state-space law against the processes themselves,
ACER's window densities against brute-force Gaussians (the MA(M) band and ACERAC's AR(1)
covariance), the pathwise term against finite differences, and both learners end to end."""

import numpy as np
import pytest
import torch
from scipy import stats

from acnoise_cli.algos import mlp_kernels as kernels
from acnoise_cli.algos.acer import BatchedACER
from acnoise_cli.algos.actor_critic import BatchedActorCritic
from acnoise_cli.algos.conditioning import NoiseConditioning
from acnoise_cli.config.compose import compose_config
from acnoise_cli.config.effective import effective_setup
from acnoise_cli.config.specs import resolve
from acnoise_cli.core.noise import make_noise
from acnoise_cli.core.timescale import Setup
from acnoise_cli.train.jobs import run_batch

NOISES = [("moving_average", {"M": 3}), ("moving_average", {"M": 5}),
          ("ar1", {"alpha": 0.6}), ("ou", {"theta": 4.0, "dt": 0.05})]
ENV_DIM, ACTION_DIM, SIGMA = 2, 2, 0.7


def process(kind, params, rows=2, seed=0):
    return make_noise(kind, SIGMA, (rows, ACTION_DIM),
                      [np.random.default_rng(seed + k) for k in range(rows)], **params)


@pytest.mark.parametrize(("kind", "params"), NOISES)
def test_the_state_filter_moves_as_the_process_does(kind, params):
    """ξ_t = C·z_t + ζ_t and z_{t+1} = A z_t + B ζ_t, z the features × scale; ζ_t has the
    fresh std."""
    noise = process(kind, params)
    f = noise.state_filter()
    zetas = []
    for _ in range(400):
        features, predicted = noise.state()
        z = features.reshape(2, f.size, ACTION_DIM) * f.scale
        np.testing.assert_allclose(predicted, np.einsum("s,bso->bo", f.C, z), atol=1e-12)
        zeta = noise.sample() - predicted
        after = noise.state()[0].reshape(2, f.size, ACTION_DIM) * f.scale
        expected = np.einsum("st,bto->bso", f.A, z) + f.B[:, None] * zeta[:, None]
        np.testing.assert_allclose(after, expected, atol=1e-12)
        zetas.append(zeta)
    # 1600 draws: the std's relative standard error is ~1.8 %; 4.5 of them
    assert np.std(zetas) == pytest.approx(noise.fresh_std(), rel=0.08)


def conditional_agent(kind, params, steps=80, moved=0.2, **options):
    """A conditional ACER agent whose memory holds `steps` steps of random states under
    `kind` noise (episodes end now and then, as the noise restarts), and whose policy has
    moved on since (by N(0, moved²) per weight; 0: on-policy). Returns (agent, noise
    filter)."""
    rng = np.random.default_rng(3)
    noise = process(kind, params)
    view = NoiseConditioning(noise)
    setup = Setup(dt=0.1, gamma=0.9, lam=0.8, sigma=SIGMA, actor_lr=0.01, critic_lr=0.01)
    options = {"hidden": 5, "memory": 128, "window": 7, "updates_per_step": 0,
               "batch_windows": 24, "truncation": 1e6, **options}
    agent = BatchedACER(ENV_DIM + view.extra_inputs, ACTION_DIM, setup,
                        [np.random.default_rng(10 + k) for k in range(2)],
                        **options, **view.agent_options())
    obs = rng.normal(size=(2, ENV_DIM))
    for t in range(steps):
        inputs, predicted = view.inputs(obs)
        action = agent.act(inputs, noise.sample())
        obs = rng.normal(size=(2, ENV_DIM))
        agent.learn(action - predicted, rng.normal(size=2), view.inputs(obs)[0],
                    rng.random(2) < 0.03)
        if t in (25, 60):
            done = np.ones(2, bool)
            noise.reset(done)
            agent.start_episodes(done)
    blind = agent.nets.params == 0  # the heads' zero blocks and the actor's state weights
    shift = moved * torch.randn(agent.nets.params.shape, generator=torch.Generator().manual_seed(4))
    agent.nets.params += shift * ~blind
    return agent, noise.state_filter()


def brute_force_log_ratio(agent, f, k, start, length, continues):
    """log p_θ − log p_old of one window's actions given the noise state at its start, from
    the joint Gaussian of the window's noise written out in full. The state is the recorded
    one for MA(M); for AR(1), under θ it is ξ_{i−1} = a_{i−1} − g_θ(s_{i−1}) when the step
    before is of the same episode (ACERAC's re-estimation), and the recorded one under the
    behaviour policy."""
    mem, sigma = agent.mem, SIGMA
    cols, pos = mem.columns, [(start + j) % mem.capacity for j in range(length)]
    rows = mem.steps[k, pos].double()
    x = rows[:, cols["x"]]
    features = x[:, ENV_DIM:-1].numpy().reshape(length, f.size, ACTION_DIM) * f.scale
    own, old = rows[:, cols["action"]].numpy(), rows[:, cols["mean"]].numpy()
    action = own + np.einsum("s,tso->to", f.C, features)  # what the robot did
    z0 = features[0]
    lags = np.subtract.outer(np.arange(length), np.arange(length))
    if f.size and np.allclose(f.C, 1):  # MA(M), M = S + 1; z0 oldest first
        q = f.scale**2
        band = ((lags >= 0) & (lags <= f.size)).astype(float)
        cov = q * band @ band.T
        known = np.array([sum((z0[f.size + t - j] for j in range(t + 1, f.size + 1)),
                              np.zeros(ACTION_DIM)) for t in range(length)])
        known_now = known
    else:  # AR(1): ACERAC's Λ[i, j] = α^|i−j| − α^(i+j+2), times σ²
        alpha = float(f.A[0, 0])
        t = np.arange(length)
        cov = sigma**2 * (alpha ** np.abs(lags) - alpha ** np.add.outer(t, t + 2))
        known = alpha ** (t + 1)[:, None] * z0[0][None]
        z0_now = z0[0]
        if continues:
            row = mem.steps[k, (start - 1) % mem.capacity].double()
            x_before = row[cols["x"]]
            feat = x_before[ENV_DIM:-1].numpy().reshape(f.size, ACTION_DIM) * f.scale
            before = row[cols["action"]].numpy() + np.einsum("s,so->o", f.C, feat)
            z0_now = before - forward(agent, x_before[None])[k, 0]
        known_now = alpha ** (t + 1)[:, None] * z0_now[None]
    current = forward(agent, x)[k]

    def log_p(mean, shift):
        return sum(stats.multivariate_normal(shift[:, d], cov).logpdf(action[:, d] - mean[:, d])
                   for d in range(ACTION_DIM))

    return log_p(current, known_now) - log_p(old, known)


def forward(agent, x):
    """g at inputs x (T, in + 1) for every agent, as float64 (agents, T, out)."""
    return agent.nets.forward(x.float()[None].expand(agent.n_agents, -1, -1).contiguous()
                              )[0].double().numpy()


@pytest.mark.parametrize(("kind", "params"), NOISES)
def test_window_density_ratios_are_those_of_the_joint_gaussian(kind, params):
    agent, f = conditional_agent(kind, params)
    win = agent.draw_windows()
    seen = agent.replayed(win)
    per_window = torch.zeros(win.start.shape, dtype=torch.float64).scatter_add_(
        1, win.window, seen.log_ratio.double() * win.valid)
    checked = 0
    for k in range(2):
        for w in range(win.start.shape[1]):
            length = int(win.lengths[k, w])
            expected = brute_force_log_ratio(agent, f, k, int(win.start[k, w]), length,
                                             bool(win.continues[k, w]))
            assert float(per_window[k, w]) == pytest.approx(expected, rel=1e-3, abs=1e-3)
            checked += length > 1
    assert checked > 10  # windows of several steps, where the state moves within the window


def test_the_pathwise_term_is_the_critics_slope_along_the_next_noise_state():
    agent, f = conditional_agent("moving_average", {"M": 3})
    win = agent.draw_windows()
    seen = agent.replayed(win)
    ones = torch.ones(win.valid.shape)
    alive = torch.zeros(win.valid.shape, dtype=torch.bool)
    path = agent._pathwise(win, seen.x, seen.x_final, ones, alive)
    k, w = 0, int(np.argmax(win.lengths[0] >= 2))
    x_next = seen.x[k, int(win.first_slot[k, w]) + 1].double()
    v = lambda x: float(agent.nets.forward(  # noqa: E731
        x.float()[None, None].expand(2, 1, -1).contiguous())[1][k, 0])
    h = 1e-2
    for d in range(ACTION_DIM):
        shift = torch.zeros_like(x_next)
        # g up by h: ζ_t, the newest state component, down by h (in feature units ÷ scale)
        shift[ENV_DIM + (f.size - 1) * ACTION_DIM + d] = -h / f.scale
        slope = (v(x_next + shift) - v(x_next - shift)) / (2 * h)
        assert float(path[k, w, d]) == pytest.approx(agent.setup.gamma * slope, rel=2e-2,
                                                     abs=1e-4)


def test_value_input_gradient_matches_autograd():
    agent, _ = conditional_agent("ar1", {"alpha": 0.6}, steps=10)
    x = torch.randn(2, 5, agent.nets.layout.n_in + 1)
    x[..., -1] = 1.0
    x.requires_grad_(True)
    agent.nets.forward(x)[1].sum().backward()
    torch.testing.assert_close(agent.nets.value_input_gradient(x.detach()), x.grad,
                               rtol=1e-4, atol=1e-6)


def test_each_half_of_the_network_alone_gives_what_the_whole_forward_gives():
    agent, _ = conditional_agent("ar1", {"alpha": 0.6}, steps=10)
    x = torch.randn(2, 7, agent.nets.layout.n_in + 1)
    x[..., -1] = 1.0
    g, v, _ = agent.nets.forward(x)
    torch.testing.assert_close(agent.nets.actor_mean(x), g, rtol=1e-6, atol=1e-7)
    torch.testing.assert_close(agent.nets.value(x), v, rtol=1e-6, atol=1e-7)


def trained(algo, density, policy, episodes=3):
    cfg = compose_config([f"algo={algo}", "dt=0.1", f"algo.density={density}", *policy,
                          *(["algo.memory=500", "algo.learning_starts=20",
                             "algo.batch_windows=8"] if algo == "acer" else [])])
    return run_batch(resolve(cfg), [0, 1], episodes)


@pytest.mark.parametrize("algo", ["acer", "actor_critic"])
def test_white_noise_is_unchanged_bit_for_bit(algo):
    plain = trained(algo, "marginal", ["policy=white"])
    conditional = trained(algo, "conditional", ["policy=white"])
    assert plain.returns == conditional.returns


@pytest.mark.parametrize("algo", ["acer", "actor_critic"])
@pytest.mark.parametrize("policy", [["policy=autocorrelated", "policy.M=3"],
                                    ["policy=ar1"], ["policy=ou"]])
def test_both_learners_train_under_the_conditional_density(algo, policy):
    out = trained(algo, "conditional", policy)
    assert out.status == ["finished", "finished"]
    assert all(len(r) == 3 and np.isfinite(r).all() for r in out.returns)
    assert out.returns != trained(algo, "marginal", policy).returns


@pytest.mark.parametrize("algo", ["acer", "actor_critic"])
def test_pathwise_false_drops_only_the_pathwise_term(algo):
    """The ablation changes a conditional run (the term is not 0 there), and nothing where the
    term does not exist (white noise has no state)."""
    noisy = ["policy=autocorrelated", "policy.M=3"]
    assert trained(algo, "conditional", [*noisy, "algo.pathwise=false"]).returns != \
        trained(algo, "conditional", noisy).returns
    assert trained(algo, "conditional", ["policy=white", "algo.pathwise=false"]).returns == \
        trained(algo, "marginal", ["policy=white"]).returns


def test_the_actor_critic_never_reads_the_noise_state():
    from acnoise_cli.train.trainer import BatchTrainer

    cfg = compose_config(["dt=0.1", "algo.density=conditional", "policy=autocorrelated",
                          "policy.M=3"])
    trainer = BatchTrainer(resolve(cfg), [0, 1], episodes=2)
    for _ in range(300):
        trainer.step()
    agent = trainer.agent
    assert isinstance(agent, BatchedActorCritic)
    w1 = agent.nets.layout.views(agent.nets.params)[0]
    env_dim, h = trainer.env.obs_dim, agent.nets.layout.n_hidden
    assert (w1[:, env_dim:, :h] == 0).all() and (w1[:, env_dim:, h:] != 0).all()
    assert agent._inv_var == pytest.approx(3 / effective_setup(cfg).setup.sigma ** 2)


def test_pink_noise_is_refused_with_the_reason():
    from acnoise_cli.core.errors import UserError

    with pytest.raises(UserError, match="no finite state"):
        trained("acer", "conditional", ["policy=pink"])


def test_an_unknown_density_is_one_clear_error():
    from acnoise_cli.core.errors import UserError

    with pytest.raises(UserError, match="algo.density='joint' is invalid; valid: marginal"):
        trained("acer", "joint", ["policy=white"])


def test_a_seed_alone_equals_the_same_seed_in_a_batch_bit_for_bit():
    cfg = compose_config(["algo=acer", "dt=0.1", "algo.memory=500", "algo.learning_starts=50",
                          "algo.batch_windows=8", "algo.density=conditional",
                          "policy=autocorrelated", "policy.M=3"])
    spec = resolve(cfg)
    batch = run_batch(spec, list(range(6)), episodes=2)
    alone = run_batch(spec, [5], episodes=2)
    assert batch.returns[5] == alone.returns[0] and batch.returns[4] != batch.returns[5]


@pytest.mark.parametrize(("kind", "params"), NOISES)
def test_the_compiled_and_the_stepwise_state_recursions_agree(kind, params):
    """The CPU runs the window recursion compiled; other devices, as torch steps."""
    agent, _ = conditional_agent(kind, params)
    win = agent.draw_windows()
    b, n = win.start.shape
    steps = int(win.lengths.max())
    dense = torch.randn(b * n, steps + 1, ACTION_DIM, generator=torch.Generator().manual_seed(5))
    compiled = torch.zeros(b * n, steps + 1, agent._filter.size, ACTION_DIM)
    from acnoise_cli.algos.acer_conditional import _window_state_errors

    f, (source, coef) = agent._filter, agent._transition
    _window_state_errors(dense.numpy(), win.lengths.ravel(), source.numpy(), coef.numpy(),
                         f.B.numpy(), f.C.numpy(), compiled.numpy())
    stepwise = agent._state_errors_stepwise(dense, win.lengths.ravel())
    torch.testing.assert_close(compiled, stepwise, rtol=1e-5, atol=1e-5)
    assert compiled.abs().sum() > 0


def autograd_nets(agent, params_):
    """ACER's networks as a torch function of weights params_ (B, size), for autograd:
    x (B, N, in + 1) → (g (B, N, out), V (B, N))."""
    named = agent.nets.named(params_)
    h = agent.nets.layout.n_hidden

    def nets(x):
        hidden = torch.tanh(torch.bmm(x[..., :-1], named["w1"]) + named["b1"][:, None])
        g = torch.bmm(hidden[..., :h], named["w2a"]) + named["b2a"][:, None]
        v = torch.bmm(hidden[..., h:], named["w2c"][..., None])[..., 0] + named["b2c"][:, None]
        return g, v

    return nets


@pytest.mark.parametrize(("kind", "params"), [NOISES[2], NOISES[3]])
def test_the_direction_with_a_re_estimated_start_holds_the_start_state_fixed(kind, params):
    """AR(1) and OU: the start state is ξ_{i−1} under θ, re-estimated for the ratios and the
    critic's inputs, but a state: the hand-written direction against autograd of
    D·(log π + V) + the pathwise part (held fixed), with g(s_{i−1}) held fixed too. Moving
    it as well would count g's effect on the next state twice, once here and once in the
    pathwise term of the window before (docs/conditional.md)."""
    agent, f = conditional_agent(kind, params, bound_penalty=0.0)
    win = agent.draw_windows()
    D, conditioned = agent._correction_terms(win)
    start = conditioned.start
    assert start is not None and win.continues.any() and not win.continues.all()
    direction = agent.ascent(win, D, conditioned).clone()
    params_ = agent.nets.params.clone().requires_grad_(True)
    nets = autograd_nets(agent, params_)

    mem = agent.mem
    steps, before = mem.gather(win.start), mem.gather((win.start - 1) % mem.capacity)
    x0 = agent._shift_state(mem.field(steps, "x"), start)
    g, v = nets(x0)
    g_before = nets(mem.field(before, "x"))[0].detach()
    z_error = float(f.C @ f.B) * (mem.field(before, "mean") - g_before) * \
        win.continues[..., None]
    innovation = mem.field(steps, "action") - g - z_error
    log_density = -0.5 * agent._inv_var * (innovation ** 2).sum(-1)
    pathwise = (conditioned.pathwise * g).sum(-1)
    objective = (D * (log_density + v) + pathwise).mean(dim=1).sum()
    (grad,) = torch.autograd.grad(objective, params_)
    torch.testing.assert_close(direction, grad, rtol=1e-4, atol=1e-6)


def test_the_actor_pushes_add_up_to_the_ascent_direction():
    """`actor_pushes` splits `ascent`'s push on g into parts (what `critic_slope_check.py
    --pushes` compares); the direction is linear in the push, so the parts' directions and
    the critic's add up to it."""
    agent, _ = conditional_agent("moving_average", {"M": 3}, bound_penalty=0.5,
                                 action_bound=0.05)
    win = agent.draw_windows()
    D, conditioned = agent._correction_terms(win)
    push = agent.actor_pushes(win, D, conditioned)
    assert push.pathwise.abs().sum() > 0 and push.penalty.abs().sum() > 0
    none = torch.zeros_like(push.weight)
    parts = [agent.nets.direction(push.x0, push.hidden, du, none).clone()  # a reused buffer
             for du in (push.score, push.pathwise, -push.penalty)]
    critic = agent.nets.direction(push.x0, push.hidden, torch.zeros_like(push.score),
                                  push.weight).clone()
    torch.testing.assert_close(sum(parts) + critic, agent.ascent(win, D, conditioned),
                               rtol=1e-4, atol=1e-6)


def history_log_density(agent, f, obs, actions, t, params, z0):
    """log p(a_t | the episode before it) + const under actor weights `params` (1, size):
    the innovations recovered from the episode's start, ζ_u = a_u − g(s_u) − C·z_u,
    z_{u+1} = A z_u + B ζ_u, from the given start state z0 (S, out) (the brute force of
    docs/conditional.md)."""
    saved = agent.nets.params.copy()
    agent.nets.params[...] = params
    z = z0
    try:
        for u in range(t + 1):
            zeta = actions[u] - agent.nets.forward(obs[u][None])[0][0] - f.C @ z
            z = f.A @ z + np.outer(f.B, zeta)
    finally:
        agent.nets.params[...] = saved
    return -0.5 * agent._inv_var * float(zeta @ zeta)


@pytest.mark.parametrize(("kind", "params"), NOISES)
def test_the_history_score_is_the_gradient_of_the_actions_log_density_given_the_episode(
        kind, params):
    """score=history: (ζ_t/q)(∂g/∂θ + C ∂z_t/∂θ) at every step of an episode equals the
    central finite difference of log p(a_t | history), the state recovered from the start
    under the perturbed weights, on every actor weight the policy reads."""
    rng = np.random.default_rng(5)
    noise = process(kind, params, rows=1)
    f, view = noise.state_filter(), NoiseConditioning(noise)
    setup = Setup(dt=0.1, gamma=0.9, lam=0.8, sigma=SIGMA, actor_lr=0.01, critic_lr=0.01)
    agent = BatchedActorCritic(ENV_DIM + view.extra_inputs, ACTION_DIM, setup,
                               [np.random.default_rng(1)], hidden=4, score="history",
                               **view.agent_options())
    readable = agent._moving  # the actor's weights, less the zeros from the noise state
    agent.nets.params[:, readable] += rng.normal(0, 0.3, (1, len(readable)))
    obs, actions = [], []
    z0 = noise.state()[0].reshape(f.size, ACTION_DIM) * f.scale  # given, whatever θ
    for t in range(9):
        inputs, predicted = view.inputs(rng.normal(size=(1, ENV_DIM)))
        mean, _, hidden = agent.nets.forward(inputs)
        action = mean + noise.sample()
        zeta = action - predicted - mean
        extra = np.zeros((1, agent.nets.layout.size))
        kernels.history_score_rows(agent.nets.params, inputs, hidden, zeta, agent._inv_var,
                                   np.ones((1, ACTION_DIM)), *agent.history_constants(),
                                   *agent.nets.dims, extra)
        score = agent.nets.gradient(inputs, hidden, zeta * agent._inv_var)[0] + extra[0]
        obs.append(inputs[0])
        actions.append(action[0])
        h = 1e-6
        for i in readable:
            up, down = agent.nets.params.copy(), agent.nets.params.copy()
            up[0, i] += h
            down[0, i] -= h
            numeric = (history_log_density(agent, f, obs, actions, t, up, z0) -
                       history_log_density(agent, f, obs, actions, t, down, z0)) / (2 * h)
            assert score[i] == pytest.approx(numeric, rel=1e-5, abs=1e-6), (t, i)


def test_the_history_score_moves_a_conditional_run_and_nothing_without_a_state():
    """score=history changes a conditional actor-critic run on MA(3) noise, and changes
    nothing under white noise or the marginal density."""
    noisy = ["policy=autocorrelated", "policy.M=3"]
    history = ["algo.score=history"]
    assert trained("actor_critic", "conditional", [*noisy, *history]).returns != \
        trained("actor_critic", "conditional", noisy).returns
    assert trained("actor_critic", "conditional", ["policy=white", *history]).returns == \
        trained("actor_critic", "marginal", ["policy=white"]).returns
    assert trained("actor_critic", "marginal", [*noisy, *history]).returns == \
        trained("actor_critic", "marginal", noisy).returns


def test_resume_with_the_history_score_is_bit_identical(assert_resume_is_bit_identical):
    """Mid-episode (the generic path steps one step at a time), so the checkpoint must carry
    the history score's trace Z, which only an episode's start clears."""
    assert_resume_is_bit_identical(["dt=0.05", "policy=autocorrelated", "algo.squash_mean=true",
                                    "algo.density=conditional", "algo.score=history"], steps=150)


@pytest.mark.parametrize(("kind", "params"), [NOISES[2], NOISES[3]])
def test_acers_history_score_moves_g_before_the_window_through_its_start_state(kind, params):
    """ACER, score=history (AR(1), OU): the hand-written direction against autograd of
    D·(log π(a_i | the episode) + V), the start state ξ_{i−1} = a_{i−1} − g(s_{i−1})
    recovered under θ and differentiated through, and no pathwise term."""
    agent, f = conditional_agent(kind, params, bound_penalty=0.0, score="history")
    win = agent.draw_windows()
    D, conditioned = agent._correction_terms(win)
    assert conditioned.pathwise is None and win.continues.any() and not win.continues.all()
    direction = agent.ascent(win, D, conditioned).clone()
    params_ = agent.nets.params.clone().requires_grad_(True)
    nets = autograd_nets(agent, params_)

    mem = agent.mem
    steps, before = mem.gather(win.start), mem.gather((win.start - 1) % mem.capacity)
    g, v = nets(agent._shift_state(mem.field(steps, "x"), conditioned.start))
    g_before = nets(mem.field(before, "x"))[0]
    z_error = float(f.C @ f.B) * (mem.field(before, "mean") - g_before) * \
        win.continues[..., None]
    innovation = mem.field(steps, "action") - g - z_error
    log_density = -0.5 * agent._inv_var * (innovation ** 2).sum(-1)
    objective = (D * (log_density + v)).mean(dim=1).sum()
    (grad,) = torch.autograd.grad(objective, params_)
    torch.testing.assert_close(direction, grad, rtol=1e-4, atol=1e-6)


def episode_start(mem, k, i):
    """Ring position of the first step of the episode that step i of agent k is in (the
    memory has not wrapped)."""
    last = mem.episode_last[k]
    return int(np.flatnonzero(last == last[i])[0])


@pytest.mark.parametrize(("kind", "params"), [NOISES[0], NOISES[1]])
def test_acers_history_score_under_a_moving_average_is_the_gradient_given_the_episode(
        kind, params):
    """ACER, score=history, MA(M), on-policy: the hand-written direction (the stored trace
    C·Z times the current W2) against autograd of D·(log π(a_i | the episode) + V), the
    start state recovered from its episode's start under θ, step by step."""
    agent, f = conditional_agent(kind, params, bound_penalty=0.0, score="history", moved=0.0)
    win = agent.draw_windows()
    D, conditioned = agent._correction_terms(win)
    assert conditioned.pathwise is None
    direction = agent.ascent(win, D, conditioned).clone()
    params_ = agent.nets.params.clone().requires_grad_(True)
    nets = autograd_nets(agent, params_)
    mem, cols = agent.mem, agent.mem.columns
    A, B, C = (torch.as_tensor(np.asarray(m), dtype=torch.float64) for m in (f.A, f.B, f.C))
    objective, back = 0.0, 0
    for k in range(agent.n_agents):
        for n in range(win.start.shape[1]):
            i = int(win.start[k, n])
            first = episode_start(mem, k, i)
            rows = mem.steps[k, first:i + 1].double()
            x = rows[:, cols["x"]]
            z = x[0, ENV_DIM:-1].reshape(f.size, ACTION_DIM) * f.scale  # given, whatever θ
            g, v = nets(x[None].float().expand(agent.n_agents, -1, -1))
            for u in range(i + 1 - first):
                own = rows[u, cols["action"]]  # a_u less C·z_u as recorded
                recorded = x[u, ENV_DIM:-1].reshape(f.size, ACTION_DIM) * f.scale
                zeta = own + C @ recorded - g[k, u].double() - C @ z
                z = A @ z + torch.outer(B, zeta)
            back += i - first
            log_density = -0.5 * agent._inv_var * (zeta ** 2).sum()
            objective = objective + D[k, n] * (log_density + v[k, -1]) / win.start.shape[1]
    assert back > 100  # windows far into their episodes, where C·Z reaches back
    (grad,) = torch.autograd.grad(objective, params_)
    # The actor's weights from the noise state never move (step size 0): the trace leaves
    # them out.
    moving = torch.as_tensor(~agent._weights_from_last_inputs(f.size * ACTION_DIM))
    torch.testing.assert_close(direction[:, moving], grad[:, moving], rtol=1e-4, atol=1e-6)


@pytest.mark.parametrize("policy", [["policy=ar1"], ["policy=ou"],
                                    ["policy=autocorrelated", "policy.M=3"]])
def test_acer_trains_under_the_history_score(policy):
    out = trained("acer", "conditional", [*policy, "algo.score=history"])
    assert out.status == ["finished", "finished"]
    assert all(len(r) == 3 and np.isfinite(r).all() for r in out.returns)
    assert out.returns != trained("acer", "conditional", [*policy, "algo.score=state"]).returns
    # auto: history under AR(1) and OU, the state score under a moving average
    auto = trained("acer", "conditional", policy).returns
    assert (out.returns == auto) == (policy != ["policy=autocorrelated", "policy.M=3"])


ACER_MA_HISTORY = ["algo=acer", "dt=0.1", "algo.memory=500", "algo.learning_starts=50",
                   "algo.batch_windows=8", "algo.density=conditional", "algo.score=history",
                   "policy=autocorrelated", "policy.M=3"]


def test_acers_history_score_under_a_moving_average_is_batch_invariant():
    spec = resolve(compose_config(ACER_MA_HISTORY))
    batch = run_batch(spec, list(range(6)), episodes=2)
    alone = run_batch(spec, [5], episodes=2)
    assert batch.returns[5] == alone.returns[0] and batch.returns[4] != batch.returns[5]


def test_resume_with_acers_history_score_under_a_moving_average_is_bit_identical(
        assert_resume_is_bit_identical):
    """Mid-episode: the checkpoint carries the agents' trace state and every stored C·Z."""
    assert_resume_is_bit_identical(ACER_MA_HISTORY, steps=120)


@pytest.mark.parametrize(("kind", "params"), NOISES)
def test_a_kinds_flag_for_acers_history_score_matches_its_law_of_motion(kind, params):
    """state_is_last_noise, which config.algo_defaults reads to resolve ACER's score=auto,
    says what ACER's own check finds in the filter: A = B Cᵀ (one step back recovers the
    state), true for AR(1) and OU, false for a moving average."""
    noise = process(kind, params)
    f = noise.state_filter()
    assert noise.state_is_last_noise == bool(np.allclose(f.A, np.outer(f.B, f.C)))
    assert noise.state_is_last_noise == (kind in ("ar1", "ou"))
