"""Index of every BDDL file the installed LIBERO ships, searchable by natural-language goal.

A user types a goal ("open the bottom drawer of the cabinet"); we find the scene. Exact
language matches win (standard suites before LIBERO-PRO perturbation variants, which reuse
the same sentences); otherwise a fuzzy score over words and characters ranks candidates.
Indexing reads only each file's `(:language ...)` line, so it costs milliseconds per suite.
"""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from leacl.libero_setup import bddl_root

STANDARD_SUITES = ("libero_90", "libero_10", "libero_goal", "libero_object", "libero_spatial")
"""LIBERO's own suites; everything else in the package is a LIBERO-PRO variant or extra."""

_LANGUAGE_RE = re.compile(r"\(:language\s+([^()]*)\)", re.IGNORECASE)
_WORD_RE = re.compile(r"[a-z0-9]+")


@dataclass(frozen=True)
class TaskEntry:
    suite: str
    name: str  # file stem
    language: str
    path: Path

    @property
    def key(self) -> str:
        """`suite/file.bddl`, the short form users and plans write."""
        return f"{self.suite}/{self.path.name}"

    @property
    def standard(self) -> bool:
        return self.suite in STANDARD_SUITES

    def as_dict(self) -> dict[str, str]:
        return {"suite": self.suite, "file": self.path.name, "key": self.key,
                "language": self.language, "path": str(self.path)}


@dataclass(frozen=True)
class Match:
    entry: TaskEntry
    score: float  # 1.0 = exact language match
    exact: bool


def normalize(text: str) -> str:
    """Lower case, words only: 'Open the bottom-drawer!' -> 'open the bottom drawer'."""
    return " ".join(_WORD_RE.findall(text.lower()))


def _suite_rank(suite: str) -> tuple[int, str]:
    return (STANDARD_SUITES.index(suite), "") if suite in STANDARD_SUITES else (99, suite)


MAX_GOAL_CHARS = 300
"""Longest goal text looked up (LIBERO's longest task language is 90 characters)."""


class Catalogue:
    """All tasks under a BDDL root, standard suites first."""

    def __init__(self, root: Path):
        self.root = root
        entries = []
        for path in root.glob("*/*.bddl"):
            head = path.read_text(encoding="utf-8", errors="replace")[:4096]
            found = _LANGUAGE_RE.search(head)
            language = " ".join(found.group(1).split()) if found else ""
            entries.append(TaskEntry(path.parent.name, path.stem, language, path))
        entries.sort(key=lambda e: (_suite_rank(e.suite), e.name))
        self.entries: tuple[TaskEntry, ...] = tuple(entries)

    @property
    def suites(self) -> list[str]:
        return sorted({e.suite for e in self.entries}, key=_suite_rank)

    def in_suite(self, suite: str | None) -> list[TaskEntry]:
        return [e for e in self.entries if suite is None or e.suite == suite]

    def resolve(self, ref: str) -> TaskEntry | None:
        """A task by `suite/file.bddl`, `suite/stem`, or an existing path."""
        stem = ref.removesuffix(".bddl")
        for entry in self.entries:
            if stem in (f"{entry.suite}/{entry.name}", str(entry.path.with_suffix(""))):
                return entry
        return None

    def search(self, goal: str, *, suite: str | None = None, limit: int = 10) -> list[Match]:
        """Tasks whose language matches `goal`: exact matches first, then fuzzy by score.
        A goal longer than `MAX_GOAL_CHARS` is refused (ValueError): fuzzy matching costs time
        in proportion to its length, and no LIBERO task is described at that length."""
        if len(goal) > MAX_GOAL_CHARS:
            raise ValueError(f"the goal is {len(goal):,} characters; describe the task in a "
                             f"sentence (at most {MAX_GOAL_CHARS})")
        wanted = normalize(goal)
        wanted_words = set(wanted.split())
        pool = self.in_suite(suite)
        exact = [Match(e, 1.0, True) for e in pool if normalize(e.language) == wanted]
        if exact:
            return exact[:limit]
        scored = []
        for entry in pool:
            lang = normalize(entry.language)
            words = set(lang.split()) | set(normalize(entry.name).split())
            overlap = len(wanted_words & words) / max(len(wanted_words | set(lang.split())), 1)
            ratio = difflib.SequenceMatcher(None, wanted, lang).ratio()
            scored.append(Match(entry, 0.7 * overlap + 0.3 * ratio, False))
        scored.sort(key=lambda m: (-m.score, _suite_rank(m.entry.suite), m.entry.name))
        return scored[:limit]

    def lookup(self, goal: str, *, min_score: float = 0.6) -> Match | None:
        """The best task for `goal` if it is exact or convincingly close, else None."""
        found = self.search(goal, limit=1)
        if found and (found[0].exact or found[0].score >= min_score):
            return found[0]
        return None


@lru_cache(maxsize=4)
def catalogue(root: Path | None = None) -> Catalogue:
    """The catalogue of the installed LIBERO package (built once per process)."""
    return Catalogue(root or bddl_root())
