"""LLM curriculum authoring end to end against the loopback OpenAI server.

The server plays scripted answers; the tests check what leacl does with them: plans that load
and instantiate, validator and plan-loader findings quoted verbatim in the next request, clear
failures, byte-identical replays without a server, and the `leacl plan` command.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
import yaml
from typer.testing import CliRunner

from leacl.author.llm_author import AuthoringError, Transcript, author_plan
from leacl.author.prompts import load_prompt
from leacl.author.scene_description import describe_scene
from leacl.cli import app
from leacl.plan import dump_plan, instantiate, plan_from_dict, save_plan
from leacl.spec.catalogue import catalogue
from leacl.spec.model import variables
from leacl.spec.reader import load, parse_formula
from leacl.spec.validate import validate

from .openai_server import Reply

DRAWER_GOAL = "open the bottom drawer of the cabinet"
DRAWER = "libero_90/KITCHEN_SCENE1_open_the_bottom_drawer_of_the_cabinet.bddl"
BOWL_GOAL = "put the white bowl on the plate"
BOWL = "libero_90/KITCHEN_SCENE7_put_the_white_bowl_on_the_plate.bddl"


def subtasks(*pairs: tuple[str, str]) -> dict[str, Any]:
    return {"subtasks": [{"name": n, "text": t} for n, t in pairs]}


def spec(goal: str, targets: dict[str, float] | None = None, *, init: list[str] | None = None,
         start: str = "previous", horizon: int = 100) -> dict[str, Any]:
    return {"goal": goal, "init": init or [], "targets": targets or {}, "start": start,
            "horizon": horizon}


def meta(name: str, low: float, high: float, easy: str, ladder: list[float],
         doc: str = "", sets: str = "goal") -> dict[str, Any]:
    return {"params": [{"name": name, "low": low, "high": high, "easy": easy, "sets": sets,
                        "doc": doc}],
            "ladder": [{name: v} for v in ladder]}


DRAWER_SCRIPT = [
    subtasks(("reach_handle", "move the gripper to the handle of the bottom drawer"),
             ("open_drawer", "pull the bottom drawer open")),
    spec("(Reach robot0_gripper wooden_cabinet_1_bottom_handle ?d)", {"d": 0.0}, start="reset"),
    spec("(Open wooden_cabinet_1_bottom_region ?f)", {"f": 1.0}, horizon=150),
    meta("d", 0.0, 0.3, "high", [0.3, 0.2, 0.1, 0.05, 0.0]),
    meta("f", 0.1, 1.0, "low", [0.1, 0.3, 0.5, 0.8, 1.0]),
]

BOWL_REACH = spec("(Reach robot0_gripper white_bowl_1 ?d)", {"d": 0.0}, start="reset")
BOWL_SCRIPT_AFTER_REACH_SPEC = [
    spec("(Grasp white_bowl_1 ?a)", {"a": 1.0}),
    spec("(Lift white_bowl_1 ?h)", {"h": 0.05}),
    spec("(And (Lift white_bowl_1 plate_1) (Align white_bowl_1 plate_1 ?d))", {"d": 0.0},
         horizon=150),
    spec("(On white_bowl_1 plate_1)"),  # no slot: no meta-task call
    meta("d", 0.0, 0.3, "high", [0.3, 0.2, 0.1, 0.05, 0.0], "reach tolerance (m)"),
    meta("a", 0.0, 1.0, "low", [0.0, 0.25, 0.5, 0.75, 1.0], "required gripper closure"),
    meta("h", -0.15, 0.2, "low", [-0.15, -0.1, -0.05, 0.0, 0.05], "lift height (m)"),
    meta("d", 0.0, 0.3, "high", [0.3, 0.2, 0.1, 0.05, 0.02, 0.0], "xy alignment tolerance (m)"),
]
BOWL_PLANNER = subtasks(("reach_bowl", "move the gripper to the white bowl"),
                        ("grasp_bowl", "grasp the white bowl"),
                        ("lift_bowl", "lift the white bowl"),
                        ("align_bowl", "carry the bowl above the plate"),
                        ("place_bowl", "put the bowl down on the plate"))
BOWL_SCRIPT = [BOWL_PLANNER, BOWL_REACH, *BOWL_SCRIPT_AFTER_REACH_SPEC]


def last_user_message(request: dict[str, Any]) -> str:
    assert request["messages"][-1]["role"] == "user"
    return request["messages"][-1]["content"]


def scene(key: str):
    return load(catalogue().resolve(key).path).unwrap()


# --- end to end ---------------------------------------------------------------------------


def test_drawer_end_to_end_plan_loads_and_instantiates(openai_server, make_client, tmp_path):
    openai_server.script(*DRAWER_SCRIPT)
    transcript = tmp_path / "plan.transcript.md"
    plan = author_plan(DRAWER_GOAL, DRAWER, make_client(), transcript_path=transcript)

    assert (plan.spec.version, plan.spec.author) == (1, "llm")
    assert plan.spec.target.bddl == DRAWER and plan.spec.target.language == DRAWER_GOAL
    reloaded = plan_from_dict(json.loads(plan.spec.model_dump_json()))
    assert [s.name for s in reloaded.subtasks] == ["reach_handle", "open_drawer"]
    assert [s.spec.start for s in reloaded.subtasks] == ["reset", "previous"]
    assert [s.spec.horizon for s in reloaded.subtasks] == [100, 150]
    for sub in reloaded.subtasks:
        for rung in sub.spec.ladder:
            assert not variables(instantiate(sub, rung).goal)
    assert instantiate(reloaded.subtasks[1]).params == (("f", 1.0),)
    assert len(openai_server.chat_requests) == 5 and openai_server.remaining == 0
    text = transcript.read_text()
    assert text.count("— accepted") == 5 and "reach_handle" in text
    # The second spec and meta-task prompts repeat their system message: written once.
    assert text.count("(identical to the system message of") == 2


def test_white_bowl_end_to_end_plan_loads_and_instantiates(openai_server, make_client, tmp_path):
    openai_server.script(*BOWL_SCRIPT)
    plan = author_plan(BOWL_GOAL, BOWL, make_client())

    out = save_plan(plan, tmp_path / "bowl.yaml")
    reloaded = plan_from_dict(yaml.safe_load(out.read_text()))
    assert [s.name for s in reloaded.subtasks] == [
        "reach_bowl", "grasp_bowl", "lift_bowl", "align_bowl", "place_bowl"]
    place = reloaded.subtasks[-1]
    assert place.space is None and instantiate(place).goal == plan.subtasks[-1].goal
    assert len(reloaded.subtasks[3].spec.ladder) == 6
    # 1 planner + 5 specs + 4 meta-tasks: the slot-free last subtask needs no meta-task.
    assert len(openai_server.chat_requests) == 10


def test_prompts_carry_vocabulary_scene_and_schema(openai_server, make_client):
    openai_server.script(*BOWL_SCRIPT)
    author_plan(BOWL_GOAL, BOWL, make_client())
    planner, first_spec = openai_server.chat_requests[:2]
    system = planner["messages"][0]["content"]
    assert "| `(Reach [effector] x [d])`" in system  # the generated vocabulary table
    assert describe_scene(scene(BOWL)) in system
    assert planner["response_format"]["json_schema"]["name"] == "task_decomposition"
    user = first_spec["messages"][-1]["content"]
    assert "subtask 1 (`reach_bowl`): move the gripper to the white bowl" in user
    assert "5. `place_bowl`: put the bowl down on the plate" in user
    meta_prompt = openai_server.chat_requests[6]["messages"][-1]["content"]
    assert "`?d`: argument `d` of `Reach` in the goal" in meta_prompt
    assert 'easy = "high"' in meta_prompt and "target value 0" in meta_prompt


# --- reflection ---------------------------------------------------------------------------


def test_invalid_spec_is_repaired_with_the_validator_diagnostics(openai_server, make_client,
                                                                 tmp_path):
    bad = spec("(Reach robot0_gripper white_bowel_1 ?d)", {"d": 0.0}, start="reset")
    openai_server.script(BOWL_PLANNER, bad, BOWL_REACH, *BOWL_SCRIPT_AFTER_REACH_SPEC)
    transcript = Transcript(title="")
    author_plan(BOWL_GOAL, BOWL, make_client(), transcript=transcript)

    goal, _ = parse_formula(bad["goal"])
    expected = [d for d in validate(scene(BOWL).with_goal(goal), allow_variables=True)
                if d.severity.value == "error"]
    assert [d.code for d in expected] == ["unknown-name"]
    retry = openai_server.chat_requests[2]
    assert retry["messages"][-2] == {"role": "assistant", "content": json.dumps(bad)}
    feedback = last_user_message(retry)
    assert expected[0].located("goal").format() in feedback
    assert "did you mean 'white_bowl_1'?" in feedback
    assert retry["messages"][:-2] == openai_server.chat_requests[1]["messages"]
    spec_rounds = [r for r in transcript.rounds if r.stage == "spec"]
    assert [(r.index, bool(r.problems)) for r in spec_rounds[:2]] == [(0, True), (1, False)]
    assert transcript.reflection_rounds() == 1


def test_spec_never_fixed_raises_naming_subtask_and_last_diagnostics(openai_server, make_client,
                                                                     tmp_path):
    bad = [spec(f"(Reach robot0_gripper white_bowel_{i} ?d)", {"d": 0.0}, start="reset")
           for i in range(3)]
    openai_server.script(BOWL_PLANNER, *bad)
    transcript = tmp_path / "t.md"
    with pytest.raises(AuthoringError) as caught:
        author_plan(BOWL_GOAL, BOWL, make_client(), rounds=2, transcript_path=transcript)

    err = caught.value
    assert err.stage == "spec" and err.subject == "subtask 1 'reach_bowl'" and err.rounds == 2
    assert "subtask 1 'reach_bowl'" in str(err) and "after 2 reflection round(s)" in str(err)
    assert len(err.problems) == 1 and "unknown name 'white_bowel_2'" in err.problems[0]
    assert err.problems[0] in str(err)
    assert len(openai_server.chat_requests) == 1 + 3
    assert "unknown name 'white_bowel_2'" in transcript.read_text()


def test_target_outside_range_and_first_start_previous_are_reported(openai_server, make_client):
    bad = spec("(Open wooden_cabinet_1_bottom_region ?f)", {"f": 1.5, "g": 0.2}, start="previous")
    openai_server.script(DRAWER_SCRIPT[0], bad, *DRAWER_SCRIPT[1:])
    author_plan(DRAWER_GOAL, DRAWER, make_client())
    feedback = last_user_message(openai_server.chat_requests[2])
    assert 'start: the first subtask has no previous subtask; use "reset"' in feedback
    assert "targets: 'g' is not a slot" in feedback

    openai_server.script(DRAWER_SCRIPT[0], spec("(Open wooden_cabinet_1_bottom_region ?f)",
                                                {"f": 1.5}, start="reset"), *DRAWER_SCRIPT[1:])
    author_plan(DRAWER_GOAL, DRAWER, make_client(cache_mode="refresh"))
    feedback = last_user_message(openai_server.chat_requests[-4])
    assert "at the target values {'f': 1.5}" in feedback and "error[out-of-range]" in feedback


def test_meta_task_repaired_with_plan_loader_problems(openai_server, make_client):
    unordered = meta("d", 0.0, 0.3, "high", [0.3, 0.1, 0.2, 0.05, 0.01])
    openai_server.script(*DRAWER_SCRIPT[:3], unordered, *DRAWER_SCRIPT[3:])
    plan = author_plan(DRAWER_GOAL, DRAWER, make_client())

    feedback = last_user_message(openai_server.chat_requests[4])
    assert ("subtasks[0].ladder[2].d: 0.2 is easier than the previous rung's 0.1; order rungs "
            "from easy to target (d is easy when high)") in feedback
    assert "ladder[4].d: the last vector must be the target, d = 0, got 0.01" in feedback
    assert plan.subtasks[0].spec.ladder[-1] == {"d": 0.0}


def test_meta_task_ladder_length_and_undeclared_slot(openai_server, make_client):
    short = {"params": [{"name": "r", "low": 0.0, "high": 0.3, "easy": "high", "sets": "goal",
                         "doc": "wrong name"}], "ladder": [{"r": 0.3}, {"r": 0.0}]}
    openai_server.script(*DRAWER_SCRIPT[:3], short, *DRAWER_SCRIPT[3:])
    author_plan(DRAWER_GOAL, DRAWER, make_client())
    feedback = last_user_message(openai_server.chat_requests[4])
    assert "ladder: has 2 vectors; give between 5 and 10" in feedback
    assert "slot ?d is used but not declared in params" in feedback


def test_init_slot_becomes_an_init_parameter(openai_server, make_client):
    reach = spec("(Reach robot0_gripper wooden_cabinet_1_bottom_handle ?d)", {"d": 0.0, "r": 1.0},
                 init=["(Reach robot0_gripper wooden_cabinet_1_bottom_handle ?r)"], start="reset")
    both = {"params": [
        {"name": "d", "low": 0.0, "high": 0.3, "easy": "high", "sets": "goal", "doc": "tolerance"},
        {"name": "r", "low": 0.05, "high": 1.0, "easy": "low", "sets": "init", "doc": "start"}],
        "ladder": [{"d": 0.3, "r": 0.1}, {"d": 0.2, "r": 0.3}, {"d": 0.1, "r": 0.5},
                   {"d": 0.05, "r": 0.8}, {"d": 0.0, "r": 1.0}]}
    openai_server.script(DRAWER_SCRIPT[0], reach, DRAWER_SCRIPT[2], both, DRAWER_SCRIPT[4])
    plan = author_plan(DRAWER_GOAL, DRAWER, make_client())

    meta_prompt = last_user_message(openai_server.chat_requests[3])
    assert "`?r`: argument `d` of `Reach` in the init" in meta_prompt
    # Reach's d is easier when high as a goal; as a start literal, low starts closest.
    assert 'usually easy = "low"' in meta_prompt and 'sets = "init"; target value 1' in meta_prompt
    reach_sub = plan.subtasks[0]
    assert [p.sets for p in reach_sub.spec.params] == ["goal", "init"]
    easiest = instantiate(reach_sub, reach_sub.spec.ladder[0])
    assert easiest.init == parse_formula(
        "(Reach robot0_gripper wooden_cabinet_1_bottom_handle 0.1)")[0:1]


def test_sim_check_findings_are_fed_back(openai_server, make_client):
    seen = []

    def sim_check(problem):
        seen.append(problem)
        return ["simulator: the gripper cannot reach the handle from the start pose"] \
            if len(seen) == 1 else []

    openai_server.script(DRAWER_SCRIPT[0], DRAWER_SCRIPT[1], *DRAWER_SCRIPT[1:])
    author_plan(DRAWER_GOAL, DRAWER, make_client(), sim_check=sim_check)
    assert len(seen) == 3  # first spec twice, second spec once
    assert not variables(seen[0].goal) and seen[0].objects == scene(DRAWER).objects
    assert ("simulator: the gripper cannot reach the handle from the start pose"
            in last_user_message(openai_server.chat_requests[2]))


def test_bad_planner_names_are_reflected(openai_server, make_client):
    openai_server.script(subtasks(("reach handle", "reach"), ("open", "a"), ("open", "b")),
                         *DRAWER_SCRIPT)
    author_plan(DRAWER_GOAL, DRAWER, make_client())
    feedback = last_user_message(openai_server.chat_requests[1])
    assert "subtasks[0].name: 'reach handle' is not an identifier" in feedback
    assert "name 'open' is used twice" in feedback


# --- malformed JSON -----------------------------------------------------------------------


def test_malformed_json_is_repaired(openai_server, make_client):
    openai_server.script(Reply('Sure! {"subtasks": [{"name": "reach_handle",'), *DRAWER_SCRIPT)
    plan = author_plan(DRAWER_GOAL, DRAWER, make_client())
    assert len(plan.subtasks) == 2
    assert "could not be used" in last_user_message(openai_server.chat_requests[1])


def test_malformed_json_every_time_fails_clearly(openai_server, make_client):
    openai_server.script(Reply("no json here"), Reply("still {not json"))
    with pytest.raises(AuthoringError) as caught:
        author_plan(DRAWER_GOAL, DRAWER, make_client(), rounds=1)
    message = str(caught.value)
    assert "planner answer for decomposition was not usable JSON after 1 repair" in message
    assert "no valid JSON object in the reply" in message


# --- cache and replay ---------------------------------------------------------------------


def test_cache_hit_and_replay_give_byte_identical_plans_without_requests(
        openai_server, make_client, tmp_path):
    bad = spec("(Reach robot0_gripper white_bowel_1 ?d)", {"d": 0.0}, start="reset")
    openai_server.script(BOWL_PLANNER, bad, BOWL_REACH, *BOWL_SCRIPT_AFTER_REACH_SPEC)
    first = save_plan(author_plan(BOWL_GOAL, BOWL, make_client()), tmp_path / "a.yaml")
    live_requests = len(openai_server.requests)
    assert live_requests == 11

    hit = save_plan(author_plan(BOWL_GOAL, BOWL, make_client()), tmp_path / "b.yaml")
    replayed = save_plan(
        author_plan(BOWL_GOAL, BOWL, make_client(base_url=None, cache_mode="replay")),
        tmp_path / "c.yaml")
    assert hit.read_bytes() == first.read_bytes() == replayed.read_bytes()
    assert len(openai_server.requests) == live_requests


# --- CLI ----------------------------------------------------------------------------------

runner = CliRunner()


def test_cli_plan_writes_plan_and_transcript(openai_server, tmp_path):
    openai_server.script(*BOWL_SCRIPT)
    out = tmp_path / "plan.yaml"
    result = runner.invoke(app, ["plan", BOWL_GOAL, "--out", str(out), "--llm-base-url",
                                 openai_server.base_url, "--model", "test-model",
                                 "--no-sim-check"],
                           env={"LEACL_LLM_CACHE": str(tmp_path / "cache")})
    assert result.exit_code == 0, result.output
    plan = plan_from_dict(yaml.safe_load(out.read_text()))
    assert plan.spec.target.bddl == BOWL and plan.spec.author == "llm"
    assert "# Authoring transcript" in (tmp_path / "plan.transcript.md").read_text()
    assert (tmp_path / "plan.llm_calls.jsonl").is_file()
    assert "place_bowl" in result.output and str(out) in result.output

    again = tmp_path / "again" / "plan.yaml"
    replay = runner.invoke(app, ["plan", BOWL_GOAL, "--out", str(again), "--model", "test-model",
                                 "--cache-mode", "replay", "--no-sim-check"],
                           env={"LEACL_LLM_CACHE": str(tmp_path / "cache"),
                                "LEACL_LLM_BASE_URL": ""})
    assert replay.exit_code == 0, replay.output
    assert again.read_bytes() == out.read_bytes()
    assert len(openai_server.chat_requests) == 10


def test_cli_plan_llm_without_endpoint_says_how_to_configure(tmp_path):
    result = runner.invoke(app, ["plan", BOWL_GOAL, "--out", str(tmp_path / "p.yaml"),
                                 "--author", "llm"],
                           env={"LEACL_LLM_BASE_URL": "", "LEACL_LLM_MODEL": "",
                                "LEACL_LLM_CACHE": str(tmp_path / "cache")})
    assert result.exit_code == 2
    assert "LEACL_LLM_BASE_URL" in result.output and "LEACL_LLM_MODEL" in result.output
    assert not (tmp_path / "p.yaml").exists()


def test_cli_plan_unknown_goal_asks_for_scene(tmp_path):
    result = runner.invoke(app, ["plan", "zzqx frobnicate the quux", "--model", "m",
                                 "--llm-base-url", "http://127.0.0.1:9/v1"])
    assert result.exit_code == 2 and "--scene" in result.output


# --- prompts and scene description --------------------------------------------------------


@pytest.mark.parametrize("name", ["task_planner", "spec_writer", "metatask", "reflection"])
def test_prompt_files_hold_nothing_task_specific(name):
    prompt = load_prompt(name)
    text = " ".join(t for _, t in prompt.sections)
    names = {n for key in (DRAWER, BOWL) for n in [*scene(key).object_names,
                                                   *scene(key).fixture_names]}
    assert not [n for n in names if n in text]
    with pytest.raises(KeyError, match="missing values"):
        prompt.render()


def test_scene_description_lists_every_name_the_validator_accepts():
    text = describe_scene(scene(DRAWER))
    for name in ("akita_black_bowl_1", "wooden_cabinet_1", "kitchen_table_plate_init_region",
                 "wooden_cabinet_1_bottom_region", "wooden_cabinet_1_bottom_handle",
                 "robot0_gripper", "(Open wooden_cabinet_1_bottom_region)"):
        assert f"`{name}" in text or name in text
    assert "(Open wooden_cabinet_1 [f]) and (Close wooden_cabinet_1 [f])" in text


def test_dump_of_authored_plan_round_trips(openai_server, make_client):
    openai_server.script(*DRAWER_SCRIPT)
    plan = author_plan(DRAWER_GOAL, DRAWER, make_client())
    text = dump_plan(plan)
    assert dump_plan(plan_from_dict(yaml.safe_load(text))) == text


def test_docs_worked_example_plan_loads():
    doc = Path(__file__).resolve().parents[2] / "docs" / "prompts.md"
    example = doc.read_text(encoding="utf-8").rsplit("```yaml\n", 1)[1].split("```", 1)[0]
    plan = plan_from_dict(yaml.safe_load(example))
    assert plan.spec.author == "llm" and plan.spec.target.bddl == BOWL


def test_cli_plan_never_replaces_an_existing_plan(tmp_path):
    existing = tmp_path / "plan.yaml"
    existing.write_text("my plan\n")
    result = runner.invoke(app, ["plan", BOWL_GOAL, "--out", str(existing), "--model", "m",
                                 "--llm-base-url", "http://127.0.0.1:9/v1"])
    assert result.exit_code == 2 and "--force" in result.output
    assert existing.read_text() == "my plan\n"
