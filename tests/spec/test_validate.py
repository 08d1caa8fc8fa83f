"""The validator finds every mistake and says exactly what to change."""

from __future__ import annotations

import pytest

from leacl.spec.model import Atom, Name
from leacl.spec.reader import parse, parse_formula
from leacl.spec.validate import SceneNames, validate


@pytest.fixture(scope="module")
def drawer(drawer_text):
    return parse(drawer_text).unwrap()


@pytest.fixture(scope="module")
def mug(mug_text):
    return parse(mug_text).unwrap()


def with_goal(problem, text):
    goal, diags = parse_formula(text)
    assert not diags, diags
    return problem.with_goal(goal)


def with_init(problem, *texts):
    literals = []
    for text in texts:
        f, diags = parse_formula(text)
        assert not diags
        literals.append(f)
    return problem.with_init(tuple(literals))


def only(diags, code):
    found = [d for d in diags if d.code == code]
    assert found, f"expected {code}, got {[d.format() for d in diags]}"
    return found[0]


def test_libero_file_is_clean(drawer, mug):
    assert validate(drawer) == []
    assert validate(mug) == []


def test_unknown_predicate_suggests_closest(drawer):
    d = only(validate(with_goal(drawer, "(Opn wooden_cabinet_1_bottom_region)")),
             "unknown-predicate")
    assert "'Opn'" in d.message and "'Open'" in d.hint


def test_wrong_arity_shows_the_signature(drawer):
    d = only(validate(with_goal(drawer, "(On plate_1)")), "wrong-arity")
    assert "On takes 2 argument(s), got 1" in d.message
    assert "(On x support)" in d.hint


def test_unknown_object_suggests_closest(drawer):
    d = only(validate(with_goal(drawer, "(On akita_bowl_1 plate_1)")), "unknown-name")
    assert "'akita_bowl_1'" in d.message and "'akita_black_bowl_1'" in d.hint


def test_unknown_region_suggests_full_name(drawer):
    d = only(validate(with_goal(drawer, "(Open bottom_region)")), "unknown-name")
    assert "'wooden_cabinet_1_bottom_region'" in d.hint


def test_argument_of_wrong_kind(drawer):
    d = only(validate(with_goal(drawer, "(Open plate_1)")), "wrong-kind")
    assert "'plate_1' is a movable object" in d.message
    assert "wooden_cabinet_1" in d.hint


def test_turn_on_a_cabinet_is_rejected_with_the_right_predicate(drawer):
    d = only(validate(with_goal(drawer, "(TurnOn wooden_cabinet_1)")), "wrong-kind")
    assert "(Open wooden_cabinet_1)" in d.hint


def test_number_out_of_range(drawer):
    d = only(validate(with_goal(drawer, "(Open wooden_cabinet_1_bottom_region 3)")),
             "out-of-range")
    assert "[0, 1]" in d.message and "lower is easier" in d.hint


def test_not_a_number(drawer):
    d = only(validate(with_goal(drawer, "(Open wooden_cabinet_1_bottom_region half)")),
             "not-a-number")
    assert "'half'" in d.message


def test_number_where_a_name_belongs(drawer):
    d = only(validate(with_goal(drawer, "(On 0.5 plate_1)")), "wrong-kind")
    assert "found a number" in d.message


def test_empty_goal(drawer):
    only(validate(drawer.with_goal(None)), "empty-goal")
    only(validate(with_goal(drawer, "(And)")), "empty-goal")


def test_contradicting_goal_literals(drawer):
    diags = validate(with_goal(drawer, "(And (Open wooden_cabinet_1_bottom_region) "
                                       "(Close wooden_cabinet_1_bottom_region))"))
    assert "cannot be both" in only(diags, "contradiction").message


