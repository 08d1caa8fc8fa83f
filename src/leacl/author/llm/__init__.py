"""Narrow, cached, replayable access to an OpenAI-compatible LLM; see docs/llm.md.

Typical use::

    config = LLMConfig.from_env()
    with LLMClient(config, call_log=run_dir / "llm_calls.jsonl") as llm:
        result = llm.complete_json(messages, schema, "subtasks", purpose="decompose:T3",
                                   repair_rounds=1)
        result.data  # validated against `schema`
        # reflection: quote the validator's findings back and ask again
        revised = llm.complete_json(with_feedback(messages, result.text, diagnostics), schema,
                                    "subtasks", purpose="decompose:T3:reflect")
"""

from leacl.author.llm.cache import Usage
from leacl.author.llm.calllog import CallRecord, read_call_log
from leacl.author.llm.client import LLMClient, LLMResult, Message, with_feedback
from leacl.author.llm.config import CacheMode, LLMConfig
from leacl.author.llm.errors import (
    CacheMissError,
    LLMAuthError,
    LLMConfigError,
    LLMError,
    LLMNotFoundError,
    LLMOutputError,
    LLMRequestError,
    LLMUnavailableError,
)
from leacl.author.llm.jsonout import extract_json_object, validate

__all__ = [
    "CacheMissError",
    "CacheMode",
    "CallRecord",
    "LLMAuthError",
    "LLMClient",
    "LLMConfig",
    "LLMConfigError",
    "LLMError",
    "LLMNotFoundError",
    "LLMOutputError",
    "LLMRequestError",
    "LLMResult",
    "LLMUnavailableError",
    "Message",
    "Usage",
    "extract_json_object",
    "read_call_log",
    "validate",
    "with_feedback",
]
