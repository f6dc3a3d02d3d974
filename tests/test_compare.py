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


def test_reproduce_under_both_densities_then_compare(cli, tmp_path):
    """The flow of docs/running.md: the white arm is trained once and compares equal to
    itself; the noisy arm is trained under each density."""
    for extra in ([], ["algo.density=conditional", "--name", "fig3b-conditional"]):
        code, _, err = cli("reproduce", "fig3b", "profile=smoke", "seeds=2", "--workers", "1",
                           f"results_dir={tmp_path}", *extra)
        assert code == 0, err
    assert len(list((tmp_path / "runs").iterdir())) == 3  # white once, autocorrelated twice
    assert (tmp_path / "fig3b-conditional" / "fig3b.png").is_file()
    a, b = str(tmp_path / "fig3b"), str(tmp_path / "fig3b-conditional")
    out = tmp_path / "cmp.md"
    code, text, err = cli("compare", a, b, "--out", str(out))
    assert code == 0, err
    assert out.read_text().strip() == text.strip()
    assert "- white, episodes 1–3: final return" in text
    assert ("autocorrelated: A actor_critic, density marginal, B actor_critic, density "
            "conditional") in text
    white = next(line for line in text.splitlines() if line.startswith("- white, episodes"))
    assert "B − A +0.0 [+0.0, +0.0] (2 seeds paired)" in white
    assert white.split("A ")[1].split(", B")[0] == white.split("B ")[1].split(";")[0]
    assert text.count("no seed reached it on both sides") == 2  # 3 episodes: never 100

    before = sorted(p.name for p in tmp_path.rglob("*"))
    bad_out = ("--out", str(tmp_path / "cmp.txt"))
    for args, says in ((("compare", str(tmp_path), a), "has no figure.json"),
                       (("compare", a, b, *bad_out), "must end in .md"),
                       (("reproduce", "fig3b", "profile=smoke", f"results_dir={tmp_path}",
                         "--name", "x/y"), "--name 'x/y': give a plain directory name")):
        code, _, err = cli(*args)
        assert code == 2 and says in err and len(err.strip().splitlines()) == 1, err
    assert sorted(p.name for p in tmp_path.rglob("*")) == before
