"""Closest-name suggestions for diagnostics.

E.g. "unknown object 'bowl_1'; did you mean 'white_bowl_1'?".
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable


def closest(word: str, candidates: Iterable[str], cutoff: float = 0.6) -> str | None:
    """The candidate most similar to `word` (case-insensitive), or None if nothing is close."""
    pool = list(dict.fromkeys(candidates))
    lowered = {c.lower(): c for c in pool}
    match = difflib.get_close_matches(word.lower(), list(lowered), n=1, cutoff=cutoff)
    if match:
        return lowered[match[0]]
    # Names like `bottom_region` are suffixes of the real `wooden_cabinet_1_bottom_region`.
    suffixed = [c for c in pool if c.lower().endswith("_" + word.lower())]
    return suffixed[0] if len(suffixed) == 1 else None
