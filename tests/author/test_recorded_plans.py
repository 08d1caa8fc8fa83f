"""The recorded LEACL curricula (benchmarks/llm/) ship, load, and replay byte-identically."""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from leacl.cli import app
from leacl.plan import load_plan, recorded_plan_for
from leacl.sim.scene import BENCHMARK_SCENES

RECORDED = Path(__file__).resolve().parents[2] / "benchmarks" / "llm"
GOALS = {
    "drawer": "open the bottom drawer of the cabinet",
    "bowl": "put the white bowl on the plate",
    "ketchup": "pick up the ketchup and put it in the basket",
    "moka": "turn on the stove and put the moka pot on it",
    "mug": "put the yellow and white mug in the microwave and close it",
}


@pytest.mark.parametrize("task", sorted(GOALS))
def test_every_paper_task_ships_its_recorded_plan(task):
    shipped = recorded_plan_for(BENCHMARK_SCENES[task])
    assert shipped is not None
    assert shipped.read_bytes() == (RECORDED / task / "plan.yaml").read_bytes()
    plan = load_plan(shipped)
    assert plan.spec.author == "llm" and plan.spec.target.bddl == BENCHMARK_SCENES[task]
    assert any(p.sets == "init" for s in plan.subtasks for p in s.spec.params)


@pytest.mark.sim
@pytest.mark.parametrize("task", sorted(GOALS))
def test_a_recorded_plan_replays_byte_identically_without_a_model(task, tmp_path):
    out = tmp_path / "plan.yaml"
    result = CliRunner().invoke(
        app, ["plan", GOALS[task], "--scene", BENCHMARK_SCENES[task], "--model",
              "anthropic-claude-helper-agent", "--cache-mode", "replay", "--out", str(out)],
        env={"LEACL_LLM_CACHE": str(RECORDED / "cache"), "LEACL_LLM_BASE_URL": ""})
    assert result.exit_code == 0, result.output
    assert out.read_bytes() == (RECORDED / task / "plan.yaml").read_bytes()
