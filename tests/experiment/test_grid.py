"""`leacl experiment`: grid settings, cell layout, running, resuming, failing cells, report."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from leacl.cli import app
from leacl.experiment.grid import GridError, GridSpec, open_grid
from leacl.experiment.report import iqm, iqm_ci, mean_ci

runner = CliRunner()

TINY = {"envs": 1, "n_steps": 64, "batch_size": 32, "eval_episodes": 2, "chain_episodes": 2,
        "eval_every": 10_000, "checkpoint_every": 128, "eval_workers": 1}
"""Training settings that make a cell take seconds."""


def tiny_grid(**overrides) -> GridSpec:
    base = dict(tasks=("drawer",), methods=("human", "sparse"), seeds=(0,),
                steps={"drawer": 256}, episodes=2, settings=TINY)
    base.update(overrides)
    return GridSpec(**base)


def test_bad_names_list_the_valid_ones():
    with pytest.raises(GridError, match="choose from drawer, bowl, ketchup, moka, mug"):
        GridSpec.from_flags("drawers", "leacl", "0", "100", 10)
    with pytest.raises(GridError, match="choose from leacl, human, no-acl, sparse, league"):
        GridSpec.from_flags("drawer", "leacl,random", "0", "100", 10)
    with pytest.raises(GridError, match="distinct seeds"):
        GridSpec.from_flags("drawer", "leacl", "1,1", "100", 10)
    with pytest.raises(GridError, match="task=N"):
        GridSpec.from_flags("drawer", "leacl", "0", "many", 10)
    spec = GridSpec.from_flags("drawer,bowl", "leacl", "0,1", "drawer=5,bowl=7", 10)
    assert spec.steps == {"drawer": 5, "bowl": 7} and len(spec.cells()) == 4


def test_flags_beside_a_grid_file_replace_its_values_and_merge_budgets_and_settings(tmp_path):
    path = tmp_path / "grid.yaml"
    path.write_text("tasks: [drawer, bowl]\nmethods: [leacl, human]\nseeds: [0, 1]\n"
                    "steps: {drawer: 1000000, bowl: 2000000}\nepisodes: 1000\n"
                    "settings: {envs: 4}\n")
    base = GridSpec.from_yaml(path)
    assert GridSpec.from_flags(base=base) == base  # no flags: the file as it is
    spec = GridSpec.from_flags(seeds="3", steps="bowl=5", episodes=20,
                               settings={"eval_every": 7}, base=base)
    assert spec.tasks == ("drawer", "bowl") and spec.methods == ("leacl", "human")
    assert spec.seeds == (3,) and spec.episodes == 20
    assert spec.steps == {"drawer": 1_000_000, "bowl": 5}
    assert spec.settings == {"envs": 4, "eval_every": 7}
    assert GridSpec.from_flags(steps="9", base=base).steps == {"drawer": 9, "bowl": 9}
    with pytest.raises(GridError, match=r"no budget >= 1 for \['mug'\]; give one, e\.g\. "
                       r"--steps mug=1000000"):
        GridSpec.from_flags(tasks="drawer,mug", base=base)
    # The CLI passes them on: a grid directory holding the file's grid refuses the change.
    open_grid(tmp_path / "out", base, resume=False)
    result = runner.invoke(app, ["experiment", "run", "--grid", str(path), "--out",
                                 str(tmp_path / "out"), "--steps", "drawer=5"])
    assert result.exit_code != 0
    assert "'drawer': 1000000" in result.output and "'drawer': 5" in result.output
    # Without --grid, --out's own grid is what the flags change: only the new seed differs.
    result = runner.invoke(app, ["experiment", "run", "--out", str(tmp_path / "out"),
                                 "--seeds", "3"])
    assert result.exit_code != 0 and "(seeds: [0, 1] -> [3])" in result.output
    # Without a file, flags not given take the CLI's defaults: the paper's five rows.
    default = GridSpec.from_flags()
    assert default.methods == ("leacl", "human", "no-acl", "sparse", "league")
    assert default.seeds == (0, 1, 2, 3, 4) and default.steps == {"drawer": 500_000}


def test_a_directory_with_another_grid_is_refused_unless_resumed(tmp_path):
    root = tmp_path / "grid"
    open_grid(root, tiny_grid(), resume=False)
    open_grid(root, tiny_grid(), resume=False)  # the same settings continue it
    other = tiny_grid(seeds=(0, 1))
    with pytest.raises(GridError,
                       match=r"other cells or settings \(seeds: \[0\] -> \[0, 1\]\).*--resume"):
        open_grid(root, other, resume=False)
    assert GridSpec.load(root) == tiny_grid()
    assert open_grid(root, other, resume=True) == other == GridSpec.load(root)
    # Some of its cells at its settings: run without --resume, the saved grid left whole.
    assert open_grid(root, tiny_grid(seeds=(1,)), resume=False) == other
    assert GridSpec.load(root) == other
    # New cells with --resume: the saved grid grows to the union, never shrinks.
    grown = open_grid(root, tiny_grid(methods=("leacl",), seeds=(2,)), resume=True)
    assert grown.methods == ("human", "sparse", "leacl") and grown.seeds == (0, 1, 2)
    assert GridSpec.load(root) == grown
    (tmp_path / "busy").mkdir()
    (tmp_path / "busy" / "notes.txt").write_text("mine")
    with pytest.raises(GridError, match="not empty and holds no grid.yaml"):
        open_grid(tmp_path / "busy", tiny_grid(), resume=False)


def test_a_running_cell_reports_its_phase_and_env_steps_and_a_stale_marker_does_not(tmp_path):
    import time

    from leacl.experiment.grid import Cell
    from leacl.experiment.runner import running_cell

    cell, root = Cell("drawer", "human", 0), tmp_path / "grid"
    folder = cell.folder(root)
    assert running_cell(cell, root, since=0.0) is None  # never started
    (folder / "run").mkdir(parents=True)
    (folder / "cell.json").write_text(json.dumps({"status": "running"}))
    assert running_cell(cell, root, since=0.0) == ("training", 0)  # no checkpoint yet
    (folder / "run" / "history.json").write_text(json.dumps([{"steps": 2048}, {"steps": 4096}]))
    assert running_cell(cell, root, since=0.0) == ("training", 4096)
    (folder / "evaluate.log").write_text("")
    assert running_cell(cell, root, since=0.0) == ("evaluating", 4096)
    # A marker written before this grid started (a killed grid's) is not a running cell.
    assert running_cell(cell, root, since=time.time() + 60) is None
    (folder / "cell.json").write_text(json.dumps({"status": "done"}))
    assert running_cell(cell, root, since=0.0) is None


@pytest.mark.parametrize(("script", "raised", "message"), [
    ("kill -9 $$", "CellFailure", "leacl train was killed by SIGKILL (log: "),
    ("echo 'error: no plan file x.yaml'; exit 1", "CellFailure",
     "leacl train failed: error: no plan file x.yaml (log: "),
    ("exit 130", "KeyboardInterrupt", "leacl train was interrupted"),
])
def test_how_a_cell_step_ended_is_told_apart(tmp_path, monkeypatch, script, raised, message):
    # A stand-in for the Python that runs `leacl`, ending as a killed, failing or interrupted
    # step does.
    import sys

    from leacl.experiment import cell

    fake = tmp_path / "python"
    fake.write_text(f"#!/bin/sh\n{script}\n")
    fake.chmod(0o755)
    monkeypatch.setattr(sys, "executable", str(fake))
    expected = cell.CellFailure if raised == "CellFailure" else KeyboardInterrupt
    with pytest.raises(expected, match=re.escape(message)):
        cell._leacl(["train"], tmp_path / "train.log")


def test_statistics():
    assert mean_ci([0.5]) == (0.5, 0.5, 0.5)
    mean, lo, hi = mean_ci([0.8, 0.9, 1.0])
    assert mean == pytest.approx(0.9) and lo == pytest.approx(0.9 - 4.303 * 0.1 / np.sqrt(3))
    assert hi == 1.0  # clipped
    assert iqm(np.array([0.0, 0.5, 0.6, 1.0])) == pytest.approx(0.55)
    point, lo, hi = iqm_ci({"a": [0.2, 0.4, 0.6], "b": [0.8, 0.9, 1.0]})
    assert lo <= point <= hi and 0.0 <= lo and hi <= 1.0


@pytest.mark.sim
def test_a_grid_runs_resumes_without_training_reports_and_survives_a_failing_cell(tmp_path):
    root = tmp_path / "grid"
    args = ["experiment", "run", "--out", str(root), "--tasks", "drawer", "--methods",
            "human,sparse", "--seeds", "0", "--steps", "256", "--episodes", "2",
            *[a for k, v in TINY.items() for a in ("--set", f"{k}={v}")]]
    # A cell whose run directory is broken fails; the other cell still runs.
    broken = root / "cells" / "drawer" / "sparse-s0" / "run"
    broken.mkdir(parents=True)
    (broken / "config.yaml").write_text("plan: [unclosed\n")
    GridSpec.from_flags("drawer", "human,sparse", "0", "256", 2, TINY).save(root)
    first = runner.invoke(app, args)
    assert first.exit_code == 1, first.output
    assert "done drawer/human-s0" in first.output and "failed drawer/sparse-s0" in first.output
    status = json.loads((root / "cells" / "drawer" / "sparse-s0" / "cell.json").read_text())
    assert status["status"] == "failed" and "sparse-s0/run/config.yaml" in status["error"]
    done = root / "cells" / "drawer" / "human-s0" / "run"
    result = json.loads((done / "eval_seed0_n2.json").read_text())
    assert result["episodes"] == 2
    report = (root / "report.md").read_text()
    assert "| Human curriculum | " in report and "paper 99.8 ± 0.2" in report
    assert "## Failed cells" in report and (root / "report.html").is_file()

    # Fix the broken cell and run again: the finished cell is not trained again.
    import shutil

    shutil.rmtree(broken)
    model = done / "final" / "model.zip"
    stamp = model.stat().st_mtime_ns
    second = runner.invoke(app, args)
    assert second.exit_code == 0, second.output
    assert "1 finished, 1 to run" in second.output
    assert model.stat().st_mtime_ns == stamp
    third = runner.invoke(app, args)
    assert third.exit_code == 0 and "2 finished, 0 to run" in third.output
    assert "(n=1)" in (root / "report.md").read_text()
    rebuilt = runner.invoke(app, ["experiment", "report", str(root)])
    assert rebuilt.exit_code == 0 and "report.md" in rebuilt.output


@pytest.mark.sim
def test_the_ray_executor_runs_the_same_cells(tmp_path):
    ray = pytest.importorskip("ray")
    from leacl.experiment.runner import run_grid

    spec = tiny_grid(methods=("human",))
    root = tmp_path / "grid"
    open_grid(root, spec, resume=False)
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        results = run_grid(spec, root, executor="ray")
    finally:
        ray.shutdown()
    assert [(r.cell, r.status) for r in results] == [("drawer/human-s0", "done")], results
    assert (root / "cells" / "drawer" / "human-s0" / "run" / "eval_seed0_n2.json").is_file()
    assert run_grid(spec, root) == []  # finished: nothing to run


@pytest.mark.sim
def test_a_cell_with_settings_but_no_checkpoint_trains_afresh_and_keeps_the_old_folder(tmp_path):
    # As a grid cloned from git (checkpoints are not committed) or a cell killed before its
    # first checkpoint: resuming is impossible, so the cell starts over without deleting anything.
    import shutil

    from leacl.experiment.runner import run_grid
    from leacl.train.config import TrainConfig

    spec = tiny_grid(methods=("human",))
    root = tmp_path / "grid"
    open_grid(root, spec, resume=False)
    stale = root / "cells" / "drawer" / "human-s0" / "run"
    stale.mkdir(parents=True)
    TrainConfig(plan="elsewhere.yaml", out=str(stale)).save(stale / "config.yaml")
    results = run_grid(spec, root)
    assert [(r.cell, r.status) for r in results] == [("drawer/human-s0", "done")], results
    assert (stale / "eval_seed0_n2.json").is_file() and (stale / "final" / "model.zip").is_file()
    kept = stale.with_name("run.unresumable-1") / "config.yaml"
    assert TrainConfig.load(kept).plan == "elsewhere.yaml"

    # Its final model without checkpoints (a clone of the committed grid) is only evaluated at
    # the same budget; at a larger one it cannot be extended and trains afresh.
    shutil.rmtree(stale / "checkpoints")
    (stale / "eval_seed0_n2.json").unlink()
    stamp = (stale / "final" / "model.zip").stat().st_mtime_ns
    assert [r.status for r in run_grid(spec, root)] == ["done"]
    assert (stale / "final" / "model.zip").stat().st_mtime_ns == stamp
    bigger = tiny_grid(methods=("human",), steps={"drawer": 512})
    open_grid(root, bigger, resume=True)
    (stale / "eval_seed0_n2.json").unlink()
    assert [r.status for r in run_grid(bigger, root)] == ["done"]
    assert (stale.with_name("run.unresumable-2") / "final" / "model.zip").is_file()
    assert (stale / "eval_seed0_n2.json").is_file()


def test_each_method_trains_on_the_plan_of_its_row(tmp_path):
    from leacl.experiment.cell import plan_for
    from leacl.experiment.grid import Cell
    from leacl.plan import builtin_plan_for, recorded_plan_for
    from leacl.sim.scene import BENCHMARK_SCENES

    key = BENCHMARK_SCENES["bowl"]
    expected = {"leacl": (recorded_plan_for(key), "leacl"),
                "human": (builtin_plan_for(key), "leacl"),
                "no-acl": (recorded_plan_for(key), "no-acl"),
                "sparse": (recorded_plan_for(key), "sparse"),
                "league": (recorded_plan_for(key), "league")}
    for method, want in expected.items():
        assert plan_for(Cell("bowl", method, 0), tmp_path) == want


def test_an_unknown_executor_is_refused_before_anything_is_written(tmp_path: Path):
    result = runner.invoke(app, ["experiment", "run", "--out", str(tmp_path / "g"),
                                 "--executor", "slurm"])
    assert result.exit_code == 1 and "--executor must be one of local, ray" in result.output
    assert not (tmp_path / "g").exists()


def test_report_of_a_directory_without_a_grid_says_so(tmp_path: Path):
    result = runner.invoke(app, ["experiment", "report", str(tmp_path)])
    assert result.exit_code == 2 and "no grid.yaml" in result.output


@pytest.mark.sim
def test_ctrl_c_stops_the_grid_and_marks_the_running_cell_interrupted(tmp_path):
    # SIGINT to the grid's process alone (a terminal's Ctrl-C also reaches its children): the
    # running cell's training stops at once, keeping its checkpoints, and no other cell starts.
    import os
    import signal
    import subprocess
    import sys
    import time

    from leacl.train.checkpoint import latest_checkpoint

    root = tmp_path / "grid"
    settings = {**TINY, "checkpoint_every": 64}
    args = [sys.executable, "-m", "leacl", "experiment", "run", "--out", str(root), "--tasks",
            "drawer", "--methods", "human,sparse", "--seeds", "0", "--steps", "100000",
            "--episodes", "2", *[a for k, v in settings.items() for a in ("--set", f"{k}={v}")]]
    proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            env={**os.environ, "MUJOCO_GL": "egl"})
    run = root / "cells" / "drawer" / "human-s0" / "run"
    try:
        deadline = time.monotonic() + 240
        while not (run.is_dir() and latest_checkpoint(run) is not None):
            assert proc.poll() is None and time.monotonic() < deadline, "no checkpoint"
            time.sleep(0.5)
        os.kill(proc.pid, signal.SIGINT)
        output = proc.communicate(timeout=120)[0]
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, output
    assert "interrupted: 0 of 2 cells finished; the same command goes on" in output
    status = json.loads((run.parent / "cell.json").read_text())
    assert status["status"] == "interrupted"
    assert "go on with `leacl train --resume" in (run.parent / "train.log").read_text()
    assert latest_checkpoint(run) is not None
    assert not (root / "cells" / "drawer" / "sparse-s0").exists()
