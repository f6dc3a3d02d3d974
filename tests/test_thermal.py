"""The servo thermal model against its closed form, and its columns in old and new stores."""

import json

import numpy as np
import pandas as pd
import pytest

from acnoise_cli.core.columns import EPISODE_COLUMNS, LATER_COLUMNS
from acnoise_cli.core.metrics import AX12, ServoThermal, servo_temperature, temperature_rise
from acnoise_cli.store.load import load
from acnoise_cli.train.episode_stats import EpisodeStats

SERVO = ServoThermal(thermal_resistance_k_per_w=40.0, time_constant_s=100.0)


def test_a_constant_torque_heats_as_the_closed_form_at_every_step():
    dt, steps, share = 0.03, 4000, 0.3  # 120 s: past one time constant
    rise = temperature_rise(np.full((steps, 1), share * 20.0), 20.0, dt, SERVO)[:, 0]
    t = dt * np.arange(1, steps + 1)
    steady = SERVO.thermal_resistance_k_per_w * SERVO.stall_heat_w * share**2
    np.testing.assert_allclose(rise, steady * (1 - np.exp(-t / SERVO.time_constant_s)),
                               rtol=1e-12)


def test_heat_goes_with_the_square_of_the_torque_share_of_each_servo():
    forces = np.array([[10.0, -1.0], [10.0, -1.0]])  # servo 1 at half its limit, 2 at a tenth
    rise = temperature_rise(forces, np.array([20.0, 10.0]), 0.03, SERVO)
    assert rise[-1, 0] / rise[-1, 1] == pytest.approx((0.5 / 0.1) ** 2)
    assert np.array_equal(temperature_rise(-forces, [20.0, 10.0], 0.03, SERVO), rise)


def test_a_servo_cools_toward_ambient_by_its_time_constant_once_unloaded():
    forces = np.r_[np.full((100, 1), 20.0), np.zeros((100, 1))]
    rise = temperature_rise(forces, 20.0, 0.03, SERVO)[:, 0]
    np.testing.assert_allclose(rise[101:] / rise[100:-1], np.exp(-0.03 / 100.0), rtol=1e-12)


def test_the_episode_figures_are_the_peak_and_the_mean_of_the_rise():
    forces = np.random.default_rng(0).normal(0, 5, (400, 21))
    rise = temperature_rise(forces, 20.0, 0.03)
    got = servo_temperature(forces, 20.0, 0.03)
    assert got == {"temp_rise_peak": rise.max(), "temp_rise_mean": rise.mean()}
    assert servo_temperature(np.zeros((0, 21)), 20.0, 0.03) == {"temp_rise_peak": 0.0,
                                                                "temp_rise_mean": 0.0}


def test_the_ax12_defaults_follow_its_datasheet_stall_point():
    assert AX12.stall_heat_w == pytest.approx(12.0 * 1.5)  # 8 Ω · (1.5 A)²


def test_each_logged_episode_carries_its_temperature():
    stats = EpisodeStats(1, 2, 50, force_limit=np.array([20.0, 10.0]))
    for _ in range(50):
        stats.add(np.zeros((1, 2)), np.array([[4.0, -2.0]]), np.ones(1))
    row = stats.pop(0, terminated=False, dt=0.03)
    want = servo_temperature(np.tile([4.0, -2.0], (50, 1)), np.array([20.0, 10.0]), 0.03)
    assert {k: row[k] for k in want} == want and set(EPISODE_COLUMNS) <= set(row)


def test_a_store_written_before_the_columns_resumes_in_its_own_layout(cli, tmp_path):
    base = ["train", "dt=0.1", "seeds=1", "checkpoint_seconds=0", "checkpoint_every=300",
            f"results_dir={tmp_path}"]
    assert cli(*base, "episodes=30")[0] == 0
    (seed_dir,) = (tmp_path / "runs").glob("*/seed0")
    log = seed_dir / "episodes.csv"
    old = pd.read_csv(log).drop(columns=list(LATER_COLUMNS))
    marked = old.assign(**{"return": old["return"].where(old.index < 29, 12345.0)})
    log.write_text(marked.to_csv(index=False))  # the last row, re-logged by the resume, marked
    meta = json.loads((seed_dir / "meta.json").read_text())
    (seed_dir / "meta.json").write_text(json.dumps({**meta, "status": "running"}))
    (ckpt,) = (tmp_path / "runs").glob("*/checkpoint-*.npz")
    ckpt.write_bytes(b"damaged")  # so it resumes from the one before, and logs episodes again
    code, _, err = cli(*base, "episodes=30")
    assert code == 0 and "resuming from" in err
    resumed = pd.read_csv(log)
    assert list(resumed.columns) == list(old.columns) and len(resumed) == 30
    assert not resumed.isna().any().any()  # every row has the old layout's fields
    assert resumed["return"].iloc[-1] == old["return"].iloc[-1]  # logged again, unmarked
    loaded = load(tmp_path)
    assert len(loaded) == 30 and loaded[list(LATER_COLUMNS)].isna().all().all()


