"""Getting a schema-valid JSON object out of whatever text a model returned.

Servers without structured output, and models that ignore it, wrap JSON in code fences, prose or
reasoning blocks. Extraction here is tolerant; validation is strict and reports every problem with
its JSON path, so the reflection loop can quote all of them back at once.

The validator covers the JSON Schema subset leacl's prompts use (listed in `SUPPORTED_KEYWORDS`);
a schema using anything else is rejected up front rather than half-checked. It is written here
because `jsonschema` is not a leacl dependency.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Mapping
from typing import Any

_DECODER = json.JSONDecoder()
_LEADING_THINK_BLOCK = re.compile(r"\A\s*<think>.*?</think>", re.DOTALL | re.IGNORECASE)

ANNOTATION_KEYWORDS = frozenset({"$schema", "title", "description", "default", "examples"})
SUPPORTED_KEYWORDS = frozenset({
    "type", "properties", "required", "additionalProperties", "items", "enum", "const",
    "minimum", "maximum", "exclusiveMinimum", "exclusiveMaximum", "minItems", "maxItems",
    "minLength", "maxLength",
}) | ANNOTATION_KEYWORDS

_TYPE_CHECKS = {
    "object": lambda v: isinstance(v, dict),
    "array": lambda v: isinstance(v, list),
    "string": lambda v: isinstance(v, str),
    "boolean": lambda v: isinstance(v, bool),
    "null": lambda v: v is None,
    "number": lambda v: isinstance(v, (int, float)) and not isinstance(v, bool),
    "integer": lambda v: (isinstance(v, int) and not isinstance(v, bool))
    or (isinstance(v, float) and math.isfinite(v) and v.is_integer()),
}


class JSONExtractionError(ValueError):
    """No JSON object could be found in the text."""


def extract_json_object(text: str) -> dict[str, Any]:
    """The first complete JSON object in `text`, ignoring fences, prose and trailing text.

    A leading `<think>...</think>` block (reasoning models) is skipped, since it often holds
    draft objects; only a leading one, so JSON strings that mention the tag stay intact.
    """
    cleaned = _LEADING_THINK_BLOCK.sub("", text, count=1)
    first_error: json.JSONDecodeError | None = None
    start = cleaned.find("{")
    while start != -1:
        try:
            value, _end = _DECODER.raw_decode(cleaned, start)
        except json.JSONDecodeError as err:
            first_error = first_error or err
        else:
            if isinstance(value, dict):
                return value
        start = cleaned.find("{", start + 1)
    if first_error is not None:
        raise JSONExtractionError(
            f"no valid JSON object in the reply; the first '{{' does not start valid JSON "
            f"({first_error.msg} at line {first_error.lineno} column {first_error.colno})"
        )
    raise JSONExtractionError("no JSON object in the reply (no '{' found)")


def check_schema(schema: Mapping[str, Any], path: str = "#") -> None:
    """Raise ValueError if `schema` uses keywords this validator does not implement."""
    unknown = sorted(set(schema) - SUPPORTED_KEYWORDS)
    if unknown:
        raise ValueError(
            f"schema at {path} uses unsupported keyword(s) {', '.join(unknown)}; "
            f"supported: {', '.join(sorted(SUPPORTED_KEYWORDS - ANNOTATION_KEYWORDS))}"
        )
    declared = schema.get("type", [])
    named = {declared} if isinstance(declared, str) else set(declared)
    bad_types = sorted(named - set(_TYPE_CHECKS))
    if bad_types:
        raise ValueError(
            f"schema at {path} has unknown type(s) {', '.join(bad_types)}; "
            f"JSON Schema types are {', '.join(sorted(_TYPE_CHECKS))}"
        )
    if "items" in schema and not isinstance(schema["items"], Mapping):
        raise ValueError(f"schema at {path}: 'items' must be one schema (tuple form unsupported)")
    for name, sub in schema.get("properties", {}).items():
        check_schema(sub, f"{path}/properties/{name}")
    for key in ("items", "additionalProperties"):
        if isinstance(schema.get(key), Mapping):
            check_schema(schema[key], f"{path}/{key}")


def validate(instance: Any, schema: Mapping[str, Any], path: str = "$") -> list[str]:
    """Every way `instance` violates `schema`, each as `"<json path>: <problem>"`; [] if valid."""
    problems: list[str] = []
    expected = schema.get("type")
    if expected is not None:
        names = [expected] if isinstance(expected, str) else list(expected)
        if not any(_TYPE_CHECKS[name](instance) for name in names):
            return [f"{path}: expected {' or '.join(names)}, got {_json_type(instance)}"]
    if "enum" in schema and instance not in schema["enum"]:
        problems.append(f"{path}: {instance!r} is not one of {schema['enum']!r}")
    if "const" in schema and instance != schema["const"]:
        problems.append(f"{path}: must be {schema['const']!r}, got {instance!r}")
    if _TYPE_CHECKS["number"](instance):
        problems.extend(_check_bounds(instance, schema, path))
    if isinstance(instance, str):
        problems.extend(
            _check_length(len(instance), schema, path, "minLength", "maxLength", "characters"))
    if isinstance(instance, list):
        problems.extend(_check_length(len(instance), schema, path, "minItems", "maxItems", "items"))
        if isinstance(schema.get("items"), Mapping):
            for index, item in enumerate(instance):
                problems.extend(validate(item, schema["items"], f"{path}[{index}]"))
    if isinstance(instance, dict):
        problems.extend(_check_object(instance, schema, path))
    return problems


def _check_object(instance: dict[str, Any], schema: Mapping[str, Any], path: str) -> list[str]:
    problems = [f"{path}: missing required property {name!r}"
                for name in schema.get("required", []) if name not in instance]
    properties: Mapping[str, Any] = schema.get("properties", {})
    extra_schema = schema.get("additionalProperties", True)
    for name, value in instance.items():
        if name in properties:
            problems.extend(validate(value, properties[name], f"{path}.{name}"))
        elif extra_schema is False:
            allowed = ", ".join(properties) or "none"
            problems.append(f"{path}: unexpected property {name!r} (allowed: {allowed})")
        elif isinstance(extra_schema, Mapping):
            problems.extend(validate(value, extra_schema, f"{path}.{name}"))
    return problems


def _check_bounds(value: float, schema: Mapping[str, Any], path: str) -> list[str]:
    problems = []
    if "minimum" in schema and value < schema["minimum"]:
        problems.append(f"{path}: {value} is below the minimum {schema['minimum']}")
    if "maximum" in schema and value > schema["maximum"]:
        problems.append(f"{path}: {value} is above the maximum {schema['maximum']}")
    if "exclusiveMinimum" in schema and value <= schema["exclusiveMinimum"]:
        problems.append(f"{path}: {value} must be greater than {schema['exclusiveMinimum']}")
    if "exclusiveMaximum" in schema and value >= schema["exclusiveMaximum"]:
        problems.append(f"{path}: {value} must be less than {schema['exclusiveMaximum']}")
    return problems


def _check_length(size: int, schema: Mapping[str, Any], path: str, low: str, high: str,
                  unit: str) -> list[str]:
    problems = []
    if low in schema and size < schema[low]:
        problems.append(f"{path}: has {size} {unit}, at least {schema[low]} required")
    if high in schema and size > schema[high]:
        problems.append(f"{path}: has {size} {unit}, at most {schema[high]} allowed")
    return problems


def _json_type(value: Any) -> str:
    for name in ("null", "boolean", "integer", "number", "string", "array", "object"):
        if _TYPE_CHECKS[name](value):
            return name
    return type(value).__name__
