"""ACER: the λ-weighted truncated-IS correction against its formula; seeds; episode ends."""

import numpy as np
import pytest

from acnoise_cli.algos.acer import BatchedACER
from acnoise_cli.config import compose_config, effective_setup
from acnoise_cli.runner import run_batch
from acnoise_cli.timescale import Setup

SETUP = Setup(dt=0.1, gamma=0.9, lam=0.8, sigma=1.0, M=1, actor_lr=0.01, critic_lr=0.01)


def filled_agent(steps=12, end_at=(6,), window=5, truncation=1.5, seed=0,
                 start_truncation=None):
    rng = np.random.default_rng(seed)
    agent = BatchedACER(3, 2, SETUP, [np.random.default_rng(1)], hidden=4, memory=50,
                        window=window, truncation=truncation, updates_per_step=0,
                        start_truncation=start_truncation)
    obs = rng.normal(size=(1, 3))
    for t in range(steps):
        action = agent.act(obs, rng.normal(size=(1, 2)))
        nxt = rng.normal(size=(1, 3))
        agent.learn(action, rng.normal(size=1), nxt, np.array([False]))
        if t in end_at:
            agent.start_episodes(np.array([True]))
        obs = nxt
    agent.nets.params += 0.3 * rng.normal(size=agent.nets.params.shape)  # policy has moved on
    return agent


def reference_correction(agent, start, start_truncation=None):
    """ρ_i D_i straight from the formula, one step at a time (ρ_i cut at start_truncation)."""
    m, s = agent.mem, agent.setup
    total, weight = 0.0, 1.0
    for k in range(agent._K):
        j = start + k
        if j >= agent.size or (k > 0 and m["end"][0, j - 1]):
            break
        g, v, _ = agent.nets.forward(m["obs"][:, j])
        v_next = agent.nets.value(m["next_obs"][:, j])
        a = m["action"][0, j]
        ratio = np.exp(0.5 * (((a - m["mean"][0, j]) ** 2).sum() - ((a - g[0]) ** 2).sum()))
        rho = min(ratio, agent._b)
        if k == 0:
            rho_start = min(ratio, start_truncation or agent._b)
        else:
            weight *= s.gamma * s.lam * rho
        d = m["reward"][0, j] + s.gamma * (0.0 if m["terminal"][0, j] else v_next[0]) - v[0]
        total += weight * d
    return rho_start * total


@pytest.mark.parametrize("start_truncation", [None, 0.5, 1e6])
@pytest.mark.parametrize("start", [0, 3, 5, 6, 9, 11])
def test_correction_matches_the_formula(start, start_truncation):
    agent = filled_agent(start_truncation=start_truncation)
    idx = (start + agent._offsets)[None, :] % 50
    steps = start + agent._offsets
    ended = agent.mem["end"][0, idx[0]]
    before = np.concatenate([[False], ended[:-1]])
    alive = ((steps < agent.size) & (np.cumsum(before) == 0))[None, :]
    scale = agent.correction(idx, alive)[0][0]
    assert scale == pytest.approx(reference_correction(agent, start, start_truncation),
                                  rel=1e-10)


def test_windows_stop_at_episode_ends_and_the_newest_step():
    agent = filled_agent(end_at=(2,))
    agent._uniform.next = lambda: np.array([0.0])  # start at the oldest step
    idx, alive = agent._window()
    assert alive[0].tolist() == [True, True, True, False, False]
    agent._uniform.next = lambda: np.array([0.99])
    _, alive = agent._window()
    assert alive[0].tolist() == [True, False, False, False, False]


def test_acer_trains_any_task_and_seed_k_of_a_batch_equals_seed_k_alone():
    cfg = compose_config(["algo=acer", "dt=0.1", "algo.memory=500"])
    eff = effective_setup(cfg)
    batch = run_batch(cfg, eff, [3, 4, 5], episodes=2)
    alone = run_batch(cfg, eff, [4], episodes=2)
    assert batch.returns[1] == alone.returns[0] and batch.returns[0] != batch.returns[1]
    cheetah = compose_config(["algo=acer", "task=half_cheetah", "policy=white",
                              "task.env.duration=0.2"])
    out = run_batch(cheetah, effective_setup(cheetah), [0, 1], episodes=2)
    assert all(len(r) == 2 for r in out.returns)


