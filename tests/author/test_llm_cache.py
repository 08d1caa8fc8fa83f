"""Answer cache and replay: hits cost no requests and return identical results."""

from __future__ import annotations

import json

import pytest

from leacl.author.llm import CacheMissError, LLMClient, LLMConfig, LLMError
from leacl.author.llm.cache import cache_key

from .openai_server import Reply, response_format_rejected
from .samples import ANSWER, MESSAGES, SCHEMA, SCHEMA_NAME


def ask(client, messages=MESSAGES):
    return client.complete_json(messages, SCHEMA, SCHEMA_NAME, purpose="test")


def test_cache_hit_makes_no_request_and_returns_identical_result(openai_server, make_client):
    openai_server.script(Reply("Plan:\n" + json.dumps(ANSWER, indent=1)))
    first = ask(make_client())
    hit = ask(make_client())

    assert len(openai_server.chat_requests) == 1
    assert hit.cached is True and first.cached is False
    assert (hit.data, hit.text, hit.usage, hit.cache_key) == (first.data, first.text,
                                                             first.usage, first.cache_key)
    assert json.dumps(hit.data) == json.dumps(first.data)


def test_replay_with_warm_cache_makes_no_request(openai_server, make_client):
    openai_server.script(ANSWER)
    recorded = ask(make_client())
    replayed = ask(make_client(cache_mode="replay"))
    assert replayed.data == recorded.data and replayed.cached
    assert len(openai_server.chat_requests) == 1


def test_replay_needs_no_endpoint(openai_server, make_client, tmp_path):
    openai_server.script(ANSWER)
    ask(make_client())
    offline = LLMConfig(model="test-model", cache_mode="replay", cache_dir=tmp_path / "cache")
    with LLMClient(offline) as client:
        assert ask(client).data == ANSWER


def test_replay_with_cold_cache_raises_naming_key_and_purpose(openai_server, make_client):
    client = make_client(cache_mode="replay")
    with pytest.raises(CacheMissError) as caught:
        client.complete_json(MESSAGES, SCHEMA, SCHEMA_NAME, purpose="decompose:T5")
    assert caught.value.purpose == "decompose:T5"
    assert caught.value.key in str(caught.value) and "decompose:T5" in str(caught.value)
    assert openai_server.requests == []


def test_refresh_calls_again_and_overwrites(openai_server, make_client):
    changed = {**ANSWER, "k": 4, "subtasks": [*ANSWER["subtasks"], "step back"]}
    openai_server.script(ANSWER, changed)
    ask(make_client())
    refreshed = ask(make_client(cache_mode="refresh"))
    assert refreshed.data == changed and not refreshed.cached
    assert ask(make_client()).data == changed
    assert len(openai_server.chat_requests) == 2


def test_key_covers_model_messages_sampling_and_schema():
    base = dict(model="m", messages=MESSAGES, temperature=0.0, seed=0, schema_name="s",
                schema=SCHEMA, response_format="json_schema")
    variants = [
        {"model": "m2"},
        {"messages": MESSAGES[:1]},
        {"temperature": 0.7},
        {"seed": 1},
        {"seed": None},
        {"schema_name": "t"},
        {"schema": {**SCHEMA, "required": ["k"]}},
        {"response_format": "json_object"},
    ]
    keys = {cache_key(**{**base, **change}) for change in variants}
    assert len(keys) == len(variants) and cache_key(**base) not in keys
    reordered = [{"content": m["content"], "role": m["role"]} for m in MESSAGES]
    assert cache_key(**{**base, "messages": reordered}) == cache_key(**base)


def test_answers_obtained_through_fallback_are_found_by_a_fresh_client(openai_server,
                                                                       make_client):
    openai_server.script(response_format_rejected(), ANSWER)
    ask(make_client())
    replayed = ask(make_client(cache_mode="replay"))
    assert replayed.data == ANSWER


def test_failed_answers_are_not_cached(openai_server, make_client):
    openai_server.script(Reply("not json"), ANSWER)
    with pytest.raises(LLMError):
        ask(make_client())
    assert ask(make_client()).data == ANSWER
    assert len(openai_server.chat_requests) == 2


def test_cache_entries_are_readable_files(openai_server, make_client):
    openai_server.script(ANSWER)
    client = make_client()
    result = ask(client)
    path = client.cache.path_for(result.cache_key)
    stored = json.loads(path.read_text())
    assert stored["data"] == ANSWER and stored["purpose"] == "test"
    assert stored["response_format_used"] == "json_schema"
    assert not list(path.parent.glob("*.tmp"))


def test_corrupt_entry_is_reported_not_served(openai_server, make_client):
    openai_server.script(ANSWER)
    client = make_client()
    result = ask(client)
    client.cache.path_for(result.cache_key).write_text("{truncated")
    with pytest.raises(LLMError, match="unreadable"):
        ask(client)
