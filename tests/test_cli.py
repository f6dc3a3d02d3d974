"""The command line end to end: exit codes, files written, messages."""

import subprocess
import sys

import pandas as pd
import pytest
import yaml


def test_help_lists_every_command(cli):
    code, out, _ = cli("--help")
    assert code == 0
    for command in ("config", "plot-noise"):
        assert command in out


def test_config_prints_yaml_with_effective_values(cli):
    code, out, _ = cli("config", "task=cartpole", "dt=0.01")
    assert code == 0
    eff = yaml.safe_load(out)["effective"]
    assert (eff["gamma"], eff["lam"], eff["actor_lr"], eff["M"], eff["sigma"]) == (
        0.995, 0.95, 0.0003, 10, 2)
    assert eff["power"] == pytest.approx(0.4)
    assert "# derived (eq. 28" in out


def test_plot_noise_writes_figure_pdf_and_series(cli, tmp_path):
    code, out, _ = cli("plot-noise", f"results_dir={tmp_path}")
    assert code == 0
    paths = out.split()
    assert [p.rsplit(".", 1)[1] for p in paths] == ["png", "pdf", "csv"]
    series = pd.read_csv(tmp_path / "fig1" / "fig1.csv")
    assert series["power"].to_numpy() == pytest.approx(0.02)
    assert set(series["row"]) == {"white", "autocorrelated"}
    per_panel = series.groupby(["row", "col"]).agg(dt=("dt", "first"), n=("xi", "size"))
    assert (per_panel["n"] * per_panel["dt"]).to_numpy() == pytest.approx(2.0)  # 2 s each
    assert (tmp_path / "fig1" / "fig1.png").stat().st_size > 10_000


def test_plot_noise_out_option_and_power_override(cli, tmp_path):
    code, _, _ = cli("plot-noise", "power=0.05", "--out", str(tmp_path / "f.png"))
    assert code == 0
    assert pd.read_csv(tmp_path / "f.csv")["power"].to_numpy() == pytest.approx(0.05)
    assert (tmp_path / "f.pdf").exists()


@pytest.mark.parametrize("args", [
    ["config", "task=foo"], ["config", "dt=0"], ["config", "policy.M=0"],
    ["config", "policy.sigma=-2"], ["config", "dt=0.03"], ["config", "dt=x"],
    ["config", "dt=["], ["plot-noise", "power=-1"], ["plot-noise", "white=[{dt: 0}]"],
    ["train", "device=cuda"], ["train", "task=walker", "dt=0.029"],
    ["train", "algo=acer", "algo.actor_out_init=-1"], ["train", "algo.hidden=x"],
    ["train", "algo=acer", "algo.optimizer=rmsprop"],
    ["train", "algo=acer", "policy=pink", "algo.density=conditional"],
    ["train", "algo.density=joint"], ["train", "algo.density=conditional", "policy=pink"],
    ["train", "algo=acer", "algo.truncation=0"], ["train", "algo=acer", "algo.truncation=-1"],
    ["train", "algo=acer", "algo.memory=100", "algo.window=200"],
    ["train", "algo=acer", "device=tpu"], ["train", "algo=acer", "device=cuda:x"],
    ["train", "algo=acer", "algo.truncation_kind=cut"],
    ["train", "algo=acer", "algo.updates_per_step=-0.5"],
    ["train", "progress_every_s=0"], ["train", "algo.pathwise=maybe"],
    ["train", "algo.score=future"],
    ["config", "dt=0.02", "policy.correlation_time_s=0.15"],
    ["config", "policy=white", "policy.correlation_time_s=0.2"],
    ["config", "policy.correlation_time_s=0.2", "policy.M=3"],
    ["config", "policy.power=0.1", "policy.sigma=1"], ["config", "policy.power=-1"],
    ["config", "policy=ou", "policy.correlation_time_s=0.1"],
    ["check-theory", "correlation_time_s=0.15"], ["reproduce", "fig3b", "progress_every_s=x"],
])
def test_bad_input_exits_2_with_one_line(cli, args, tmp_path):
    code, out, err = cli(*args, f"results_dir={tmp_path / 'r'}")
    assert code == 2
    assert len(err.strip().splitlines()) == 1 and err.startswith("acnoise: error: ")
    assert not (tmp_path / "r").exists()  # nothing written for bad input


