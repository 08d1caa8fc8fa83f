"""The reader turns bad input into located diagnostics and never raises or hangs."""

from __future__ import annotations

import time

import pytest

from leacl.spec.model import And, Atom, Name, Not, Number, Or, Variable
from leacl.spec.reader import load, parse, parse_bytes, parse_formula


def codes(result):
    return [d.code for d in result.diagnostics]


def test_reads_libero_problem_sections(drawer_text):
    p = parse(drawer_text, "drawer.bddl").unwrap()
    assert p.problem_class == "LIBERO_Kitchen_Tabletop_Manipulation"
    assert p.language == "open the bottom drawer of the cabinet"
    assert p.object_names == ["akita_black_bowl_1", "plate_1"]
    assert p.fixture_names == ["kitchen_table", "wooden_cabinet_1"]
    assert "wooden_cabinet_1_bottom_region" in p.region_names
    region = next(r for r in p.regions if r.name == "wooden_cabinet_init_region")
    assert region.ranges == ((-0.01, -0.31, 0.01, -0.29),)
    assert region.yaw_rotation == ((3.141592653589793, 3.141592653589793),)
    assert p.goal == And((Atom("Open", (Name("wooden_cabinet_1_bottom_region"),)),))
    assert [n.text for n in p.obj_of_interest] == ["wooden_cabinet_1"]


def test_spans_point_at_the_source(drawer_text):
    p = parse(drawer_text).unwrap()
    atom = p.goal.children[0]
    line = drawer_text.splitlines()[atom.span.line - 1]
    assert line[atom.span.col - 1 :].startswith("(Open wooden_cabinet_1_bottom_region)")


def test_formulas_with_numbers_variables_and_nesting():
    f, diags = parse_formula("(And (Or (Proximity bowl_1 plate_1 0.05) (On bowl_1 plate_1)) "
                             "(Not (Grasp bowl_1 ?a)))")
    assert diags == []
    assert f == And((
        Or((Atom("Proximity", (Name("bowl_1"), Name("plate_1"), Number(0.05))),
            Atom("On", (Name("bowl_1"), Name("plate_1"))))),
        Not(Atom("Grasp", (Name("bowl_1"), Variable("a")))),
    ))


def test_predicate_names_are_case_insensitive_and_canonicalised():
    f, _ = parse_formula("(turnon flat_stove_1)")
    assert f == Atom("TurnOn", (Name("flat_stove_1"),))


@pytest.mark.parametrize(
    "mutate, code",
    [
        (lambda t: t[: len(t) // 2], "unbalanced-paren"),  # truncated
        (lambda t: t + ")", "unbalanced-paren"),
        (lambda t: t.replace("(:objects", "(:objcts"), "unknown-section"),
        (lambda t: t.replace("plate_1 - plate", "plate_1 -"), "missing-category"),
        (lambda t: t.replace("(-0.01 -0.31 0.01 -0.29)", "(-0.01 abc 0.01 -0.29)"), "not-a-number"),
        (lambda t: t.replace("(-0.01 -0.31 0.01 -0.29)", "(-0.01 0.01 -0.29)"),
         "bad-region-attribute"),
        (lambda t: t.replace("(:goal", "(:goal (Open x)"), "bad-goal"),
        (lambda t: t.replace("(:fixtures", "(:init (On x y))\n  (:fixtures"), "duplicate-section"),
        (lambda t: t.replace("(And (Open", "(Not (Open a) (Open"), "not-arity"),
        (lambda t: t.replace("(problem LIBERO_Kitchen_Tabletop_Manipulation)", ""),
         "missing-problem-name"),
        (lambda t: "", "empty-input"),
        (lambda t: "hello", "not-a-problem"),
    ],
)
def test_bad_input_gives_a_located_diagnostic(drawer_text, mutate, code):
    result = parse(mutate(drawer_text), "bad.bddl")
    assert not result.ok
    assert code in codes(result)
    for diag in result.diagnostics:
        assert diag.span.line >= 1 and diag.span.col >= 1
        assert diag.format().startswith(f"bad.bddl:{diag.span.line}:{diag.span.col}: error[")
        assert diag.hint


def test_unknown_section_suggests_the_closest(drawer_text):
    result = parse(drawer_text.replace("(:objects", "(:objcts"))
    diag = next(d for d in result.diagnostics if d.code == "unknown-section")
    assert "':objects'" in diag.hint


def test_unclosed_paren_names_where_it_opened():
    result = parse("(define (problem P)\n  (:goal (And (Open x)\n")
    messages = [d.message for d in result.diagnostics if d.code == "unbalanced-paren"]
    assert any("opened at 2:3" in m for m in messages)


def test_a_byte_order_mark_is_named():
    result = parse_bytes(b"\xef\xbb\xbf(define (problem P))", "x.bddl")
    assert codes(result) == ["byte-order-mark"]
    assert "BOM" in result.diagnostics[0].message and "without BOM" in result.diagnostics[0].hint


def test_non_utf8_bytes_are_located():
    data = b"(define (problem P)\n  (:language caf\xe9)\n)"
    result = parse_bytes(data, "x.bddl")
    assert codes(result) == ["not-utf8"]
    assert (result.diagnostics[0].span.line, result.diagnostics[0].span.col) == (2, 17)


def test_huge_input_is_refused_quickly():
    start = time.perf_counter()
    result = parse("(" + "a " * 5_000_000 + ")")  # 10 MB
    assert codes(result) == ["file-too-large"]
    assert time.perf_counter() - start < 1.0


def test_deep_nesting_is_bounded_and_fast():
    start = time.perf_counter()
    result = parse("(define (problem P) (:goal " + "(Not " * 50_000 + "(True)" + ")" * 50_002)
    assert "too-deep" in codes(result)
    assert time.perf_counter() - start < 0.5


def test_missing_file_is_a_diagnostic(tmp_path):
    result = load(tmp_path / "nope.bddl")
    assert codes(result) == ["unreadable"]


def test_a_number_too_large_for_a_float_is_an_error_not_infinity():
    from leacl.spec.reader import parse_formula

    formula, diagnostics = parse_formula("(Lift plate_1 kitchen_table 1e309)")
    assert [d.code for d in diagnostics] == ["number-out-of-range"]
    assert diagnostics[0].span.col == 29