def _seed_with(seed_dir, seed, speeds, fell):
    """A seed directory holding only eval.csv and baseline.csv, at the given speeds."""
    seed_dir.mkdir(parents=True)
    (seed_dir / "meta.json").write_text(json.dumps({"seed": seed, "status": "finished"}))
    for name, speed in (("eval.csv", speeds[0]), ("baseline.csv", speeds[1])):
        rows = [{c: 0.0 for c in EPISODE_COLUMNS} | {"episode": e + 1, "forward_speed": v,
                                                     "terminated": fell and name != "eval.csv"}
                for e, v in enumerate(speed)]
        pd.DataFrame(rows, columns=list(EPISODE_COLUMNS)).to_csv(seed_dir / name, index=False)


def test_the_summary_sets_the_trained_walk_against_the_primitive_alone(tmp_path):
    from acnoise_cli.analysis.fig3 import _against_primitive, _primitive_line

    dirs, gains = [], [0.10, 0.30, 0.20, 0.25]
    for seed, gain in enumerate(gains):
        dirs.append(tmp_path / f"seed{seed}")
        _seed_with(dirs[-1], seed, ([0.8 + gain, 0.8 + gain], [0.8, 0.8]), fell=seed == 0)
    got = _against_primitive(dirs, np.random.default_rng(0))
    assert got["eval_speed"] == pytest.approx(0.8 + np.mean(gains))
    assert got["base_speed"] == pytest.approx(0.8) and got["base_terminated"] == 0.25
    assert got["speed_diff"] == pytest.approx(np.mean(gains)) and got["speed_n_pairs"] == 4
    assert min(gains) - 1e-9 <= got["speed_diff_low"] < got["speed_diff"] < got["speed_diff_high"]
    assert got["speed_diff_high"] <= max(gains) + 1e-9
    line = _primitive_line(got)
    assert f"+{100 * np.mean(gains) / 0.8:.0f} %" in line and "falls in 25.0 %" in line


def test_the_summary_says_what_spinning_cost_each_arm_and_the_paired_gap(tmp_path):
    from acnoise_cli.analysis.fig3 import _spin_line, _spins, _with_spin_cost

    white = pd.Series([40.0, 38.0, 42.0, 36.0])
    auto = pd.Series([20.0, 19.0, 18.0, 17.0])
    table = pd.DataFrame({"arm": ["white", "autocorrelated"], "diff": [19.5, 19.5]})
    got = _with_spin_cost(table, {"white": white, "autocorrelated": auto},
                          np.random.default_rng(0)).set_index("arm")
    assert got.loc["white", "spin_cost"] == pytest.approx(39.0)
    assert got.loc["autocorrelated", "spin_cost"] == pytest.approx(18.5)
    assert got.loc["white", "spin_diff"] == got.loc["autocorrelated", "spin_diff"] == -20.5
    lo, hi = got.loc["white", "spin_diff_low"], got.loc["white", "spin_diff_high"]
    assert -24.0 <= lo < -20.5 < hi <= -19.0  # within the pairs' differences, -24 … -19
    line = _spin_line(got.loc["white"], got.loc["autocorrelated"])
    assert "white 39.0 [" in line and "autocorrelated 18.5 [" in line
    assert "accounts for +20.5 of the final return's paired difference +19.5" in line
    # Stores from before the column (NaN) and the planar walker (0 throughout) say nothing.
    assert not _spins(pd.DataFrame({"spin_cost": [np.nan, 1.0]}))
    assert not _spins(pd.DataFrame({"spin_cost": [0.0, 0.0]}))
    assert _spins(pd.DataFrame({"spin_cost": [0.0, 0.5]})) and not _spins(pd.DataFrame({"x": [1]}))
