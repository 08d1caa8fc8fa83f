"""The stages a method trains through, and the goal encoding the policy is conditioned on.

A stage is a plan subtask, possibly with its teacher removed (no-acl) or replaced by the target
goal alone (sparse). The policy sees `[one-hot stage index, stage parameters in [0, 1]]`, the
parameters normalised with 0 = easy so that the same slot means "how hard" for every stage.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from leacl.plan import Plan, Subtask
from leacl.plan.schema import SubtaskSpec
from leacl.spec.printer import format_formula


@dataclass(frozen=True)
class Stage:
    index: int
    subtask: Subtask
    use_teacher: bool

    @property
    def name(self) -> str:
        return self.subtask.name

    @property
    def horizon(self) -> int:
        return self.subtask.spec.horizon

    @property
    def hold(self) -> int:
        """Steps in a row the goal must hold for the stage to succeed."""
        return self.subtask.spec.hold

    @property
    def gripper_closed(self) -> bool:
        """Whether the stage's steps command the gripper closed (plan key ``gripper``)."""
        return self.subtask.spec.gripper == "closed"

    @property
    def budget(self) -> float:
        """The stage's weight in sharing the training steps left among the stages left."""
        return self.subtask.spec.budget


def stages_for(plan: Plan, method: str) -> list[Stage]:
    """leacl: the plan's subtasks with teachers; no-acl and league: the same at target
    parameters (league's dense rewards come from the curriculum's episodes); sparse: one stage
    whose goal is the target's LIBERO goal over the plan's whole horizon."""
    if method == "sparse":
        assert plan.problem.goal is not None
        spec = SubtaskSpec(name="target", text=plan.problem.language,
                           goal=format_formula(plan.problem.goal), horizon=plan.total_horizon)
        return [Stage(0, Subtask(0, spec, plan.problem.goal, (), None), use_teacher=False)]
    return [Stage(s.index, s, use_teacher=(method == "leacl" and s.space is not None))
            for s in plan.subtasks]


class GoalEncoder:
    """`[one-hot(stage), unit params padded with zeros]`, width n_stages + max n_params."""

    def __init__(self, stages: list[Stage]):
        self.stages = stages
        self.n_params = max((len(s.subtask.spec.params) for s in stages), default=0)
        self.dim = len(stages) + self.n_params

    def encode(self, stage: int, params: dict[str, float]) -> np.ndarray:
        out = np.zeros(self.dim, dtype=np.float32)
        out[stage] = 1.0
        space = self.stages[stage].subtask.space
        if space is not None and params:
            unit = space.to_unit(params)
            out[len(self.stages): len(self.stages) + len(unit)] = unit
        return out
