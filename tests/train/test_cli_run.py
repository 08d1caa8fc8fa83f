"""`leacl run`'s pipeline picks its plan source and says which it used; settings from the CLI."""

from __future__ import annotations

import subprocess
import sys

import pytest

from leacl.pipeline import PipelineError, choose_plan, find_scene, run_goal
from leacl.train.config import TrainConfig, parse_settings

DRAWER = "libero_90/KITCHEN_SCENE1_open_the_bottom_drawer_of_the_cabinet.bddl"
BLACK_BOWL = "libero_90/KITCHEN_SCENE2_put_the_black_bowl_at_the_back_on_the_plate.bddl"


@pytest.fixture
def no_endpoint(monkeypatch):
    for var in ("LEACL_LLM_BASE_URL", "LEACL_LLM_MODEL"):
        monkeypatch.delenv(var, raising=False)


def test_auto_without_endpoint_takes_the_team_plan(no_endpoint, tmp_path):
    path, used = choose_plan("open the bottom drawer of the cabinet", DRAWER, tmp_path, "auto")
    assert used == "team" and path.name == "drawer.yaml"


def test_llm_author_needs_an_endpoint(no_endpoint, tmp_path):
    with pytest.raises(PipelineError, match="LEACL_LLM_BASE_URL"):
        choose_plan("open the bottom drawer of the cabinet", DRAWER, tmp_path, "llm")


@pytest.mark.sim
def test_no_team_plan_and_no_endpoint_falls_back_to_the_offline_author(no_endpoint, tmp_path):
    from leacl.plan import load_plan

    path, used = choose_plan("put the black bowl at the back on the plate", BLACK_BOWL,
                             tmp_path, "auto")
    assert used == "offline" and path == tmp_path / "authored_plan.yaml"
    assert load_plan(path).spec.author == "offline"
    with pytest.raises(PipelineError, match="no team-written plan"):
        choose_plan("put the black bowl at the back on the plate", BLACK_BOWL, tmp_path, "team")


def test_unknown_author_and_goal_are_refused(tmp_path):
    with pytest.raises(PipelineError, match="author must be one of"):
        choose_plan("open the bottom drawer of the cabinet", DRAWER, tmp_path, "robot")
    with pytest.raises(PipelineError, match="no LIBERO task matches"):
        find_scene("juggle three flaming torches")
    with pytest.raises(PipelineError, match="episodes must be >= 1"):
        run_goal("open the bottom drawer of the cabinet", out=tmp_path / "r", episodes=0)
    assert not (tmp_path / "r").exists()


def test_every_training_setting_is_reachable_with_set():
    names = [f for f in TrainConfig.__dataclass_fields__ if f not in ("plan", "out")]
    values = {"method": "sparse", "teacher": "alp-gmm", "teacher_hp": {"fit_rate": 100},
              "net_arch": [64, 64], "device": "cpu", "envs_per_worker": 3, "eval_workers": "null",
              "freeze_subtasks": "true", "revisit_stages": "true"}
    defaults = TrainConfig(plan="p", out="o")
    items = [f"{n}={values.get(n, 0.5 if isinstance(getattr(defaults, n), float) else 7)}"
             for n in names]
    parsed = parse_settings(items)
    config = TrainConfig.from_overrides(plan="p", out="o", **parsed)
    assert set(parsed) == set(names) and config.net_arch == [64, 64] and config.steps == 7
    assert config.replay_fraction == 0.5 and config.teacher_hp == {"fit_rate": 100}
    assert config.freeze_subtasks is True and config.revisit_stages is True


@pytest.mark.parametrize("item, message", [
    ("colour=blue", "unknown setting 'colour'"),
    ("steps=many", "setting steps takes int"),
    ("learning_rate=yes", "setting learning_rate takes float"),
    ("steps", "write KEY=VALUE"),
    ("net_arch=[1, 2", "not valid YAML"),
])
def test_bad_settings_are_named(item, message):
    with pytest.raises(ValueError, match=message):
        parse_settings([item])


def test_cli_reports_a_bad_setting_in_one_line(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "leacl", "train", DRAWER, "--out",
                           str(tmp_path / "run"), "--set", "replay_fraction=2"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 1 and "Traceback" not in proc.stderr
    assert proc.stderr.strip().splitlines() == [
        "error: replay_fraction must be in [0, 1), got 2.0"]
    assert not (tmp_path / "run").exists()


def test_a_goal_shared_by_several_tasks_is_resolved_and_said():
    found = find_scene("open the bottom drawer of the cabinet")
    assert found.key == DRAWER  # standard suites first
    assert found.also and "give a task key" in found.note()
    assert find_scene(found.also[0]).key == found.also[0]  # a key picks the other one


def test_a_near_miss_gets_suggestions():
    with pytest.raises(PipelineError, match='closest: "open the top drawer of the cabinet"'):
        find_scene("open the drawer please now")
