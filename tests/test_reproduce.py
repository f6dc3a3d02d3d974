"""`acnoise reproduce`, `plot` and `runs` end to end into a temp dir."""

import json
from pathlib import Path

import pandas as pd
import pytest

from acnoise_cli.core.errors import UserError


def test_reproduce_fig3b_smoke_writes_figure_and_summaries(cli, tmp_path):
    code, out, err = cli("reproduce", "fig3b", "profile=smoke", "seeds=2", "--workers", "1",
                         f"results_dir={tmp_path}")
    assert code == 0, err
    out_dir = tmp_path / "fig3b"
    for name in ("fig3b.png", "fig3b.pdf", "summary.csv", "summary.md", "figure.json"):
        assert (out_dir / name).is_file(), name
    summary = pd.read_csv(out_dir / "summary.csv")
    assert set(summary["arm"]) == {"white", "autocorrelated"}
    assert (summary["n_seeds"] == 2).all() and (summary["episodes"] == 3).all()
    row = summary.set_index("arm").loc["autocorrelated"]
    assert (row["dt"], row["M"]) == (0.01, 10)
    assert row["final_low"] <= row["final_return"] <= row["final_high"]
    assert row["eval_seeds"] == 2 and row["eval_low"] <= row["eval_return"] <= row["eval_high"]
    assert 0 <= row["final_terminated"] <= 1 and 0 <= row["eval_terminated"] <= 1
    text = (out_dir / "summary.md").read_text()
    assert "Paper:" in text and "Final return: white" in text
    assert "Learner: actor_critic, density marginal." in text
    assert "Paired difference, autocorrelated − white (2 seeds paired by index)" in text
    assert "Too few episodes to judge the final performance: 3 per seed" in text  # smoke
    assert text.count("without noise (the policy mean, learning off; 2 seeds)") == 2

    # Redraw from the store alone, and list the runs.
    manifest = json.loads((out_dir / "figure.json").read_text())
    (out_dir / "fig3b.png").unlink()
    assert cli("plot", str(out_dir))[0] == 0 and (out_dir / "fig3b.png").is_file()
    code, listing, _ = cli("runs", str(tmp_path))
    assert code == 0
    assert set(manifest["panels"]["fig3b"]) == {"white", "autocorrelated"}

    # A diverged seed is counted as excluded, and kept out of every number.
    white = Path(manifest["panels"]["fig3b"]["white"]["path"])
    meta = json.loads((white / "seed1" / "meta.json").read_text())
    (white / "seed1" / "meta.json").write_text(json.dumps({**meta, "status": "diverged"}))
    assert cli("plot", str(out_dir))[0] == 0
    after = pd.read_csv(out_dir / "summary.csv").set_index("arm").loc["white"]
    seed0 = pd.read_csv(white / "seed0" / "episodes.csv")["return"].iloc[-1]  # 3 episodes
    assert (after["n_seeds"], after["excluded_seeds"]) == (1, "[1]")
    assert after["final_return"] == pytest.approx(seed0)


def test_reproduce_summarises_only_the_seeds_asked_for(cli, tmp_path):
    """The store keeps both seeds of an earlier run; a later seeds=1 judges seed 0 alone."""
    for seeds in ("seeds=2", "seeds=1"):
        code, _, err = cli("reproduce", "fig3b", "profile=smoke", seeds, "--workers", "1",
                           f"results_dir={tmp_path}")
        assert code == 0, err
    summary = pd.read_csv(tmp_path / "fig3b" / "summary.csv")
    assert (summary["n_seeds"] == 1).all()
    assert len(list((tmp_path / "runs").glob("*/seed1"))) == 2  # still stored, just not asked

    # A seed named in the manifest that the store lacks is reported, not silently dropped.
    manifest_path = tmp_path / "fig3b" / "figure.json"
    manifest = json.loads(manifest_path.read_text())
    manifest["panels"]["fig3b"]["white"]["seeds"] = [0, 7]
    manifest_path.write_text(json.dumps(manifest))
    assert cli("plot", str(tmp_path / "fig3b"))[0] == 0
    summary = pd.read_csv(tmp_path / "fig3b" / "summary.csv").set_index("arm")
    assert summary.loc["white", "n_seeds"] == 1 and summary.loc["white", "excluded_seeds"] == "[7]"


