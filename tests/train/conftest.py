"""Tiny plans on the drawer scene for fast end-to-end training tests."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

DRAWER = "libero_90/KITCHEN_SCENE1_open_the_bottom_drawer_of_the_cabinet.bddl"


def write_plan(path: Path, *, goal_ladder: list[float], target_goal: str | None = None,
               horizon: int = 20) -> Path:
    data = {
        "version": 1,
        "author": "test",
        "target": {"bddl": DRAWER, "language": "open the bottom drawer of the cabinet",
                   "goal": target_goal},
        "subtasks": [{
            "name": "near_handle",
            "text": "bring the gripper near the bottom handle",
            "goal": "(Reach robot0_gripper wooden_cabinet_1_bottom_handle ?d)",
            "horizon": horizon,
            "params": [{"name": "d", "low": 0.0, "high": 1.0, "easy": "high", "sets": "goal"}],
            "ladder": [{"d": d} for d in goal_ladder],
        }],
    }
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


@pytest.fixture
def easy_plan(tmp_path) -> Path:
    """A subtask that holds from LIBERO's start (the handle is < 0.8 m from the gripper)."""
    return write_plan(tmp_path / "easy.yaml", goal_ladder=[1.0, 0.8],
                      target_goal="(Reach robot0_gripper wooden_cabinet_1_bottom_handle 0.8)")


@pytest.fixture
def hard_plan(tmp_path) -> Path:
    """A subtask an untrained policy essentially never solves (touch the handle)."""
    return write_plan(tmp_path / "hard.yaml", goal_ladder=[0.02, 0.0], horizon=32)


def add_second_subtask(plan: Path, target_goal: str) -> Path:
    """The plan with its subtask repeated as a second one, and another target goal."""
    data = yaml.safe_load(plan.read_text())
    data["subtasks"].append(dict(data["subtasks"][0], name="near_handle_again"))
    data["target"]["goal"] = target_goal
    plan.write_text(yaml.safe_dump(data, sort_keys=False))
    return plan
