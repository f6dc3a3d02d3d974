"""ACER: windows, the truncated correction and the gradient against brute force; seeds;
episode ends; replay intensity; checkpoints; bad settings."""

import numpy as np
import pytest
import torch

from acnoise_cli.algos.acer import BatchedACER
from acnoise_cli.algos.replay import ReplayMemory, check_fits, geometric
from acnoise_cli.config.compose import compose_config
from acnoise_cli.config.specs import resolve
from acnoise_cli.core.timescale import Setup
from acnoise_cli.train.jobs import run_batch

SETUP = Setup(dt=0.1, gamma=0.9, lam=0.8, sigma=1.0, M=1, actor_lr=0.01, critic_lr=0.01)


def filled_agent(steps=40, end_at=(6, 20), n_agents=2, **options):
    """An agent whose memory holds `steps` random steps (episodes ending after end_at), and
    whose policy has moved on since."""
    rng = np.random.default_rng(0)
    options = {"hidden": 4, "memory": 64, "window": 6, "updates_per_step": 0,
               "batch_windows": 16, **options}
    agent = BatchedACER(3, 2, SETUP, [np.random.default_rng(k) for k in range(n_agents)],
                        **options)
    obs = rng.normal(size=(n_agents, 3))
    for t in range(steps):
        action = agent.act(obs, rng.normal(size=(n_agents, 2)))
        nxt = rng.normal(size=(n_agents, 3))
        agent.learn(action, rng.normal(size=n_agents), nxt, rng.random(n_agents) < 0.05)
        if t in end_at:
            agent.start_episodes(np.ones(n_agents, bool))
        obs = nxt
    moved = 0.3 * torch.randn(agent.nets.params.shape, generator=torch.Generator().manual_seed(1))
    agent.nets.params += moved * agent.nets.in_use()  # the heads' zero blocks stay 0
    return agent


def state_value(agent, k, x):
    """g and V of agent k at one input x̃ = [obs, 1]."""
    g, v, _ = agent.nets.forward(x[None, None].expand(agent.n_agents, 1, -1).contiguous())
    return g[k, 0].double(), float(v[k, 0])


def brute_force_D(agent, k, start, length):
    """D of one window straight from the formula, one stored step at a time."""
    mem, s, b = agent.mem, agent.setup, agent._b
    cols = mem.columns
    total, product = 0.0, 1.0
    for j in range(length):
        step = mem.steps[k, (start + j) % mem.capacity]
        x, action = step[cols["x"]], step[cols["action"]].double()
        g, v = state_value(agent, k, x)
        _, v_next = state_value(agent, k, mem.next_obs[k, (start + j) % mem.capacity])
        old_sq = float(step[cols["old_sq"]])  # ‖a − μ_old‖², μ_old: the mean it was taken under
        product *= float(np.exp(0.5 * (old_sq - float(((action - g) ** 2).sum()))))
        c = b * np.tanh(product / b) if agent._soft else min(product, b)
        terminal = bool(step[cols["terminal"]] > 0.5)
        d = float(step[cols["reward"]]) + s.gamma * (0.0 if terminal else v_next) - v
        discount = s.gamma * (1 if agent._lam_lengths is not None else s.lam)
        total += discount**j * c * d
    return total


@pytest.mark.parametrize("lengths", ["geometric", "fixed"])
@pytest.mark.parametrize("kind", ["hard", "soft"])
def test_correction_matches_the_formula_window_by_window(lengths, kind):
    agent = filled_agent(window_lengths=lengths, truncation_kind=kind, truncation=1.5)
    win = agent.draw_windows()
    D = agent.correction(win).double()
    starts = win.start.numpy()
    for k in range(agent.n_agents):
        for w in range(win.start.shape[1]):
            expected = brute_force_D(agent, k, int(starts[k, w]), int(win.lengths[k, w]))
            assert float(D[k, w]) == pytest.approx(expected, rel=2e-4, abs=2e-5)


def test_windows_stop_at_episode_ends_and_the_newest_step():
    mem = ReplayMemory(1, 16, 1, 1, torch.device("cpu"))
    z, x = torch.zeros(1, 1), torch.zeros(1, 2)
    for t in range(10):
        mem.add(x, z, z, torch.zeros(1), torch.zeros(1, dtype=torch.bool), x)
        if t == 3:
            mem.end_episodes(np.array([True]))
    # Starts at steps 0, 2, 3, 4 and 9 (uniforms pick ⌊u·10⌋), all asking for 5 steps.
    u = np.array([[0.0, 0.25, 0.35, 0.45, 0.95]])
    win = mem.windows(np.concatenate([u, np.zeros_like(u)], axis=1), cap=5, lam=None)
    assert win.lengths.tolist() == [[4, 2, 1, 5, 1]]
    assert win.valid.sum() == 13 and win.pos[0, :4].tolist() == [0, 1, 2, 3]
    assert win.last[0].nonzero()[:, 0].tolist() == [3, 5, 6, 11, 12]


