"""Curriculum plans: the YAML file every curriculum source (team, LLM, offline planner) writes.

`load_plan(path)` validates a plan completely (schema, task-language checks of every ladder
rung against the target scene) and `instantiate(subtask, params)` turns a parameter vector into
an `Instance` the simulator accepts. Nothing in a plan is ever executed.
"""

from leacl.plan.plan import (
    PLAN_VERSION,
    Plan,
    PlanError,
    Subtask,
    builtin_plan_for,
    dump_plan,
    instantiate,
    load_plan,
    plan_from_dict,
    recorded_plan_for,
    resolve_plan,
    save_plan,
)

__all__ = [
    "PLAN_VERSION",
    "Plan",
    "PlanError",
    "Subtask",
    "builtin_plan_for",
    "recorded_plan_for",
    "dump_plan",
    "instantiate",
    "load_plan",
    "plan_from_dict",
    "resolve_plan",
    "save_plan",
]
