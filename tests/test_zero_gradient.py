"""A task whose true policy gradient is 0: constant reward, frozen critic V ≡ 0, so every TD
error is the same constant ε. Whatever ACER learns there is its estimator's bias.

The state is a leaky memory of past actions, s_{t+1} = 0.8 s_t + a_t, so s_t shows ξ_{t−1}:
under white noise ξ_t is independent of s_t and the score ε (a_t − g(s_t))/σ² has mean 0;
under MA(3) noise ξ_t shares two of its three terms with ξ_{t−1}, and the marginal density
N(g(s), σ²) that ACER uses (the paper's) makes the policy mean drift with its own noise.
The conditional density (`algo.density=conditional`) scores ζ_t, the part of ξ_t drawn at
step t, which nothing before it shows: the drift must vanish. The classic actor-critic's
eligibility trace is checked the same way, under both of its conditional scores.
"""

import numpy as np
import pytest

from acnoise_cli.algos.acer import BatchedACER
from acnoise_cli.algos.actor_critic import BatchedActorCritic
from acnoise_cli.algos.conditioning import NoiseConditioning, Unconditioned
from acnoise_cli.core.noise import make_noise
from acnoise_cli.core.timescale import Setup

pytestmark = pytest.mark.slow  # ~10 s per case here

PROBES = np.linspace(-1.0, 1.0, 9)[:, None]  # states at which the policy mean is read


def level_and_slope(agent, extra: int) -> np.ndarray:
    """(2, B): each agent's policy mean over the probe states, as its level (mean) and its
    least-squares slope in s (how much g follows the state, and so the past noise)."""
    b = agent.n_agents
    g = np.stack([agent.act(np.hstack([np.full((b, 1), s), np.zeros((b, extra))]),
                            np.zeros((b, 1)))[:, 0] for s in PROBES[:, 0]])
    s = PROBES[:, 0] - PROBES[:, 0].mean()
    return np.stack([g.mean(axis=0), s @ g / (s @ s)])


def constant_task(kind: str, seeds: int, density: str, actor_lr: float, noise: dict):
    """(setup, noise process, the agent's view of it, agent generators) of the constant task
    with its critic frozen (critic step 0), the same for both learners."""
    setup = Setup(dt=0.1, gamma=0.9, lam=0.5, sigma=0.5, M=noise.get("M", 1),
                  actor_lr=actor_lr, critic_lr=0.0)
    process = make_noise(kind, 0.5, (seeds, 1), [np.random.default_rng(k) for k in range(seeds)],
                         **noise)
    view = NoiseConditioning(process) if density == "conditional" else Unconditioned()
    return setup, process, view, [np.random.default_rng(1000 + k) for k in range(seeds)]


def drift(kind: str, steps: int, seeds: int = 10, epsilon: float = 0.1,
          density: str = "marginal", memory: int = 5000, score: str = "state",
          **noise) -> np.ndarray:
    """(2, seeds): change of each seed's policy mean (level, slope) over `steps` steps of
    the constant task."""
    setup, process, view, rngs = constant_task(kind, seeds, density, 1e-3, noise)
    agent = BatchedACER(1 + view.extra_inputs, 1, setup, rngs, hidden=8, memory=memory,
                        batch_windows=32, learning_starts=100, window=10, score=score,
                        **view.agent_options())
    agent.nets.named()["w2c"].zero_()  # V ≡ 0 and, at critic step 0, frozen: every d is ε
    return mean_change(agent, view, process, steps, epsilon)


def mean_change(agent, view, process, steps: int, epsilon: float) -> np.ndarray:
    """(2, B): each agent's change of its policy mean (level, slope) over `steps` steps of
    the constant task, s_{t+1} = 0.8 s_t + a_t with reward ε."""
    seeds = agent.n_agents
    before, state = level_and_slope(agent, view.extra_inputs), np.zeros((seeds, 1))
    for _ in range(steps):
        inputs, predicted = view.inputs(state)
        action = agent.act(inputs, process.sample())
        state = 0.8 * state + action
        agent.learn(action - predicted, np.full(seeds, epsilon), view.inputs(state)[0],
                    np.zeros(seeds, bool))
    return level_and_slope(agent, view.extra_inputs) - before


def assert_no_drift(changes: np.ndarray, label: str = "") -> None:
    """Each row of changes (level, slope) has a 95 % t-interval that holds 0."""
    for change in changes:
        low, high = t_interval(change)
        assert low < 0 < high, label