def test_windows_follow_the_ring_past_its_end():
    mem = ReplayMemory(1, 8, 1, 1, torch.device("cpu"))
    for t in range(13):  # steps 5 … 12 remain, at ring positions 5, 6, 7, 0, 1, …
        x, a = torch.tensor([[float(t), 1.0]]), torch.zeros(1, 1)
        mem.add(x, a, a, torch.zeros(1), torch.zeros(1, dtype=torch.bool), x)
    win = mem.windows(np.array([[0.25, 0.0]]), cap=4, lam=None)  # start: the 3rd oldest
    assert win.pos[0].tolist() == [7, 0, 1, 2]
    assert mem.field(mem.gather(win.pos), "x")[0, :, 0].tolist() == [7, 8, 9, 10]


def test_memory_bytes_count_every_ring_at_its_capacity():
    """A step of obs_dim 3, action_dim 2: x̃ 4, action 2, ‖a − μ‖², reward, terminal (9
    floats), the mean 2 more, next x̃ 4, a trace row 7; and its episode's last index (int64).
    What the rings hold is what the check before allocating counts."""
    b, cap = 3, 10
    plain = ReplayMemory(b, cap, 3, 2, torch.device("cpu"))
    assert plain.nbytes == b * cap * ((9 + 4) * 4 + 8) == b * cap * plain.step_bytes
    full = ReplayMemory(b, cap, 3, 2, torch.device("cpu"), keep_means=True, trace_width=7)
    assert full.nbytes == b * cap * ((9 + 2 + 4 + 7) * 4 + 8) == b * cap * full.step_bytes


def test_a_memory_the_device_cannot_hold_is_refused_naming_the_largest_that_fits(monkeypatch):
    monkeypatch.setattr("acnoise_cli.algos.replay.device_memory_bytes", lambda device: 10_000)
    cpu = torch.device("cpu")
    check_fits(2, 50, 100, cpu)  # 2 × 50 × 100 bytes: exactly the device's
    with pytest.raises(ValueError, match="memory=51: .* valid here: memory ≤ 50, or fewer"):
        check_fits(2, 51, 100, cpu)
    step = ReplayMemory.bytes_per_step(3, 2, False, 0)  # 60 bytes
    with pytest.raises(ValueError, match=f"valid here: memory ≤ {10_000 // step},"):
        ReplayMemory(1, 10_000, 3, 2, cpu)  # refused before it is allocated


def test_geometric_lengths_have_the_authors_law():
    """Geometric(1 − λ) on {1, 2, …}: mean 1/(1 − λ), P(G = 1) = 1 − λ (sample CIs, fixed seed)."""
    lam, n = 0.8, 200_000
    g = geometric(np.random.default_rng(0).random(n), lam)
    sd = np.sqrt(lam) / (1 - lam)  # the law's standard deviation
    assert abs(g.mean() - 1 / (1 - lam)) < 4 * sd / np.sqrt(n)
    p = 1 - lam
    assert abs((g == 1).mean() - p) < 4 * np.sqrt(p * (1 - p) / n)
    assert g.min() == 1 and geometric(np.zeros(3), 0.0).tolist() == [1, 1, 1]


def test_the_hand_written_direction_is_the_gradient_of_the_objective():
    agent = filled_agent(bound_penalty=0.5, action_bound=0.3)
    win = agent.draw_windows()
    D = agent.correction(win)
    direction = agent.ascent(win, D).clone()
    params = agent.nets.params.clone().requires_grad_(True)
    named = agent.nets.named(params)
    w1, b1, w2a, b2a, w2c, b2c = (named[k] for k in ("w1", "b1", "w2a", "b2a", "w2c", "b2c"))
    steps = agent.mem.gather(win.start)
    x, action = agent.mem.field(steps, "x"), agent.mem.field(steps, "action")
    assert (x[..., -1] == 1).all()  # x̃ = [obs, 1]
    obs, h = x[..., :-1], agent.nets.layout.n_hidden
    hidden = torch.tanh(torch.bmm(obs, w1) + b1[:, None])
    g = torch.bmm(hidden[..., :h], w2a) + b2a[:, None]
    v = torch.bmm(hidden[..., h:], w2c[..., None])[..., 0] + b2c[:, None]
    log_density = -0.5 * ((action - g) ** 2).sum(-1)  # σ = 1
    penalty = 0.5 * (torch.relu(g.abs() - 0.3) ** 2).sum(-1)
    objective = (D * (log_density + v) - penalty).mean(dim=1).sum()
    (grad,) = torch.autograd.grad(objective, params)
    assert (penalty > 0).any()
    torch.testing.assert_close(direction, grad, rtol=1e-4, atol=1e-6)


