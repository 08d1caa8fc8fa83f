"""Run directories are never overwritten or misdirected, and every run can be resumed:
regressions for the data-loss items of the run-directory review (numbered as there)."""

from __future__ import annotations

import hashlib
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from leacl.train.checkpoint import latest_checkpoint, read_checkpoint, save_checkpoint
from leacl.train.config import TrainConfig
from leacl.train.trainer import resume, train

pytestmark = pytest.mark.sim


def small_config(plan, out, **overrides) -> TrainConfig:
    base = dict(plan=str(plan), out=str(out), steps=256, envs=1, n_steps=64, batch_size=32,
                eval_episodes=2, chain_episodes=2, eval_every=10_000, checkpoint_every=128,
                teacher_hp={"queue_len": 4})
    base.update(overrides)
    return TrainConfig(**base)


def _digest(root: Path) -> dict[str, str]:
    return {str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(root.rglob("*")) if p.is_file()}


@pytest.fixture
def finished_run(hard_plan, tmp_path) -> Path:
    run = tmp_path / "finished"
    train(small_config(hard_plan, run), show_progress=False)
    return run


def test_1_a_finished_run_without_checkpoints_is_not_overwritten(finished_run, hard_plan,
                                                                 tmp_path):
    copy = tmp_path / "copy"
    shutil.copytree(finished_run, copy, ignore=shutil.ignore_patterns("checkpoints"))
    before = _digest(copy)
    with pytest.raises(FileExistsError, match="already holds a run .*--resume"):
        train(small_config(hard_plan, copy), show_progress=False)
    assert _digest(copy) == before


def test_2_resume_trains_into_the_directory_it_is_given(finished_run, tmp_path):
    copy = tmp_path / "copy"
    shutil.copytree(finished_run, copy)
    original = _digest(finished_run)
    result = resume(copy, steps=512, show_progress=False)
    assert result.run_dir == copy and result.steps >= 512
    assert _digest(finished_run) == original  # the run the copy came from is untouched
    assert TrainConfig.load(copy / "config.yaml").out == str(copy)
    assert read_checkpoint(latest_checkpoint(copy))[2]["steps"] >= 512


def test_3_a_finished_run_is_extended_only_when_asked(finished_run):
    with pytest.raises(ValueError, match=r"is finished \(256 env steps\); pass --steps"):
        resume(finished_run, show_progress=False)
    with pytest.raises(ValueError, match="does not extend"):
        resume(finished_run, steps=128, show_progress=False)
    assert resume(finished_run, steps=384, show_progress=False).steps >= 384


def test_3_a_run_killed_before_its_final_model_is_finished_by_resume(finished_run):
    shutil.rmtree(finished_run / "final")
    result = resume(finished_run, show_progress=False)
    assert result.steps == 256 and (finished_run / "final" / "model.zip").is_file()


def test_3_a_plan_edited_after_the_checkpoint_is_named_and_the_run_left_alone(finished_run):
    plan = finished_run / "plan.yaml"
    plan.write_text(plan.read_text().replace("d: 0.02", "d: 0.05").replace("d: 0.0\n", "d: 0.01\n"))
    before = _digest(finished_run)
    with pytest.raises(ValueError, match="subtask 'near_handle': .*the plan changed after the "
                                         "checkpoint: restore its plan.yaml"):
        resume(finished_run, steps=384, show_progress=False)
    assert _digest(finished_run) == before


def test_4_a_checkpoint_without_progress_still_guards_the_run(finished_run, hard_plan):
    (latest_checkpoint(finished_run) / "progress.json").unlink()
    with pytest.raises(FileExistsError, match="already holds a run"):
        train(small_config(hard_plan, finished_run), show_progress=False)


