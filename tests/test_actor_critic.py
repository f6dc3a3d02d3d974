"""The batched classic actor-critic: gradients, TD targets, and seed independence."""

import numpy as np
import pytest

from acnoise_cli.algos.actor_critic import BatchedActorCritic
from acnoise_cli.algos.mlp import ActorCriticNets, Layout, init_params
from acnoise_cli.config.compose import compose_config
from acnoise_cli.config.specs import resolve
from acnoise_cli.core.timescale import Setup
from acnoise_cli.train.jobs import run_batch

SETUP = Setup(dt=0.1, gamma=0.95, lam=0.5, sigma=2.0, M=1, actor_lr=0.003, critic_lr=0.003)


def nets(n_agents=3, n_in=4, hidden=6, n_out=2, seed=0):
    layout = Layout(n_in, hidden, n_out)
    rngs = [np.random.default_rng(seed + k) for k in range(n_agents)]
    return ActorCriticNets(layout, init_params(layout, rngs, out_scale=1.0))


def test_views_share_memory_with_the_flat_rows():
    net = nets()
    for view in net.layout.views(net.params):
        assert np.shares_memory(view, net.params)
    assert net.layout.actor_mask().sum() == 4 * 6 + 6 + 6 * 2 + 2


def test_gradient_matches_finite_differences():
    net, rng = nets(), np.random.default_rng(9)
    x, u = rng.normal(size=(3, 4)), rng.normal(size=(3, 2))
    mean, value, hidden = net.forward(x)
    grad = net.gradient(x, hidden, u).copy()
    actor = net.layout.actor_mask()

    def objective(params):  # Σ_j u_j g_j for actor parameters, V for critic parameters
        probe = ActorCriticNets(net.layout, params)
        g, v, _ = probe.forward(x)
        return (g * u).sum(axis=1), v

    eps = 1e-6
    for i in np.random.default_rng(1).choice(net.layout.size, 40, replace=False):
        bumped = [net.params.copy(), net.params.copy()]
        bumped[0][:, i] += eps
        bumped[1][:, i] -= eps
        (ga, va), (gb, vb) = objective(bumped[0]), objective(bumped[1])
        numeric = ((ga - gb) if actor[i] else (va - vb)) / (2 * eps)
        np.testing.assert_allclose(grad[:, i], numeric, rtol=1e-5, atol=1e-8)
    np.testing.assert_allclose(net.value(x), value, rtol=1e-12)


def test_no_bootstrap_past_a_terminal_state():
    rngs = [np.random.default_rng(k) for k in range(2)]
    agent = BatchedActorCritic(3, 1, SETUP, rngs, hidden=5)
    obs = np.ones((2, 3))
    agent.act(obs, np.zeros((2, 1)))
    v_s = agent.nets.value(obs)
    v_next = agent.nets.value(2 * obs)
    td = agent.learn(np.zeros((2, 1)), np.array([1.0, 1.0]), 2 * obs, np.array([True, False]))
    np.testing.assert_allclose(td, [1.0 - v_s[0], 1.0 + 0.95 * v_next[1] - v_s[1]], rtol=1e-12)


def test_step_sizes_and_traces_follow_the_setup():
    agent = BatchedActorCritic(3, 1, SETUP, [np.random.default_rng(0)], hidden=5)
    obs, before = np.ones((1, 3)), agent.nets.params.copy()
    agent.act(obs, np.array([[1.0]]))
    td = agent.learn(np.array([[1.0]]), np.array([1.0]), obs, np.array([True]))
    # First step: trace = gradient, so Δparams = β td ∇ (per-parameter β here equal).
    expect = 0.003 * td[0] * agent.trace[0]
    np.testing.assert_allclose(agent.nets.params[0] - before[0], expect, rtol=1e-10)
    agent.start_episodes(np.array([True]))
    assert not agent.trace.any()


