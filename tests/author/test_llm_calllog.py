"""The run's llm_calls.jsonl: one complete, well-formed line per call, whatever its outcome."""

from __future__ import annotations

import json

import pytest

from leacl.author.llm import CallRecord, LLMAuthError, LLMClient, LLMConfig, read_call_log

from .openai_server import Reply, Status, rate_limited
from .samples import ANSWER, MESSAGES, SCHEMA, SCHEMA_NAME

FIELDS = {"timestamp", "purpose", "model", "cache_key", "prompt_hash", "round", "latency_s",
          "prompt_tokens", "completion_tokens", "cost_usd", "cache_hit", "attempts",
          "response_format", "outcome", "error"}


def lines(tmp_path):
    return (tmp_path / "llm_calls.jsonl").read_text().splitlines()


def test_one_line_per_call_with_all_fields(openai_server, make_client, tmp_path):
    openai_server.script(rate_limited(1), ANSWER, Reply("garbage"), ANSWER)
    client = make_client()
    client.complete_json(MESSAGES, SCHEMA, SCHEMA_NAME, purpose="decompose")   # retried once
    client.complete_json(MESSAGES, SCHEMA, SCHEMA_NAME, purpose="decompose")   # cache hit
    other = [*MESSAGES[:1], {"role": "user", "content": "Open the drawer."}]
    client.complete_json(other, SCHEMA, SCHEMA_NAME, purpose="repair", repair_rounds=1)

    raw = lines(tmp_path)
    assert len(raw) == 4
    records = [json.loads(line) for line in raw]
    assert all(set(r) == FIELDS for r in records)
    ok, hit, bad, repaired = records

    assert (ok["outcome"], ok["attempts"], ok["cache_hit"], ok["round"]) == ("ok", 2, False, 0)
    assert ok["purpose"] == "decompose" and ok["model"] == "test-model"
    assert ok["prompt_tokens"] > 0 and ok["completion_tokens"] > 0
    assert ok["response_format"] == "json_schema" and ok["latency_s"] >= 0

    assert (hit["outcome"], hit["cache_hit"], hit["attempts"]) == ("cache_hit", True, 0)
    assert hit["cache_key"] == ok["cache_key"] and hit["prompt_hash"] == ok["prompt_hash"]
    assert hit["cost_usd"] == 0.0 and hit["prompt_tokens"] == 0

    assert (bad["outcome"], bad["round"]) == ("output_error", 0)
    assert "no JSON object" in bad["error"]
    assert (repaired["outcome"], repaired["round"]) == ("ok", 1)
    assert repaired["cache_key"] == bad["cache_key"]
    assert repaired["prompt_hash"] != bad["prompt_hash"]   # the repair prompt is longer
    assert all(r["timestamp"].endswith("+00:00") for r in records)
    assert [CallRecord(**r) for r in records] == read_call_log(tmp_path / "llm_calls.jsonl")


def test_failures_are_logged_before_they_are_raised(openai_server, make_client, tmp_path):
    openai_server.script(Status(401, "bad key"))
    with pytest.raises(LLMAuthError):
        make_client().complete_json(MESSAGES, SCHEMA, SCHEMA_NAME, purpose="p")
    (record,) = read_call_log(tmp_path / "llm_calls.jsonl")
    assert record.outcome == "auth_error" and record.attempts == 1
    assert "401" in record.error


def test_cost_uses_the_price_table(openai_server, tmp_path):
    openai_server.models = ("gpt-4o-mini-2024-07-18",)
    openai_server.script(ANSWER)
    config = LLMConfig(base_url=openai_server.base_url, model="gpt-4o-mini-2024-07-18",
                       cache_dir=tmp_path / "cache")
    with LLMClient(config, call_log=tmp_path / "llm_calls.jsonl") as client:
        client.complete_json(MESSAGES, SCHEMA, SCHEMA_NAME, purpose="p")
    (record,) = read_call_log(tmp_path / "llm_calls.jsonl")
    expected = (record.prompt_tokens * 0.15 + record.completion_tokens * 0.60) / 1e6
    assert record.cost_usd == pytest.approx(expected) and record.cost_usd > 0
