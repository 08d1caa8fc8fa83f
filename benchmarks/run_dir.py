"""A benchmark's run-directory argument: the run's settings, plan and stages, or a clean exit."""

from __future__ import annotations

import sys
from pathlib import Path

from leacl.plan import Plan
from leacl.train.checkpoint import load_run
from leacl.train.config import TrainConfig
from leacl.train.stages import Stage, stages_for


def load_run_or_exit(run: Path) -> tuple[TrainConfig, Plan, list[Stage]]:
    """``run``'s config, plan and stages; exits with one line when it is no run directory."""
    if not (run / "config.yaml").is_file():
        sys.exit(f"error: {run} is not a run directory (no config.yaml)")
    config, plan = load_run(run)
    return config, plan, stages_for(plan, config.method)