@pytest.mark.parametrize("policy", ["autocorrelated", "white", "ou", "ar1", "pink"])
def test_seed_k_of_a_batch_equals_seed_k_alone(policy):
    cfg = compose_config([f"policy={policy}", "dt=0.05"])
    spec = resolve(cfg)
    batch = run_batch(spec, list(range(10)), episodes=2)  # a full Fig. 3 arm's batch
    alone = run_batch(spec, [9], episodes=2)
    assert batch.returns[9] == alone.returns[0]
    assert batch.returns[8] != batch.returns[9]  # different seeds, different numbers
    assert all(len(r) == 2 for r in batch.returns)


def test_same_seed_twice_is_identical():
    cfg = compose_config(["dt=0.1"])
    spec = resolve(cfg)
    assert run_batch(spec, [0, 1], 3).returns == run_batch(spec, [0, 1], 3).returns


def test_compiled_tanh_is_within_two_ulp_and_keeps_nan_inf_and_sign():
    from acnoise_cli.algos.mlp_kernels import tanh_inplace

    rng = np.random.default_rng(0)
    x = np.concatenate([rng.normal(0, 1, 400_000), rng.normal(0, 6, 200_000),
                        rng.uniform(-0.7, 0.7, 200_000), rng.uniform(0.6, 0.65, 50_000),
                        np.geomspace(1e-300, 30, 5000)])
    x = np.concatenate([x, -x])
    out = x.copy()
    tanh_inplace(out)
    exact = np.tanh(x.astype(np.longdouble))  # 80-bit on x86: a reference finer than 1 ulp
    ulp = np.spacing(np.abs(exact).astype(np.float64)).astype(np.longdouble)
    assert float(np.max(np.abs(out - exact) / ulp)) <= 2.0
    np.testing.assert_array_equal(out[: x.size // 2], -out[x.size // 2:])  # odd, exactly
    special = np.array([np.nan, np.inf, -np.inf, 0.0, -0.0, 22.0, 1e308])
    tanh_inplace(special)
    assert np.isnan(special[0]) and list(special[1:3]) == [1.0, -1.0]
    assert np.signbit(special[4]) and not np.signbit(special[3]) and special[5] == special[6] == 1


def test_float32_tanh_errs_by_under_4e_minus_7_and_keeps_nan_inf_and_sign():
    from acnoise_cli.algos.mlp_kernels import tanh32_inplace

    rng = np.random.default_rng(0)
    x = np.concatenate([rng.normal(0, 1, 400_000), rng.normal(0, 6, 200_000),
                        np.linspace(0, 12, 1_000_001), np.geomspace(1e-38, 30, 5000)])
    x = np.concatenate([x, -x]).astype(np.float32)
    out = x.copy()
    tanh32_inplace(out)
    assert float(np.max(np.abs(out - np.tanh(x.astype(np.float64))))) < 3.8e-7
    assert np.abs(out).max() <= 1.0  # so that 1 − h² ≥ 0
    np.testing.assert_array_equal(out[: x.size // 2], -out[x.size // 2:])  # odd, exactly
    special = np.array([np.nan, np.inf, -np.inf, 0.0, -0.0, 9.0, 1e38], dtype=np.float32)
    tanh32_inplace(special)
    assert np.isnan(special[0]) and list(special[1:3]) == [1.0, -1.0]
    assert np.signbit(special[4]) and not np.signbit(special[3]) and special[5] == special[6] == 1


def test_float32_tanh_of_a_value_is_the_same_wherever_it_sits_in_the_array():
    """A seed's hidden units are one stretch of the batch's array: the vectorised loop's body
    and its tail must round alike, or a seed's numbers would depend on its batch."""
    from acnoise_cli.algos.mlp_kernels import tanh32_inplace

    x = np.random.default_rng(1).normal(0, 3, 4099).astype(np.float32)
    whole = x.copy()
    tanh32_inplace(whole)
    for start in range(40):
        for length in (1, 7, 37, 130):
            part = x[start:start + length].copy()
            tanh32_inplace(part)
            np.testing.assert_array_equal(part, whole[start:start + length])
