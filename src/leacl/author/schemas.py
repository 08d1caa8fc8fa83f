"""JSON Schemas of the three authoring answers (task planner, spec writer, meta-task generator).

The schemas are sent to the server as structured-output constraints and checked by the LLM layer
(`leacl.author.llm.jsonout`, which implements a JSON Schema subset: no `pattern`, no `anyOf`).
They fix only the shape; meaning (names in the scene, predicate arity, ladder order) is checked
afterwards by the task-language validator and the plan loader, whose findings go back to the
model as reflection. Each schema is versioned together with the prompt that asks for it
(`prompts/<name>.v<N>.md`), because a prompt describes the fields of its schema.
"""

from __future__ import annotations

from typing import Any

PLANNER_SCHEMA_NAME = "task_decomposition"
PLANNER_SCHEMA: dict[str, Any] = {
    "type": "object",
    "properties": {
        "subtasks": {
            "type": "array",
            "minItems": 1,
            "maxItems": 12,
            "items": {
                "type": "object",
                "properties": {
                    "name": {"type": "string", "minLength": 1, "maxLength": 48,
                             "description": "snake_case identifier, unique in the plan"},
                    "text": {"type": "string", "minLength": 1, "maxLength": 200,
                             "description": "one single-action instruction in plain English"},
                },
                "required": ["name", "text"],
                "additionalProperties": False,
            },
        },
    },
    "required": ["subtasks"],
    "additionalProperties": False,
}
"""Task planner: the target task as an ordered list of single-action subtasks."""

SPEC_SCHEMA_NAME = "subtask_spec"
SPEC_SCHEMA: dict[str, Any] = {
    "type": "object",
    "properties": {
        "goal": {"type": "string", "minLength": 2,
                 "description": "one goal formula in the task language; may hold ?slots"},
        "init": {"type": "array", "items": {"type": "string", "minLength": 2},
                 "description": "extra initial literals on top of the scene's; may hold ?slots"},
        "targets": {"type": "object", "additionalProperties": {"type": "number"},
                    "description": "the real subtask's value for every ?slot, by slot name"},
        "start": {"type": "string", "enum": ["reset", "previous"]},
        "horizon": {"type": "integer", "minimum": 10, "maximum": 1000},
    },
    "required": ["goal", "init", "targets", "start", "horizon"],
    "additionalProperties": False,
}
"""Spec writer: one subtask as a task template (goal and init literals with `?slots`)."""

METATASK_SCHEMA_NAME = "meta_task"
METATASK_SCHEMA: dict[str, Any] = {
    "type": "object",
    "properties": {
        "params": {
            "type": "array",
            "minItems": 1,
            "items": {
                "type": "object",
                "properties": {
                    "name": {"type": "string", "minLength": 1},
                    "low": {"type": "number"},
                    "high": {"type": "number"},
                    "easy": {"type": "string", "enum": ["low", "high"]},
                    "sets": {"type": "string", "enum": ["goal", "init"]},
                    "doc": {"type": "string"},
                },
                "required": ["name", "low", "high", "easy", "sets", "doc"],
                "additionalProperties": False,
            },
        },
        "ladder": {
            "type": "array",
            "minItems": 2,
            "items": {"type": "object", "additionalProperties": {"type": "number"}},
            "description": "parameter vectors ordered from easiest to the real target",
        },
    },
    "required": ["params", "ladder"],
    "additionalProperties": False,
}
"""Meta-task generator: the subtask's parameter space and its difficulty ladder."""
