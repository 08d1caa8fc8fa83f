"""Render the vocabulary table as Markdown: for `docs/task-language.md` and the LLM prompts.

Generated, never hand-written, so the docs and the prompts cannot drift from the code.
"""

from __future__ import annotations

from leacl.spec.vocabulary import ARTICULATIONS, CONNECTIVES, PREDICATES, VIRTUAL_SITES


def predicates_markdown() -> str:
    """One row per predicate: signature, arguments (with number specs), meaning, :init use."""
    rows = [
        "| predicate | arguments | meaning | in :init | source |",
        "|---|---|---|---|---|",
    ]
    for p in PREDICATES:
        args = "<br>".join(param.describe() for param in p.params) or "–"
        rows.append(f"| `{p.signature()}` | {args} | {p.meaning} | "
                    f"{'yes' if p.init_realizable else 'no'} | {p.source} |")
    return "\n".join(rows)


def articulations_markdown() -> str:
    rows = [
        "| category | predicates | active range (open / on) | rest range (closed / off) |",
        "|---|---|---|---|",
    ]
    for a in ARTICULATIONS.values():
        rows.append(f"| `{a.category}` | {' / '.join(a.predicates)} | "
                    f"[{a.active_range[0]:g}, {a.active_range[1]:g}] | "
                    f"[{a.rest_range[0]:g}, {a.rest_range[1]:g}] |")
    return "\n".join(rows)


def sites_markdown() -> str:
    rows = ["| category | site (full name: `<entity>_<site>`) | body |", "|---|---|---|"]
    rows += [f"| `{s.category}` | `{s.name}` | `{s.body}` |" for s in VIRTUAL_SITES]
    return "\n".join(rows)


def vocabulary_markdown() -> str:
    """The whole generated reference section."""
    return "\n\n".join([
        "### Predicates",
        predicates_markdown(),
        f"Connectives: {', '.join(f'`{c}`' for c in CONNECTIVES)} (nest freely; `Not` takes one "
        "formula).",
        "### Articulated fixtures",
        articulations_markdown(),
        "### Named sites added by leacl",
        sites_markdown(),
    ])
