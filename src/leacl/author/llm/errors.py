"""Typed failures of the LLM layer, so callers catch exactly what they can handle.

Peers crash on any API error or retry forever; here a bad key, a wrong model name, an exhausted
retry budget, an unusable answer and a replay miss are distinct exceptions with messages that say
what to change.
"""

from __future__ import annotations


class LLMError(Exception):
    """Base class of every error raised by `leacl.author.llm`."""


class LLMConfigError(LLMError, ValueError):
    """The configuration cannot work (missing endpoint or model, invalid value)."""


class LLMRequestError(LLMError):
    """The server rejected the request and retrying the same request cannot help."""

    def __init__(self, message: str, *, status: int | None = None) -> None:
        super().__init__(message)
        self.status = status


class LLMAuthError(LLMRequestError):
    """HTTP 401/403: the API key is missing, wrong, or lacks access to the model."""


class LLMNotFoundError(LLMRequestError):
    """HTTP 404: the model is unknown to the server, or the base URL points at the wrong place."""


class LLMUnavailableError(LLMError):
    """Transient failures (429, 5xx, timeouts, connection errors) outlasted the retry budget."""

    def __init__(self, message: str, *, attempts: int) -> None:
        super().__init__(message)
        self.attempts = attempts


class LLMOutputError(LLMError):
    """The model answered, but not with a JSON object that satisfies the schema.

    `raw_text` is the reply verbatim and `reason` says what is wrong with it, so a reflection loop
    can quote both back to the model.
    """

    def __init__(self, reason: str, *, raw_text: str, purpose: str) -> None:
        preview = raw_text if len(raw_text) <= 400 else raw_text[:400] + "..."
        super().__init__(
            f"unusable LLM answer for {purpose!r}: {reason}\n--- raw reply ---\n{preview}")
        self.reason = reason
        self.raw_text = raw_text
        self.purpose = purpose


class CacheMissError(LLMError):
    """Replay mode asked for an answer the cache does not hold."""

    def __init__(self, key: str, purpose: str, cache_dir: str) -> None:
        super().__init__(
            f"replay mode: no cached answer for {purpose!r} (key {key}) in {cache_dir}; "
            "run once with cache_mode='use' (LEACL_LLM_CACHE_MODE=use) against a live endpoint "
            "to record it, or point LEACL_LLM_CACHE at the cache the run was recorded with"
        )
        self.key = key
        self.purpose = purpose
