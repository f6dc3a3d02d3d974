"""Noise processes against the paper's formulas, by simulation with fixed seeds.

Tolerances come from the sample size: every estimate below is a mean of n i.i.d. terms
(one per independent env row), so it lies within Z standard errors of its expectation,
with Z = 5 (a two-sided miss has probability below 1e-6 per check).
"""

import math

import numpy as np
import pytest

from acnoise_cli.core.noise import (
    NOISE_KINDS,
    AR1Noise,
    ColoredNoise,
    MovingAverageNoise,
    OUNoise,
    WhiteNoise,
    make_noise,
    noise_at_power,
)

Z = 5.0
N_ENVS = 20_000


def run(proc, steps: int) -> np.ndarray:
    """(steps, n_envs, action_dim) of consecutive samples."""
    return np.stack([proc.sample() for _ in range(steps)])


def var_tolerance(var: float, n: int) -> float:
    """Z standard errors of a sample variance of n normals: Var(s²) = 2σ⁴/n."""
    return Z * var * math.sqrt(2.0 / n)


def corr_tolerance(rho: float, n: int) -> float:
    """Z standard errors of a sample correlation of n normal pairs: (1−ρ²)/√n."""
    return Z * max(1.0 - rho**2, 1e-3) / math.sqrt(n)


BUILDERS = {
    "white": lambda shape, rng: WhiteNoise(1.5, shape, rng),
    "ma3": lambda shape, rng: MovingAverageNoise(2.0, 3, shape, rng),
    "ma10": lambda shape, rng: MovingAverageNoise(2.0, 10, shape, rng),
    "ar1": lambda shape, rng: AR1Noise(0.7, 0.8, shape, rng),
    "ou": lambda shape, rng: OUNoise(1.2, 2.0, 0.05, shape, rng),
    "pink": lambda shape, rng: ColoredNoise(1.0, 1.0, shape, rng, horizon=64),
}


def process(name, n_envs=N_ENVS, seed=0, dim=1):
    return BUILDERS[name]((n_envs, dim), np.random.default_rng(seed))