def test_memory_for_ten_seeds_of_half_cheetah():
    agent = BatchedACER(17, 6, SETUP, [np.random.default_rng(k) for k in range(10)])
    size = sum(a.nbytes for a in agent.mem.values())
    assert size < 4 * 2**30  # the budget; the default memory is 100k steps per seed
    assert size == 10 * 100_000 * ((17 * 2 + 6 * 2 + 1) * 8 + 2)  # 378 MB: float64 + 2 flags


def test_actor_out_init_rescales_only_the_actors_output_weights():
    rngs = lambda: [np.random.default_rng(k) for k in range(3)]  # noqa: E731
    default = BatchedACER(5, 2, SETUP, rngs(), hidden=4)
    explicit = BatchedACER(5, 2, SETUP, rngs(), hidden=4, actor_out_init=0.1)
    zero = BatchedACER(5, 2, SETUP, rngs(), hidden=4, actor_out_init=0.0)
    assert np.array_equal(default.nets.params, explicit.nets.params)  # today's draws, bit for bit
    flat_w2a = np.zeros(default.nets.layout.size, bool)
    default.nets.layout.views(flat_w2a[None])[2][...] = True
    assert flat_w2a.sum() == 4 * 2 and np.array_equal(zero.nets.params[:, ~flat_w2a],
                                        default.nets.params[:, ~flat_w2a])
    assert not zero.nets.params[:, flat_w2a].any()
    obs = np.random.default_rng(9).normal(size=(3, 5))
    noise = np.full((3, 2), 0.25)
    assert np.array_equal(zero.act(obs, noise), noise)  # g(s) = 0 exactly: the action is ξ
    assert np.abs(default.act(obs, noise) - noise).max() > 0
    with pytest.raises(ValueError, match="actor_out_init"):
        BatchedACER(5, 2, SETUP, rngs(), actor_out_init=-1.0)


def test_actor_warmup_moves_only_the_critic_for_its_first_steps():
    warmup = 4
    agent = BatchedACER(3, 2, SETUP, [np.random.default_rng(1)], hidden=4, memory=50,
                        window=3, updates_per_step=2, actor_warmup_steps=warmup)
    actor = agent.nets.layout.actor_mask()
    rng = np.random.default_rng(0)
    start = agent.nets.params.copy()
    obs = rng.normal(size=(1, 3))
    for t in range(warmup + 1):
        before = agent.nets.params.copy()
        action = agent.act(obs, rng.normal(size=(1, 2)))
        obs = rng.normal(size=(1, 3))
        agent.learn(action, np.ones(1), obs, np.array([False]))
        if t < warmup:
            assert np.array_equal(agent.nets.params[:, actor], start[:, actor])
            assert not np.array_equal(agent.nets.params[:, ~actor], before[:, ~actor])
    assert not np.array_equal(agent.nets.params[:, actor], start[:, actor])  # step warmup + 1


