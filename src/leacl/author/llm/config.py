"""Where the LLM lives and how to call it, resolved once from arguments and the environment.

This is the only place in leacl that reads the LLM environment variables; everything else receives
an `LLMConfig`, so a run's settings can be printed, saved with the run and reproduced.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any, Literal, get_args

from leacl.author.llm.errors import LLMConfigError

CacheMode = Literal["use", "refresh", "replay"]
"""`use`: answer from the cache when possible, else call and store; `refresh`: always call and
overwrite; `replay`: never call, a miss is an error (reproducible runs, CI)."""

CACHE_MODES: tuple[str, ...] = get_args(CacheMode)

ENV_BASE_URL = "LEACL_LLM_BASE_URL"
ENV_MODEL = "LEACL_LLM_MODEL"
ENV_API_KEY = "OPENAI_API_KEY"
ENV_CACHE_DIR = "LEACL_LLM_CACHE"
ENV_CACHE_MODE = "LEACL_LLM_CACHE_MODE"
ENV_TIMEOUT = "LEACL_LLM_TIMEOUT_S"
ENV_MAX_RETRIES = "LEACL_LLM_MAX_RETRIES"
ENV_MAX_REPLY = "LEACL_LLM_MAX_REPLY_CHARS"

DEFAULT_CACHE_DIR = Path("~/.cache/leacl/llm")


@dataclass(frozen=True)
class LLMConfig:
    """Settings of one OpenAI-compatible endpoint and of the answer cache in front of it."""

    base_url: str | None = None
    """Endpoint root including the API version, e.g. `https://api.openai.com/v1`."""
    model: str | None = None
    """Model name as the server knows it, e.g. `gpt-4o-mini` or `qwen2.5:7b-instruct`."""
    api_key: str | None = field(default=None, repr=False)
    """Bearer token; local servers usually need none. Never printed or saved."""
    temperature: float = 0.0
    """Sampling temperature; 0 makes answers as repeatable as the server allows."""
    seed: int | None = 0
    """Sampling seed sent to servers that honour it; None omits it from the request."""
    timeout_s: float = 60.0
    """Per-request timeout; a timed-out request counts as a transient failure and is retried."""
    max_retries: int = 5
    """Retries after the first attempt for 429, 5xx, timeouts and connection errors."""
    max_reply_chars: int = 200_000
    """Longest reply accepted (a plan answer is a few thousand characters); a longer one is
    refused, never parsed or sent back in a repair round."""
    cache_dir: Path = DEFAULT_CACHE_DIR
    """Folder of the content-addressed answer cache."""
    cache_mode: CacheMode = "use"
    """How the cache is used; see `CacheMode`."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "cache_dir", Path(self.cache_dir).expanduser())
        if self.base_url is not None:
            object.__setattr__(self, "base_url", self.base_url.rstrip("/"))
        if self.cache_mode not in CACHE_MODES:
            raise LLMConfigError(
                f"cache_mode must be one of {', '.join(CACHE_MODES)}, got {self.cache_mode!r}"
            )
        if self.temperature < 0:
            raise LLMConfigError(f"temperature must be >= 0, got {self.temperature}")
        if self.timeout_s <= 0:
            raise LLMConfigError(f"timeout_s must be > 0, got {self.timeout_s}")
        if self.max_retries < 0:
            raise LLMConfigError(f"max_retries must be >= 0, got {self.max_retries}")
        if self.max_reply_chars < 1:
            raise LLMConfigError(f"max_reply_chars must be >= 1, got {self.max_reply_chars}")

    @classmethod
    def from_env(cls, environ: Mapping[str, str] | None = None, **overrides: Any) -> LLMConfig:
        """Explicit `overrides` first, then the environment, then the defaults.

        Overrides equal to None count as not given, so a CLI can pass its optional flags through.
        `environ` defaults to `os.environ`; tests pass a dict.
        """
        env = os.environ if environ is None else environ
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(overrides) - known)
        if unknown:
            raise LLMConfigError(f"unknown LLMConfig field(s): {', '.join(unknown)}")
        from_env: dict[str, Any] = {
            "base_url": env.get(ENV_BASE_URL) or None,
            "model": env.get(ENV_MODEL) or None,
            "api_key": env.get(ENV_API_KEY) or None,
            "cache_dir": env.get(ENV_CACHE_DIR) or None,
            "cache_mode": env.get(ENV_CACHE_MODE) or None,
            "timeout_s": _number(env, ENV_TIMEOUT, float),
            "max_retries": _number(env, ENV_MAX_RETRIES, int),
            "max_reply_chars": _number(env, ENV_MAX_REPLY, int),
        }
        values = {k: v for k, v in from_env.items() if v is not None}
        values.update({k: v for k, v in overrides.items() if v is not None})
        return cls(**values)

    @property
    def is_configured(self) -> bool:
        """True when an endpoint and a model are set, i.e. a live call is possible."""
        return bool(self.base_url) and bool(self.model)

    def as_record(self) -> dict[str, Any]:
        """JSON-ready settings to save with a run; the API key is left out."""
        record = asdict(self)
        record.pop("api_key")
        record["cache_dir"] = str(self.cache_dir)
        return record


def _number(env: Mapping[str, str], name: str, kind: type) -> Any:
    """The number in environment variable ``name`` (None if unset or empty)."""
    text = env.get(name)
    if not text:
        return None
    try:
        return kind(text)
    except ValueError:
        raise LLMConfigError(f"{name}={text!r} is not a{'n integer' if kind is int else ' number'}"
                             ) from None
