"""JSON extraction, the schema validator, Retry-After parsing and the price table, in isolation."""

from __future__ import annotations

import json
import random

import pytest
from hypothesis import given
from hypothesis import strategies as st

from leacl.author.llm.jsonout import JSONExtractionError, extract_json_object, validate
from leacl.author.llm.pricing import estimate_cost_usd
from leacl.author.llm.retry import MAX_RETRY_AFTER_S, backoff_delay, retry_after_s

json_values = st.recursive(
    st.none() | st.booleans() | st.integers() | st.text(),
    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.text(), inner, max_size=3),
    max_leaves=10,
)
prose = st.text(alphabet=st.characters(blacklist_characters="{"), max_size=40)


@given(obj=st.dictionaries(st.text(), json_values, max_size=4), before=prose, after=st.text())
def test_first_object_is_found_whatever_surrounds_it(obj, before, after):
    assert extract_json_object(before + json.dumps(obj) + after) == obj


@given(obj=st.dictionaries(st.text(), json_values, max_size=4))
def test_fenced_and_indented_objects_are_found(obj):
    assert extract_json_object(f"```json\n{json.dumps(obj, indent=2)}\n```") == obj


def test_only_a_leading_reasoning_block_is_skipped():
    assert extract_json_object('<think>try {"k": 0}</think>\n{"k": 3}') == {"k": 3}
    assert extract_json_object('{"note": "<think>x</think>"}') == {"note": "<think>x</think>"}


def test_prose_braces_that_are_not_json_are_skipped():
    assert extract_json_object('Use {curly} braces: {"a": 1}') == {"a": 1}


@pytest.mark.parametrize("text, message", [("no json here", "no '{' found"),
                                           ('{"a": 1,', "does not start valid JSON"),
                                           ("[1, 2]", "no '{' found")])
def test_extraction_failures_say_why(text, message):
    with pytest.raises(JSONExtractionError, match=message):
        extract_json_object(text)


SCHEMA = {
    "type": "object",
    "required": ["name", "ranges"],
    "properties": {
        "name": {"type": "string", "minLength": 1},
        "kind": {"enum": ["position", "angle"]},
        "ranges": {"type": "array", "maxItems": 2,
                   "items": {"type": "number", "minimum": -1, "exclusiveMaximum": 1}},
        "count": {"type": "integer"},
        "note": {"type": ["string", "null"]},
    },
}


def test_valid_instance_has_no_problems():
    assert validate({"name": "x", "kind": "angle", "ranges": [-1, 0.5], "count": 2.0,
                     "note": None, "free": 1}, SCHEMA) == []


def test_every_problem_is_reported_with_its_path():
    problems = validate({"name": "", "kind": "size", "ranges": [-2, 1, "a"], "count": True,
                         "note": 3}, SCHEMA)
    assert problems == [
        "$.name: has 0 characters, at least 1 required",
        "$.kind: 'size' is not one of ['position', 'angle']",
        "$.ranges: has 3 items, at most 2 allowed",
        "$.ranges[0]: -2 is below the minimum -1",
        "$.ranges[1]: 1 must be less than 1",
        "$.ranges[2]: expected number, got string",
        "$.count: expected integer, got boolean",
        "$.note: expected string or null, got integer",
    ]


def test_missing_required_and_wrong_root_type():
    assert validate({}, SCHEMA) == ["$: missing required property 'name'",
                                    "$: missing required property 'ranges'"]
    assert validate([], SCHEMA) == ["$: expected object, got array"]


@pytest.mark.parametrize("headers, expected", [
    ({"Retry-After": "3"}, 3.0),
    ({"retry-after": "1.5"}, 1.5),
    ({"retry-after-ms": "20"}, 0.02),
    ({"Retry-After": "-4"}, 0.0),
    ({"Retry-After": "86400"}, MAX_RETRY_AFTER_S),
    ({"Retry-After": "Wed, 21 Oct 2015 07:28:10 GMT"}, 10.0),
    ({"Retry-After": "soon"}, None),
    ({}, None),
])
def test_retry_after_parsing(headers, expected):
    now = 1445412480.0  # 2015-10-21 07:28:00 UTC
    got = retry_after_s(headers, now=now)
    if expected is None:
        assert got is None
    else:
        assert got == pytest.approx(expected)


def test_backoff_doubles_with_jitter_and_is_capped():
    rng = random.Random(0)
    for index in range(10):
        ceiling = min(60.0, 2.0**index)
        assert ceiling / 2 <= backoff_delay(index, rng) <= ceiling


@pytest.mark.parametrize("model, expected", [
    ("gpt-4o-mini", 0.15 + 0.60),
    ("gpt-4o-mini-2024-07-18", 0.15 + 0.60),
    ("gpt-4o", 2.50 + 10.00),
    ("gpt-4.1-mini-2025-04-14", 0.40 + 1.60),
    ("qwen2.5:7b-instruct", 0.0),
    ("gpt-4oo", 0.0),
])
def test_price_table_matches_dated_snapshots_by_prefix(model, expected):
    assert estimate_cost_usd(model, 1_000_000, 1_000_000) == pytest.approx(expected)