def t_interval(x: np.ndarray) -> tuple[float, float]:
    """95 % CI of the mean of x (Student's t, n − 1 degrees of freedom)."""
    from scipy import stats

    half = stats.t.ppf(0.975, len(x) - 1) * x.std(ddof=1) / np.sqrt(len(x))
    return x.mean() - half, x.mean() + half


@pytest.mark.parametrize("epsilon", [0.1, -0.1])
def test_under_white_noise_the_policy_mean_does_not_drift(epsilon):
    assert_no_drift(drift("white", 1500, epsilon=epsilon))  # level, then slope


@pytest.mark.parametrize("epsilon", [0.1, -0.1])
def test_under_ma3_noise_the_marginal_density_makes_the_mean_follow_or_fight_its_noise(epsilon):
    """The bias that a noise-aware density is to remove (the next issue): the slope of g
    in s, which carries the past noise, drifts, one way or the other with the sign of ε."""
    low, high = t_interval(drift("moving_average", 1500, M=3, epsilon=epsilon)[1])
    assert low > 0 or high < 0


NOISES = {"MA(3)": {"kind": "moving_average", "M": 3},
          "MA(10)": {"kind": "moving_average", "M": 10},
          "AR(1)": {"kind": "ar1", "alpha": 0.8}}


@pytest.mark.parametrize("noise", list(NOISES))
def test_under_the_conditional_density_the_policy_mean_does_not_drift(noise):
    """At ε = +0.1, where white noise's drift is tight (±0.1). At ε = −0.1 every seed's
    mean wanders by ~±2 under white noise too (docs/results.md), which no density removes,
    so a CI there says little either way."""
    assert_no_drift(drift(steps=1500, epsilon=0.1, density="conditional", **NOISES[noise]))


@pytest.mark.parametrize("noise", list(NOISES))
def test_acers_history_score_does_not_drift(noise):
    """score=history moves g before the window's start: through its re-estimated state
    (AR(1)), or through the stored trace C·Z (a moving average, which here reaches back
    1500 steps: the task never ends an episode). With V ≡ 0 that push is the only change
    from the state score, so it must add no drift. 30 seeds: with the first 10 alone, the
    MA(3) level's interval only just holds 0 ([−0.0002, +0.146]), too near the edge for a
    test; with 30 it is [−0.015, +0.073], as the state score's [−0.019, +0.076]."""
    assert_no_drift(drift(steps=1500, seeds=30, epsilon=0.1, density="conditional",
                          score="history", **NOISES[noise]))


@pytest.mark.parametrize("noise", ["MA(10)", "AR(1)"])
def test_under_the_marginal_density_the_slope_drifts_with_any_autocorrelated_noise(noise):
    low, high = t_interval(drift(steps=1500, epsilon=0.1, **NOISES[noise])[1])
    assert low > 0 or high < 0


def drift_actor_critic(kind: str, steps: int, seeds: int = 10, epsilon: float = 0.1,
                       density: str = "marginal", score: str = "state", **noise) -> np.ndarray:
    """`drift` for the classic actor-critic: (2, seeds), each seed's change of its policy
    mean (level, slope) over `steps` steps of the constant task, its critic V ≡ 0 frozen."""
    setup, process, view, rngs = constant_task(kind, seeds, density, 1e-2, noise)
    agent = BatchedActorCritic(1 + view.extra_inputs, 1, setup, rngs, hidden=8, score=score,
                               **view.agent_options())
    agent.nets.layout.views(agent.nets.params)[4][...] = 0.0  # w2c: V ≡ 0, every d is ε
    return mean_change(agent, view, process, steps, epsilon)


@pytest.mark.parametrize("noise", list(NOISES))
def test_the_actor_critics_mean_drifts_under_the_marginal_density_only(noise):
    """The actor-critic's eligibility trace carries the marginal score's bias too: its slope
    drifts. Scored given the noise state, or given the episode (score=history), it does
    not. With V ≡ 0 the pathwise term is 0, so this cannot tell the state score from
    pathwise=false."""
    low, high = t_interval(drift_actor_critic(steps=1500, **NOISES[noise])[1])
    assert low > 0 or high < 0
    for score in ("state", "history"):
        assert_no_drift(drift_actor_critic(steps=1500, density="conditional", score=score,
                                           **NOISES[noise]), score)
