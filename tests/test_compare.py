"""`acnoise compare`: two figures' arms, seeds paired, on synthetic runs and end to end."""

import numpy as np
import pandas as pd
import pytest

from acnoise_cli.analysis.compare import comparable, compare_arm

META = {"threshold": 50.0, "block": 10, "threshold_of": "return"}


def runs(shift=0.0, episodes=100, seeds=range(10)):
    """Returns that rise by 1 per episode from a seed's own offset, `shift` higher."""
    offsets = np.random.default_rng(0).normal(0, 5, 10)
    return pd.DataFrame([{"seed": s, "episode": e, "return": e + offsets[s] + shift,
                          "status": "finished"}
                         for s in seeds for e in range(1, episodes + 1)])


def test_a_curve_ten_higher_ends_ten_higher_and_reaches_the_threshold_a_block_sooner():
    row = compare_arm(runs(), runs(shift=10.0), META, np.random.default_rng(1))
    assert (row["final_diff"], row["final_diff_low"], row["final_diff_high"]) == \
        pytest.approx((10.0, 10.0, 10.0))
    assert (row["hits_diff"], row["hits_n_pairs"]) == (pytest.approx(-10.0), 10)
    assert row["reach_a"] == row["reach_b"] == 10


def test_a_longer_run_is_compared_over_the_shorter_ones_episodes():
    row = compare_arm(runs(), runs(episodes=150), META, np.random.default_rng(1))
    assert row["episodes"] == 100
    assert row["final_diff"] == pytest.approx(0.0)


def test_seeds_pair_by_index_and_only_seeds_reaching_on_both_sides_count():
    row = compare_arm(runs(), runs(seeds=[0, 1, 2]), META, np.random.default_rng(1))
    assert (row["n_a"], row["n_b"], row["final_n_pairs"]) == (10, 3, 3)
    never = compare_arm(runs(), runs(shift=-200.0), META, np.random.default_rng(1))
    assert never["reach_b"] == 0 and never["hits_n_pairs"] == 0
    assert np.isnan(never["hits_diff"])


def test_a_diverged_seed_is_left_out():
    table = runs(seeds=[0, 1])
    table.loc[table["seed"] == 1, "status"] = "diverged"
    assert set(comparable(table)["seed"]) == {0}


def test_compare_cli_on_a_figure_and_itself_and_its_bad_input(cli, tmp_path):
    code, _, err = cli("reproduce", "fig3b", "profile=smoke", "seeds=2",
                       f"results_dir={tmp_path}")
    assert code == 0, err
    fig = str(tmp_path / "fig3b")
    out = tmp_path / "cmp.md"
    code, text, err = cli("compare", fig, fig, "--out", str(out))
    assert code == 0, err
    assert out.read_text().strip() == text.strip()
    for arm in ("white", "autocorrelated"):
        assert f"- {arm}, episodes 1–3: final return" in text
        assert f"{arm}: A actor_critic, density marginal, B actor_critic, density marginal" in text
    assert text.count("B − A +0.0 [+0.0, +0.0] (2 seeds paired)") == 2
    first = next(line for line in text.splitlines() if "final return A" in line)
    assert first.split("A ")[1].split(", B")[0] == first.split("B ")[1].split(";")[0]
    assert text.count("no seed reached it on both sides") == 2  # 3 episodes: never 100

    before = sorted(p.name for p in tmp_path.rglob("*"))
    bad_out = ("--out", str(tmp_path / "cmp.txt"))
    for args, says in ((("compare", str(tmp_path), fig), "has no figure.json"),
                       (("compare", fig, fig, *bad_out), "must end in .md")):
        code, _, err = cli(*args)
        assert code == 2 and says in err and len(err.strip().splitlines()) == 1, err
    assert sorted(p.name for p in tmp_path.rglob("*")) == before
