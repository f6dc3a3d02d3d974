"""`acnoise check-theory` end to end, and its pass/fail rule."""

import pandas as pd
from scipy import stats

from acnoise_cli.analysis.theory import Check


def test_check_theory_runs_and_every_formula_holds(cli, tmp_path):
    code, out, err = cli("check-theory", "noise_envs=4000", f"results_dir={tmp_path}")
    assert code == 0, err
    checks = pd.read_csv(tmp_path / "check-theory" / "checks.csv")
    assert checks["ok"].all() and len(checks) > 30
    # One z for the family: all right formulas pass together with probability ≥ 99 %.
    assert (checks["z_fail"] == stats.norm.isf(0.01 / (2 * len(checks)))).all()
    eq27 = checks[checks["group"].str.startswith("cart-pole")]
    # What eq. 27's checks accept, at the default 3000 copies: within ±25 % of the ratio.
    se = (eq27["ci_high"] - eq27["ci_low"]) / (2 * 1.96)
    accepted = eq27["z_fail"] * se + eq27["model_tol"] * eq27["expected"]
    assert (accepted / eq27["expected"]).max() < 0.25
    white = eq27[eq27["group"].str.contains("white")]
    assert sorted(white["expected"].round(12).unique()) == [0.1, 0.2, 0.5]  # shrinks ∝ δ
    assert (eq27[eq27["group"].str.contains("equal")]["expected"].round(12) == 1.0).all()
    assert (tmp_path / "check-theory" / "cartpole_variance.png").is_file()
    # Noise set in seconds: the same correlation time at every δ, for each correlated kind.
    tau = checks[checks["group"].str.endswith("at τ=0.2 s")]
    assert len(tau) == 3 * 4 and (tau["expected"] == 0.2).all()


def test_a_formula_far_outside_its_ci_fails():
    assert Check("g", "q", "f", expected=1.0, measured=1.01, se=0.01).ok
    assert not Check("g", "q", "f", expected=1.0, measured=1.2, se=0.01).ok
    assert Check("g", "q", "f", expected=1.0, measured=1.2, se=0.01, model_tol=0.2).ok


def test_bad_settings_exit_2(cli, tmp_path):
    code, _, err = cli("check-theory", "dts=[0.1,0.03]", f"results_dir={tmp_path}")
    assert code == 2 and "0.03" in err
