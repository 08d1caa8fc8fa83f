"""The offline author: a plan from the target's goal formula and scene, without a model."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from typer.testing import CliRunner

from leacl.author.offline import OfflineAuthorError, author_offline
from leacl.plan import instantiate, load_plan
from leacl.spec.catalogue import catalogue
from leacl.spec.model import Atom, Name, atoms
from leacl.spec.reader import load

TASKS = [e for e in catalogue().entries if e.suite in ("libero_90", "libero_10")]


def _literal(atom: Atom) -> tuple[str, tuple[str, ...]]:
    """A literal without its numbers: what LIBERO's own version of it names."""
    return atom.predicate, tuple(a.text for a in atom.args if isinstance(a, Name))


def test_every_libero_90_and_10_task_gets_a_plan_that_loads_and_ends_in_its_target():
    assert len(TASKS) == 100
    for entry in TASKS:
        plan = author_offline(entry.language, entry.key)
        assert plan.spec.author == "offline" and plan.spec.target.bddl == entry.key
        starts = [s.spec.start for s in plan.subtasks]
        assert starts[0] == "reset" and set(starts[1:]) <= {"previous"}, entry.key
        target = {_literal(a) for a in atoms(load(entry.path).unwrap().goal)}
        last = instantiate(plan.subtasks[-1])  # its target rung
        assert target <= {_literal(a) for a in atoms(last.goal)}, entry.key
        for sub in plan.subtasks:  # every rung instantiates (the loader checked each)
            assert sub.spec.ladder == [] or sub.spec.ladder[-1] == sub.target_params


def _names(key: str) -> list[str]:
    entry = catalogue().resolve(key)
    assert entry is not None
    return [s.name for s in author_offline(entry.language, entry.key).subtasks]


@pytest.mark.parametrize(("key", "expected"), [
    # pick and place on an object, into a container object, onto a stove's region
    ("libero_90/KITCHEN_SCENE2_put_the_black_bowl_at_the_back_on_the_plate.bddl",
     ["reach_akita_black_bowl", "grasp_akita_black_bowl", "lift_akita_black_bowl",
      "carry_akita_black_bowl", "place_akita_black_bowl"]),
    ("libero_90/LIVING_ROOM_SCENE1_pick_up_the_cream_cheese_box_and_put_it_in_the_basket.bddl",
     ["reach_cream_cheese", "grasp_cream_cheese", "lift_cream_cheese", "carry_cream_cheese",
      "place_cream_cheese"]),
    # a drawer, a stove knob
    ("libero_90/KITCHEN_SCENE10_close_the_top_drawer_of_the_cabinet.bddl",
     ["reach_wooden_cabinet_top_handle", "close_wooden_cabinet_top_region"]),
    ("libero_90/KITCHEN_SCENE8_turn_off_the_stove.bddl",
     ["reach_flat_stove_knob", "turn_off_flat_stove"]),
    # open first, then put inside it (no carry over a drawer: straight in)
    ("libero_90/KITCHEN_SCENE1_open_the_top_drawer_of_the_cabinet_and_put_the_bowl_in_it.bddl",
     ["reach_wooden_cabinet_top_handle", "open_wooden_cabinet_top_region",
      "reach_akita_black_bowl", "grasp_akita_black_bowl", "lift_akita_black_bowl",
      "carry_akita_black_bowl"]),
])
def test_operators_and_their_order(key, expected):
    assert _names(key) == expected


def test_a_two_step_goal_releases_before_closing_and_keeps_what_it_achieved():
    entry = catalogue().resolve(
        "libero_10/KITCHEN_SCENE6_put_the_yellow_and_white_mug_in_the_microwave_and_close_it")
    assert entry is not None
    plan = author_offline(entry.language, entry.key)
    names = [s.name for s in plan.subtasks]
    assert names[-3:] == ["release_white_yellow_mug", "reach_microwave_handle", "close_microwave"]
    inside = "(In white_yellow_mug_1 microwave_1_heating_region)"
    for sub in plan.subtasks[names.index("release_white_yellow_mug"):]:
        assert inside in sub.spec.init  # later subtasks start with the mug inside
    assert plan.subtasks[-1].spec.goal == f"(And {inside} (Close microwave_1 ?f))"


def test_stove_first_then_the_pot_with_its_handle_site():
    entry = catalogue().resolve(
        "libero_10/KITCHEN_SCENE3_turn_on_the_stove_and_put_the_moka_pot_on_it")
    assert entry is not None
    plan = author_offline(entry.language, entry.key)
    assert [s.name for s in plan.subtasks][:2] == ["reach_flat_stove_knob", "turn_on_flat_stove"]
    grasp = next(s for s in plan.subtasks if s.name == "grasp_moka_pot")
    assert grasp.spec.goal == "(Grasp moka_pot_1_handle_region ?a)"
    assert "(TurnOn flat_stove_1)" in grasp.spec.init


