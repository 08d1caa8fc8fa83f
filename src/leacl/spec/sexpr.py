"""S-expression reader that remembers where every token came from.

BDDL is a Lisp-like language; we read it into `SAtom` / `SList` nodes carrying `Span`s so every
later diagnostic can point at `line:col`. The reader never raises on bad input: it returns the
nodes it could build plus diagnostics, and bounds nesting depth and input size so that hostile
input (a 10 MB file, ten thousand open parentheses) costs milliseconds, not a hang.
"""

from __future__ import annotations

from dataclasses import dataclass

from leacl.spec.diagnostics import Diagnostic, Span

MAX_DEPTH = 64
MAX_CHARS = 2_000_000
_DELIMITERS = frozenset("();")


@dataclass(frozen=True)
class SAtom:
    text: str
    span: Span


@dataclass(frozen=True)
class SList:
    items: tuple[SNode, ...]
    span: Span

    @property
    def head(self) -> str | None:
        """The first item's text if it is an atom (`(:goal ...)` -> ':goal')."""
        return self.items[0].text if self.items and isinstance(self.items[0], SAtom) else None


SNode = SAtom | SList


@dataclass(frozen=True)
class Comment:
    """A `;` comment: its text (from `;` to the end of the line) and whether code precedes it
    on its line (`trailing`) or it stands on a line of its own."""

    text: str
    span: Span
    trailing: bool


def read(text: str, *, max_depth: int = MAX_DEPTH) -> tuple[list[SNode], list[Diagnostic]]:
    """Read all top-level forms of `text`; return them and what went wrong while reading."""
    if len(text) > MAX_CHARS:
        return [], [
            Diagnostic(
                "file-too-large",
                f"input has {len(text):,} characters; a task spec is at most {MAX_CHARS:,}",
                Span(1, 1, 1, 1),
                "a LIBERO BDDL problem is a few kilobytes: check that this is the right file",
            )
        ]
    return _Reader(text, max_depth).read_all()


def tokens(text: str) -> tuple[list[SAtom], list[Comment]]:
    """Every atom of `text` in reading order and every comment, for layout-aware tools
    (`leacl.spec.comments`). Empty lists for input `read` would refuse."""
    if len(text) > MAX_CHARS:
        return [], []
    reader = _Reader(text, MAX_DEPTH)
    forms, _ = reader.read_all()
    atoms: list[SAtom] = []
    pending: list[SNode] = list(reversed(forms))
    while pending:
        node = pending.pop()
        if isinstance(node, SAtom):
            atoms.append(node)
        else:
            pending.extend(reversed(node.items))
    return atoms, reader.comments


class _Reader:
    def __init__(self, text: str, max_depth: int):
        self.text = text
        self.max_depth = max_depth
        self.pos = 0
        self.line = 1
        self.col = 1
        self.diagnostics: list[Diagnostic] = []
        self.comments: list[Comment] = []
        self._code_line = 0  # the last line that held a parenthesis or an atom

    def read_all(self) -> tuple[list[SNode], list[Diagnostic]]:
        # An explicit stack instead of recursion: depth is bounded by policy, not by Python.
        forms: list[SNode] = []
        stack: list[tuple[list[SNode], int, int]] = []  # (items, open line, open col)
        too_deep_at: Span | None = None
        while True:
            self._skip_space_and_comments()
            if self.pos >= len(self.text):
                break
            ch = self.text[self.pos]
            self._code_line = self.line
            if ch == "(":
                if len(stack) >= self.max_depth:
                    # Stop here: the rest of a runaway nest only costs time to read.
                    too_deep_at = Span(self.line, self.col, self.line, self.col + 1)
                    break
                stack.append(([], self.line, self.col))
                self._advance(1)
            elif ch == ")":
                if not stack:
                    self.diagnostics.append(
                        Diagnostic(
                            "unbalanced-paren",
                            "unexpected ')' with no matching '('",
                            Span(self.line, self.col, self.line, self.col + 1),
                            "delete this ')' or add the missing '(' before it",
                        )
                    )
                    self._advance(1)
                    continue
                items, line, col = stack.pop()
                self._advance(1)
                node = SList(tuple(items), Span(line, col, self.line, self.col))
                (stack[-1][0] if stack else forms).append(node)
            else:
                atom = self._read_atom()
                (stack[-1][0] if stack else forms).append(atom)
        if too_deep_at is not None:
            self.diagnostics.append(
                Diagnostic(
                    "too-deep",
                    f"expressions nest deeper than {self.max_depth} levels",
                    too_deep_at,
                    "flatten the formula: (And a (And b c)) is the same as (And a b c)",
                )
            )
            return [], self.diagnostics
        for _items, line, col in reversed(stack):
            self.diagnostics.append(
                Diagnostic(
                    "unbalanced-paren",
                    f"'(' opened at {line}:{col} is never closed (input ends at "
                    f"{self.line}:{self.col})",
                    Span(line, col, line, col + 1),
                    "add the missing ')' (the file may be truncated)",
                )
            )
        return forms, self.diagnostics

    def _advance(self, n: int) -> None:
        for ch in self.text[self.pos : self.pos + n]:
            if ch == "\n":
                self.line += 1
                self.col = 1
            else:
                self.col += 1
        self.pos += n

    def _skip_space_and_comments(self) -> None:
        text = self.text
        while self.pos < len(text):
            ch = text[self.pos]
            if ch.isspace():
                self._advance(1)
            elif ch == ";":
                end = text.find("\n", self.pos)
                end = len(text) if end < 0 else end
                line, col = self.line, self.col
                self.comments.append(Comment(text[self.pos : end].rstrip(),
                                             Span(line, col, line, col + end - self.pos),
                                             trailing=self._code_line == line))
                self._advance(end - self.pos)
            else:
                return

    def _read_atom(self) -> SAtom:
        start, line, col = self.pos, self.line, self.col
        end = start
        text = self.text
        while end < len(text) and not text[end].isspace() and text[end] not in _DELIMITERS:
            end += 1
        self._advance(end - start)
        return SAtom(text[start:end], Span(line, col, self.line, self.col))
