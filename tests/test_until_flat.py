"""`reproduce --until-flat`: a panel grown, doubling its episodes, until its curves flatten."""

import pandas as pd
import pytest

from acnoise_cli.cli.reproduce import grow_until_flat


def _row(arm: str, episodes: int, rise_high: float, gain: float = 50.0, n_seeds: int = 10):
    return {"arm": arm, "n_seeds": n_seeds, "episodes": episodes, "rise": rise_high - 2.0,
            "rise_low": rise_high - 4.0, "rise_high": rise_high, "gain": gain}


def _rounds(tables: dict[int, list[dict]], start: int, cap: int, arms: list[str]):
    """Runs the loop on canned summaries: (episodes of each round, the last, what it said)."""
    asked, said = [], []

    def run_round(episodes: int) -> pd.DataFrame:
        asked.append(episodes)
        return pd.DataFrame(tables[episodes])

    last = grow_until_flat(run_round, start, cap, arms, said.append)
    return asked, last, said


def test_rounds_double_until_every_judged_arm_is_flat():
    # Flat: the late change's CI ends below 10 % of the gain (5.0 here).
    tables = {e: [_row("white", e, rise), _row("autocorrelated", e, 1.0)]
              for e, rise in ((25, 30.0), (50, 6.0), (100, 4.9))}
    asked, last, said = _rounds(tables, 25, 1000, ["white", "autocorrelated"])
    assert asked == [25, 50, 100] and last == 100
    assert said[0] == ("not flat at 25 episodes per seed (white +28.0 [+26.0, +30.0] after a "
                       "gain of +50.0 over the last 20 %); going on to 50")
    assert said[-1] == "white, autocorrelated flat at 100 episodes per seed"


def test_only_the_judged_arms_decide():
    tables = {25: [_row("white", 25, 30.0), _row("autocorrelated", 25, 1.0)]}
    asked, _, said = _rounds(tables, 25, 1000, ["autocorrelated"])
    assert asked == [25] and said == ["autocorrelated flat at 25 episodes per seed"]


def test_the_next_round_never_passes_the_cap():
    tables = {e: [_row("white", e, 30.0)] for e in (25, 50, 100)}
    asked, last, said = _rounds(tables, 25, 199, ["white"])
    assert asked == [25, 50, 100] and last == 100
    assert said[-1].startswith("not flat at 100 episodes per seed, and 200 would pass "
                               "--max-episodes 199: white")


def test_too_few_episodes_are_never_flat_and_a_lost_arm_stops_the_rounds():
    nan = float("nan")  # a curve of 10 episodes has no late change to measure
    tables = {10: [_row("white", 10, nan)], 20: [_row("white", 20, 1.0)]}
    asked, _, said = _rounds(tables, 10, 100, ["white"])
    assert asked == [10, 20] and "fewer than the 20 a flat curve is judged on" in said[0]
    lost = {10: [_row("white", 10, 30.0, n_seeds=0)]}
    asked, _, said = _rounds(lost, 10, 100, ["white"])
    assert asked == [10] and said == ["stopped at 10 episodes per seed: no finished seed in "
                                      "white"]


def test_reproduce_until_flat_grows_the_run_in_the_store(cli, tmp_path):
    code, _, err = cli("reproduce", "fig3b", "profile=smoke", "seeds=2", "--workers", "1",
                       "--until-flat", "white", "--max-episodes", "6", f"results_dir={tmp_path}")
    assert code == 0, err
    summary = pd.read_csv(tmp_path / "fig3b" / "summary.csv")
    assert (summary["episodes"] == 6).all()
    assert "fig3b: not flat at 3 episodes per seed (white: 3 episodes per seed" in err
    assert "going on to 6" in err and "12 would pass --max-episodes 6" in err
    runs = sorted(p.name for p in (tmp_path / "runs").iterdir())
    assert len(runs) == 4  # each arm at 3 and at 6 episodes: the shorter runs stay
    figure = tmp_path / "fig3b"
    assert (figure / "summary-6-episodes.md").read_text() == (figure / "summary.md").read_text()
    assert (figure / "summary-3-episodes.md").read_text() != (figure / "summary.md").read_text()
    rounds = (figure / "until-flat.md").read_text().splitlines()
    assert len(rounds) == 2 and all(r.startswith("- 20") for r in rounds)  # dated
    assert "not flat at 3 episodes per seed" in rounds[0] and "going on to 6" in rounds[0]
    assert "not flat at 6 episodes per seed, and 12 would pass --max-episodes 6" in rounds[1]


@pytest.mark.parametrize("args, says", [
    (["fig3", "--until-flat", "all"], "--until-flat judges one panel's curves"),
    (["fig3b", "--until-flat", "whit"], "(white, autocorrelated)"),
    (["fig3b", "--until-flat", "white", "--max-episodes", "2"], "give at least 3"),
    (["fig3b", "--max-episodes", "6"], "only with --until-flat"),
])
def test_bad_until_flat_input_is_one_line_and_trains_nothing(cli, tmp_path, args, says):
    code, out, err = cli("reproduce", *args, "profile=smoke", f"results_dir={tmp_path}")
    assert code == 2 and says in err and len(err.strip().splitlines()) == 1, err
    assert not any(tmp_path.iterdir())
