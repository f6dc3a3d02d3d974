"""`acnoise train` end to end into a temp dir: files, numbers, errors."""

import json

import pandas as pd
import pytest
import yaml

from acnoise_cli.store.load import load


def seed_dirs(root):
    return sorted((root / "runs").glob("*/seed*"))


def test_train_writes_config_meta_and_episode_log(cli, tmp_path):
    code, _, err = cli("train", "profile=smoke", "seeds=2", "dt=0.05", f"results_dir={tmp_path}")
    assert code == 0, err
    dirs = seed_dirs(tmp_path)
    assert [d.name for d in dirs] == ["seed0", "seed1"]
    assert dirs[0].parent.name.startswith("cartpole-autocorrelated-dt0.05-")
    cfg = yaml.safe_load((dirs[0] / "config.yaml").read_text())
    assert cfg["effective"]["M"] == 2 and cfg["effective"]["gamma"] == 0.975
    assert cfg["seed"] == 0
    meta = json.loads((dirs[1] / "meta.json").read_text())
    assert meta["status"] == "finished" and meta["seed"] == 1 and meta["end"]
    log = pd.read_csv(dirs[0] / "episodes.csv")
    assert list(log["episode"]) == [1, 2, 3]
    assert (log["length"] <= 400).all() and (log["sim_time_s"].diff().dropna() > 0).all()
    frame = load(tmp_path)
    assert len(frame) == 6 and set(frame["seed"]) == {0, 1} and (frame["dt"] == 0.05).all()


def test_each_trained_seed_is_played_without_noise_after_training(cli, tmp_path):
    learning_off = ["algo=acer", "algo.updates_per_step=0", "profile=smoke", "seeds=2",
                    "eval_episodes=3"]
    evals = {}
    for sigma in (0.5, 3.0):  # different training noise, same (unlearned) policy
        root = tmp_path / str(sigma)
        assert cli("train", *learning_off, f"policy.sigma={sigma}", f"results_dir={root}")[0] == 0
        evals[sigma] = [pd.read_csv(d / "eval.csv") for d in seed_dirs(root)]
        trained = [pd.read_csv(d / "episodes.csv") for d in seed_dirs(root)]
        assert [len(e) for e in evals[sigma]] == [3, 3]
        assert list(evals[sigma][0].columns) == list(trained[0].columns)
    # Without noise the policy is g(s) alone, whatever σ it was trained with.
    for a, b in zip(evals[0.5], evals[3.0], strict=True):
        pd.testing.assert_frame_equal(a, b)
    assert cli("train", "profile=smoke", "seeds=1", "eval_episodes=0",
               f"results_dir={tmp_path / 'none'}")[0] == 0
    assert not (seed_dirs(tmp_path / "none")[0] / "eval.csv").exists()


def test_same_command_twice_gives_identical_returns(cli, tmp_path):
    for name in ("a", "b"):
        assert cli("train", "profile=smoke", "seeds=2", f"results_dir={tmp_path / name}")[0] == 0
    a, b = (load(tmp_path / n) for n in ("a", "b"))
    pd.testing.assert_series_equal(a["return"], b["return"])


def test_hydra_cfg_flag_prints_the_config_and_trains_nothing(cli, tmp_path):
    code, out, _ = cli("train", "--cfg", "job", f"results_dir={tmp_path}")
    assert code == 0
    assert yaml.safe_load(out)["task"]["name"] == "cartpole"
    assert not (tmp_path / "runs").exists()


def test_hydra_multirun_sweeps_dt(cli_process, tmp_path):
    code, _, err = cli_process("train", "-m", "profile=smoke", "seeds=1", "dt=0.1,0.05",
                       f"results_dir={tmp_path}")
    assert code == 0, err
    names = sorted(d.parent.name.split("-")[2] for d in seed_dirs(tmp_path))
    assert names == ["dt0.05", "dt0.1"]


@pytest.mark.parametrize("args", [
    ["dt=0.015"],                 # not a multiple of the physics step (0.01)
    ["dt=0.03"],                  # M' = 10/3
    ["task=nope"], ["dt=-1"], ["policy.M=0"], ["seeds=0"], ["algo=nope"],
    ["eval_episodes=-1"], ["eval_episodes=x"],
])
def test_bad_input_exits_2_and_writes_nothing(cli, tmp_path, args):
    (tmp_path / "keep.txt").write_text("precious")
    code, _, err = cli("train", "profile=smoke", *args, f"results_dir={tmp_path}")
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.txt"]


def test_read_only_results_dir_is_a_clear_error(cli, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    code, _, err = cli("train", "profile=smoke", f"results_dir={blocker}/sub")
    assert code == 2 and "not writable" in err


def test_batch_size_changes_no_number_through_the_cli(cli, tmp_path):
    """batch_size is outside a run's identity: one seed per batch gives the default's numbers."""
    frames = []
    for name, extra in (("batched", []), ("one_by_one", ["batch_size=1"])):
        root = tmp_path / name
        code, _, err = cli("train", "dt=0.1", "seeds=3", "episodes=3", *extra,
                           f"results_dir={root}")
        assert code == 0, err
        frames.append(load(root).sort_values(["seed", "episode"])[["seed", "episode", "return"]]
                      .reset_index(drop=True))
    pd.testing.assert_frame_equal(*frames)
    assert frames[0]["return"].nunique() > 3  # the seeds differ


@pytest.mark.parametrize("task, ref_dt, dt", [
    (["task=gym", "task.env_id=Hopper-v5"], 0.016, 0.008),
    (["task=gym", "task.env_id=Swimmer-v5"], 0.04, 0.04),
    (["task=dmc", "task.domain=walker", "task.task=run"], 0.025, 0.0125),
])
def test_any_gymnasium_mujoco_or_dm_control_task_trains_at_the_smoke_profile(
        cli, tmp_path, task, ref_dt, dt):
    code, _, err = cli("train", *task, f"task.reference.dt={ref_dt}", f"dt={dt}",
                       "profile=smoke", "seeds=2", "eval_episodes=1", f"results_dir={tmp_path}")
    assert code == 0, err
    frame = load(tmp_path)
    assert sorted(frame.groupby("seed")["episode"].max()) == [2, 2]
    eff = yaml.safe_load(next(tmp_path.glob("runs/*/seed0/config.yaml")).read_text())["effective"]
    assert eff["reward_factor"] == pytest.approx(dt / ref_dt)  # eq. 30 from the user's δ
    assert eff["M"] == round(ref_dt / dt)  # eq. 32


@pytest.mark.parametrize("task, says", [
    (["task=gym", "task.env_id=CartPole-v1", "task.reference.dt=0.02"], "Discrete actions"),
    (["task=gym", "task.env_id=Pendulum-v1", "task.reference.dt=0.05"],
     "not a gymnasium MuJoCo env"),
    (["task=gym", "task.env_id=Hopper-v5"], "needs task.reference.dt"),
    (["task=gym", "task.reference.dt=0.008"], "needs task.env_id"),
    (["task=gym", "task.env_id=Hopper-v5", "task.reference.dt=0.008", "dt=0.009",
      "policy=white"], "not a whole multiple of the physics timestep"),
    (["task=dmc", "task.domain=walker", "task.task=fly", "task.reference.dt=0.025"],
     "not a dm_control suite task"),
])
def test_an_env_that_cannot_be_a_task_is_one_line(cli, tmp_path, task, says):
    code, _, err = cli("train", *task, f"results_dir={tmp_path / 'r'}")
    assert code == 2 and len(err.strip().splitlines()) == 1 and says in err, err
    assert not (tmp_path / "r").exists()