def test_partial_open_and_close_fractions_are_consistent(drawer):
    ok = with_goal(drawer, "(And (Open wooden_cabinet_1_bottom_region 0.3) "
                           "(Close wooden_cabinet_1_bottom_region 0.5))")
    assert validate(ok) == []
    bad = with_goal(drawer, "(And (Open wooden_cabinet_1_bottom_region 0.6) "
                            "(Close wooden_cabinet_1_bottom_region 0.5))")
    only(validate(bad), "contradiction")


def test_literal_and_its_negation(drawer):
    only(validate(with_goal(drawer, "(And (On akita_black_bowl_1 plate_1) "
                                    "(Not (On akita_black_bowl_1 plate_1)))")), "contradiction")


def test_init_literal_that_cannot_be_constructed(drawer):
    d = only(validate(with_init(drawer, "(Contact akita_black_bowl_1)")), "init-unrealizable")
    assert "(Contact ...)" in d.message and "Reach" in d.hint and "Grasp" in d.hint
    assert validate(with_init(drawer, "(Grasp akita_black_bowl_1)")) == []
    only(validate(with_init(drawer, "(Not (Open wooden_cabinet_1))")), "init-unrealizable")


def test_init_contradiction(mug):
    only(validate(with_init(mug, "(Open microwave_1)", "(Close microwave_1)")), "contradiction")


def test_parameterized_libero_plus_atoms_validate(drawer):
    goal = ("(And (Reach robot0_gripper wooden_cabinet_1_bottom_handle 0.05) "
            "(Reach wooden_cabinet_1_bottom_handle) (Lift akita_black_bowl_1 plate_1 -0.1) "
            "(Lift akita_black_bowl_1 0.02) (Align akita_black_bowl_1 plate_1 0.1))")
    assert validate(with_goal(drawer, goal)) == []


def test_slots_need_values_unless_a_template(drawer):
    p = with_goal(drawer, "(Open wooden_cabinet_1_bottom_region ?f)")
    only(validate(p), "unbound-variable")
    assert validate(p, allow_variables=True) == []


def test_subtask_must_use_the_scene_names(drawer, mug):
    subtask = with_goal(mug, "(Open microwave_1)")
    diags = validate(subtask, scene=drawer)
    assert any(d.code == "not-in-scene" and "microwave_1" in d.message for d in diags)
    assert validate(drawer.with_goal(drawer.goal), scene=drawer) == []


def test_every_finding_is_reported_not_just_the_first(drawer):
    p = with_goal(drawer, "(And (Opn x) (On plate_1) (Open wooden_cabinet_1_bottom_region 7))")
    assert {d.code for d in validate(p)} >= {"unknown-predicate", "wrong-arity", "out-of-range"}


def test_findings_carry_source_positions(drawer_text):
    text = drawer_text.replace("(Open wooden_cabinet_1_bottom_region)", "(Open plate_9)")
    p = parse(text).unwrap()
    d = only(validate(p, file="t.bddl"), "unknown-name")
    line = text.splitlines()[d.span.line - 1]
    assert line[d.span.col - 1 :].startswith("plate_9")
    assert d.format().startswith(f"t.bddl:{d.span.line}:{d.span.col}: error[unknown-name]")


def test_scene_names_know_articulations_and_sites(drawer):
    names = SceneNames.of(drawer)
    assert names.articulation_of("wooden_cabinet_1_bottom_region") == "wooden_cabinet_1"
    assert names.articulation_of("plate_1") is None
    assert "wooden_cabinet_1_bottom_handle" in names.sites


def test_split_category_is_flagged(drawer):
    from dataclasses import replace

    from leacl.spec.model import Declaration

    objs = (Declaration("a_1", "plate"), Declaration("b_1", "akita_black_bowl"),
            Declaration("a_2", "plate"))
    only(validate(replace(drawer, objects=objs)), "split-category")


def test_atom_model_ignores_spans_in_equality():
    from leacl.spec.diagnostics import Span

    assert Atom("On", (Name("a", Span(1, 2, 1, 3)),)) == Atom("On", (Name("a"),))
