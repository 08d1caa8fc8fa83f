"""Carry a file's `;` comments over to its canonical text, so `leacl spec fmt` loses nothing.

The printer works from the `Problem` model, which has no comments. `keep_comments` puts each
comment of the source back next to the code it annotated: the atoms of source and canonical
text are matched in order (numbers compared by value, words case-blind); a comment on a line
of its own goes on its own line before the canonical line holding the next atom it preceded,
with that line's indentation; a comment after code goes at the end of the canonical line that
holds the atom before it. Comments after the last atom go at the end.
"""

from __future__ import annotations

from bisect import bisect_left
from difflib import SequenceMatcher

from leacl.spec.sexpr import SAtom, tokens


def keep_comments(source: str, formatted: str) -> str:
    """`formatted` (the canonical text of `source`) with every comment of `source` placed."""
    source_atoms, comments = tokens(source)
    if not comments:
        return formatted
    formatted_atoms, _ = tokens(formatted)
    lines = formatted.split("\n")
    target = _atom_lines(source_atoms, formatted_atoms)
    before: dict[int, list[str]] = {}
    after: dict[int, list[str]] = {}
    tail: list[str] = []
    starts = [(a.span.line, a.span.col) for a in source_atoms]
    for comment in comments:
        # Index of the first source atom after the comment.
        following = bisect_left(starts, (comment.span.line, comment.span.col))
        if comment.trailing and following > 0 and target[following - 1] is not None:
            after.setdefault(_line(target, following - 1), []).append(comment.text)
        elif (line := _next_line(target, following)) is not None:
            before.setdefault(line, []).append(comment.text)
        else:
            tail.append(comment.text)
    out: list[str] = []
    for number, text in enumerate(lines, start=1):
        indent = text[: len(text) - len(text.lstrip())]
        out += [indent + c for c in before.get(number, [])]
        out.append("  ".join([text, *after.get(number, [])]) if number in after else text)
    ending = [""] if out[-1] == "" else []
    return "\n".join(out[: len(out) - len(ending)] + tail + ending)


def _atom_lines(source: list[SAtom], formatted: list[SAtom]) -> list[int | None]:
    """For every source atom, the canonical line of the atom it matches (None if unmatched)."""
    matcher = SequenceMatcher(None, [_key(a) for a in source], [_key(a) for a in formatted],
                              autojunk=False)
    lines: list[int | None] = [None] * len(source)
    for block in matcher.get_matching_blocks():
        for k in range(block.size):
            lines[block.a + k] = formatted[block.b + k].span.line
    return lines


def _key(atom: SAtom) -> str:
    try:
        return repr(float(atom.text))
    except ValueError:
        return atom.text.lower()


def _line(target: list[int | None], index: int) -> int:
    line = target[index]
    assert line is not None
    return line


def _next_line(target: list[int | None], start: int) -> int | None:
    """The canonical line of the first matched source atom at or after `start`."""
    return next((line for line in target[start:] if line is not None), None)
