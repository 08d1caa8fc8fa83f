"""A small decomposition-shaped request shared by the LLM tests."""

from __future__ import annotations

SCHEMA = {
    "type": "object",
    "properties": {
        "subtasks": {"type": "array", "items": {"type": "string"}, "minItems": 1},
        "k": {"type": "integer", "minimum": 1},
    },
    "required": ["subtasks", "k"],
    "additionalProperties": False,
}
SCHEMA_NAME = "subtasks"
MESSAGES = [
    {"role": "system", "content": "You split manipulation tasks into single-action subtasks."},
    {"role": "user", "content": "Put the mug in the microwave and close it."},
]
ANSWER = {"subtasks": ["pick up the mug", "place the mug in the microwave", "close the microwave"],
          "k": 3}
