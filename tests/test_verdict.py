"""summary.md's verdict on final performance: by the paired CI, once the curves are flat."""

import numpy as np
import pandas as pd
from test_aggregate import saturating_runs, synthetic_runs

from acnoise_cli.analysis.aggregate import (
    final_by_seed,
    late_rise,
    paired_difference,
    tenth_gain,
)
from acnoise_cli.analysis.fig3 import _gain_line, final_verdict


def rows(white: pd.DataFrame, auto: pd.DataFrame) -> tuple[pd.Series, pd.Series]:
    """The two arms' summary rows, as panel_data makes them."""
    rng = np.random.default_rng(0)
    paired = paired_difference(final_by_seed(auto), final_by_seed(white), rng)
    return tuple(pd.Series({"episodes": int(r["episode"].max()), **late_rise(r, rng),
                            **tenth_gain(r, rng), **paired}) for r in (white, auto))


def test_too_few_episodes_are_never_judged():
    assert final_verdict(*rows(saturating_runs(episodes=10), saturating_runs(
        episodes=10, offset=50, seed=1))).startswith("Too few episodes to judge")


def test_a_curve_still_rising_is_not_judged_even_when_the_arms_differ():
    text = final_verdict(*rows(synthetic_runs(), saturating_runs(episodes=100, offset=-50)))
    assert text.startswith("Too few episodes to judge") and "white +20.0" in text
    assert "autocorrelated" not in text.split("episodes:")[1]  # that arm is flat


def test_flat_curves_are_judged_by_the_paired_ci():
    white = saturating_runs()
    higher = final_verdict(*rows(white, saturating_runs(offset=10, seed=1)))
    assert higher == "The paired CI of the difference excludes 0: autocorrelated ends higher."
    same = final_verdict(*rows(white, saturating_runs(seed=1)))
    assert same.startswith("The paired CI of the difference covers 0")


def test_the_gain_line_names_an_arm_that_declined_and_only_it():
    white = saturating_runs()
    declining = white.assign(**{"return": -white["return"]})
    line = _gain_line(*rows(white, declining))
    assert line.endswith("declined (CI below 0): autocorrelated.") and "white +" in line
    assert _gain_line(*rows(white, white)).endswith("no arm's CI lies below 0.")
