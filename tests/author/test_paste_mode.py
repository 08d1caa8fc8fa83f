"""Paste mode: a person answers each request (stdin or an exchange folder); the answers go
through the same parsing, repair, cache, call log and validation as a served model's."""

from __future__ import annotations

import json
import threading
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from leacl.author.llm import LLMClient, LLMConfig, read_call_log
from leacl.author.llm.manual import END_MARK, ExchangeResponder, NoAnswerError
from leacl.author.llm_author import author_plan
from leacl.cli import app
from leacl.plan import load_plan

from .test_authoring import DRAWER, DRAWER_GOAL, DRAWER_SCRIPT

runner = CliRunner()


def pasted(*answers: object) -> str:
    """What a person types: each reply, then a line END."""
    return "".join(f"{a if isinstance(a, str) else json.dumps(a, indent=2)}\n{END_MARK}\n"
                   for a in answers)


def plan_cmd(tmp_path: Path, *extra: str) -> list[str]:
    return ["plan", DRAWER_GOAL, "--scene", DRAWER, "--out", str(tmp_path / "plan.yaml"),
            "--no-sim-check", *extra]


ENV = {"LEACL_LLM_BASE_URL": "", "LEACL_LLM_MODEL": ""}


def test_stdin_answers_make_the_plan_and_replay_without_input(tmp_path):
    env = {**ENV, "LEACL_LLM_CACHE": str(tmp_path / "cache")}
    result = runner.invoke(app, plan_cmd(tmp_path, "--manual"), input=pasted(*DRAWER_SCRIPT),
                           env=env)
    assert result.exit_code == 0, result.output
    assert result.output.count("# Request ") == len(DRAWER_SCRIPT)
    assert "## system" in result.output and "JSON Schema" in result.output
    plan = load_plan(tmp_path / "plan.yaml")
    assert plan.spec.author == "llm" and [s.name for s in plan.subtasks] == ["reach_handle",
                                                                            "open_drawer"]
    calls = read_call_log(tmp_path / "plan.llm_calls.jsonl")
    assert {c.response_format for c in calls} == {"manual"} and {c.model for c in calls} == {
        "manual"}
    again = tmp_path / "again"
    replay = runner.invoke(app, ["plan", DRAWER_GOAL, "--scene", DRAWER, "--out",
                                 str(again / "plan.yaml"), "--no-sim-check", "--model", "manual",
                                 "--cache-mode", "replay"], input="", env=env)
    assert replay.exit_code == 0, replay.output
    assert (again / "plan.yaml").read_bytes() == (tmp_path / "plan.yaml").read_bytes()


def test_a_pasted_answer_that_is_not_json_is_asked_again_with_the_reason(tmp_path):
    env = {**ENV, "LEACL_LLM_CACHE": str(tmp_path / "cache")}
    typed = pasted("Sure! First reach the handle, then pull.", *DRAWER_SCRIPT)
    result = runner.invoke(app, plan_cmd(tmp_path, "--manual"), input=typed, env=env)
    assert result.exit_code == 0, result.output
    second = result.output.split("# Request 2")[1]
    assert "could not be used" in second.split("# Request 3")[0]
    assert load_plan(tmp_path / "plan.yaml").spec.author == "llm"


@pytest.mark.parametrize("typed", ["", pasted(DRAWER_SCRIPT[0])])
def test_input_that_ends_early_exits_cleanly_and_writes_no_plan(tmp_path, typed):
    env = {**ENV, "LEACL_LLM_CACHE": str(tmp_path / "cache")}
    result = runner.invoke(app, plan_cmd(tmp_path, "--manual"), input=typed, env=env)
    assert result.exit_code == 1
    assert "error: no answer to request" in result.output and "the input ended" in result.output
    assert "Traceback" not in result.output
    assert not (tmp_path / "plan.yaml").exists()


def test_manual_does_not_go_with_the_offline_author(tmp_path):
    result = runner.invoke(app, plan_cmd(tmp_path, "--manual", "--author", "offline"), env=ENV)
    assert result.exit_code == 2 and "--author offline" in result.output


