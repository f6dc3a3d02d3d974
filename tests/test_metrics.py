"""Smoothness metrics on noise alone, against eq. 8 and simple spectra."""

import math

import numpy as np
import pytest

from acnoise_cli.core.metrics import (
    episode_metrics,
    high_freq_power_fraction,
    mean_sq_increment,
    mean_sq_jerk,
)
from acnoise_cli.core.noise import MovingAverageNoise


def noise_run(M, sigma=2.0, steps=20_000, seed=0):
    proc = MovingAverageNoise(sigma, M, (1, 1), np.random.default_rng(seed))
    return np.array([proc.sample()[0] for _ in range(steps)])


@pytest.mark.parametrize("M", [1, 3, 10])
def test_mean_sq_increment_matches_eq8(M):
    actions = noise_run(M)
    expect = 2 * 2.0**2 / M
    # Increments are M-dependent only within M lags: the effective sample is ~steps/(2M),
    # and a squared Gaussian has relative sd √2, so 5 standard errors are:
    tol = 5 * expect * math.sqrt(2 / (len(actions) / (2 * M)))
    assert abs(mean_sq_increment(actions) - expect) < tol


def test_rate_form_and_jerk_scale_with_dt():
    actions = noise_run(1, steps=1000)
    m1, m2 = episode_metrics(actions, 0.1), episode_metrics(actions, 0.01)
    assert m2["action_increment_rate"] == pytest.approx(100 * m1["action_increment_rate"])
    assert mean_sq_jerk(actions, 0.01) == pytest.approx(1e6 * mean_sq_jerk(actions, 0.1))


def test_high_frequency_fraction():
    t = np.arange(2000) * 0.01
    slow = np.sin(2 * np.pi * 0.5 * t)[:, None]
    fast = np.sin(2 * np.pi * 10 * t)[:, None]
    assert high_freq_power_fraction(slow, 0.01) < 1e-3
    assert high_freq_power_fraction(fast, 0.01) > 0.999
    white = noise_run(1, steps=4000)
    # White noise spreads its power evenly up to Nyquist (50 Hz at dt = 0.01).
    assert high_freq_power_fraction(white, 0.01) == pytest.approx(48 / 50, abs=0.02)
    assert high_freq_power_fraction(noise_run(10, steps=4000), 0.01) < 0.9


def test_short_episodes_give_zeros_not_errors():
    assert episode_metrics(np.zeros((1, 1)), 0.1)["mean_sq_jerk"] == 0.0


def test_actuator_load():
    from acnoise_cli.core.metrics import actuator_load

    forces = np.array([[10.0], [-10.0], [5.0], [0.0]])
    load = actuator_load(forces, 10.0)
    assert load["mean_sq_force"] == pytest.approx((100 + 100 + 25) / 4)
    assert load["frac_at_force_limit"] == 0.5