def test_4_a_truncated_latest_checkpoint_falls_back_to_the_previous_one(finished_run, capsys):
    newest = latest_checkpoint(finished_run)
    steps = sorted(p.name for p in (finished_run / "checkpoints").glob("step_*"))
    assert len(steps) == 2 and newest.name == steps[-1]
    model = newest / "model.zip"
    model.write_bytes(model.read_bytes()[:100])
    skipped: list[str] = []
    fallback = latest_checkpoint(finished_run, skipped)
    assert fallback.name == steps[0]
    assert skipped == [f"{newest.name}: model.zip is truncated or not a zip file"]
    (newest / "curriculum.json").unlink()
    result = resume(finished_run, steps=512, show_progress=False)
    assert result.steps >= 512


def test_4_clean_up_never_deletes_the_checkpoint_just_written(tmp_path):
    class Model:
        def save(self, path: Path) -> None:
            path.write_bytes(b"PK\x05\x06" + b"\0" * 18)  # an empty zip archive

    run = tmp_path / "run"
    save_checkpoint(run, 900, Model(), {}, {"stage_0": np.zeros((0, 0))}, {"steps": 900})
    save_checkpoint(run, 1000, Model(), {}, {"stage_0": np.zeros((0, 0))}, {"steps": 1000})
    written = save_checkpoint(run, 500, Model(), {}, {"stage_0": np.zeros((0, 0))},
                              {"steps": 500})  # a resumed run below a stale checkpoint
    kept = sorted(p.name for p in (run / "checkpoints").glob("step_*"))
    assert written.is_dir() and latest_checkpoint(run) == written
    assert kept == ["step_0000000500", "step_0000001000"]


def _leacl(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "leacl", *args], capture_output=True,
                          text=True, timeout=300)


def test_6_evaluate_never_replaces_a_result_unless_forced(finished_run, tmp_path):
    first = _leacl("evaluate", str(finished_run), "--episodes", "2")
    assert first.returncode == 0, first.stderr
    saved = (finished_run / "eval_seed0_n2.json").read_bytes()
    again = _leacl("evaluate", str(finished_run), "--episodes", "2")
    assert again.returncode == 1 and "Traceback" not in again.stderr
    assert again.stderr.strip().startswith("error:") and "--out" in again.stderr
    assert (finished_run / "eval_seed0_n2.json").read_bytes() == saved
    elsewhere = _leacl("evaluate", str(finished_run), "--episodes", "2", "--out",
                       str(tmp_path / "evals"))
    assert elsewhere.returncode == 0 and (tmp_path / "evals" / "eval_seed0_n2.json").is_file()


@pytest.mark.parametrize("args, message", [
    (["--episodes", "0"], "episodes must be >= 1"),
    (["--episodes", "-1"], "episodes must be >= 1"),
    (["--episodes", "2", "--video", "3"], "video must be between 0"),
    (["--episodes", "2", "--recover-after", "-1"], "recover_after must be >= 0"),
])
def test_6_evaluate_refuses_bad_counts_before_running(finished_run, args, message):
    proc = _leacl("evaluate", str(finished_run), *args)
    assert proc.returncode == 1 and "Traceback" not in proc.stderr
    assert message in proc.stderr and len(proc.stderr.strip().splitlines()) == 1


def test_6_evaluate_on_a_directory_that_is_not_a_run(tmp_path):
    proc = _leacl("evaluate", str(tmp_path), "--episodes", "2")
    assert proc.returncode == 1 and "is not a run directory" in proc.stderr
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("setting", [["--teacher", "nonexistent"],
                                     ["--set", "teacher_hp={bogus: 1}"]])
def test_6_a_refused_teacher_leaves_no_half_made_run(hard_plan, tmp_path, setting):
    out = tmp_path / "run"
    proc = _leacl("train", str(hard_plan), "--out", str(out), "--steps", "64", *setting)
    assert proc.returncode == 1 and "Traceback" not in proc.stderr
    assert "teacher" in proc.stderr and not out.exists()


def test_6_envs_that_cannot_be_built_leave_no_half_made_run(hard_plan, tmp_path):
    out = tmp_path / "run"
    proc = _leacl("train", str(hard_plan), "--out", str(out), "--steps", "64",
                  "--set", "wrist_margin=5")
    assert proc.returncode == 1 and "Traceback" not in proc.stderr
    assert "wrist_margin must be >= 0 and below half" in proc.stderr and not out.exists()