def test_reproduce_fig3_runs_every_panel(cli, tmp_path):
    code, _, err = cli("reproduce", "fig3", "profile=smoke", "seeds=1", "--workers", "1",
                       f"results_dir={tmp_path}")
    assert code == 0, err
    manifest = json.loads((tmp_path / "fig3" / "figure.json").read_text())
    assert manifest["missing"] == []
    text = (tmp_path / "fig3" / "summary.md").read_text()
    assert "not run" not in text and "Humanoid walking" in text
    fig3c = text.split("## fig3c")[1]
    assert "Servo temperature (AX-12 model" in fig3c  # servo_health panels only
    assert "Spin cost per episode" in fig3c  # the Bioloid spins; Half-Cheetah has no yaw
    assert "Servo temperature" not in text.split("## fig3c")[0]
    assert "Spin cost" not in text.split("## fig3c")[0]


def test_reproduce_list_and_bad_names(cli, tmp_path):
    code, out, _ = cli("reproduce", "--list")
    assert code == 0 and "fig3b" in out
    code, _, err = cli("reproduce", "fig9", f"results_dir={tmp_path}")
    assert code == 2 and "unknown figure 'fig9'" in err
    code, _, err = cli("reproduce", "fig3b", "dt=0.03", f"results_dir={tmp_path}")
    assert code == 2 and not (tmp_path / "runs").exists()
    code, _, err = cli("plot", str(tmp_path))
    assert code == 2 and "figure.json" in err


def test_reproduce_list_names_each_panels_learner_under_the_overrides(cli):
    code, out, _ = cli("reproduce", "--list")
    assert code == 0 and "(actor_critic, density marginal)" in out
    code, out, _ = cli("reproduce", "--list", "algo.density=conditional")
    assert code == 0 and "(actor_critic, density conditional)" in out
    code, out, _ = cli("reproduce", "--list", "algo.density=conditional", "algo.pathwise=false")
    assert code == 0 and "(acer, density conditional, no pathwise term)" in out
    code, out, _ = cli("reproduce", "--list", "algo.density=conditional", "algo.score=history")
    assert code == 0 and "(actor_critic, density conditional, history score)" in out
    code, out, _ = cli("reproduce", "--list", "algo.density=conditional", "policy=ar1")
    assert code == 0 and "(acer, density conditional, history score)" in out  # ACER's auto
    assert "(actor_critic, density conditional)" in out
    code, out, _ = cli("reproduce", "--list", "algo.truncation=3")
    assert code == 0 and \
        "fig3b: not under these overrides: unknown setting 'algo.truncation'" in out
    code, _, err = cli("reproduce", "--list", "algo.densty=conditional")
    assert code == 2 and len(err.strip().splitlines()) == 1


def test_train_sweeps_the_arms_of_an_experiment_with_hydra_multirun(cli_process, tmp_path):
    code, _, err = cli_process("train", "-m", "experiment=fig3b", "arm=white,autocorrelated",
                       "profile=smoke", "seeds=1", f"results_dir={tmp_path}")
    assert code == 0, err
    names = sorted(p.name.rsplit("-", 1)[0] for p in (tmp_path / "runs").iterdir())
    assert names == ["cartpole-autocorrelated-dt0.01", "cartpole-white-dt0.1"]


def test_unknown_arm_is_a_clear_error(cli, tmp_path):
    code, _, err = cli("train", "experiment=fig3b", "arm=pink", f"results_dir={tmp_path}")
    assert code == 2 and "valid: white, autocorrelated" in err


def test_plot_redraws_with_iqm_over_simulated_time(cli, tmp_path):
    assert cli("reproduce", "fig3b", "profile=smoke", "seeds=2", "--workers", "1",
               f"results_dir={tmp_path}")[0] == 0
    code, _, err = cli("plot", str(tmp_path / "fig3b"), "--statistic", "iqm", "--x", "sim_time_s")
    assert code == 0, err
    code, _, err = cli("plot", str(tmp_path / "fig3b"), "--statistic", "median")
    assert code == 2 and "valid statistic: mean, iqm" in err


