"""The results store: skip finished runs, resume interrupted ones bit-identically, locks."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from acnoise_cli.core.errors import UserError
from acnoise_cli.store import snapshot
from acnoise_cli.store.load import load
from acnoise_cli.store.locks import seed_locks

# Long enough (~1 s of training) that a kill 0.2 s after the first checkpoint finds it running.
BASE = ["train", "dt=0.1", "seeds=2"]
TRAIN = [*BASE, "episodes=500", "checkpoint_seconds=0", "checkpoint_every=300"]
# No kill needed, so shorter: still 40 checkpoints, the last two 300 steps apart.
SHORT_TRAIN = [*BASE, "episodes=60", "checkpoint_seconds=0", "checkpoint_every=300"]


def seed_dirs(root):
    return sorted((root / "runs").glob("*/seed*"))


def returns(root):
    frame = load(root)
    return frame.sort_values(["seed", "episode"])[["seed", "episode", "return"]].reset_index(
        drop=True)


def test_finished_runs_are_skipped(cli, tmp_path):
    args = [*BASE, "episodes=3", f"results_dir={tmp_path}"]
    assert cli(*args)[0] == 0
    log = seed_dirs(tmp_path)[0] / "episodes.csv"
    before = (log.stat().st_mtime_ns, log.read_text())
    assert cli(*args)[0] == 0
    assert (log.stat().st_mtime_ns, log.read_text()) == before


def test_kill_9_then_rerun_equals_the_uninterrupted_run(cli, tmp_path):
    assert cli(*TRAIN, f"results_dir={tmp_path / 'whole'}")[0] == 0
    root = tmp_path / "killed"
    cmd = [sys.executable, "-m", "acnoise_cli.cli", *TRAIN, f"results_dir={root}"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 120
    while not list(root.glob("runs/*/checkpoint-*.npz")) and time.time() < deadline:
        time.sleep(0.01)
    time.sleep(0.2)  # let it run past the checkpoint, so the rerun must drop logged rows
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    meta = json.loads((seed_dirs(root)[0] / "meta.json").read_text())
    assert meta["status"] == "running", "the run finished before it was killed"
    code, _, err = cli(*TRAIN, f"results_dir={root}")
    assert code == 0, err
    assert "1000/1000 episodes, ETA done" in err  # the checkpoint's episodes count as done
    pd.testing.assert_frame_equal(returns(root), returns(tmp_path / "whole"))
    assert json.loads((seed_dirs(root)[0] / "meta.json").read_text())["resumed"]


def test_checkpoints_load_without_pickle(cli, tmp_path):
    args = [*BASE, "episodes=2", "checkpoint_every=100", "checkpoint_seconds=0"]
    assert cli(*args, f"results_dir={tmp_path}")[0] == 0
    (ckpt,) = tmp_path.glob("runs/*/checkpoint-*.npz")
    arrays, plain, extra = snapshot.load(ckpt)
    assert extra["seeds"] == [0, 1] and "agent.nets.params" in arrays
    assert arrays["agent.nets.params"].shape[0] == 2


def test_two_processes_on_one_config_do_not_collide(cli, tmp_path):
    # Far more episodes than the first process can train before it is killed: with 400, it
    # could finish (and let go of its locks) before the second one looked, on a busy machine.
    args = [*BASE, "episodes=100000", f"results_dir={tmp_path}"]
    proc = subprocess.Popen([sys.executable, "-m", "acnoise_cli.cli", *args],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 120
    while not list(tmp_path.glob("runs/*/.lock-seed*")) and time.time() < deadline:
        time.sleep(0.01)
    assert list(tmp_path.glob("runs/*/.lock-seed*")), "the first process took no lock in 120 s"
    code, _, err = cli(*args)
    proc.kill()
    proc.wait()
    assert code == 2 and "in use by process" in err and " on " in err  # pid and host


def _hold_locks_until_killed(base, seeds) -> int:
    """A child process that takes the seeds' locks and sleeps; its pid, once it holds them."""
    read, write = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: no pytest, no cleanup, just the locks
        try:
            with seed_locks(base, seeds):
                os.write(write, b"x")
                time.sleep(60)
        finally:
            os._exit(0)
    os.close(write)
    assert os.read(read, 1) == b"x"
    os.close(read)
    return pid


