"""Regenerate the vocabulary section of docs/task-language.md from the code.

The docs hold the table between two markers; `tests/spec/test_docs.py` fails when they drift.
Run: python3 scripts/update_vocabulary_docs.py
"""

from __future__ import annotations

from pathlib import Path

from leacl.fileio import atomic_write_text
from leacl.spec.vocabulary_doc import vocabulary_markdown

BEGIN = "<!-- BEGIN GENERATED: leacl spec vocabulary -->"
END = "<!-- END GENERATED -->"
DOC = Path(__file__).resolve().parents[1] / "docs" / "task-language.md"


def main() -> None:
    text = DOC.read_text(encoding="utf-8")
    head, rest = text.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    atomic_write_text(DOC, f"{head}{BEGIN}\n{vocabulary_markdown()}\n{END}{tail}")


if __name__ == "__main__":
    main()
