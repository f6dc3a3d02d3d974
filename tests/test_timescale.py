"""Rescaling with δ (eq. 28–32) against the paper's tables."""

import math

import pytest

from acnoise_cli.core.timescale import RescaleError, Setup, rescale

CARTPOLE_REF = Setup(dt=0.1, gamma=0.95, lam=0.5, sigma=2.0, M=1, actor_lr=0.003, critic_lr=0.003)


def test_cartpole_row_rescaled_to_001_is_exactly_the_papers_second_row():
    fine = rescale(CARTPOLE_REF, 0.01)
    assert (fine.dt, fine.gamma, fine.lam, fine.sigma, fine.M) == (0.01, 0.995, 0.95, 2.0, 10)
    assert (fine.actor_lr, fine.critic_lr) == (0.0003, 0.0003)
    assert fine.reward_factor == 0.1
    assert fine.power == pytest.approx(CARTPOLE_REF.power)  # eq. 15 kept: 4·0.1·1 = 4·0.01·10


@pytest.mark.parametrize("dt", [0.05, 0.02, 0.01, 0.005, 0.001])
def test_there_and_back_is_the_identity(dt):
    assert rescale(rescale(CARTPOLE_REF, dt), CARTPOLE_REF.dt) == CARTPOLE_REF


def test_same_dt_is_the_identity_and_table_rows_without_step_sizes_stay_none():
    bioloid = Setup(dt=0.03, gamma=0.99, lam=0.9, sigma=10.0)
    assert rescale(bioloid, 0.03) == bioloid
    assert rescale(bioloid, 0.01).actor_lr is None


@pytest.mark.parametrize("dt", [0.03, 0.07, 0.15])
def test_non_integer_M_is_rejected_naming_valid_dts(dt):
    with pytest.raises(RescaleError) as err:
        rescale(CARTPOLE_REF, dt)
    msg = str(err.value)
    assert "\n" not in msg and f"dt={dt:g}" in msg and "nearest valid" in msg
    for part in msg.split("nearest valid: ")[1].split(";")[0].split(", "):
        valid_dt = float(part.split()[0].removeprefix("dt="))
        assert rescale(CARTPOLE_REF, valid_dt).M >= 1  # each suggestion is accepted


def test_rounding_when_asked():
    assert rescale(CARTPOLE_REF, 0.03, round_M=True).M == 3
    assert rescale(CARTPOLE_REF, 0.15, round_M=True).M == 1


def test_keep_power_through_sigma_for_white_noise():
    fine = rescale(CARTPOLE_REF, 0.01, noise_rule="sigma")
    assert fine.M == 1 and fine.sigma == pytest.approx(2.0 * math.sqrt(10))
    assert fine.power == pytest.approx(CARTPOLE_REF.power)
    untouched = rescale(CARTPOLE_REF, 0.01, noise_rule="none")
    assert (untouched.M, untouched.sigma) == (1, 2.0)
    assert untouched.power == pytest.approx(CARTPOLE_REF.power / 10)


@pytest.mark.parametrize("dt", [0.0, -0.1, float("nan"), float("inf"), "0.1"])
def test_bad_dt_is_rejected(dt):
    with pytest.raises(RescaleError):
        rescale(CARTPOLE_REF, dt)


def test_dt_too_coarse_for_the_discount_is_rejected():
    with pytest.raises(RescaleError, match="outside"):
        rescale(CARTPOLE_REF, 2.0, noise_rule="none")