def test_seed_k_of_a_batch_equals_seed_k_alone_bit_for_bit():
    cfg = compose_config(["algo=acer", "dt=0.1", "algo.memory=500", "algo.learning_starts=50",
                          "algo.batch_windows=8"])
    spec = resolve(cfg)
    batch = run_batch(spec, list(range(10)), episodes=2)  # a full Fig. 3 arm's batch
    alone = run_batch(spec, [9], episodes=2)
    assert batch.returns[9] == alone.returns[0] and batch.returns[8] != batch.returns[9]


def test_a_seed_is_evaluated_with_the_policy_it_finished_with_whatever_its_batch():
    """In a batch, a seed that finishes first goes on stepping and learning, unlogged, while
    the rest finish: eval.csv must still play the policy of its last training episode, as
    the same seed alone would."""
    cfg = compose_config(["algo=acer", "dt=0.1", "algo.memory=500", "algo.learning_starts=50",
                          "algo.batch_windows=8", "eval_episodes=2"])
    spec = resolve(cfg)
    batch = run_batch(spec, [0, 1, 2], episodes=3)
    lengths = [sum(r["length"] for r in rows) for rows in batch.evaluation]
    for k, seed in enumerate([0, 1, 2]):
        alone = run_batch(spec, [seed], episodes=3)
        assert batch.returns[k] == alone.returns[0]
        assert batch.evaluation[k] == alone.evaluation[0], seed
    assert len(set(lengths)) > 1  # the seeds' policies differ, so a mix-up would show


def test_a_checkpoint_after_a_seed_finished_keeps_the_policy_it_finished_with(tmp_path):
    from acnoise_cli.store import snapshot
    from acnoise_cli.train.evaluation import evaluate
    from acnoise_cli.train.trainer import BatchTrainer

    spec = resolve(compose_config(["algo=acer", "dt=0.1", "algo.memory=500",
                                   "algo.learning_starts=50", "algo.batch_windows=8"]))
    whole = BatchTrainer(spec, [0, 1, 2], episodes=3)
    while whole.loop.active.all():  # until the first seed finishes
        whole.step()
    for _ in range(5):  # a few unlogged updates of it
        whole.step()
    snapshot.save(tmp_path / "ckpt.npz", whole.checkpointed(), {"seeds": [0, 1, 2]})
    resumed = BatchTrainer(spec, [0, 1, 2], episodes=3)
    snapshot.restore(resumed.checkpointed(), *snapshot.load(tmp_path / "ckpt.npz")[:2])
    for trainer in (whole, resumed):
        while trainer.running:
            trainer.step()
    assert evaluate(whole, 2) == evaluate(resumed, 2)


def test_acer_trains_half_cheetah():
    cheetah = compose_config(["algo=acer", "task=half_cheetah", "policy=white",
                              "task.env.duration=0.2", "algo.learning_starts=5"])
    out = run_batch(resolve(cheetah), [0, 1], episodes=2)
    assert all(len(r) == 2 for r in out.returns)


def test_updates_per_step_may_be_a_fraction_and_learning_waits_for_its_start():
    """40 steps, learning from the 10th stored step on: at 1/4 the credit reaches 1 at steps
    4, 8, …, 40, of which 12 … 40 count; at 2, two updates at each of steps 10 … 40."""
    for rate, expected in ((0.25, 8), (2, 62), (0, 0)):
        assert filled_agent(updates_per_step=rate, learning_starts=10).updates == expected


def test_memory_for_ten_seeds_of_half_cheetah():
    agent = BatchedACER(17, 6, SETUP, [np.random.default_rng(k) for k in range(10)])
    size = agent.mem.steps.nbytes + agent.mem.next_obs.nbytes + agent.mem.episode_last.nbytes
    assert size == 10 * 100_000 * ((18 + 6 + 3 + 18) * 4 + 8)  # 188 MB: float32 + an index
    assert size < 4 * 2**30


