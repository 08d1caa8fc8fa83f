"""The plan file's shape, as pydantic models (strict: unknown keys are errors).

These models check only shape and types; meaning (formulas, names, ladder order) is checked
in `leacl.plan.plan` where the task language and the target scene are at hand.
"""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class ParamSpec(_Strict):
    """One curriculum parameter: a `?slot` of the subtask's goal or init literals."""

    name: str = Field(pattern=r"^[A-Za-z_][A-Za-z0-9_]*$")
    low: float
    high: float
    easy: Literal["low", "high"]
    sets: Literal["goal", "init"] = Field(
        description="whether the slot is an argument of a goal atom or of an init literal")
    doc: str = ""


CONTROL_FREQ = 20
"""Policy steps per second in every LIBERO scene (robosuite 1.4's default, kept by LIBERO): a
subtask's ``horizon`` counts these steps."""


class SubtaskSpec(_Strict):
    name: str = Field(pattern=r"^[A-Za-z_][A-Za-z0-9_\-]*$")
    text: str
    goal: str = Field(description="goal formula in the task language; may hold ?slots")
    init: list[str] = Field(default_factory=list, description="init literals; may hold ?slots")
    start: Literal["reset", "previous"] = "reset"
    horizon: int = Field(gt=0, le=10_000, description=f"policy steps at {CONTROL_FREQ} Hz")
    hold: int = Field(
        default=1, ge=1, le=1_000, description="policy steps in a row the goal must hold for "
        "the subtask to succeed (1: the step it first holds, LIBERO's rule; more: a success "
        "that lasts, e.g. an object that stays in the hand; docs/plans.md, 'Lasting success')")
    budget: float = Field(
        default=1.0, gt=0, le=100, description="the subtask's weight when the training steps "
        "left are shared among the subtasks left: a stage may train for weight / (sum of the "
        "weights left) of them before its budget ends it (docs/training.md, 'Stage budgets')")
    gripper: Literal["free", "closed"] = Field(
        default="free", description="free: the policy's last action number opens or closes the "
        "gripper; closed: every step of this subtask commands it closed, for a subtask that "
        "carries a held object and must not let go of it (docs/plans.md, 'Gripper closed')")
    params: list[ParamSpec] = Field(default_factory=list)
    ladder: list[dict[str, float]] = Field(
        default_factory=list, description="parameter vectors ordered easiest to the target")


class TargetSpec(_Strict):
    bddl: str = Field(description="catalogue key (suite/file.bddl) or a path to a BDDL file")
    language: str = ""
    goal: str | None = Field(default=None, description="defaults to the BDDL file's goal")


class PlanSpec(_Strict):
    version: int
    author: str = "team"
    target: TargetSpec
    grasp: Literal["contact", "pinch"] = Field(
        default="contact", description="what 'x is grasped' means in this plan's goals and init "
        "literals: contact (both finger pads touch x, LIBERO+) or pinch (each pad also presses "
        "x toward the other; docs/task-language.md, 'Grasped')")
    control: Literal["pose", "top-down"] = Field(
        default="pose", description="what the policy's action commands: pose (LIBERO's OSC_POSE, "
        "7 numbers) or top-down (position, yaw and gripper, the gripper kept pointing down; "
        "docs/simulator.md, 'Control modes')")
    subtasks: list[SubtaskSpec] = Field(min_length=1)
