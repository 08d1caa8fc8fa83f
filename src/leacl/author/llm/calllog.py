"""One JSON line per LLM call in a run's `llm_calls.jsonl`: what was asked, its cost, its outcome.

A run's LLM behaviour (retries, cache hits, failures, spend) must be auditable afterwards without
re-running it. Each record is written with a single `write` and flushed, so concurrent clients
appending to the same file and a run killed mid-call both leave only whole lines.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Literal

Outcome = Literal[
    "ok", "cache_hit", "cache_miss", "output_error", "auth_error", "not_found", "request_error",
    "unavailable",
]


@dataclass(frozen=True)
class CallRecord:
    """One line of `llm_calls.jsonl`; field meanings are documented in docs/llm.md."""

    timestamp: str
    purpose: str
    model: str
    cache_key: str
    prompt_hash: str
    round: int
    latency_s: float
    prompt_tokens: int
    completion_tokens: int
    cost_usd: float
    cache_hit: bool
    attempts: int
    response_format: str | None
    outcome: Outcome
    error: str | None = None


class CallLog:
    """Appends `CallRecord`s to a JSONL file, creating its folder on first use."""

    def __init__(self, path: Path) -> None:
        self.path = Path(path)

    def append(self, record: CallRecord) -> None:
        self.path.parent.mkdir(parents=True, exist_ok=True)
        line = json.dumps(asdict(record), ensure_ascii=False, sort_keys=False) + "\n"
        with self.path.open("a", encoding="utf-8") as handle:
            handle.write(line)
            handle.flush()


def read_call_log(path: Path) -> list[CallRecord]:
    """All records of a call log, for reports and tests."""
    with Path(path).open(encoding="utf-8") as handle:
        return [CallRecord(**json.loads(line)) for line in handle if line.strip()]
