"""Structured output, format fallback, tolerant extraction and repair, over real loopback HTTP."""

from __future__ import annotations

import json

import pytest

from leacl.author.llm import LLMOutputError, LLMRequestError, with_feedback

from .openai_server import Reply, Status, response_format_rejected
from .samples import ANSWER, MESSAGES, SCHEMA, SCHEMA_NAME


def ask(client, **kwargs):
    return client.complete_json(MESSAGES, SCHEMA, SCHEMA_NAME, purpose="test", **kwargs)


def test_valid_structured_answer(openai_server, make_client):
    openai_server.script(ANSWER)
    result = ask(make_client())

    assert result.data == ANSWER
    assert result.cached is False
    assert result.usage.completion_tokens > 0
    (body,) = openai_server.chat_requests
    assert body["model"] == "test-model"
    assert body["messages"] == MESSAGES
    assert body["temperature"] == 0.0 and body["seed"] == 0
    assert body["response_format"] == {
        "type": "json_schema",
        "json_schema": {"name": SCHEMA_NAME, "schema": SCHEMA, "strict": False},
    }


def test_api_key_reaches_the_server_as_bearer_token(openai_server, make_client):
    openai_server.script(ANSWER)
    ask(make_client(api_key="sk-secret"))
    headers = {k.lower(): v for k, v in openai_server.requests[0].headers.items()}
    assert headers["authorization"] == "Bearer sk-secret"


def test_rejected_json_schema_falls_back_to_json_object_and_is_remembered(openai_server,
                                                                          make_client):
    openai_server.script(response_format_rejected("json_schema"), ANSWER, ANSWER)
    client = make_client()

    assert ask(client).data == ANSWER
    first, second = openai_server.chat_requests
    assert first["response_format"]["type"] == "json_schema"
    assert second["response_format"] == {"type": "json_object"}
    # Without server-side enforcement the schema must travel in the prompt.
    assert second["messages"][0]["role"] == "system"
    assert json.dumps(SCHEMA, indent=2) in second["messages"][0]["content"]
    assert second["messages"][1:] == MESSAGES[1:]

    other = [*MESSAGES[:1], {"role": "user", "content": "Open the top drawer."}]
    client.complete_json(other, SCHEMA, SCHEMA_NAME, purpose="second call")
    assert openai_server.chat_requests[2]["response_format"] == {"type": "json_object"}
    assert client.response_format == "json_object"


def test_server_without_any_response_format_gets_schema_in_prompt_only(openai_server,
                                                                       make_client):
    openai_server.script(response_format_rejected("json_schema"),
                         response_format_rejected("json_object"), Reply(json.dumps(ANSWER)))
    assert ask(make_client()).data == ANSWER
    last = openai_server.chat_requests[-1]
    assert "response_format" not in last
    assert "JSON Schema" in last["messages"][0]["content"]


def test_schema_instructions_get_their_own_system_message_when_there_is_none(openai_server,
                                                                             make_client):
    openai_server.script(response_format_rejected(), ANSWER)
    user_only = MESSAGES[1:]
    make_client().complete_json(user_only, SCHEMA, SCHEMA_NAME, purpose="test")
    sent = openai_server.chat_requests[-1]["messages"]
    assert sent[0]["role"] == "system" and "JSON Schema" in sent[0]["content"]
    assert sent[1:] == user_only


def test_other_bad_request_is_not_mistaken_for_format_rejection(openai_server, make_client):
    openai_server.script(Status(400, "This model's maximum context length is 8192 tokens"))
    with pytest.raises(LLMRequestError, match="maximum context length"):
        ask(make_client())
    assert len(openai_server.chat_requests) == 1


@pytest.mark.parametrize("reply", [
    "Here is the plan:\n```json\n" + json.dumps(ANSWER, indent=2) + "\n```\nHope this helps!",
    "<think>maybe {\"k\": 0}?</think>" + json.dumps(ANSWER),
    "Sure. " + json.dumps(ANSWER) + " {\"k\": 99}",
])
def test_json_is_extracted_from_prose_fences_and_reasoning(openai_server, make_client, reply):
    openai_server.script(Reply(reply))
    result = ask(make_client())
    assert result.data == ANSWER
    assert result.text == reply


def test_malformed_json_raises_output_error_with_raw_text(openai_server, make_client):
    raw = '{"subtasks": ["pick up the mug", "close it"], "k": 2'
    openai_server.script(Reply(raw))
    with pytest.raises(LLMOutputError) as caught:
        ask(make_client())
    assert caught.value.raw_text == raw
    assert caught.value.purpose == "test"
    assert "no valid JSON object" in caught.value.reason
    assert len(openai_server.chat_requests) == 1


