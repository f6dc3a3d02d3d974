"""Composition of conf/ and the effective values derived for dt."""

import math

import pytest
import yaml

from acnoise_cli.config.compose import GROUPS, compose_config, group_options
from acnoise_cli.config.effective import budget_episodes, effective_setup, seed_list
from acnoise_cli.core.errors import UserError
from acnoise_cli.experiments.panels import arm_overrides

# Presets that take the user's env: they resolve once it is named, and say so until then.
USER_ENV = {"task=gym": ["task.env_id=Hopper-v5", "task.reference.dt=0.008"],
            "task=dmc": ["task.domain=walker", "task.task=run", "task.reference.dt=0.025"]}


@pytest.mark.parametrize("group", GROUPS)
def test_every_preset_composes_and_resolves(group):
    options = group_options(group)
    assert options, f"conf/{group}/ has no presets"
    for option in options:
        preset = f"{group}={option}"
        if preset in USER_ENV:
            with pytest.raises(UserError, match="needs task.reference.dt"):
                effective_setup(compose_config([preset]))
        cfg = compose_config([preset, *USER_ENV.get(preset, [])])
        eff = effective_setup(cfg)
        assert eff.power > 0 and eff.setup.dt > 0
        assert budget_episodes(cfg) >= 1


def test_default_is_the_papers_autocorrelated_policy_with_M_rescaled():
    eff = effective_setup(compose_config(["dt=0.01"]))
    s = eff.setup
    assert (s.gamma, s.lam, s.actor_lr, s.critic_lr, s.M, s.sigma) == (
        0.995, 0.95, 0.0003, 0.0003, 10, 2.0)
    assert s.reward_factor == 0.1 and eff.power == pytest.approx(0.4)
    assert eff.sources["M"].startswith("derived (eq. 32")


def test_white_policy_keeps_M_1_and_sigma_and_optionally_power():
    plain = effective_setup(compose_config(["policy=white", "dt=0.01"]))
    assert (plain.setup.M, plain.setup.sigma) == (1, 2.0)
    assert plain.power == pytest.approx(0.04)
    kept = effective_setup(compose_config(["policy=white", "dt=0.01", "policy.noise_rule=sigma"]))
    assert kept.power == pytest.approx(0.4)


def test_explicit_values_win_and_are_recorded():
    eff = effective_setup(compose_config(["dt=0.01", "algo.gamma=0.99", "policy.M=3"]))
    assert eff.setup.gamma == 0.99 and eff.setup.M == 3
    assert eff.sources["gamma"].startswith("set in config")
    assert eff.sources["lam"].startswith("derived")


def test_paper_tables_for_the_other_tasks():
    arm = ["experiment=fig3a", "policy.sigma=0.3", "policy.M=3"]
    cheetah = effective_setup(compose_config(arm))
    assert (cheetah.setup.dt, cheetah.setup.sigma, cheetah.setup.M) == (0.02, 0.3, 3)
    assert (cheetah.setup.gamma, cheetah.setup.lam) == (0.99, 0.9)
    # Step sizes tuned here (the paper's β = 1e-5 barely moved these networks in 100 episodes).
    assert (cheetah.setup.actor_lr, cheetah.setup.critic_lr) == (1e-4, 1e-3)
    # The paper's Bioloid σ 10 and 7 (M 3), ÷ 200 onto set-point radians; γ .99, λ .9, δ .03.
    # fig3c_gait: the same arms on the walker with its reference gait.
    for panel, extra in (("fig3c", []), ("fig3c", ["task=humanoid"]), ("fig3c", ["task=walker"]),
                         ("fig3c_gait", [])):
        white, auto = (effective_setup(compose_config(arm_overrides(panel, arm, extra)))
                       for arm in ("white", "autocorrelated"))
        assert (white.setup.dt, white.setup.sigma, white.setup.M) == (0.03, 0.05, 1)
        assert (auto.setup.dt, auto.setup.sigma, auto.setup.M) == (0.03, 0.035, 3)
        assert (white.setup.gamma, white.setup.lam) == (0.99, 0.9)
    assert compose_config(["experiment=fig3c_gait"]).task.env.gait.period == 1.542
    assert compose_config(["experiment=fig3c"]).task.env.gait.period == 0.6  # the Bioloid's


def test_other_noise_kinds_match_the_reference_power():
    for policy in ("ou", "ar1", "pink"):
        eff = effective_setup(compose_config([f"policy={policy}", "dt=0.02"]))
        assert eff.power == pytest.approx(4.0 * 0.1), policy


def test_seeds_and_budget():
    assert seed_list(compose_config(["seed=5", "seeds=3"])) == [5, 6, 7]
    assert seed_list(compose_config(["seeds=[0,3,7]"])) == [0, 3, 7]
    assert budget_episodes(compose_config(["profile=smoke"])) == 3
    assert budget_episodes(compose_config(["episodes=42"])) == 42


@pytest.mark.parametrize("overrides,needle", [
    (["task=nope"], "task=nope is unknown; valid task values: bioloid, bioloid_gait, cartpole"),
    (["policy=brown"], "policy=brown is unknown"),
    (["dt=0"], "dt=0 is invalid"),
    (["dt=-0.01"], "dt=-0.01 is invalid"),
    (["dt=abc"], "dt='abc' is not a number"),
    (["policy.M=0"], "policy.M=0 is invalid"),
    (["policy.M=2.5"], "policy.M=2.5 is not a whole number"),
    (["policy.sigma=-1"], "policy.sigma=-1 is invalid"),
    (["dt=0.03"], "not a whole number; nearest valid: dt=0.025 (M'=4)"),
    (["algo.gamma=1.5"], "algo.gamma=1.5 is invalid"),
    (["seeds=0"], "seeds=0 is invalid"),
    (["bogus=1"], "unknown setting 'bogus'"),
])
def test_bad_input_is_one_clear_line(overrides, needle):
    with pytest.raises(UserError) as err:
        cfg = compose_config(overrides)
        effective_setup(cfg)
        seed_list(cfg)
    assert needle in str(err.value) and "\n" not in str(err.value)


@pytest.mark.parametrize("policy", ["autocorrelated", "ar1", "ou"])
def test_noise_in_seconds_keeps_its_correlation_time_and_power_at_every_dt(policy):
    """policy.correlation_time_s and policy.power fix τ = δΣρ_k and P = σ²τ, whatever dt."""
    for dt in (0.1, 0.05, 0.02, 0.01):
        cfg = compose_config([f"policy={policy}", f"dt={dt}", "policy.correlation_time_s=0.2",
                              "policy.power=0.05"])
        eff = effective_setup(cfg)
        assert eff.correlation_time_s == pytest.approx(0.2, rel=1e-12)
        assert eff.power == pytest.approx(0.05, rel=1e-12)
        assert eff.setup.sigma == pytest.approx(math.sqrt(0.05 / 0.2), rel=1e-12)
        if policy == "autocorrelated":
            assert round(0.2 / dt) == eff.setup.M
        elif policy == "ar1":
            assert eff.noise_params["alpha"] == pytest.approx((0.2 - dt) / (0.2 + dt))
        else:
            alpha = (0.2 - dt) / (0.2 + dt)
            assert eff.noise_params["theta"] == pytest.approx(-math.log(alpha) / dt)


def test_config_shows_what_the_seconds_became(cli):
    code, out, _ = cli("config", "policy=ar1", "dt=0.01", "policy.correlation_time_s=0.2")
    eff = yaml.safe_load(out)["effective"]
    assert code == 0 and eff["correlation_time_s"] == 0.2
    assert eff["alpha"] == pytest.approx(0.19 / 0.21)
