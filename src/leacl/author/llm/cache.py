"""Content-addressed answer cache: the same request never costs twice, and runs can be replayed.

Peers either keep no record (Eureka, CurricuLLM) or only a per-run log. Here an answer is stored
under the sha256 of everything that determines it, so a later run, a rerun of a figure, or CI in
`replay` mode gets the byte-identical answer without a network. Entries are written atomically,
so a killed run never leaves a half-written answer that would later be served.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from leacl.author.llm.errors import LLMError
from leacl.fileio import atomic_write_text

CACHE_FORMAT = 1
"""Bumped when the stored entry layout changes; entries of another format are misses."""


def canonical_json(value: Any) -> str:
    """One spelling per value: sorted keys, no whitespace, UTF-8 kept as is."""
    return json.dumps(value, sort_keys=True, separators=(",", ":"), ensure_ascii=False)


def sha256_hex(value: Any) -> str:
    return hashlib.sha256(canonical_json(value).encode("utf-8")).hexdigest()


def cache_key(*, model: str, messages: Sequence[Mapping[str, str]], temperature: float,
              seed: int | None, schema_name: str, schema: Mapping[str, Any],
              response_format: str) -> str:
    """sha256 of the canonical JSON of everything that determines the answer.

    `messages` are the caller's, before any format instructions the client adds, and
    `response_format` is the kind the caller asked for, not the one a server fallback ended up
    using: the key must be computable before the call, identically in every process.
    """
    return sha256_hex({
        "model": model,
        "messages": [dict(m) for m in messages],
        "temperature": temperature,
        "seed": seed,
        "schema_name": schema_name,
        "schema": schema,
        "response_format": response_format,
    })


@dataclass(frozen=True)
class Usage:
    """Token counts as reported by the server (0 when it reports none)."""

    prompt_tokens: int = 0
    completion_tokens: int = 0

    def __add__(self, other: Usage) -> Usage:
        return Usage(self.prompt_tokens + other.prompt_tokens,
                     self.completion_tokens + other.completion_tokens)


@dataclass(frozen=True)
class CacheEntry:
    """A stored answer: the raw reply, its parsed data, and what obtaining it took."""

    key: str
    model: str
    purpose: str
    text: str
    data: dict[str, Any]
    usage: Usage
    response_format_used: str
    """`json_schema`, `json_object` or `prompt`: how the server was actually asked."""

    def to_json(self) -> str:
        return json.dumps({"format": CACHE_FORMAT, **asdict(self)}, indent=2, sort_keys=True,
                          ensure_ascii=False) + "\n"

    @classmethod
    def from_json(cls, text: str) -> CacheEntry:
        raw = json.loads(text)
        raw.pop("format")
        raw["usage"] = Usage(**raw["usage"])
        return cls(**raw)


class ResponseCache:
    """Entries as `<root>/<key[:2]>/<key>.json`, human-readable, one file per answer."""

    def __init__(self, root: Path) -> None:
        self.root = Path(root)

    def path_for(self, key: str) -> Path:
        return self.root / key[:2] / f"{key}.json"

    def get(self, key: str) -> CacheEntry | None:
        """The stored entry, or None if there is none (or it is of an older format)."""
        path = self.path_for(key)
        try:
            text = path.read_text(encoding="utf-8")
        except FileNotFoundError:
            return None
        try:
            if json.loads(text).get("format") != CACHE_FORMAT:
                return None
            entry = CacheEntry.from_json(text)
        except (ValueError, TypeError, KeyError) as err:
            raise LLMError(
                f"cache entry {path} is unreadable ({err}); delete it or rerun with "
                "cache_mode='refresh'"
            ) from err
        if entry.key != key:
            raise LLMError(f"cache entry {path} holds key {entry.key}, expected {key}; delete it")
        return entry

    def put(self, entry: CacheEntry) -> Path:
        return atomic_write_text(self.path_for(entry.key), entry.to_json())