def _with_goal(tmp_path: Path, goal: str) -> Path:
    entry = catalogue().resolve("libero_90/KITCHEN_SCENE7_put_the_white_bowl_on_the_plate")
    assert entry is not None
    text = entry.path.read_text()
    start = text.index("(:goal")
    end = text.index("\n)", start)  # the goal block ends before the problem's closing paren
    path = tmp_path / "custom.bddl"
    path.write_text(text[:start] + f"(:goal\n    (And {goal})\n  )" + text[end:])
    return path


def test_a_site_to_aim_at_is_not_where_the_fingers_go(tmp_path):
    """The plate's `center_region` is where a held object is aimed, not a grasp site: moving
    the plate grasps the plate itself."""
    plan = author_offline("put the plate on the microwave",
                          _with_goal(tmp_path, "(On plate_1 microwave_1_top_side)"))
    grasp = next(s for s in plan.subtasks if s.name == "grasp_plate")
    assert grasp.spec.goal.startswith("(Grasp plate_1 ")


def test_a_goal_literal_without_an_operator_is_named_with_what_to_do(tmp_path):
    path = _with_goal(tmp_path, "(Contact plate_1)")
    with pytest.raises(OfflineAuthorError, match=re.escape("(Contact plate_1)")) as err:
        author_offline("touch the plate", path)
    assert "--manual" in str(err.value) and "docs/llm.md" in str(err.value)


def test_a_failing_check_tries_the_fallbacks_then_reports_every_finding():
    key = "libero_90/KITCHEN_SCENE7_put_the_white_bowl_on_the_plate.bddl"
    seen: list[tuple[str, tuple[str, ...]]] = []

    def refuse_grasps(sub, plan):
        assert (plan.grasp_rule, plan.control) == ("pinch", "top-down")  # it carries the bowl
        seen.append((sub.name, sub.spec.init))
        return [f"{sub.name}: blocked"] if sub.name.startswith("grasp") else []

    with pytest.raises(OfflineAuthorError, match="1 simulator finding") as err:
        author_offline("put the white bowl on the plate", key, check=refuse_grasps)
    assert err.value.findings == ["grasp_white_bowl: blocked"]
    tried = [list(init) for name, init in seen if name == "grasp_white_bowl"]
    assert tried == [[f"(Reach robot0_gripper white_bowl_1 {d})"] for d in ("0.05", "0.08",
                                                                           "0.12")] + [[]]


def test_the_last_resort_starts_where_the_previous_subtask_ends():
    """When no constructed start builds, the subtask keeps its goal curriculum and drops its
    start literal and init slots (it starts from the previous subtask's end states)."""
    key = "libero_90/KITCHEN_SCENE7_put_the_white_bowl_on_the_plate.bddl"

    def refuse_constructed_places(sub, plan):
        blocked = sub.name == "place_white_bowl" and sub.spec.init
        return [f"{sub.name}: blocked"] if blocked else []

    plan = author_offline("put the white bowl on the plate", key,
                          check=refuse_constructed_places)
    place = plan.subtasks[-1]
    assert place.name == "place_white_bowl" and place.spec.init == []
    assert place.spec.params == [] and place.spec.start == "previous"


@pytest.mark.sim
def test_the_simulator_check_widens_a_blocked_grasp_start():
    """The mug stands too close to the microwave for the hand to start 5 cm from it; the check
    finds that and the plan keeps the first start that builds."""
    from leacl.sim.plan_check import PlanChecker

    key = "libero_10/KITCHEN_SCENE6_put_the_yellow_and_white_mug_in_the_microwave_and_close_it.bddl"
    with PlanChecker(key) as checker:
        plan = author_offline("put the mug in the microwave and close it", key,
                              check=checker.check_subtask)
        assert checker.check_plan(plan) == []
    grasp = next(s for s in plan.subtasks if s.name == "grasp_white_yellow_mug")
    assert grasp.spec.init[0] != "(Reach robot0_gripper white_yellow_mug_1 0.05)"


@pytest.mark.sim
def test_leacl_plan_without_an_endpoint_writes_the_offline_plan(tmp_path, monkeypatch):
    from leacl.cli import app

    for var in ("LEACL_LLM_BASE_URL", "LEACL_LLM_MODEL"):
        monkeypatch.delenv(var, raising=False)
    out = tmp_path / "plan.yaml"
    result = CliRunner().invoke(app, ["plan", "turn off the stove", "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert "author: offline" in result.output and f"plan: {out}" in result.output
    assert [s.name for s in load_plan(out).subtasks] == ["reach_flat_stove_knob",
                                                         "turn_off_flat_stove"]
    again = CliRunner().invoke(app, ["plan", "turn off the stove", "--out", str(out)])
    assert again.exit_code == 2 and "already exists" in again.output
