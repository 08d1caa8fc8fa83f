"""Fixtures for the LLM layer: a scripted loopback OpenAI server and a client wired to it."""

from __future__ import annotations

import random
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest

from leacl.author.llm import LLMClient, LLMConfig

from .openai_server import ScriptedOpenAIServer


@pytest.fixture
def openai_server() -> Iterator[ScriptedOpenAIServer]:
    """A started server offering model `test-model`; script answers with `.script(...)`."""
    with ScriptedOpenAIServer() as server:
        yield server


@pytest.fixture
def sleeps() -> list[float]:
    """Every retry pause the client asked for, in order (nothing actually sleeps)."""
    return []


@pytest.fixture
def make_client(openai_server: ScriptedOpenAIServer, tmp_path: Path,
                sleeps: list[float]) -> Iterator[Callable[..., LLMClient]]:
    """Build clients on the loopback server with a per-test cache and call log.

    Keyword arguments override `LLMConfig` fields; the call log is `tmp_path/llm_calls.jsonl`.
    """
    clients: list[LLMClient] = []

    def make(**overrides: Any) -> LLMClient:
        settings: dict[str, Any] = {"base_url": openai_server.base_url, "model": "test-model",
                                    "api_key": "sk-test", "timeout_s": 5.0, "max_retries": 3,
                                    "cache_dir": tmp_path / "cache"}
        settings.update(overrides)
        client = LLMClient(LLMConfig(**settings), call_log=tmp_path / "llm_calls.jsonl",
                           sleep=sleeps.append, rng=random.Random(0))
        clients.append(client)
        return client

    yield make
    for client in clients:
        client.close()