def test_adam_first_step_moves_every_weight_by_its_step_size_along_its_direction():
    """Adam's first normalised direction is m̂/(√v̂ + ε) = u/(|u| + ε): each weight moves by
    its own step size (actor's or critic's), whatever the scale of its ascent direction u."""
    setup = Setup(dt=0.1, gamma=0.9, lam=0.8, sigma=0.05, M=1, actor_lr=1e-4, critic_lr=1e-2)
    agents = {opt: BatchedACER(3, 2, setup, [np.random.default_rng(1)], hidden=4, memory=50,
                               window=3, updates_per_step=1, optimizer=opt)
              for opt in ("sgd", "adam")}
    moves = {}
    for opt, agent in agents.items():
        rng = np.random.default_rng(0)
        obs, before = rng.normal(size=(1, 3)), agent.nets.params.copy()
        agent.learn(agent.act(obs, 0.05 * rng.normal(size=(1, 2))), np.ones(1),
                    rng.normal(size=(1, 3)), np.array([False]))
        moves[opt] = (agent.nets.params - before)[0]
    actor = agents["adam"].nets.layout.actor_mask()
    moved = np.abs(moves["sgd"]) > 0
    assert moved[actor].any() and moved[~actor].any()
    step = np.where(actor, 1e-4, 1e-2)
    u = moves["sgd"] / step  # the plain step is step · u
    np.testing.assert_allclose(moves["adam"], step * u / (np.abs(u) + 1e-8), rtol=1e-9)
    clear = np.abs(u) > 1e-4  # directions well above ε: the move is the step size itself
    assert clear[actor].sum() > 5 and clear[~actor].sum() > 5
    assert (np.abs(moves["adam"][clear]) > 0.9999 * step[clear]).all()
    with pytest.raises(ValueError, match="optimizer='rmsprop' is invalid; valid: sgd, adam"):
        BatchedACER(3, 2, setup, [np.random.default_rng(1)], optimizer="rmsprop")


def test_resume_with_adam_is_bit_identical(assert_resume_is_bit_identical):
    """The moments and the step count are part of the checkpoint."""
    assert_resume_is_bit_identical(["algo=acer", "algo.optimizer=adam", "dt=0.1",
                                    "algo.memory=500"], steps=120)


def trained(overrides: list[str], steps: int):
    from acnoise_cli.runner import BatchTrainer

    cfg = compose_config(["algo=acer", "dt=0.1", "algo.memory=500", *overrides])
    trainer = BatchTrainer(cfg, effective_setup(cfg), [0, 1], episodes=3)
    for _ in range(steps):
        trainer.step()
    return trainer


def test_conditioning_on_white_noise_changes_nothing():
    """White noise has no state: the option must leave every number as it was."""
    plain = trained(["policy=white"], 150)
    conditioned = trained(["policy=white", "algo.condition_on_noise=true"], 150)
    assert plain.loop.returns == conditioned.loop.returns
    np.testing.assert_array_equal(plain.agent.nets.params, conditioned.agent.nets.params)


def test_conditioning_on_a_moving_average_feeds_its_state_to_the_critic_only():
    trainer = trained(["policy=autocorrelated", "policy.M=3",
                       "algo.condition_on_noise=true"], 150)
    agent, noise, mem = trainer.agent, trainer.noise, trainer.agent.mem
    env_dim, dim = trainer.env.obs_dim, trainer.env.action_dim
    assert agent.nets.layout.n_in == env_dim + 2 * dim
    w1 = agent.nets.layout.views(agent.nets.params)[0]
    h = agent.nets.layout.n_hidden
    assert (w1[:, env_dim:, :h] == 0).all()  # the actor never reads the noise's state …
    assert (w1[:, env_dim:, h:] != 0).all()  # … the critic does
    assert agent._inv_var == pytest.approx(3 / noise.sigma**2)  # ζ's variance σ²/M
    # A stored action less its mean is the fresh ζ_t, which the next state shows last.
    last = (agent.head - 1) % mem["action"].shape[1]
    fresh = mem["action"][:, last] - mem["mean"][:, last]
    np.testing.assert_allclose(fresh, noise.fresh_std() * mem["next_obs"][:, last, -dim:],
                               atol=1e-12)


def test_a_conditioning_agent_is_evaluated_on_its_observations_alone():
    cfg = compose_config(["algo=acer", "dt=0.1", "algo.memory=500", "policy=autocorrelated",
                          "policy.M=3", "algo.condition_on_noise=true", "eval_episodes=2"])
    out = run_batch(cfg, effective_setup(cfg), [0, 1], episodes=2)
    assert [len(rows) for rows in out.evaluation] == [2, 2]


def test_resume_with_noise_conditioning_is_bit_identical(assert_resume_is_bit_identical):
    assert_resume_is_bit_identical(["algo=acer", "dt=0.1", "algo.memory=500",
                                    "policy=autocorrelated", "policy.M=3",
                                    "algo.condition_on_noise=true"], steps=120)