def test_cart_pole_arms_are_split_seed_by_seed_after_the_costlier_pieces():
    from acnoise_cli.experiments.panels import build_panel
    from acnoise_cli.experiments.schedule import expected_cost, schedule

    arms = build_panel("fig3b", ["profile=paper"]).arms
    fine, white = arms["autocorrelated"], arms["white"]
    assert expected_cost(fine) > 5 * expected_cost(white)  # 10× the steps per episode
    pieces = schedule([white, fine], workers=2)
    assert [p.label for p in pieces] == [fine.label] * 10 + [white.label] * 10
    assert [p.seeds for p in pieces] == [[s] for s in fine.seeds] + [[s] for s in white.seeds]
    assert schedule([white, fine], workers=1) == [fine, white]  # one worker: nothing to split


def test_acer_arms_stay_whole_unless_one_outweighs_a_workers_share():
    from acnoise_cli.experiments.panels import build_panel
    from acnoise_cli.experiments.schedule import expected_cost, schedule

    cheetah = build_panel("fig3a", ["profile=quick"]).arms
    cart = build_panel("fig3b", ["profile=quick"]).arms
    jobs = [*cheetah.values(), *cart.values()]
    pieces = schedule(jobs, workers=2)
    assert [p.seeds for p in pieces[:2]] == [list(range(10))] * 2  # ACER first, batched
    assert len(pieces) == 2 + 20
    costs = [expected_cost(p) for p in pieces]
    assert costs == sorted(costs, reverse=True)
    # With four workers, Half-Cheetah's arm (3.2 shares) goes in three slices of its seeds.
    split = schedule([cheetah["white"], cart["white"]], workers=4)
    assert [p.seeds for p in split if p.algo.name == "acer"] == [[3, 4, 5, 6], [0, 1, 2],
                                                                [7, 8, 9]]


def test_replay_memories_of_arms_run_at_once_must_fit_together(monkeypatch):
    """Fig. 3a's two arms: 10 seeds × 100,000 steps × 188 bytes = 188 MB each. A machine of
    300 MB holds either alone but not both side by side. What counts is the pieces that
    run at once: three workers cut each arm in two, and three pieces of 5 seeds fit."""
    from acnoise_cli.experiments.panels import build_panel
    from acnoise_cli.experiments.schedule import check_workers_fit

    panel = build_panel("fig3a", ["profile=quick"])
    jobs = list(panel.arms.values())
    replay = {j.store.path: panel.replay_bytes[arm] for arm, j in panel.arms.items()}
    assert set(replay.values()) == {100_000 * (4 * (17 + 4 + 6 + 18) + 8)}
    monkeypatch.setattr("acnoise_cli.experiments.schedule.device_memory_bytes",
                        lambda device: 300 * 10**6)
    with pytest.raises(UserError, match=r"^--workers 2: .* need 0\.4 GiB, more than the "
                                        r"0\.3 GiB of this cpu device; valid here: "
                                        r"--workers ≤ 1, or a smaller algo.memory$"):
        check_workers_fit(jobs, 2, replay)
    check_workers_fit(jobs, 1, replay)
    check_workers_fit(jobs, 3, replay)  # 3 × 94 MB
    monkeypatch.setattr("acnoise_cli.experiments.schedule.device_memory_bytes",
                        lambda device: 400 * 10**6)
    check_workers_fit(jobs, 2, replay)


def test_reproduce_refuses_workers_whose_memories_do_not_fit_before_any_write(
        cli, tmp_path, monkeypatch):
    monkeypatch.setattr("acnoise_cli.experiments.schedule.device_memory_bytes",
                        lambda device: 300 * 10**6)
    code, _, err = cli("reproduce", "fig3a", "--workers", "2", f"results_dir={tmp_path / 'r'}")
    assert code == 2 and len(err.strip().splitlines()) == 1
    assert "--workers 2: the replay memories of the arms trained at once" in err
    assert not (tmp_path / "r").exists()


def test_split_arms_give_the_same_numbers_as_one_process(cli, tmp_path):
    args = ["reproduce", "fig3b", "profile=smoke", "seeds=3"]
    assert cli(*args, "--workers", "1", f"results_dir={tmp_path / 'one'}")[0] == 0
    code, _, err = cli(*args, "--workers", "3", f"results_dir={tmp_path / 'three'}")
    assert code == 0, err
    from acnoise_cli.store.load import load

    one, three = (load(tmp_path / d).sort_values(["dt", "seed", "episode"])["return"]
                  .to_numpy() for d in ("one", "three"))
    assert len(one) == 2 * 3 * 3 and (one == three).all()


