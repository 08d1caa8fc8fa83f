"""A benchmark's run-directory argument: the run's settings, plan and stages (or its chained
episodes), or a clean exit."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from leacl.plan import Plan, instantiate
from leacl.sim.predicates import grasped_test
from leacl.sim.samplers.sampler import InitSampler
from leacl.spec.model import Formula, Name, atoms
from leacl.spec.vocabulary import EFFECTOR_NAMES
from leacl.train.chain import ChainedEvaluator
from leacl.train.checkpoint import latest_checkpoint, load_run, read_checkpoint
from leacl.train.config import TrainConfig
from leacl.train.curriculum import Curriculum
from leacl.train.episode_env import EnvArgs
from leacl.train.evaluate import load_run_policy
from leacl.train.stages import GoalEncoder, Stage, stages_for
from leacl.train.subtask_policies import SubtaskPolicies


def load_run_or_exit(run: Path) -> tuple[TrainConfig, Plan, list[Stage]]:
    """``run``'s config, plan and stages; exits with one line when it is no run directory."""
    if not (run / "config.yaml").is_file():
        sys.exit(f"error: {run} is not a run directory (no config.yaml)")
    config, plan = load_run(run)
    return config, plan, stages_for(plan, config.method)


@dataclass
class CheckpointedRun:
    """A run at its newest checkpoint, to replay its subtasks as they trained: the policy with
    its frozen copies, a curriculum (teachers as configured, no replays) that ``restore()``
    gives the checkpoint's teacher states and start buffers, and the env settings."""

    config: TrainConfig
    plan: Plan
    stages: list[Stage]
    checkpoint: Path
    progress: dict[str, Any]
    state: dict[str, Any]
    buffers: dict[str, np.ndarray]
    curriculum: Curriculum
    policy: SubtaskPolicies
    env_args: EnvArgs

    def restore(self, buffers: dict[str, np.ndarray] | None = None) -> None:
        """The curriculum as the checkpoint saved it, with ``buffers`` (default: the saved
        start buffers) to draw starts from."""
        self.curriculum.load_state_dict(self.state, self.buffers if buffers is None else buffers)


def checkpointed_run_or_exit(run: Path) -> CheckpointedRun:
    """``run`` at its newest complete checkpoint (restored); exits with one line when it is no
    run directory or has no complete checkpoint."""
    config, plan, stages = load_run_or_exit(run)
    ckpt = latest_checkpoint(run, [])
    if ckpt is None:
        sys.exit(f"error: {run} has no complete checkpoint")
    state, buffers, progress = read_checkpoint(ckpt)
    curriculum = Curriculum(stages, teacher=config.teacher, teacher_hp=config.teacher_hp,
                            seed=0, replay_fraction=0.0, start_buffer=config.start_buffer)
    env_args = EnvArgs.for_plan(plan, max(s.horizon for s in stages), curriculum.encoder.dim,
                                stops=config.arm_stops)
    loaded = CheckpointedRun(config, plan, stages, ckpt, progress, state, buffers, curriculum,
                             load_run_policy(run, ckpt), env_args)
    loaded.restore()
    return loaded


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


def held_tests(stages: list[Stage], scene: Any
               ) -> tuple[list[str | None], list[Callable[[Any], bool] | None]]:
    """Per subtask: the object it moves (the first object its goal names, the hand aside;
    None when it names none) and a test of whether the hand holds it in a state's data."""
    resolver = InitSampler(scene).resolver
    moved = [moved_object(instantiate(stage.subtask).goal, scene) for stage in stages]
    tests = [None if obj is None else grasped_test(resolver, resolver.place(Name(obj)))
             for obj in moved]
    return moved, tests


def moved_object(goal: Formula, scene: Any) -> str | None:
    """The object ``goal`` moves: the first object of ``scene`` it names, the hand aside (None
    when it names none)."""
    return next((arg.text for atom in atoms(goal) for arg in atom.args
                 if isinstance(arg, Name) and arg.text not in EFFECTOR_NAMES
                 and arg.text in scene.index.objects), None)
