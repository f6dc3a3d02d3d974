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
from acnoise_cli.analysis.fig3 import (
    _gain_line,
    _hits_line,
    final_verdict,
    hits_by_seed,
    paired_hits,
)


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


def _ramps(delays: dict[int, float | None]) -> pd.DataFrame:
    """Per seed, a return equal to the episode number less its delay (None: always 0)."""
    e = np.arange(1, 201)
    return pd.concat([pd.DataFrame({"seed": s, "episode": e, "sim_time_s": e * 1.0,
                                    "return": 0.0 * e if d is None else e - d})
                      for s, d in delays.items()], ignore_index=True)


def test_episodes_to_threshold_are_paired_over_the_seeds_that_reached_it_in_both_arms():
    meta = {"threshold": 50.0, "block": 10, "threshold_of": "return"}
    # Blocks of 10: episodes 51-60 average 55.5, the first ≥ 50; a delay d adds d.
    white = hits_by_seed(_ramps({0: 0, 1: 0, 2: 0, 3: 0}), meta)
    auto = hits_by_seed(_ramps({0: 0, 1: 10, 2: 20, 3: None}), meta)
    assert list(white) == [60.0] * 4 and list(auto[:3]) == [60.0, 70.0, 80.0]
    assert np.isnan(auto[3])
    got = paired_hits(auto, white, np.random.default_rng(0))
    assert got["n_pairs"] == 3 and got["diff"] == 10.0  # seed 3 never reached it
    assert 0.0 <= got["diff_low"] < 10.0 < got["diff_high"] <= 20.0
    line = _hits_line(pd.Series({f"hits_{k}": v for k, v in got.items()}))
    assert line.startswith("Paired difference of episodes to threshold, autocorrelated − "
                           "white (3 seeds that reached it in both arms): +10 [")
