"""A benchmark's run-directory argument: the run's settings, plan and stages (or its chained
episodes), or a clean exit."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from leacl.plan import Plan
from leacl.train.chain import ChainedEvaluator
from leacl.train.checkpoint import load_run
from leacl.train.config import TrainConfig
from leacl.train.evaluate import load_run_policy
from leacl.train.stages import GoalEncoder, Stage, stages_for
from leacl.train.subtask_policies import SubtaskPolicies


def load_run_or_exit(run: Path) -> tuple[TrainConfig, Plan, list[Stage]]:
    """``run``'s config, plan and stages; exits with one line when it is no run directory."""
    if not (run / "config.yaml").is_file():
        sys.exit(f"error: {run} is not a run directory (no config.yaml)")
    config, plan = load_run(run)
    return config, plan, stages_for(plan, config.method)


def add_chain_arguments(parser: argparse.ArgumentParser, episodes: int, seed_help: str) -> None:
    """The arguments of a script that runs a run's chained episodes: the run directory,
    ``--episodes`` (default ``episodes``), ``--seed`` and ``--out``."""
    parser.add_argument("run", type=Path, help="a run directory (final/model.zip or checkpoints)")
    parser.add_argument("--episodes", type=int, default=episodes)
    parser.add_argument("--seed", type=int, default=0, help=seed_help)
    parser.add_argument("--out", type=Path, default=None, help="append the result here (.md)")


def chained_run(run: Path) -> tuple[list[Stage], SubtaskPolicies, ChainedEvaluator]:
    """``run``'s stages, the policies that act for them, and an evaluator for its chained
    episodes under the control it trained with (as `leacl evaluate`); exits with one line
    when it is no run directory."""
    config, plan, stages = load_run_or_exit(run)
    evaluator = ChainedEvaluator(plan, stages, GoalEncoder(stages), stops=config.arm_stops)
    return stages, load_run_policy(run), evaluator
