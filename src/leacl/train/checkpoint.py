"""Atomic, resumable checkpoints of a run.

A checkpoint is a folder `checkpoints/step_<N>/` holding the SB3 model (`model.zip`), the
curriculum state (`curriculum.json`: stage, teacher state_dicts with RNG state, records), the
start-state buffers (`buffers.npz`) and progress (`progress.json`). It is written under a
temporary name and renamed when complete; `checkpoints/latest` (a one-line file, replaced
atomically) names the newest. A run killed at any instant therefore resumes from the last
complete checkpoint and loses at most one interval.
"""

from __future__ import annotations

import io
import json
import os
import shutil
from pathlib import Path
from typing import Any

import numpy as np

from leacl.fileio import atomic_write_bytes, atomic_write_text
from leacl.plan import Plan, load_plan
from leacl.train.config import TrainConfig

KEEP = 2


def save_checkpoint(run_dir: Path, step: int, model: Any, curriculum_state: dict[str, Any],
                    buffers: dict[str, np.ndarray], progress: dict[str, Any]) -> Path:
    root = run_dir / "checkpoints"
    final = root / f"step_{step:010d}"
    tmp = root / f".tmp_step_{step:010d}_{os.getpid()}"
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    model.save(tmp / "model.zip")
    atomic_write_text(tmp / "curriculum.json", json.dumps(curriculum_state))
    packed = io.BytesIO()
    np.savez(packed, **buffers)  # type: ignore[arg-type]  # the stub types **kwds as a flag
    atomic_write_bytes(tmp / "buffers.npz", packed.getvalue())
    atomic_write_text(tmp / "progress.json", json.dumps(progress, indent=2))
    if final.exists():
        shutil.rmtree(final)
    os.replace(tmp, final)
    atomic_write_text(root / "latest", final.name + "\n")
    for old in sorted(p for p in root.glob("step_*") if p.is_dir())[:-KEEP]:
        shutil.rmtree(old, ignore_errors=True)
    return final


def load_run(run_dir: Path) -> tuple[TrainConfig, Plan]:
    """A run directory's settings and plan, as it was trained."""
    return TrainConfig.load(run_dir / "config.yaml"), load_plan(run_dir / "plan.yaml")


def latest_checkpoint(run_dir: Path) -> Path | None:
    pointer = run_dir / "checkpoints" / "latest"
    if not pointer.is_file():
        return None
    path = run_dir / "checkpoints" / pointer.read_text(encoding="utf-8").strip()
    return path if (path / "progress.json").is_file() else None


def read_checkpoint(path: Path) -> tuple[dict[str, Any], dict[str, np.ndarray], dict[str, Any]]:
    curriculum = json.loads((path / "curriculum.json").read_text(encoding="utf-8"))
    with np.load(path / "buffers.npz") as data:
        buffers = {k: data[k] for k in data.files}
    progress = json.loads((path / "progress.json").read_text(encoding="utf-8"))
    return curriculum, buffers, progress