def test_reproduce_takes_overrides_only_the_panels_algorithm_knows(cli, tmp_path):
    """`algo.optimizer` exists for ACER (Fig. 3c's), not for the default actor-critic."""
    code, _, err = cli("reproduce", "fig3c_gait", "profile=smoke", "seeds=1", "--workers", "1",
                       "algo.optimizer=sgd", "algo.updates_per_step=0", f"results_dir={tmp_path}")
    assert code == 0, err
    (config,) = (tmp_path / "runs").glob("*-white-*/seed0/config.yaml")
    text = config.read_text()
    assert "optimizer: sgd" in text and "updates_per_step: 0" in text and "gait:" in text

    # With fig3, Cart-Pole's actor-critic has no optimizer: the error names the panel.
    code, _, err = cli("reproduce", "fig3", "profile=smoke", "algo.optimizer=sgd",
                       f"results_dir={tmp_path / 'other'}")
    assert code == 2 and "fig3b: unknown setting 'algo.optimizer'" in err
    assert not (tmp_path / "other" / "runs").exists()


def test_every_panel_keeps_its_episode_ticks_when_only_one_has_a_temperature_row():
    from acnoise_cli.analysis.drawing import plot_fig3
    from acnoise_cli.core.columns import SMOOTHNESS_PANEL, TEMPERATURE_PANEL

    curve = pd.DataFrame({"episode": [10, 20, 30], "estimate": [1.0, 2.0, 3.0],
                          "low": [0.5, 1.5, 2.5], "high": [1.5, 2.5, 3.5], "n_seeds": 10})
    plain = {"return": curve, SMOOTHNESS_PANEL: curve}
    curves = {"fig3b": {"white": plain}, "fig3c": {"white": {**plain, TEMPERATURE_PANEL: curve}}}
    fig = plot_fig3(curves, titles={}, missing=[])
    fig.canvas.draw()

    def labelled(ax):
        ticks = ax.xaxis.get_major_ticks()
        return any(t.label1.get_visible() and t.label1.get_text() for t in ticks)

    axes = fig.axes  # row by row: fig3b, fig3c on each of the three rows
    assert labelled(axes[2]), "fig3b's lowest drawn row has no episode ticks"
    assert not labelled(axes[3]), "fig3c's middle row should leave its ticks to the row below"
    assert labelled(axes[5])


def test_a_worker_sends_its_start_and_reused_episodes_apart_from_trained_ones():
    """Reused episodes (NaN-scored) are never merged into a scored message, or the parent
    would count them in the rate behind its ETA."""
    import os
    import queue

    from acnoise_cli.experiments.schedule import _WorkerProgress

    q = queue.Queue()
    report = _WorkerProgress("arm", q, os.getppid(), interval=1e9)
    report.start()
    report(2, 5.0)
    report(80, float("nan"))  # a piece resuming: its checkpoint's episodes
    report(3, 1.0)
    report.flush()
    messages = [q.get_nowait() for _ in range(q.qsize())]
    assert messages[0][:2] == ("arm", 0) and messages[2][:2] == ("arm", 80)
    assert messages[1] == ("arm", 2, 5.0) and messages[3] == ("arm", 3, 1.0)
    assert all(m[2] != m[2] for m in (messages[0], messages[2]))  # NaN


def test_summary_names_the_noisy_arms_learner_and_each_arms_where_they_differ(tmp_path):
    from acnoise_cli.analysis.fig3 import panel_learners

    def store(name, density, kind="moving_average", score="state"):
        (tmp_path / name / "seed0").mkdir(parents=True)
        (tmp_path / name / "seed0" / "config.yaml").write_text(
            f"policy:\n  kind: {kind}\nalgo:\n  name: acer\n  density: {density}\n"
            f"  pathwise: true\n  score: {score}\n")
        return str(tmp_path / name)

    # A white arm, whatever density its run was stored under, serves every panel alike.
    white = store("w", "conditional", kind="white", score="history")
    auto, marginal = store("a", "conditional"), store("m", "marginal")
    assert panel_learners({"white": white, "autocorrelated": auto}) == \
        "acer, density conditional"
    assert panel_learners({"white": white, "autocorrelated": marginal}) == \
        "acer, density marginal"
    assert panel_learners({"conditional": auto, "marginal": marginal}) == \
        "conditional acer, density conditional; marginal acer, density marginal"
    assert panel_learners({"white": white, "again": white}) == \
        "acer, white noise (the same under every density)"
