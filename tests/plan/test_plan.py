"""Plan files: schema round trip, clear errors for bad plans, instantiation."""

from __future__ import annotations

import copy

import pytest
import yaml

from leacl.fileio import read_yaml
from leacl.plan import (
    PlanError,
    builtin_plan_for,
    dump_plan,
    instantiate,
    load_plan,
    plan_from_dict,
    save_plan,
)
from leacl.plan.plan import (
    CARRYING_SETTINGS,
    LASTING_HOLD,
    carries_objects,
    with_carrying_settings,
)
from leacl.spec.model import Atom, Name, Number
from leacl.spec.validate import validate

DRAWER_KEY = "libero_90/KITCHEN_SCENE1_open_the_bottom_drawer_of_the_cabinet.bddl"


@pytest.fixture(scope="module")
def drawer_data() -> dict:
    path = builtin_plan_for(DRAWER_KEY)
    assert path is not None, "the team-written drawer plan must ship with the package"
    return yaml.safe_load(path.read_text())


def problems_of(data) -> list[str]:
    with pytest.raises(PlanError) as err:
        plan_from_dict(data)
    return err.value.problems


def test_builtin_drawer_plan_loads(drawer_data):
    plan = plan_from_dict(drawer_data)
    assert [s.name for s in plan.subtasks] == ["reach_handle", "open_drawer"]
    assert plan.problem.language == "open the bottom drawer of the cabinet"
    assert plan.total_horizon == 250
    assert plan.subtasks[1].spec.start == "previous"
    assert plan.subtasks[0].space.ndim == 2


def test_round_trip_through_yaml(drawer_data, tmp_path):
    plan = plan_from_dict(drawer_data)
    path = save_plan(plan, tmp_path / "plan.yaml")
    again = load_plan(path)
    assert again.spec == plan.spec
    assert dump_plan(again) == dump_plan(plan)


def test_instantiate_fills_slots(drawer_data):
    plan = plan_from_dict(drawer_data)
    inst = instantiate(plan.subtasks[1], {"f": 0.3})
    assert inst.goal == Atom("Open", (Name("wooden_cabinet_1_bottom_region"), Number(0.3)))
    assert inst.start == "previous" and inst.label == "open_drawer"
    target = instantiate(plan.subtasks[0])  # default: the target rung
    assert dict(target.params) == {"d": 0.02, "r": 1.0}
    problem = plan.problem.with_goal(target.goal).with_init(target.init)
    assert validate(problem) == []


def test_instantiate_requires_every_param(drawer_data):
    plan = plan_from_dict(drawer_data)
    with pytest.raises(KeyError, match="needs values for"):
        instantiate(plan.subtasks[0], {"d": 0.1})


def test_unknown_slot_is_reported(drawer_data):
    data = copy.deepcopy(drawer_data)
    data["subtasks"][1]["goal"] = "(Open wooden_cabinet_1_bottom_region ?g)"
    found = problems_of(data)
    assert any("slot ?g is used but not declared" in p for p in found)
    assert any("'f' sets goal but ?f does not appear" in p for p in found)


def test_ladder_outside_bounds(drawer_data):
    data = copy.deepcopy(drawer_data)
    data["subtasks"][1]["ladder"][3] = {"f": 1.7}
    assert any("subtasks[1].ladder[3].f: 1.7 is outside [0.1, 1]" in p
               for p in problems_of(data))


def test_ladder_must_go_from_easy_to_target(drawer_data):
    data = copy.deepcopy(drawer_data)
    data["subtasks"][1]["ladder"] = [{"f": 0.5}, {"f": 0.2}, {"f": 1.0}]
    assert any("ladder[1].f: 0.2 is easier" in p for p in problems_of(data))


def test_unknown_object_in_a_subtask(drawer_data):
    data = copy.deepcopy(drawer_data)
    data["subtasks"][1]["goal"] = "(Open wooden_cabinet_2_bottom_region ?f)"
    found = problems_of(data)
    assert any("unknown name 'wooden_cabinet_2_bottom_region'" in p and
               "wooden_cabinet_1_bottom_region" in p for p in found)


def test_unknown_key_and_bad_types(drawer_data):
    data = copy.deepcopy(drawer_data)
    data["subtasks"][0]["horizn"] = 100
    data["subtasks"][1]["horizon"] = "long"
    found = problems_of(data)
    assert any(p.startswith("subtasks[0].horizn") for p in found)
    assert any(p.startswith("subtasks[1].horizon") for p in found)


def test_wrong_version_and_missing_target(drawer_data):
    assert "version: expected 1" in problems_of({**drawer_data, "version": 7})[0]
    data = copy.deepcopy(drawer_data)
    data["target"]["bddl"] = "libero_90/NOPE.bddl"
    assert "no LIBERO task or file" in problems_of(data)[0]


def test_first_subtask_cannot_start_from_previous(drawer_data):
    data = copy.deepcopy(drawer_data)
    data["subtasks"][0]["start"] = "previous"
    assert any("first subtask has no previous" in p for p in problems_of(data))


