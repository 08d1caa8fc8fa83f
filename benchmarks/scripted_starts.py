"""The starts a scripted controller runs a subtask from (scripted_lift, _place and _pull.py).

A run's newest checkpoint gives the start-state buffer of the subtask before the one asked for
(the end states in which that subtask succeeded at its target: what this one trains from),
drawn uniformly whatever the run's ``start_half_life``; with
``constructed`` the subtask's init literals are built by the samplers on LIBERO's initial
states instead (a constructed hold).
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from leacl.plan import instantiate
from leacl.plan.plan import Plan
from leacl.sim.robot import ARM_JOINTS
from leacl.spec.instance import Instance
from leacl.teachers import StateError
from leacl.train.checkpoint import latest_checkpoint, load_run, read_checkpoint
from leacl.train.curriculum import Curriculum
from leacl.train.episode_env import EnvArgs
from leacl.train.stages import GoalEncoder, Stage, stages_for

AT_LIMIT = 0.02
"""An arm joint this close (rad) to an end of its range is at its limit."""


def joints_at_limit(model: Any, data: Any) -> list[str]:
    """The arm joints (`ARM_JOINTS`) within `AT_LIMIT` of an end of their range in ``data``."""
    ids = [model.joint(name).id for name in ARM_JOINTS]
    q, ranges = data.qpos[model.jnt_qposadr[ids]], model.jnt_range[ids]
    margin = np.minimum(q - ranges[:, 0], ranges[:, 1] - q)
    return [ARM_JOINTS[j] for j in np.flatnonzero(margin < AT_LIMIT)]


def add_arguments(parser: argparse.ArgumentParser, what: str) -> None:
    """The arguments every scripted check takes; ``what``: the subtask's kind ("lift")."""
    parser.add_argument("run", type=Path, help="a run directory with checkpoints")
    parser.add_argument("--stage", required=True, help=f"the {what} subtask's name")
    parser.add_argument("--episodes", type=int, default=30)
    parser.add_argument("--constructed", action="store_true",
                        help="start instead from the stage's init literals built by the "
                             "samplers on LIBERO's initial states (a constructed hold)")
    parser.add_argument("--out", type=Path, default=None, help="append the result here (.md)")


@dataclass
class ScriptedStarts:
    """One subtask of a run, its target instance, its starts and an env to run them on."""

    plan: Plan
    names: list[str]
    stage: Stage
    target: Instance
    checkpoint: Path
    steps: int
    pool: Any
    env: Any
    """The plan's `EpisodeEnv` (its control mode and grasp rule)."""
    constructed: bool
    goal_encoding: np.ndarray
    """The goal slot a policy is given for the subtask at its target."""
    encoder: GoalEncoder
    index: int
    """The subtask's position in the plan."""

    def encoding(self, params: dict[str, float]) -> np.ndarray:
        """The goal slot for the subtask at ``params`` (a rung of its ladder)."""
        return self.encoder.encode(self.index, params)

    @property
    def scene_env(self) -> Any:
        return self.env.env.unwrapped

    @property
    def previous(self) -> str:
        return self.names[self.names.index(self.stage.name) - 1]

    @property
    def description(self) -> str:
        """What the starts are, for a result line."""
        from leacl.spec import format_formula

        if self.constructed:
            literals = ", ".join(map(format_formula, self.target.init))
            return f"holds constructed by the samplers ({literals})"
        return f"{self.previous} end states"

    def reset(self, i: int, rng: np.random.Generator) -> np.ndarray:
        """Start episode ``i``: a buffer state drawn with ``rng``, or a constructed hold on
        initial state ``i``; the goal is the subtask's at its target. Returns the first
        observation (its goal slot filled for a policy)."""
        if not self.constructed:
            return self.reset_from(i, self.pool[int(rng.integers(len(self.pool)))])
        options = {"goal_encoding": self.goal_encoding,
                   "instance": replace(self.target, start="reset")}
        return self.scene_env.reset(seed=i, options=options)[0]

    def reset_from(self, i: int, start: np.ndarray) -> np.ndarray:
        """Start episode ``i`` from ``start`` (a kept end state, or one changed from it) as it
        is, nothing built on it; the goal is the subtask's at its target. Returns the first
        observation."""
        options = {"goal_encoding": self.goal_encoding, "sim_state": start,
                   "instance": Instance(goal=self.target.goal, start="previous")}
        return self.scene_env.reset(seed=i, options=options)[0]


def scripted_starts(args: argparse.Namespace) -> ScriptedStarts:
    """The starts of ``args.stage`` in ``args.run``; exits with a message on bad input."""
    config, plan = load_run(args.run)
    stages = stages_for(plan, config.method)
    names = [s.name for s in stages]
    if args.stage not in names[1:]:
        sys.exit(f"error: --stage must name a subtask after the first; the plan has {names}")
    k = names.index(args.stage)
    ckpt = latest_checkpoint(args.run, [])
    if ckpt is None:
        sys.exit(f"error: {args.run} has no complete checkpoint")
    curriculum = Curriculum(stages, teacher="ladder-adr", teacher_hp={}, seed=0,
                            replay_fraction=0.0, start_buffer=10**6)
    state, buffers, progress = read_checkpoint(ckpt)
    try:
        curriculum.load_state_dict(state, buffers)
    except StateError as exc:
        sys.exit(f"error: {ckpt}: {exc}")
    pool = curriculum.buffers[k - 1]
    if not pool and not args.constructed:
        sys.exit(f"error: no end states of {names[k - 1]} in {ckpt}")
    stage = stages[k]
    env = EnvArgs.for_plan(plan, stage.horizon, curriculum.encoder.dim,
                           stops=config.arm_stops).build()
    encoding = curriculum.encoder.encode(k, stage.subtask.target_params)
    return ScriptedStarts(plan, names, stage, instantiate(stage.subtask), ckpt,
                          int(progress["steps"]), pool, env, args.constructed, encoding,
                          curriculum.encoder, k)