def _wait_until_zombie(pid: int) -> None:
    """Dead but not reaped: where a pid check (os.kill(pid, 0)) still says alive."""
    deadline = time.time() + 10
    while Path(f"/proc/{pid}/stat").read_text().split(")")[-1].split()[0] != "Z":
        assert time.time() < deadline
        time.sleep(0.001)


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads /proc (Linux)")
def test_a_killed_holders_lock_is_free_at_once_twenty_times_in_a_row(tmp_path):
    base = tmp_path / "runs" / "cfg"
    for _ in range(20):
        pid = _hold_locks_until_killed(base, [0, 1])
        with pytest.raises(UserError, match=f"in use by process {pid} on "), seed_locks(base, [1]):
            pass
        os.kill(pid, signal.SIGKILL)
        _wait_until_zombie(pid)
        with seed_locks(base, [0, 1]):  # at once, before the killed one is reaped
            assert sorted(p.name for p in base.glob(".lock-*")) == [".lock-seed0", ".lock-seed1"]
        os.waitpid(pid, 0)
    assert list(base.glob(".lock-*")) == []  # released locks leave no files


def test_other_config_in_the_same_dir_runs_beside(cli, tmp_path):
    for dt in ("0.1", "0.05"):
        assert cli("train", f"dt={dt}", "seeds=1", "episodes=2", f"results_dir={tmp_path}")[0] == 0
    assert len(list((tmp_path / "runs").iterdir())) == 2


def test_corrupt_and_partial_files_are_reported_and_skipped(cli, tmp_path, capsys):
    assert cli("train", "dt=0.1", "seeds=3", "episodes=2", f"results_dir={tmp_path}")[0] == 0
    dirs = seed_dirs(tmp_path)
    (dirs[0] / "meta.json").write_text("{not json")
    (dirs[1] / "episodes.csv").write_bytes(b"\\x00\\xff garbage")
    frame = load(tmp_path)
    err = capsys.readouterr().err
    assert set(frame["seed"]) == {2} and "seed0" in err and "seed1" in err


def test_a_diverging_run_is_marked_with_where_it_happened(cli, tmp_path):
    code, _, err = cli("train", "dt=0.1", "seeds=2", "episodes=5", "algo.critic_lr=1e6",
                       "algo.actor_lr=1e6", f"results_dir={tmp_path}")
    assert code == 0, err
    metas = [json.loads((d / "meta.json").read_text()) for d in seed_dirs(tmp_path)]
    diverged = [m for m in metas if m["status"] == "diverged"]
    assert diverged and all("diverged at episode" in m["detail"] for m in diverged)
    frame = load(tmp_path)  # episodes logged before the divergence keep the run's status
    assert set(frame.loc[frame["status"] == "diverged", "seed"]) <= {m["seed"] for m in diverged}
    assert not set(frame.loc[frame["status"] == "finished", "seed"]) & {m["seed"] for m in diverged}


