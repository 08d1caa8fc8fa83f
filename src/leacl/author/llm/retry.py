"""How long to wait before retrying a transient failure.

Kept apart from the client so the policy (exponential backoff with jitter, capped, and a server's
`Retry-After` taking precedence) can be read and tested on its own.
"""

from __future__ import annotations

import email.utils
import random
import time
from collections.abc import Mapping

BASE_DELAY_S = 1.0
MAX_DELAY_S = 60.0
MAX_RETRY_AFTER_S = 300.0
"""A server asking for a longer pause than this is waited on for this long, then retried."""


def backoff_delay(retry_index: int, rng: random.Random) -> float:
    """Delay before retry `retry_index` (0-based): 1, 2, 4, ... s up to a cap, times U(0.5, 1)."""
    ceiling = min(MAX_DELAY_S, BASE_DELAY_S * 2.0**retry_index)
    return ceiling * (0.5 + 0.5 * rng.random())


def retry_after_s(headers: Mapping[str, str], now: float | None = None) -> float | None:
    """The pause a server asked for via `retry-after-ms` or `Retry-After`, if any, capped.

    `Retry-After` may be seconds or an HTTP date; `now` (epoch seconds) is injectable for tests.
    """
    lowered = {k.lower(): v for k, v in headers.items()}
    if "retry-after-ms" in lowered:
        try:
            return _clamp(float(lowered["retry-after-ms"]) / 1000.0)
        except ValueError:
            pass  # malformed; fall through to Retry-After or backoff
    value = lowered.get("retry-after")
    if value is None:
        return None
    try:
        return _clamp(float(value))
    except ValueError:
        pass  # not seconds; try the HTTP-date form
    try:
        when = email.utils.parsedate_to_datetime(value)
    except (TypeError, ValueError):
        return None
    return _clamp(when.timestamp() - (time.time() if now is None else now))


def _clamp(seconds: float) -> float:
    return min(max(seconds, 0.0), MAX_RETRY_AFTER_S)