def test_actor_out_init_rescales_only_the_actors_output_weights():
    rngs = lambda: [np.random.default_rng(k) for k in range(3)]  # noqa: E731
    default = BatchedACER(5, 2, SETUP, rngs(), hidden=4)
    zero = BatchedACER(5, 2, SETUP, rngs(), hidden=4, actor_out_init=0.0)
    w2a = torch.zeros(1, default.nets.size, dtype=torch.bool)
    default.nets.named(w2a)["w2a"][...] = True
    w2a = w2a[0].numpy()
    assert w2a.sum() == 4 * 2
    np.testing.assert_array_equal(zero.nets.flat()[:, ~w2a], default.nets.flat()[:, ~w2a])
    assert not zero.nets.flat()[:, w2a].any()
    obs = np.random.default_rng(9).normal(size=(3, 5))
    noise = np.full((3, 2), 0.25)
    assert np.array_equal(zero.act(obs, noise), noise)  # g(s) = 0 exactly: the action is ξ
    assert np.abs(default.act(obs, noise) - noise).max() > 0


def test_actor_warmup_moves_only_the_critic_for_its_first_steps():
    agent = filled_agent(steps=0, updates_per_step=1, learning_starts=0, actor_warmup_steps=4,
                         n_agents=1)
    actor = agent.nets.actor_mask()
    rng = np.random.default_rng(0)
    start = agent.nets.flat()
    obs = rng.normal(size=(1, 3))
    for t in range(5):
        before = agent.nets.flat()
        agent.learn(agent.act(obs, rng.normal(size=(1, 2))), np.ones(1),
                    rng.normal(size=(1, 3)), np.array([False]))
        if t < 4:
            np.testing.assert_array_equal(agent.nets.flat()[:, actor], start[:, actor])
            assert not np.array_equal(agent.nets.flat()[:, ~actor], before[:, ~actor])
    assert not np.array_equal(agent.nets.flat()[:, actor], start[:, actor])  # step 5


def test_adam_first_step_moves_every_weight_by_its_step_size_along_its_direction():
    """Adam's first step is lr · u/(|u| + ε): each weight moves by its own step size (the
    actor's or the critic's), whatever the scale of its ascent direction u; sgd's is lr · u."""
    setup = Setup(dt=0.1, gamma=0.9, lam=0.8, sigma=0.05, M=1, actor_lr=1e-4, critic_lr=1e-2)
    moves = {}
    for opt in ("sgd", "adam"):
        agent = BatchedACER(3, 2, setup, [np.random.default_rng(1)], hidden=4, memory=50,
                            window=3, learning_starts=0, optimizer=opt)
        rng = np.random.default_rng(0)
        obs, before = rng.normal(size=(1, 3)), agent.nets.flat()
        agent.learn(agent.act(obs, 0.05 * rng.normal(size=(1, 2))), np.ones(1),
                    rng.normal(size=(1, 3)), np.array([False]))
        moves[opt] = (agent.nets.flat() - before)[0]
    actor = agent.nets.actor_mask()
    step = np.where(actor, 1e-4, 1e-2)
    u = moves["sgd"] / step
    clear = np.abs(u) > 1e-3  # directions well above ε: the move is the step size itself
    assert clear[actor].sum() > 5 and clear[~actor].sum() > 5
    np.testing.assert_allclose(np.abs(moves["adam"][clear]), step[clear], rtol=1e-3)
    assert (np.sign(moves["adam"][clear]) == np.sign(u[clear])).all()


@pytest.mark.parametrize("optimizer", ["adam", "sgd"])
def test_resume_is_bit_identical(assert_resume_is_bit_identical, optimizer):
    """Weights, Adam's moments and step count, the memory and the generators are all saved."""
    assert_resume_is_bit_identical(["algo=acer", f"algo.optimizer={optimizer}", "dt=0.1",
                                    "algo.memory=500", "algo.learning_starts=50",
                                    "algo.batch_windows=8", "algo.updates_per_step=0.5"],
                                   steps=120)


