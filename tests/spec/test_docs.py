"""The documented vocabulary is the code's vocabulary."""

from __future__ import annotations

from pathlib import Path

from leacl.spec.vocabulary_doc import vocabulary_markdown

DOC = Path(__file__).resolve().parents[2] / "docs" / "task-language.md"


def test_docs_vocabulary_is_generated_from_code():
    text = DOC.read_text(encoding="utf-8")
    assert vocabulary_markdown() in text, (
        "docs/task-language.md is out of date: run python3 scripts/update_vocabulary_docs.py")


def test_docs_example_spec_is_valid():
    from leacl.spec.reader import parse
    from leacl.spec.validate import validate

    text = DOC.read_text(encoding="utf-8")
    example = text.split("```lisp\n", 1)[1].split("```", 1)[0]
    problem = parse(example).unwrap()
    assert [d.format() for d in validate(problem)] == []