def test_an_arm_whose_replay_memory_the_machine_cannot_hold_is_one_line_before_any_write(
        cli, tmp_path, monkeypatch):
    """Fig. 3a's autocorrelated arm under the history score stores a trace per step: 3.1 GB
    for 10 seeds, more than a machine of 1 GiB, where the base config (no trace) fits."""
    monkeypatch.setattr("acnoise_cli.algos.replay.device_memory_bytes", lambda device: 2**30)
    code, _, err = cli("train", "experiment=fig3a", "arm=autocorrelated",
                       "algo.density=conditional", "algo.score=history", "episodes=1",
                       f"results_dir={tmp_path / 'r'}")
    assert code == 2 and len(err.strip().splitlines()) == 1
    assert "memory=100000: the replay memory of 10 seed(s)" in err and "batch_size" in err
    assert not (tmp_path / "r").exists()


def test_console_script_prints_no_traceback():
    proc = subprocess.run([sys.executable, "-m", "acnoise_cli.cli", "config", "dt=0.07"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr and "nearest valid" in proc.stderr


@pytest.mark.parametrize("args", [
    ["plot-noise", "--out", "/proc/forbidden/x.png"],
    ["plot-noise", "results_dir=/proc/forbidden"],
    ["check-theory", "results_dir=/proc/forbidden"],
    ["train", "episodes=1", "seeds=[0]", "results_dir=/proc/forbidden"],
    ["reproduce", "fig3b", "profile=smoke", "results_dir=/proc/forbidden"],
])
def test_every_writing_command_says_in_one_line_that_it_cannot_write(cli, args):
    code, _, err = cli(*args)
    assert code == 2
    assert err.startswith("acnoise: error: ") and len(err.strip().splitlines()) == 1
    assert "/proc/forbidden" in err and "not writable" in err


def test_plot_of_an_unwritable_figure_directory_is_one_line(cli, tmp_path, monkeypatch):
    (tmp_path / "figure.json").write_text("{}")
    monkeypatch.setattr("tempfile.NamedTemporaryFile", _refuse)
    code, _, err = cli("plot", str(tmp_path))
    assert code == 2 and f"path={tmp_path} is not writable" in err


@pytest.mark.parametrize("text", ["{}", "not json", "[1, 2]"])
def test_plot_and_compare_of_a_malformed_figure_json_are_one_line(cli, tmp_path, text):
    (tmp_path / "figure.json").write_text(text)
    for args in (("plot", str(tmp_path)), ("compare", str(tmp_path), str(tmp_path))):
        code, out, err = cli(*args)
        assert code == 2 and out == "" and len(err.strip().splitlines()) == 1, err
        assert "is not one that `acnoise reproduce` writes" in err
    assert [p.name for p in tmp_path.iterdir()] == ["figure.json"]


def _refuse(*args, **kwargs):
    raise PermissionError(13, "Permission denied")


@pytest.mark.parametrize("where", ["no/such/dir", "."])
def test_runs_of_a_directory_without_runs_is_one_line_and_exit_2(cli, tmp_path, where):
    code, out, err = cli("runs", str(tmp_path / where))
    assert code == 2 and out == ""
    assert err.startswith("acnoise: error: ") and "holds no runs" in err


@pytest.mark.parametrize("arm, sigma, M", [("white", 0.5, 1), ("autocorrelated", 0.3, 3)])
def test_config_of_one_arm_prints_that_arms_values(cli, arm, sigma, M):
    code, out, _ = cli("config", "experiment=fig3a", f"arm={arm}")
    assert code == 0
    cfg = yaml.safe_load(out)
    assert (cfg["effective"]["sigma"], cfg["effective"]["M"]) == (sigma, M)
    assert cfg["task"]["name"] == "half_cheetah"


def test_config_of_an_unknown_arm_is_one_line(cli):
    code, _, err = cli("config", "experiment=fig3a", "arm=pink")
    assert code == 2 and "arm=pink is not an arm of experiment=fig3a" in err


def test_off_a_terminal_progress_is_a_plain_line_per_arm(capsys):
    from acnoise_cli.cli.console import console, parallel_progress

    assert not console.is_terminal  # pytest captures stderr
    with parallel_progress(["a", "b"], [4, 2], interval_s=0.0) as on_episodes:
        on_episodes("a", 2, 10.0)
        on_episodes("b", 2, -1.0)
    lines = capsys.readouterr().err.splitlines()
    assert lines[0].startswith("a: 2/4 episodes, ETA ") and lines[0].endswith("recent return 10.0")
    assert lines[-1] == "b: 2/2 episodes, ETA done, recent return -1.0"
    assert not any("\x1b" in line or "━" in line for line in lines)  # no rich redraws


def test_episodes_found_done_count_but_do_not_speed_up_the_eta(capsys, monkeypatch):
    """A resumed run reports its checkpoint's episodes as NaN-scored: they count towards the
    total, but the rate (hence the ETA) is of the episodes trained in this process."""
    from acnoise_cli.cli import console as console_mod

    now = [0.0]
    monkeypatch.setattr(console_mod.time, "monotonic", lambda: now[0])
    with console_mod.parallel_progress(["a"], [100], interval_s=1e9) as on_episodes:
        on_episodes("a", 80, float("nan"))  # from a checkpoint
        now[0] = 10.0
        on_episodes("a", 10, 5.0)  # 10 episodes in 10 s: 10 left, 10 s to go
    line = capsys.readouterr().err.splitlines()[-1]
    assert line == "a: 90/100 episodes, ETA 0:00:10, recent return 5.0"


def test_an_arm_that_waited_for_a_core_is_timed_from_its_own_start(capsys, monkeypatch):
    """With one worker the arms run one after another: the second's rate is over its own
    time (from its worker's start message), not since the first arm began."""
    from acnoise_cli.cli import console as console_mod

    now = [0.0]
    monkeypatch.setattr(console_mod.time, "monotonic", lambda: now[0])
    with console_mod.parallel_progress(["a", "b"], [100, 100], interval_s=1e9) as on_episodes:
        on_episodes("a", 0, float("nan"))
        now[0] = 100.0
        on_episodes("a", 100, 1.0)
        on_episodes("b", 0, float("nan"))  # b's worker starts once a is done
        now[0] = 110.0
        on_episodes("b", 10, 2.0)  # 10 episodes in 10 s: 90 left, 90 s to go
    line = capsys.readouterr().err.splitlines()[-1]
    assert line == "b: 10/100 episodes, ETA 0:01:30, recent return 2.0"


def test_the_plain_eta_follows_the_recent_rate_once_episodes_grow_longer(capsys, monkeypatch):
    """100 episodes in the first 100 s (a robot that falls at once), then one per 90 s: after
    RATE_WINDOW_S of the slow ones the rate is theirs alone, 880 left at 90 s each, where
    the rate since the start would say under 4 hours."""
    from acnoise_cli.cli import console as console_mod

    now = [0.0]
    monkeypatch.setattr(console_mod.time, "monotonic", lambda: now[0])
    assert console_mod.RATE_WINDOW_S == 900.0
    with console_mod.parallel_progress(["a"], [1000], interval_s=0.0) as on_episodes:
        on_episodes("a", 0, float("nan"))
        now[0] = 100.0
        on_episodes("a", 100, 1.0)
        for k in range(1, 21):
            now[0] = 100.0 + 90.0 * k
            on_episodes("a", 1, 1.0)
    line = capsys.readouterr().err.splitlines()[-1]
    assert line == "a: 120/1000 episodes, ETA 22:00:00, recent return 1.0"


def test_the_live_bar_counts_a_resumed_pieces_episodes_but_not_in_its_rate(monkeypatch):
    """On a terminal: a second piece of an arm that resumes mid-run adds its checkpoint's
    episodes to the bar, and the rate behind the ETA restarts instead of jumping."""
    from acnoise_cli.cli import console as console_mod

    now, bars = [0.0], []
    monkeypatch.setattr(console_mod.console, "_force_terminal", True)
    monkeypatch.setattr(console_mod.console, "get_time", lambda: now[0])
    make_bar = console_mod._progress_bar
    monkeypatch.setattr(console_mod, "_progress_bar", lambda: bars.append(make_bar()) or bars[0])
    with console_mod.parallel_progress(["a"], [100]) as on_episodes:
        for t, count, score in ((0, 10, 1.0), (10, 10, 1.0), (11, 50, float("nan")),
                                (21, 10, 1.0), (31, 10, 1.0)):
            now[0] = t
            on_episodes("a", count, score)
        task = bars[0].tasks[0]
        assert task.completed == 90
        assert task.speed == pytest.approx(1.0)  # 10 episodes in 10 s, the checkpoint's not