def test_unreadable_yaml(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text("version: [1\n")
    with pytest.raises(PlanError, match="cannot read YAML"):
        load_plan(path)


def test_the_grasp_rule_defaults_to_contact_round_trips_and_is_checked(drawer_data, tmp_path):
    assert plan_from_dict(drawer_data).grasp_rule == "contact"
    assert "grasp" not in yaml.safe_load(dump_plan(plan_from_dict(drawer_data)))
    pinch = plan_from_dict({**drawer_data, "grasp": "pinch"})
    assert pinch.grasp_rule == "pinch"
    assert load_plan(save_plan(pinch, tmp_path / "plan.yaml")).grasp_rule == "pinch"
    (problem,) = problems_of({**drawer_data, "grasp": "squeeze"})
    assert problem.startswith("grasp") and "'contact' or 'pinch'" in problem, problem


def test_the_control_mode_defaults_to_pose_round_trips_and_is_checked(drawer_data, tmp_path):
    assert plan_from_dict(drawer_data).control == "pose"
    assert "control" not in yaml.safe_load(dump_plan(plan_from_dict(drawer_data)))
    top_down = plan_from_dict({**drawer_data, "control": "top-down"})
    assert top_down.control == "top-down"
    assert load_plan(save_plan(top_down, tmp_path / "plan.yaml")).control == "top-down"
    (problem,) = problems_of({**drawer_data, "control": "joints"})
    assert problem.startswith("control") and "'pose' or 'top-down'" in problem, problem


def test_a_subtask_hold_defaults_to_one_round_trips_and_must_fit_the_horizon(drawer_data,
                                                                             tmp_path):
    assert all(s.spec.hold == 1 for s in plan_from_dict(drawer_data).subtasks)
    assert all("hold" not in s for s in yaml.safe_load(dump_plan(plan_from_dict(drawer_data)))[
        "subtasks"])
    first = {**drawer_data["subtasks"][0], "hold": 5}
    held = plan_from_dict({**drawer_data, "subtasks": [first, *drawer_data["subtasks"][1:]]})
    assert load_plan(save_plan(held, tmp_path / "plan.yaml")).subtasks[0].spec.hold == 5
    too_long = {**first, "hold": first["horizon"] + 1}
    (problem,) = problems_of({**drawer_data, "subtasks": [too_long, *drawer_data["subtasks"][1:]]})
    assert problem.startswith("subtasks[0].hold") and "horizon" in problem, problem


def test_a_subtask_gripper_defaults_to_free_round_trips_and_is_checked(drawer_data, tmp_path):
    assert all(s.spec.gripper == "free" for s in plan_from_dict(drawer_data).subtasks)
    assert all("gripper" not in s for s in yaml.safe_load(
        dump_plan(plan_from_dict(drawer_data)))["subtasks"])
    last = {**drawer_data["subtasks"][-1], "gripper": "closed"}
    closed = plan_from_dict({**drawer_data, "subtasks": [*drawer_data["subtasks"][:-1], last]})
    reloaded = load_plan(save_plan(closed, tmp_path / "plan.yaml"))
    assert [s.spec.gripper for s in reloaded.subtasks][-1] == "closed"
    bad = {**last, "gripper": "shut"}
    (problem,) = problems_of({**drawer_data, "subtasks": [*drawer_data["subtasks"][:-1], bad]})
    where = f"subtasks[{len(drawer_data['subtasks']) - 1}].gripper"
    assert problem.startswith(where) and "'free' or 'closed'" in problem, problem


def test_plans_that_carry_objects_get_the_carrying_settings(drawer_data):
    bowl = read_yaml(builtin_plan_for("libero_90/KITCHEN_SCENE7_put_the_white_bowl_on_the_plate"
                                      ".bddl"))
    unset = {k: v for k, v in bowl.items() if k not in CARRYING_SETTINGS}
    plan = with_carrying_settings(unset, "<test>")
    assert carries_objects(plan)
    assert (plan.grasp_rule, plan.control) == ("pinch", "top-down")
    drawer = with_carrying_settings(drawer_data, "<test>")
    assert not carries_objects(drawer)
    assert (drawer.grasp_rule, drawer.control) == ("contact", "pose")
    assert all(s.spec.hold == 1 for s in drawer.subtasks)  # no object carried: LIBERO's rule
    chosen = with_carrying_settings({**unset, "control": "pose"}, "<test>")
    assert (chosen.grasp_rule, chosen.control) == ("pinch", "pose")  # the author's choice kept
    # The lift proves the grasp lasts: it gets the lasting-success hold unless set.
    no_holds = {**unset, "subtasks": [{k: v for k, v in sub.items() if k != "hold"}
                                      for sub in unset["subtasks"]]}
    holds = {s.name: s.spec.hold for s in with_carrying_settings(no_holds, "<test>").subtasks}
    assert holds == {"reach_bowl": 1, "grasp_bowl": 1, "lift_bowl": LASTING_HOLD,
                     "carry_bowl": 1, "lower_bowl": 1, "place_bowl": 1}
    # Without a lift, the grasp itself must last.
    no_lift = {**no_holds, "subtasks": [sub for sub in no_holds["subtasks"]
                                        if sub["name"] != "lift_bowl"]}
    holds = {s.name: s.spec.hold for s in with_carrying_settings(no_lift, "<test>").subtasks}
    assert holds == {"reach_bowl": 1, "grasp_bowl": LASTING_HOLD, "carry_bowl": 1,
                     "lower_bowl": 1, "place_bowl": 1}
    lift_set = [dict(sub, hold=3) if sub["name"] == "lift_bowl" else sub
                for sub in no_holds["subtasks"]]
    kept = with_carrying_settings({**no_holds, "subtasks": lift_set}, "<test>")
    assert kept.subtasks[2].spec.hold == 3  # the author's own hold is kept
    assert "hold: 3" in dump_plan(kept) and "hold: 10" not in dump_plan(kept)