def _answer_files(folder: Path, answers: list[object], stop: threading.Event) -> None:
    """Plays the person at the exchange folder: answers each request file as it appears."""
    done = 0
    while not stop.is_set() and done < len(answers):
        req = folder / f"req-{done + 1:03d}.md"
        if req.is_file():
            (folder / f"resp-{done + 1:03d}.txt").write_text(json.dumps(answers[done]))
            done += 1
        time.sleep(0.005)


def test_the_exchange_folder_carries_every_request_and_answer(tmp_path):
    folder = tmp_path / "exchange"
    folder.mkdir()
    stop = threading.Event()
    person = threading.Thread(target=_answer_files, args=(folder, DRAWER_SCRIPT, stop))
    person.start()
    try:
        config = LLMConfig(model="manual", cache_dir=tmp_path / "cache")
        with LLMClient(config, responder=ExchangeResponder(folder, poll_s=0.01,
                                                           announce=lambda text: None)) as client:
            plan = author_plan(DRAWER_GOAL, DRAWER, client)
    finally:
        stop.set()
        person.join()
    assert [s.name for s in plan.subtasks] == ["reach_handle", "open_drawer"]
    requests = sorted(p.name for p in folder.glob("req-*.md"))
    assert requests == [f"req-{i:03d}.md" for i in range(1, len(DRAWER_SCRIPT) + 1)]
    first = (folder / "req-001.md").read_text()
    assert first.startswith("# Request 1:") and DRAWER_GOAL in first


def test_an_unanswered_exchange_request_times_out_with_what_to_do(tmp_path):
    config = LLMConfig(model="manual", cache_dir=tmp_path / "cache")
    responder = ExchangeResponder(tmp_path / "x", poll_s=0.01, timeout_s=0.05,
                                  announce=lambda text: None)
    with LLMClient(config, responder=responder) as client, pytest.raises(
            NoAnswerError, match="resp-001.txt after 0.05 s; write the reply there"):
        author_plan(DRAWER_GOAL, DRAWER, client)
    assert (tmp_path / "x" / "req-001.md").is_file()


def test_v2_prompts_name_the_constructible_starts_and_v1_answers_still_replay(tmp_path):
    """The v2 spec writer lists the predicates the simulator can build at a start (from the
    vocabulary); a cache recorded with the v1 prompts replays with --prompts v1 only."""
    from leacl.author.llm import CacheMissError
    from leacl.author.llm_author import PROMPT_SETS
    from leacl.author.prompts import load_prompt
    from leacl.spec.vocabulary import PREDICATES

    v2 = load_prompt("spec_writer", PROMPT_SETS["v2"]["spec_writer"])
    assert "constructible" in v2.placeholders
    assert "constructible" not in load_prompt("spec_writer", 1).placeholders
    requests: list[str] = []

    def person(request):
        requests.append(request.markdown())
        return json.dumps(DRAWER_SCRIPT[len(requests) - 1])

    config = LLMConfig(model="manual", cache_dir=tmp_path / "cache")
    with LLMClient(config, responder=person) as client:
        v1 = author_plan(DRAWER_GOAL, DRAWER, client, prompts="v1")
    spec_request = requests[1]
    assert "Only these\n   predicates can be constructed" not in spec_request
    replay = LLMConfig(model="manual", cache_dir=tmp_path / "cache", cache_mode="replay")
    with LLMClient(replay) as client:
        assert author_plan(DRAWER_GOAL, DRAWER, client, prompts="v1") == v1
        with pytest.raises(CacheMissError):
            author_plan(DRAWER_GOAL, DRAWER, client)  # v2 asks other questions
    requests.clear()
    with LLMClient(LLMConfig(model="manual", cache_dir=tmp_path / "c2"),
                   responder=person) as client:
        author_plan(DRAWER_GOAL, DRAWER, client)
    constructible = [p.signature() for p in PREDICATES if p.init_realizable]
    assert all(f"`{sig}`" in requests[1] for sig in constructible)