@pytest.mark.parametrize("bad, message", [
    ({"truncation": 0.0}, "truncation=0.0: expected a finite number > 0"),
    ({"window": 80}, "window=80, memory=64: expected 1 ≤ window ≤ memory"),
    ({"truncation_kind": "cut"}, "truncation_kind='cut' is invalid; valid: hard, soft"),
    ({"window_lengths": "poisson"}, "window_lengths='poisson' is invalid"),
    ({"optimizer": "rmsprop"}, "optimizer='rmsprop' is invalid; valid: adam, sgd"),
    ({"updates_per_step": -1}, "updates_per_step=-1"),
    ({"device": "tpu"}, "device='tpu' is unknown; valid: cpu, cuda, cuda:N"),
    ({"pathwise": "maybe"}, "pathwise='maybe': expected true or false"),
])
def test_bad_settings_are_refused_with_what_is_valid(bad, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(")):
        filled_agent(steps=0, **bad)


def test_cuda_without_a_gpu_is_a_clear_error():
    if torch.cuda.is_available():
        pytest.skip("a GPU is visible: bench/gpu_check.py covers device=cuda")
    with pytest.raises(ValueError, match="device=cuda: torch sees no CUDA device here"):
        filled_agent(steps=0, device="cuda")


def test_the_gpu_check_runs_here_and_finds_the_cpu_against_itself_bit_for_bit():
    """bench/gpu_check.py, which only a device machine runs in full: its agreement check on
    the CPU against the CPU, for every case it covers (the history trace's tensors among
    them), so the script cannot rot unseen on CPU-only machines."""
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "bench" / "gpu_check.py"
    loader = importlib.util.spec_from_file_location("gpu_check", path)
    gpu_check = importlib.util.module_from_spec(loader)
    loader.loader.exec_module(gpu_check)
    assert len(gpu_check.CASES) == 4
    for options in gpu_check.CASES.values():  # 10 updates past learning_starts
        assert gpu_check.agreement("cpu", 110, options) == 0.0


def trained(overrides: list[str], steps: int):
    from acnoise_cli.train.trainer import BatchTrainer

    cfg = compose_config(["algo=acer", "dt=0.1", "algo.memory=500", "algo.learning_starts=20",
                          "algo.batch_windows=8", *overrides])
    trainer = BatchTrainer(resolve(cfg), [0, 1], episodes=3)
    for _ in range(steps):
        trainer.step()
    return trainer


def test_conditioning_on_white_noise_changes_nothing():
    """White noise has no state: the option must leave every number as it was."""
    plain = trained(["policy=white"], 150)
    conditioned = trained(["policy=white", "algo.density=conditional"], 150)
    assert plain.loop.returns == conditioned.loop.returns
    np.testing.assert_array_equal(plain.agent.nets.flat(), conditioned.agent.nets.flat())


def test_conditioning_on_a_moving_average_feeds_its_state_to_the_critic_only():
    trainer = trained(["policy=autocorrelated", "policy.M=3",
                       "algo.density=conditional"], 150)
    agent, noise, mem = trainer.agent, trainer.noise, trainer.agent.mem
    env_dim, dim = trainer.env.obs_dim, trainer.env.action_dim
    layout = agent.nets.layout
    assert layout.n_in == env_dim + 2 * dim
    w1 = agent.nets.named()["w1"].numpy()
    h = layout.n_hidden
    assert (w1[:, env_dim:, :h] == 0).all()  # the actor never reads the noise's state …
    assert (w1[:, env_dim:, h:] != 0).all()  # … the critic does
    assert agent._inv_var == pytest.approx(3 / noise.sigma**2)  # ζ's variance σ²/M
    # A stored action less its mean is the fresh ζ_t, which the next state shows last
    # (before the constant 1 of x̃).
    last = (mem.stored - 1) % mem.capacity
    old_sq = mem.steps[:, last, mem.columns["old_sq"]].double().numpy()
    shown = noise.fresh_std() * mem.next_obs[:, last, -dim - 1:-1].double().numpy()
    np.testing.assert_allclose(old_sq, (shown**2).sum(axis=1), rtol=1e-4)


def test_a_conditioning_agent_is_evaluated_on_its_observations_alone():
    cfg = compose_config(["algo=acer", "dt=0.1", "algo.memory=500", "policy=autocorrelated",
                          "policy.M=3", "algo.density=conditional", "eval_episodes=2",
                          "algo.batch_windows=8"])
    out = run_batch(resolve(cfg), [0, 1], episodes=2)
    assert [len(rows) for rows in out.evaluation] == [2, 2]


def test_resume_with_noise_conditioning_is_bit_identical(assert_resume_is_bit_identical):
    assert_resume_is_bit_identical(["algo=acer", "dt=0.1", "algo.memory=500",
                                    "policy=autocorrelated", "policy.M=3",
                                    "algo.density=conditional", "algo.learning_starts=50",
                                    "algo.batch_windows=8"], steps=120)


def test_the_heads_zero_blocks_stay_zero_through_training():
    """Wh holds the actor's and the critic's output weights in one matrix (torch_nets): the
    actor's units never feed V, nor the critic's g."""
    agent = filled_agent(updates_per_step=2, learning_starts=5)
    assert agent.updates > 0
    assert not agent.nets.params[:, ~agent.nets.in_use()].any()