def test_schema_violations_are_all_reported(openai_server, make_client):
    openai_server.script({"subtasks": [], "k": 0, "extra": True})
    with pytest.raises(LLMOutputError) as caught:
        ask(make_client())
    reason = caught.value.reason
    assert "$.subtasks: has 0 items, at least 1 required" in reason
    assert "$.k: 0 is below the minimum 1" in reason
    assert "unexpected property 'extra'" in reason


def test_truncated_reply_says_it_was_cut_off(openai_server, make_client):
    openai_server.script(Reply('{"subtasks": ["pick', finish_reason="length"))
    with pytest.raises(LLMOutputError, match="finish_reason=length"):
        ask(make_client())


def test_repair_round_quotes_the_problem_and_accepts_the_fixed_answer(openai_server, make_client):
    broken = '{"subtasks": ["pick up the mug"], "k": }'
    openai_server.script(Reply(broken), ANSWER)
    result = ask(make_client(), repair_rounds=1)

    assert result.data == ANSWER
    first, second = openai_server.chat_requests
    assert first["messages"] == MESSAGES
    assert second["messages"][: len(MESSAGES)] == MESSAGES
    assistant, user = second["messages"][len(MESSAGES):]
    assert assistant == {"role": "assistant", "content": broken}
    assert user["role"] == "user"
    assert "no valid JSON object" in user["content"] and "line 1 column" in user["content"]


def test_repair_rounds_exhausted_raise_the_last_output_error(openai_server, make_client):
    openai_server.script(Reply("no idea"), Reply("still no idea"))
    with pytest.raises(LLMOutputError) as caught:
        ask(make_client(), repair_rounds=1)
    assert caught.value.raw_text == "still no idea"
    assert len(openai_server.chat_requests) == 2


@pytest.mark.parametrize("schema, problem", [
    ({"type": "object", "anyOf": []}, "unsupported keyword"),
    ({"type": "float"}, "unknown type"),
])
def test_unsupported_schemas_are_refused_before_any_request(openai_server, make_client, schema,
                                                            problem):
    with pytest.raises(ValueError, match=problem):
        make_client().complete_json(MESSAGES, schema, SCHEMA_NAME, purpose="test")
    assert openai_server.requests == []


def test_bad_schema_name_and_messages_are_refused(make_client):
    client = make_client()
    with pytest.raises(ValueError, match="schema_name"):
        client.complete_json(MESSAGES, SCHEMA, "sub tasks!", purpose="test")
    with pytest.raises(ValueError, match="messages\\[0\\]"):
        client.complete_json([{"role": "user"}], SCHEMA, SCHEMA_NAME, purpose="test")


def test_caller_feedback_reaches_the_server_in_the_next_request(openai_server, make_client):
    revised = {**ANSWER, "k": 2, "subtasks": ANSWER["subtasks"][1:]}
    openai_server.script(ANSWER, revised)
    client = make_client()
    first = ask(client)
    diagnostics = "<input>:3:7: error[unknown-predicate]: 'Inside' is not a predicate"
    followup = with_feedback(MESSAGES, first.text, diagnostics)
    second = client.complete_json(followup, SCHEMA, SCHEMA_NAME, purpose="reflect")

    assert second.data == revised
    sent = openai_server.chat_requests[1]["messages"]
    assert sent[-2:] == [{"role": "assistant", "content": first.text},
                         {"role": "user", "content": diagnostics}]


def test_a_body_that_is_not_a_chat_completion_is_a_clear_error(openai_server, make_client):
    from .openai_server import RawBody

    openai_server.script(RawBody("<html><body>502 Bad Gateway</body></html>"))
    with pytest.raises(LLMRequestError, match="not an OpenAI chat completion.*base URL"):
        ask(make_client(), repair_rounds=2)
    assert len(openai_server.chat_requests) == 1  # not re-asked: the endpoint is wrong


def test_an_oversized_reply_is_refused_and_never_sent_back(openai_server, make_client):
    huge = "x" * (20 * 2**20)
    openai_server.script(Reply(huge), ANSWER)
    result = ask(make_client(), repair_rounds=1)
    assert result.data == ANSWER
    first, repair = openai_server.chat_requests
    assert len(json.dumps(repair)) < 100_000  # the 20 MB answer was not quoted back
    assert "max_reply_chars" in json.dumps(repair)


def test_timeout_retries_and_reply_cap_come_from_the_environment():
    from leacl.author.llm import LLMConfig, LLMConfigError

    config = LLMConfig.from_env({"LEACL_LLM_TIMEOUT_S": "12.5", "LEACL_LLM_MAX_RETRIES": "1",
                                 "LEACL_LLM_MAX_REPLY_CHARS": "5000"})
    assert (config.timeout_s, config.max_retries, config.max_reply_chars) == (12.5, 1, 5000)
    with pytest.raises(LLMConfigError, match="LEACL_LLM_MAX_RETRIES='many' is not an integer"):
        LLMConfig.from_env({"LEACL_LLM_MAX_RETRIES": "many"})
