"""Property-based tests: random and mutated inputs never crash the reader or the validator,
every failure is a located diagnostic, and random formulas survive print -> parse."""

from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from leacl.spec.model import And, Atom, Name, Not, Number, Or, Variable
from leacl.spec.printer import format_formula, format_problem
from leacl.spec.reader import parse, parse_bytes, parse_formula
from leacl.spec.validate import validate
from leacl.spec.vocabulary import predicate_names

TOKENS = ["(", ")", "(", ")", " ", "\n", ":goal", ":init", "And", "Or", "Not", "Open", "On",
          "Reach", "plate_1", "wooden_cabinet_1", "0.5", "-3", "?d", "1e309", "nan", ";c\n",
          "(define", "(problem", ":regions", ":target", ":ranges", "-", "\x00", "é"]


def check_total(result) -> None:
    """The contract: a problem or diagnostics, every diagnostic located and explained."""
    for diag in result.diagnostics:
        assert diag.span.line >= 1 and diag.span.col >= 1, diag
        assert diag.message and diag.code
    if result.problem is not None:
        for diag in validate(result.problem):
            assert diag.span.line >= 0 and diag.message and diag.hint, diag


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.sampled_from(TOKENS), max_size=80).map(" ".join))
def test_random_token_soup(text):
    check_total(parse(text))


@settings(max_examples=200, deadline=None)
@given(st.binary(max_size=400))
def test_random_bytes(data):
    check_total(parse_bytes(data))


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                   HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_mutated_libero_files(drawer_text, data):
    text = drawer_text
    for _ in range(data.draw(st.integers(1, 4))):
        pos = data.draw(st.integers(0, len(text)))
        op = data.draw(st.sampled_from(["delete", "insert", "truncate", "swap"]))
        if op == "delete":
            text = text[:pos] + text[pos + data.draw(st.integers(1, 20)):]
        elif op == "insert":
            text = text[:pos] + data.draw(st.sampled_from(TOKENS)) + text[pos:]
        elif op == "truncate":
            text = text[:pos]
        else:
            words = text.split(" ")
            last = len(words) - 1
            i, j = data.draw(st.integers(0, last)), data.draw(st.integers(0, last))
            words[i], words[j] = words[j], words[i]
            text = " ".join(words)
    result = parse(text)
    check_total(result)
    if result.ok:
        # Whatever survived mutation still prints and reads back to the same problem.
        assert parse(format_problem(result.problem)).unwrap() == result.problem


names = st.sampled_from(["plate_1", "akita_black_bowl_1", "wooden_cabinet_1_bottom_region",
                         "robot0_gripper"]).map(Name)
numbers = st.floats(-10, 10, allow_nan=False).map(Number)
slots = st.sampled_from(["d", "f", "h"]).map(Variable)
atoms = st.builds(lambda p, a: Atom(p, tuple(a)), st.sampled_from(predicate_names()),
                  st.lists(st.one_of(names, numbers, slots), max_size=3))
formulas = st.recursive(
    atoms,
    lambda inner: st.one_of(
        st.lists(inner, max_size=3).map(lambda c: And(tuple(c))),
        st.lists(inner, max_size=3).map(lambda c: Or(tuple(c))),
        inner.map(Not),
    ),
    max_leaves=12,
)


@settings(max_examples=300, deadline=None)
@given(formulas)
def test_formula_print_parse_round_trip(formula):
    again, diags = parse_formula(format_formula(formula))
    assert diags == []
    assert again == formula


@settings(max_examples=200, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(goal=formulas)
def test_validator_is_total_on_random_goals(drawer_text, goal):
    problem = parse(drawer_text).unwrap().with_goal(goal)
    for diag in validate(problem, allow_variables=True):
        assert diag.message and diag.hint and diag.code