def test_two_configs_train_concurrently_into_one_results_dir(tmp_path):
    procs = [subprocess.Popen([sys.executable, "-m", "acnoise_cli.cli", "train", f"dt={dt}",
                               "seeds=2", "episodes=4", f"results_dir={tmp_path}"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
             for dt in ("0.1", "0.05")]
    for proc in procs:
        assert proc.wait(timeout=300) == 0, proc.stderr.read()
    frame = load(tmp_path)
    assert frame.groupby("dt")["seed"].nunique().to_dict() == {0.05: 2, 0.1: 2}
    assert (frame.groupby(["dt", "seed"])["episode"].max() == 4).all()


def test_a_different_budget_is_a_different_run(cli, tmp_path):
    for episodes in ("2", "3"):
        assert cli("train", "dt=0.1", "seeds=1", f"episodes={episodes}",
                   f"results_dir={tmp_path}")[0] == 0
    lengths = sorted(load(tmp_path).groupby("run")["episode"].max())
    assert lengths == [2, 3]


def test_a_full_disk_is_a_clear_error_and_the_rerun_resumes(cli, tmp_path, monkeypatch):
    from acnoise_cli.store.results import SeedRun

    original = SeedRun.append_episode
    calls = {"n": 0}

    def filling_up(self, row):
        calls["n"] += 1
        if calls["n"] > 5:
            raise OSError(28, "No space left on device")
        original(self, row)

    args = [*BASE, "episodes=6", "checkpoint_every=200", "checkpoint_seconds=0",
            f"results_dir={tmp_path}"]
    monkeypatch.setattr(SeedRun, "append_episode", filling_up)
    code, _, err = cli(*args)
    last = err.strip().splitlines()[-1]  # after the progress bar it had drawn so far
    assert code == 2 and last.startswith("acnoise: error:") and "No space left" in last
    monkeypatch.setattr(SeedRun, "append_episode", original)
    assert cli(*args)[0] == 0
    assert (load(tmp_path).groupby("seed")["episode"].max() == 6).all()


def test_checkpoints_wait_for_checkpoint_seconds(tmp_path):
    from acnoise_cli.train.checkpoints import CheckpointRule

    rule = CheckpointRule(tmp_path / "c.npz", every=100, seconds=60.0)
    assert rule.limit(250) == 50 and not rule.due(300, since_last=59.0)
    assert rule.due(300, since_last=60.0) and not rule.due(301, since_last=600.0)
    assert CheckpointRule().limit(250) > 10**12 and not CheckpointRule().due(0, 1e9)


def _fake_seed(config_dir: Path, seed: int, status: str, episodes: int, task: str) -> None:
    seed_dir = config_dir / f"seed{seed}"
    seed_dir.mkdir(parents=True)
    (seed_dir / "meta.json").write_text(json.dumps({"seed": seed, "status": status}))
    eff = {"dt": 0.005, "M": 20, "sigma": 0.035, "episodes": 3000}
    (seed_dir / "config.yaml").write_text(yaml.safe_dump(
        {"task": {"name": task}, "policy": {"name": "autocorrelated"}, "effective": eff}))
    (seed_dir / "episodes.csv").write_text("episode\n" + "1\n" * episodes)


def test_runs_table_keeps_one_line_per_run_at_80_columns(tmp_path):
    from rich.console import Console

    from acnoise_cli.cli.console import runs_table

    for k, task in enumerate(("dmc_cheetah_run", "half_cheetah", "walker_gait")):
        config_dir = tmp_path / "runs" / f"{task}-autocorrelated-dt0.005-{k}bcdef12"
        for seed in range(10):
            _fake_seed(config_dir, seed, "finished" if seed < 7 else "running",
                       2999 if seed < 7 else 1234, task)
    console = Console(width=80, record=True, color_system=None)
    console.print(runs_table(tmp_path, 80))
    lines = console.export_text().splitlines()
    rows = [line for line in lines if "bcdef12" in line]
    assert len(rows) == 3 and max(map(len, lines)) <= 80
    assert all("7/10 done" in row and "1234–2999/3000" in row for row in rows)
    assert [row.split()[-1] for row in rows] == ["0bcdef12", "1bcdef12", "2bcdef12"]


def _as_if_killed_after_its_last_checkpoint(root):
    """A finished run made to look interrupted: its seeds' status back to running."""
    for seed_dir in seed_dirs(root):
        meta = json.loads((seed_dir / "meta.json").read_text())
        (seed_dir / "meta.json").write_text(json.dumps({**meta, "status": "running"}))


@pytest.mark.parametrize("damaged", [["checkpoint"], ["checkpoint", "previous"]])
def test_a_corrupt_checkpoint_is_recovered_and_the_numbers_equal_the_uninterrupted_run(
        cli, tmp_path, damaged):
    whole, root = tmp_path / "whole", tmp_path / "damaged"
    for where in (whole, root):
        assert cli(*SHORT_TRAIN, f"results_dir={where}")[0] == 0
    (ckpt,) = root.glob("runs/*/checkpoint-*.npz")
    files = {"checkpoint": ckpt, "previous": snapshot.previous(ckpt)}
    _as_if_killed_after_its_last_checkpoint(root)
    for name in damaged:
        files[name].write_bytes(np.random.default_rng(0).bytes(100))
    code, _, err = cli(*SHORT_TRAIN, f"results_dir={root}")
    assert code == 0
    said = [line for line in err.splitlines() if line.startswith("acnoise: ")]
    assert len(said) == 1 and f"{ckpt.name} is unreadable" in said[0]
    assert ("start over" in said[0]) == (len(damaged) == 2)
    assert ("resuming from" in said[0]) == (len(damaged) == 1)
    pd.testing.assert_frame_equal(returns(root), returns(whole))
    assert all(json.loads((d / "meta.json").read_text())["status"] == "finished"
               for d in seed_dirs(root))


def test_a_checkpoint_whose_contents_changed_fails_its_checksum(tmp_path):
    from types import SimpleNamespace

    path = tmp_path / "c.npz"
    snapshot.save(path, SimpleNamespace(w=np.arange(3.0)))
    snapshot.save(path, SimpleNamespace(w=np.arange(4.0)))  # the first is kept as previous
    assert snapshot.load(snapshot.previous(path))[0]["w"].shape == (3,)
    with np.load(path) as data:
        payload = {k: data[k] for k in data.files}
    payload["a/w"] = payload["a/w"] + 1  # a well-formed file with other numbers
    np.savez(path, **payload)
    with pytest.raises(snapshot.CorruptSnapshot, match="checksum"):
        snapshot.load(path)


def test_an_atomic_write_that_fails_leaves_the_old_file_and_no_temp_file(tmp_path, monkeypatch):
    from acnoise_cli.store.files import atomic_write_text

    target = tmp_path / "meta.json"
    atomic_write_text(target, "old")

    def fail(*args):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "replace", fail)
    with pytest.raises(OSError, match="No space"):
        atomic_write_text(target, "new")
    assert target.read_text() == "old" and sorted(p.name for p in tmp_path.iterdir()) == [
        "meta.json"]


def test_a_partial_last_episode_row_is_skipped_and_reported(cli, tmp_path, capsys):
    assert cli("train", "dt=0.1", "seeds=1", "episodes=3", f"results_dir={tmp_path}")[0] == 0
    (log,) = [d / "episodes.csv" for d in seed_dirs(tmp_path)]
    with log.open("a") as handle:
        handle.write("4,800,80.0,12.5")  # a kill mid-write: the row's first four fields
    capsys.readouterr()
    frame = load(tmp_path)
    assert frame["episode"].tolist() == [1, 2, 3]
    assert "ignoring 1 partial episode rows" in capsys.readouterr().err


def test_tensorboard_events_hold_the_numbers_of_episodes_csv(cli, tmp_path):
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    code, _, err = cli("train", "dt=0.1", "seeds=2", "episodes=4", "logger=tensorboard",
                       f"results_dir={tmp_path}")
    assert code == 0, err
    for seed_dir in seed_dirs(tmp_path):
        events = EventAccumulator(str(seed_dir / "tensorboard"))
        events.Reload()
        episodes = pd.read_csv(seed_dir / "episodes.csv")
        for column in ("return", "length", "mean_sq_action_increment", "mean_sq_jerk"):
            logged = events.Scalars(f"episode/{column}")
            assert [e.step for e in logged] == episodes["episode"].tolist()
            # TensorBoard stores float32.
            np.testing.assert_array_equal([e.value for e in logged],
                                          episodes[column].to_numpy(np.float32))


def test_an_unknown_logger_is_one_line_and_writes_nothing(cli, tmp_path):
    code, _, err = cli("train", "logger=wandb", f"results_dir={tmp_path / 'r'}")
    assert code == 2 and "logger=wandb is unknown; valid: none, tensorboard" in err
    assert not (tmp_path / "r").exists()


def test_settings_added_later_leave_existing_run_names_alone():
    """policy.correlation_time_s and policy.power, while null, are out of the hash: a store
    written before they existed keeps its names, so its runs are reused and resumed (the
    names below are those of commit fb44f00, whose quick profile gave Cart-Pole 4000 episodes)."""
    from acnoise_cli.config.compose import compose_config
    from acnoise_cli.config.effective import budget_episodes, target_dt
    from acnoise_cli.config.store_names import config_dir

    names = []
    for overrides in (["task=cartpole", "episodes=4000"], ["task=half_cheetah", "policy=white"],
                      ["task=walker", "algo=acer", "policy=ou"]):
        cfg = compose_config(overrides)
        names.append(config_dir(Path("r"), cfg, target_dt(cfg), budget_episodes(cfg)).name)
    assert names == ["cartpole-autocorrelated-dt0.1-1e2b0501", "half_cheetah-white-dt0.02-f2e8ab5f",
                     "walker-ou-dt0.03-751594e3"]
    cfg = compose_config(["task=cartpole", "policy.correlation_time_s=0.1"])  # set: identity
    assert config_dir(Path("r"), cfg, 0.1, 4000).name != names[0]


@pytest.mark.parametrize("algo", ["acer", "actor_critic"])
def test_a_white_arm_is_one_run_under_either_density_and_a_noisy_arm_is_two(algo):
    """White noise gives the same numbers under both densities (tests/test_conditional.py):
    `reproduce ... algo.density=conditional` reuses the marginal white arm, not retrains it."""
    from acnoise_cli.config.compose import compose_config
    from acnoise_cli.config.store_names import config_dir

    def name(*overrides):
        return config_dir(Path("r"), compose_config([f"algo={algo}", *overrides]), 0.1, 10).name

    for policy in ("policy=white", "policy=autocorrelated"):
        same = name(policy, "algo.density=marginal") == name(policy, "algo.density=conditional")
        assert same == (policy == "policy=white"), policy


@pytest.mark.parametrize("algo", ["acer", "actor_critic"])
def test_pathwise_false_is_its_own_run_only_where_there_is_a_noise_state(algo):
    """algo.pathwise=true (every earlier run's) keeps existing names; false names a new run
    under the conditional density on autocorrelated noise, and nowhere else (no effect)."""
    from acnoise_cli.config.compose import compose_config
    from acnoise_cli.config.store_names import config_dir

    def name(*overrides):
        return config_dir(Path("r"), compose_config([f"algo={algo}", *overrides]), 0.1, 10).name

    for setting in (["policy=autocorrelated", "algo.density=conditional"],
                    ["policy=autocorrelated"], ["policy=white", "algo.density=conditional"]):
        differs = name(*setting, "algo.pathwise=false") != name(*setting)
        assert differs == ("algo.density=conditional" in setting and
                           "policy=autocorrelated" in setting), setting
        assert name(*setting, "algo.pathwise=true") == name(*setting)


def test_the_history_score_is_its_own_run_only_where_there_is_a_noise_state():
    """algo.score=state (every earlier run's) keeps existing names; history names a new run
    under the conditional density on autocorrelated noise, whatever algo.pathwise says
    (it has no pathwise term), and nowhere else."""
    from acnoise_cli.config.compose import compose_config
    from acnoise_cli.config.store_names import config_dir

    def name(*overrides):
        return config_dir(Path("r"), compose_config(["algo=actor_critic", *overrides]), 0.1,
                          10).name

    for setting in (["policy=autocorrelated", "algo.density=conditional"],
                    ["policy=autocorrelated"], ["policy=white", "algo.density=conditional"]):
        conditioned = setting == ["policy=autocorrelated", "algo.density=conditional"]
        history = name(*setting, "algo.score=history")
        assert (history != name(*setting)) == conditioned, setting
        assert name(*setting, "algo.score=state") == name(*setting)
        assert name(*setting, "algo.score=history", "algo.pathwise=false") == history


def test_acers_default_score_names_the_run_it_stands_for():
    """ACER's algo.score=auto is the history score under the conditional density where ACER
    has it (AR(1), OU) and the state score elsewhere: its runs take the names of those, so
    earlier runs under either are reused, and the saved config says which it was."""
    from acnoise_cli.config.compose import compose_config
    from acnoise_cli.config.specs import resolve

    def run(*overrides):
        cfg = compose_config(["algo=acer", "dt=0.1", *overrides])
        return cfg.algo.score, resolve(cfg).store.path.name

    for policy, meant in (("policy=ar1", "history"), ("policy=ou", "history"),
                          ("policy=autocorrelated", "state"), ("policy=white", "state")):
        conditional = (policy, "algo.density=conditional")
        assert run(*conditional) == run(*conditional, f"algo.score={meant}"), policy
        assert run(*conditional)[0] == meant
        assert run(policy) == run(policy, "algo.score=state")  # marginal: no score to take
    cfg = compose_config(["algo=acer", "policy=ar1", "algo.density=conditional"])
    assert "score: history" in next(iter(resolve(cfg).store.config_yaml.values()))
    assert compose_config(["algo=actor_critic", "policy=ar1"]).algo.score == "state"


def test_the_git_state_is_read_once_per_process(monkeypatch):
    """A run's meta names the commit its process loaded: a commit made during a long
    reproduce does not relabel the arms that start after it."""
    from acnoise_cli.store import results

    results._git_state.cache_clear()
    calls, real = [], results.subprocess.run
    monkeypatch.setattr(results.subprocess, "run", lambda *a, **k: calls.append(a) or real(*a, **k))
    first, second = results._git_state(), results._git_state()
    results._git_state.cache_clear()
    assert first == second and len(calls) == 2  # rev-parse and status, once
