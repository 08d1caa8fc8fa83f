"""A subtask's `budget` weight: its stage's share of the training steps left."""

from __future__ import annotations

import pytest
import yaml

from leacl.plan import PlanError, dump_plan, load_plan
from leacl.train.curriculum import Curriculum
from leacl.train.stages import stages_for
from leacl.train.trainer import train

from .test_train_e2e import UNREACHABLE_TARGET, small_config


def weighted(plan_path, weights: list[float]):
    """The plan with its one subtask repeated once per weight, each with that budget."""
    data = yaml.safe_load(plan_path.read_text())
    first = data["subtasks"][0]
    data["subtasks"] = [dict(first, name=f"near_handle_{k}", budget=w)
                        for k, w in enumerate(weights)]
    data["target"]["goal"] = UNREACHABLE_TARGET
    plan_path.write_text(yaml.safe_dump(data, sort_keys=False))
    return plan_path


def curriculum(plan_path) -> Curriculum:
    return Curriculum(stages_for(load_plan(plan_path), "leacl"), teacher="ladder-adr",
                      teacher_hp={}, seed=0, replay_fraction=0.0, start_buffer=4)


def test_the_share_is_the_weight_over_the_weights_left(hard_plan):
    cur = curriculum(weighted(hard_plan, [2.0, 1.0, 1.0]))
    assert cur.budget_share() == pytest.approx(0.5)
    cur.advance("budget", None)
    assert cur.budget_share() == pytest.approx(0.5)  # 1 of the 1 + 1 left
    cur.advance("budget", None)
    assert cur.budget_share() == pytest.approx(1.0)
    cur.revisit(0.95)  # the two stages their budgets ended train again, the first first,
    assert cur.stage == 0 and cur.budget_share() == pytest.approx(2 / 4)  # then the last


def test_equal_weights_share_equally_and_are_not_written(hard_plan):
    plan = load_plan(weighted(hard_plan, [1.0, 1.0]))
    assert curriculum(hard_plan).budget_share() == pytest.approx(0.5)
    assert "budget" not in dump_plan(plan)
    three = load_plan(weighted(hard_plan, [3.0, 1.0]))
    assert "budget: 3.0" in dump_plan(three)


def test_a_budget_that_is_not_positive_is_a_located_plan_error(hard_plan):
    with pytest.raises(PlanError, match=r"subtasks\[1\]\.budget"):
        load_plan(weighted(hard_plan, [1.0, 0.0]))


@pytest.mark.sim
def test_a_heavier_stage_trains_longer_before_its_budget_ends_it(hard_plan, tmp_path):
    """Two subtasks nobody solves: with weights 3 and 1 the first trains for 3/4 of the steps
    (equal weights: 1/2)."""
    config = small_config(weighted(hard_plan, [3.0, 1.0]), tmp_path / "run", steps=512,
                          eval_every=10_000)
    first, second = train(config, show_progress=False).stages
    assert first["reason"] == "budget" and 384 <= first["steps"] < 512
    assert second["steps"] <= 512 - first["steps"] + 64