@pytest.mark.parametrize("name", list(BUILDERS))
def test_stationary_variance_at_every_step_including_after_reset(name):
    proc = process(name, seed=1)
    before = run(proc, 12)
    mask = np.zeros(N_ENVS, bool)
    mask[: N_ENVS // 2] = True
    proc.reset(mask)
    after = run(proc, 12)[:, mask]  # the first steps after a reset, reset rows only
    for xs in (before, after):
        var = xs.var(axis=1)[..., 0]  # per step, across independent envs
        n = xs.shape[1]
        assert np.all(np.abs(var - proc.sigma**2) < var_tolerance(proc.sigma**2, n)), var


@pytest.mark.parametrize("M", [1, 3, 10])
def test_moving_average_lag_differences_eq8(M):
    sigma = 2.0
    xs = run(MovingAverageNoise(sigma, M, (N_ENVS, 2), np.random.default_rng(2)), M + 3)
    t = xs.shape[0] - 1
    for i in range(1, M):
        d2 = (xs[t] - xs[t - i]) ** 2  # per dimension, one i.i.d. value per env
        expect = 2 * i * sigma**2 / M
        assert abs(d2.mean() - expect) < var_tolerance(expect, d2.size), (i, d2.mean(), expect)


@pytest.mark.parametrize("M", [1, 3, 10])
def test_moving_average_uncorrelated_beyond_M(M):
    xs = run(MovingAverageNoise(2.0, M, (N_ENVS, 1), np.random.default_rng(3)), 2 * M + 2)
    t = xs.shape[0] - 1
    for lag in (M, M + 1):
        r = np.corrcoef(xs[t, :, 0], xs[t - lag, :, 0])[0, 1]
        assert abs(r) < corr_tolerance(0.0, N_ENVS), (lag, r)
    if M > 1:  # and correlated within M, as (M − lag)/M
        r1 = np.corrcoef(xs[t, :, 0], xs[t - 1, :, 0])[0, 1]
        assert abs(r1 - (M - 1) / M) < corr_tolerance((M - 1) / M, N_ENVS)


@pytest.mark.parametrize("kind", ["ar1", "ou"])
def test_ar1_and_ou_lag1_autocorrelation(kind):
    proc = process(kind, seed=4)
    xs = run(proc, 6)
    r = np.corrcoef(xs[-1, :, 0], xs[-2, :, 0])[0, 1]
    assert abs(r - proc.alpha) < corr_tolerance(proc.alpha, N_ENVS)
    if kind == "ou":
        assert proc.alpha == pytest.approx(math.exp(-2.0 * 0.05))


@pytest.mark.parametrize("beta", [0.0, 1.0, 2.0])
def test_colored_spectrum_slope(beta):
    horizon, n = 256, 4000
    proc = ColoredNoise(1.0, beta, (n, 1), np.random.default_rng(5), horizon=horizon)
    chunk = run(proc, horizon)[:, :, 0]  # one whole chunk per env
    periodogram = np.abs(np.fft.rfft(chunk, axis=0)) ** 2
    k = np.arange(1, horizon // 2)  # drop the zero and Nyquist frequencies
    log_p = np.log(periodogram[k].mean(axis=1))
    log_f = np.log(k / horizon)
    slope = np.polyfit(log_f, log_p, 1)[0]
    # A mean of n exponentials has relative sd 1/√n, so log_p has sd ≈ 1/√n per frequency.
    se = (1 / math.sqrt(n)) / math.sqrt(((log_f - log_f.mean()) ** 2).sum())
    assert abs(slope + beta) < Z * se, (slope, beta, se)


@pytest.mark.parametrize("name", list(BUILDERS))
def test_power_by_simulating_eq11(name):
    """P_ξ = (1/(tδ)) E(δ Σ ξ_i)² (eq. 12) against power(dt): σ²δM for the moving average."""
    dt, steps, n = 0.02, 1024, 4000
    proc = process(name, n_envs=n, seed=6)
    xs = run(proc, steps)[:, :, 0]
    per_env = (dt * xs.sum(axis=0)) ** 2 / (steps * dt)  # i.i.d. across envs
    expect = proc.power(dt)
    # The sum is Gaussian, so per_env is expect·χ²₁: sd expect·√2; finite-t bias is O(M/t).
    bias = expect * 2 * getattr(proc, "M", 1) / steps
    if isinstance(proc, AR1Noise):
        bias = expect * 2 / ((1 - proc.alpha) * steps)
    assert abs(per_env.mean() - expect) < Z * expect * math.sqrt(2 / n) + bias
    if isinstance(proc, MovingAverageNoise):
        assert expect == pytest.approx(proc.sigma**2 * dt * proc.M, rel=1e-12)


def test_envs_are_independent():
    for name in BUILDERS:
        xs = run(process(name, seed=7), 5)[-1, :, 0]
        r = np.corrcoef(xs[0::2], xs[1::2])[0, 1]
        assert abs(r) < corr_tolerance(0.0, N_ENVS // 2), name


def test_same_seed_same_samples_and_different_seed_differs():
    a, b, c = (run(p, 30) for p in (
        process("ma10", n_envs=4, seed=8),
        process("ma10", n_envs=4, seed=8),
        process("ma10", n_envs=4, seed=9),
    ))
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)


def test_row_noise_depends_only_on_its_own_generator():
    """Row k of a batch equals the same process run alone from row k's generator."""
    seeds = [11, 12, 13]
    for kind, params in [("moving_average", {"M": 4}), ("ar1", {"alpha": 0.5}),
                         ("colored", {"beta": 1.0, "horizon": 8})]:
        batch = make_noise(kind, 1.0, (3, 2), [np.random.default_rng(s) for s in seeds], **params)
        alone = make_noise(kind, 1.0, (1, 2), [np.random.default_rng(seeds[1])], **params)
        xs_batch, xs_alone = [], []
        for t in range(40):
            xs_batch.append(batch.sample()[1])
            xs_alone.append(alone.sample()[0])
            if t % 7 == 6:  # resets of other rows must not disturb row 1
                batch.reset(np.array([True, t % 14 == 13, False]))
                if t % 14 == 13:
                    alone.reset()
        np.testing.assert_array_equal(np.array(xs_batch), np.array(xs_alone))


@pytest.mark.parametrize("kind,params", [("white", {}), ("moving_average", {"M": 7}),
                                         ("ar1", {"alpha": 0.9}), ("ou", {"theta": 3.0}),
                                         ("colored", {"beta": 1.0, "horizon": 128})])
def test_noise_at_power_meets_the_target(kind, params):
    proc = noise_at_power(kind, 0.02, 0.01, (2, 1), np.random.default_rng(0), **params)
    assert proc.power(0.01) == pytest.approx(0.02, rel=1e-12)
    assert proc.kind == kind


def test_moving_average_power_formula_matches_fig1_setting():
    proc = noise_at_power("moving_average", 0.02, 0.01, (1, 1), np.random.default_rng(0), M=10)
    assert proc.sigma == pytest.approx(math.sqrt(0.02 / (0.01 * 10)))


@pytest.mark.parametrize("bad", [
    lambda: MovingAverageNoise(1.0, 0, (1, 1), np.random.default_rng()),
    lambda: MovingAverageNoise(1.0, 2.5, (1, 1), np.random.default_rng()),
    lambda: WhiteNoise(-1.0, (1, 1), np.random.default_rng()),
    lambda: AR1Noise(1.0, 1.0, (1, 1), np.random.default_rng()),
    lambda: ColoredNoise(1.0, 1.0, (1, 1), np.random.default_rng(), horizon=7),
    lambda: WhiteNoise(1.0, (0, 1), np.random.default_rng()),
    lambda: make_noise("brown", 1.0, (1, 1), np.random.default_rng()),
])
def test_bad_parameters_raise_one_line_errors(bad):
    with pytest.raises(ValueError) as err:
        bad()
    assert "\n" not in str(err.value) and "=" in str(err.value)


def test_every_kind_is_registered_and_has_a_repr():
    assert set(NOISE_KINDS) == {"white", "moving_average", "ar1", "ou", "colored"}
    assert repr(process("ma3", n_envs=2)) == "MovingAverageNoise(sigma=2, M=3, shape=(2, 1))"


def step_states(proc, steps: int, reset_at: int | None = None):
    """Per step: (state before the sample, its prediction, the sample, the state after)."""
    out = []
    for t in range(steps):
        if t == reset_at:
            proc.reset(np.arange(proc.shape[0]) % 2 == 0)
        features, predicted = proc.state()
        xi = proc.sample()
        out.append((features, predicted, xi, proc.state()[0]))
    return out


@pytest.mark.parametrize("M", [1, 2, 4])
def test_moving_average_state_is_its_past_zetas_and_predicts_all_but_the_fresh_one(M):
    sigma, dim = 1.5, 2
    proc = MovingAverageNoise(sigma, M, (N_ENVS, dim), np.random.default_rng(M))
    scale = sigma / math.sqrt(M)  # std of one ζ
    assert proc.state_size == (M - 1) * dim and proc.fresh_std() == scale
    for features, predicted, xi, after in step_states(proc, 7, reset_at=3):
        blocks = features.reshape(N_ENVS, M - 1, dim)
        np.testing.assert_allclose(predicted, scale * blocks.sum(axis=1), atol=1e-12)
        if M > 1:  # oldest first: the oldest drops out, the fresh ζ_t comes in last
            np.testing.assert_array_equal(after[:, :-dim], features[:, dim:])
            np.testing.assert_allclose(scale * after[:, -dim:], xi - predicted, atol=1e-12)
    fresh, predicted = (xi - predicted)[:, 0], predicted[:, 0]
    assert abs(fresh.var() - scale**2) < var_tolerance(scale**2, N_ENVS)
    if M > 1:  # the fresh draw is independent of the state
        assert abs(np.corrcoef(fresh, predicted)[0, 1]) < corr_tolerance(0.0, N_ENVS)


def test_ar1_state_is_the_last_sample_and_predicts_alpha_times_it():
    sigma, alpha = 2.0, 0.8
    proc = AR1Noise(sigma, alpha, (N_ENVS, 1), np.random.default_rng(5))
    assert proc.state_size == 1 and proc.fresh_std() == pytest.approx(sigma * 0.6)
    for features, predicted, xi, after in step_states(proc, 5, reset_at=2):
        np.testing.assert_allclose(predicted, alpha * sigma * features, atol=1e-12)
        np.testing.assert_allclose(sigma * after, xi, atol=1e-12)
    fresh = (xi - predicted)[:, 0]
    assert abs(fresh.var() - 0.36 * sigma**2) < var_tolerance(0.36 * sigma**2, N_ENVS)
    assert abs(np.corrcoef(fresh, predicted[:, 0])[0, 1]) < corr_tolerance(0.0, N_ENVS)


def test_colored_noise_has_no_state_and_says_which_kinds_do():
    proc = ColoredNoise(1.0, 1.0, (1, 1), np.random.default_rng(0))
    with pytest.raises(ValueError, match="valid: white, moving_average, ar1, ou$"):
        proc.state_size  # noqa: B018


@pytest.mark.parametrize("name", list(BUILDERS))
def test_reseed_gives_the_numbers_of_a_process_newly_made_with_that_seed(name):
    used = process(name, n_envs=3, seed=1)
    for _ in range(7):  # mid-stream, and mid-block of the buffered normals
        used.sample()
    used.reseed(np.random.default_rng(4))
    fresh = process(name, n_envs=3, seed=4)
    np.testing.assert_array_equal([used.sample() for _ in range(300)],
                                  [fresh.sample() for _ in range(300)])
