"""Retry and fail-fast behaviour for transient and permanent server errors, over loopback HTTP."""

from __future__ import annotations

import socket

import pytest

from leacl.author.llm import (
    LLMAuthError,
    LLMClient,
    LLMConfig,
    LLMNotFoundError,
    LLMRequestError,
    LLMUnavailableError,
)

from .openai_server import Delay, Status, rate_limited
from .samples import ANSWER, MESSAGES, SCHEMA, SCHEMA_NAME


def ask(client):
    return client.complete_json(MESSAGES, SCHEMA, SCHEMA_NAME, purpose="test")


def test_429_then_success_honours_retry_after(openai_server, make_client, sleeps):
    openai_server.script(rate_limited(7), ANSWER)
    assert ask(make_client()).data == ANSWER
    assert sleeps == [7.0]
    assert len(openai_server.chat_requests) == 2


def test_retry_after_ms_takes_precedence(openai_server, make_client, sleeps):
    openai_server.script(Status(429, "slow down", {"retry-after-ms": "250", "Retry-After": "9"}),
                         ANSWER)
    ask(make_client())
    assert sleeps == [0.25]


def test_500s_back_off_exponentially_then_give_up(openai_server, make_client, sleeps):
    openai_server.script(*[Status(500, "upstream crashed")] * 4)
    with pytest.raises(LLMUnavailableError, match="gave up after 3 attempts") as caught:
        ask(make_client(max_retries=2))
    assert caught.value.attempts == 3
    assert len(openai_server.chat_requests) == 3
    assert openai_server.remaining == 1
    # Jittered exponential backoff: retry i waits within [0.5, 1] * 2**i seconds.
    assert len(sleeps) == 2
    assert 0.5 <= sleeps[0] <= 1.0 and 1.0 <= sleeps[1] <= 2.0


def test_503_then_success(openai_server, make_client, sleeps):
    openai_server.script(Status(503, "loading model"), Status(502, "bad gateway"), ANSWER)
    assert ask(make_client()).data == ANSWER
    assert len(sleeps) == 2


def test_timeout_then_success(openai_server, make_client, sleeps):
    openai_server.script(Delay(3.0), ANSWER)
    assert ask(make_client(timeout_s=0.3)).data == ANSWER
    assert len(openai_server.chat_requests) == 2
    assert len(sleeps) == 1


def test_connection_refused_is_retried_then_unavailable(tmp_path, sleeps):
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    config = LLMConfig(base_url=f"http://127.0.0.1:{port}/v1", model="m", max_retries=1,
                       timeout_s=2, cache_dir=tmp_path)
    with LLMClient(config, sleep=sleeps.append) as client:
        with pytest.raises(LLMUnavailableError, match="gave up after 2 attempts"):
            ask(client)
    assert len(sleeps) == 1


@pytest.mark.parametrize("api_key, problem", [("sk-wrong", "was rejected"),
                                              (None, "no API key is set")])
def test_401_fails_fast_naming_the_env_var(openai_server, make_client, sleeps, api_key, problem):
    openai_server.script(Status(401, "Incorrect API key provided"), ANSWER)
    with pytest.raises(LLMAuthError) as caught:
        ask(make_client(api_key=api_key))
    message = str(caught.value)
    assert problem in message and "OPENAI_API_KEY" in message
    assert "sk-wrong" not in message
    assert caught.value.status == 401
    assert len(openai_server.chat_requests) == 1
    assert sleeps == []


def test_403_says_the_key_lacks_access_to_the_model(openai_server, make_client):
    openai_server.script(Status(403, "Project does not have access to model"))
    with pytest.raises(LLMAuthError, match="not allowed to use model 'test-model'"):
        ask(make_client())
    assert len(openai_server.chat_requests) == 1


def test_404_for_unknown_model_lists_the_models_on_offer(openai_server, make_client):
    with pytest.raises(LLMNotFoundError) as caught:
        ask(make_client(model="gpt-99"))
    message = str(caught.value)
    assert "'gpt-99'" in message and "LEACL_LLM_MODEL" in message and "test-model" in message
    assert len(openai_server.chat_requests) == 1


def test_404_for_wrong_base_url_names_the_base_url(openai_server, make_client):
    root = openai_server.base_url.removesuffix("/v1")
    with pytest.raises(LLMNotFoundError) as caught:
        ask(make_client(base_url=root))
    message = str(caught.value)
    assert "LEACL_LLM_BASE_URL" in message and root in message and "/v1" in message


def test_scripted_404_is_not_found(openai_server, make_client, sleeps):
    openai_server.script(Status(404, "Not Found"))
    with pytest.raises(LLMNotFoundError):
        ask(make_client())
    assert len(openai_server.chat_requests) == 1 and sleeps == []


def test_exhausted_quota_is_not_retried(openai_server, make_client, sleeps):
    openai_server.script(Status(429, "You exceeded your current quota",
                                error_code="insufficient_quota"), ANSWER)
    with pytest.raises(LLMRequestError, match="quota is exhausted"):
        ask(make_client())
    assert sleeps == []
