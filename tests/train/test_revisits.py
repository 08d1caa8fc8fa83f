"""revisit_stages: after the last subtask is mastered while the chain falls short, the subtasks
their budget ended, and those the chain check loses too often at, train again from their frozen
copies, then the last subtask once more."""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml

from leacl.plan import builtin_plan_for, load_plan
from leacl.train import callbacks
from leacl.train.callbacks import CurriculumCallback, revisit_threshold
from leacl.train.chain import ChainedEpisode, conversions
from leacl.train.checkpoint import latest_checkpoint, read_checkpoint
from leacl.train.config import TrainConfig
from leacl.train.curriculum import Curriculum, stage_ending
from leacl.train.evaluate import load_run_policy
from leacl.train.stages import stages_for
from leacl.train.trainer import resume, train

from .conftest import DRAWER
from .test_frozen_subtasks import _weights, tiny_policy
from .test_train_e2e import UNREACHABLE_TARGET, small_config


def drawer_curriculum() -> Curriculum:
    plan = load_plan(builtin_plan_for(DRAWER))
    return Curriculum(stages_for(plan, "leacl"), teacher="ladder-adr", teacher_hp={}, seed=0,
                      replay_fraction=0.0, start_buffer=4)


def test_the_stages_its_budget_ended_are_revisited_in_order_then_the_last_then_it_ends():
    cur = drawer_curriculum()
    assert cur.stages_left() == 2 and not cur.revisiting
    with pytest.raises(RuntimeError, match="revisit needs"):
        cur.revisit(0.95)  # the first stage is running, nothing to go back to
    cur.records[0].steps = 500
    cur.advance("budget", None)
    assert cur.revisit_candidates() == [0] and cur.stages_left() == 1
    assert cur.revisit(0.95) == 0
    assert cur.stage == 0 and cur.revisiting and not cur.finished
    assert cur.records[1].done and cur.records[1].reason == "mastered"
    assert cur.records[0].revisit_from == 500 and not cur.records[0].done
    assert cur.stages_left() == 2 and cur.revisit_candidates() == [1]  # the last, after it

    restored = drawer_curriculum()
    restored.load_state_dict(json.loads(json.dumps(cur.state_dict())), cur.buffers_arrays())
    assert restored.stage == 0 and restored.revisiting
    assert restored.records[0].revisit_from == 500

    cur.records[1].steps = 700
    cur.advance("mastered", 0.9)
    assert cur.stage == 1 and cur.revisiting and cur.stages_left() == 1
    assert cur.records[1].revisit_from == 700 and not cur.records[1].done
    assert cur.records[0].reason == "budget" and cur.records[0].revisit_reason == "mastered"
    assert stage_ending(cur.records[0].as_dict()) == "budget; revisited: mastered"
    cur.advance("mastered", 0.92)
    assert cur.finished and not cur.revisiting
    assert stage_ending(cur.records[1].as_dict()) == "mastered; revisited: mastered"


def test_a_mastered_stage_is_revisited_only_when_marked_weak():
    cur = drawer_curriculum()
    cur.advance("mastered", 0.95)
    assert not cur.records[0].revisit_wanted
    assert cur.revisit(0.95) is None  # nothing to go back to: the last stage trains on
    assert cur.stage == 1 and not cur.records[1].done and not cur.revisiting
    assert cur.revisit(0.95, weak=[0, 1]) == 0  # the last stage is not weak: it comes last
    assert cur.revisiting and cur.records[0].revisit_wanted and cur.revisit_candidates() == [1]
    restored = drawer_curriculum()
    restored.load_state_dict(json.loads(json.dumps(cur.state_dict())), cur.buffers_arrays())
    assert restored.records[0].revisit_wanted and restored.revisiting
    assert restored.revisit_candidates() == [1]
    cur.advance("budget", None)
    assert cur.stage == 1 and cur.revisiting
    assert stage_ending(cur.records[0].as_dict()) == "mastered; revisited: budget"
    cur.advance("budget", None)
    assert cur.finished


def _chain(reached: list[int], subtasks: int = 2) -> list[ChainedEpisode]:
    return [ChainedEpisode(r == subtasks, 100, r, [], []) for r in reached]


def test_conversions_are_the_share_passing_of_those_reaching_each_subtask():
    episodes = _chain([0, 1, 1, 2, 2, 2, 2, 3], subtasks=3)
    assert conversions(episodes, 3) == [7 / 8, 5 / 7, 1 / 5]
    assert conversions(_chain([0, 0], subtasks=3), 3) == [0.0, None, None]
    # the target held before the last subtask's goal: a success passes every subtask
    assert conversions([ChainedEpisode(True, 9, 1, [], [])], 2) == [1.0, 1.0]
    assert revisit_threshold(0.9, 6) == pytest.approx(0.9826, abs=1e-4)
    assert revisit_threshold(0.9, 1) == 0.9


class _Recorder:
    def __init__(self):
        self.values: dict[str, float] = {}

    def record(self, key, value):
        self.values[key] = value


class _ChainPool:
    """Chain checks answer with the queued episodes."""

    def __init__(self):
        self.queue: list[list[ChainedEpisode]] = []

    def chained_episodes(self, *args, **kwargs):
        return self.queue.pop(0)


def test_where_the_chain_check_loses_decides_the_revisits_and_their_higher_bar(monkeypatch):
    """Drawer, 2 subtasks, both mastered: a chain that fails only at the last subtask revisits
    nothing; one that loses episodes at the first revisits it, and the revisit ends only at
    0.9 ** (1 / 2) held out rather than at 0.9; then the last subtask trains again and ends at
    0.9 held out and the chain check."""
    config = TrainConfig(plan="drawer", out="x", freeze_subtasks=True, revisit_stages=True,
                         confirm_episodes=0)
    cur = drawer_curriculum()
    cur.teachers = [None, None]  # at the target from the start: every check counts
    pool = _ChainPool()
    callback = CurriculumCallback(config, cur, type("V", (), {"requeue": lambda self: None})(),
                                  None, None, pool, 0, [{}])
    recorder = _Recorder()
    callback.model = type("Model", (), {"policy": tiny_policy(0), "logger": recorder})()
    held_out = [0.0]
    monkeypatch.setattr(callbacks, "stage_success", lambda *args: held_out[0])
    step = [0]

    def check(rate: float) -> None:
        step[0] += config.eval_every
        callback.num_timesteps = step[0]
        held_out[0] = rate
        callback._maybe_advance()

    check(0.95)
    assert cur.stage == 1  # the first stage is mastered, no chain check before the last
    pool.queue.append(_chain([1] * 10))  # every episode passes the first, none the second
    check(0.95)
    assert cur.stage == 1 and not cur.revisiting and not pool.queue
    assert recorder.values["eval/chain_passed/" + cur.stages[0].name] == 1.0
    pool.queue.append(_chain([0] + [1] * 9))
    check(0.95)
    assert cur.revisiting and cur.stage == 0 and callback.takes_over == 0
    assert set(callback.frozen) == {0, 1}  # the last subtask froze; 0's copy will take over
    check(0.93)  # above 0.9, below the revisit's bar
    assert cur.revisiting and cur.stage == 0 and not pool.queue
    check(0.96)  # no chain check yet: the last subtask is still to train again
    assert cur.records[0].revisit_reason == "mastered" and not pool.queue
    assert cur.revisiting and cur.stage == 1 and callback.takes_over == 1
    assert set(callback.frozen) == {0, 1}  # 1's copy takes over at the next rollout
    pool.queue.append(_chain([1] * config.chain_episodes))
    check(0.91)  # the last subtask's own bar is 0.9; the chain check still fails
    assert cur.revisiting and cur.stage == 1 and not pool.queue
    pool.queue.append(_chain([2] * config.chain_episodes))
    check(0.91)
    assert cur.finished and cur.records[1].revisit_reason == "mastered"


def test_revisits_need_frozen_subtasks():
    with pytest.raises(ValueError, match="revisit_stages needs freeze_subtasks"):
        TrainConfig(plan="drawer", out="x", revisit_stages=True)


def test_a_revisited_subtask_takes_over_its_frozen_copy_after_the_update():
    """The swap waits for the next rollout (the PPO update in between trains on the rollout
    of the subtask before), then the live policy holds the copy's weights."""
    config = TrainConfig(plan="drawer", out="x", freeze_subtasks=True, revisit_stages=True)
    callback = CurriculumCallback(config, drawer_curriculum(), None, None, None, None, 0, [],
                                  frozen={0: tiny_policy(1), 1: tiny_policy(2)}, takes_over=0)
    live = tiny_policy(0)
    callback.model = type("Model", (), {"policy": live})()
    callback._on_rollout_start()
    for a, b in zip(_weights(live), _weights(tiny_policy(1)), strict=True):
        np.testing.assert_array_equal(a, b)
    assert set(callback.frozen) == {1} and callback.takes_over is None
    callback._on_rollout_start()  # nothing pending: the live policy is left alone
    for a, b in zip(_weights(live), _weights(tiny_policy(1)), strict=True):
        np.testing.assert_array_equal(a, b)


@pytest.fixture
def hard_then_easy(hard_plan, easy_plan):
    """Subtask 1 is never solved (its stage ends by its budget), subtask 2 holds from the
    start (mastered at once), and the target never holds (the chain fails)."""
    data = yaml.safe_load(hard_plan.read_text())
    easy = yaml.safe_load(easy_plan.read_text())["subtasks"][0]
    data["subtasks"].append(dict(easy, name="near_handle_again"))
    data["target"]["goal"] = UNREACHABLE_TARGET
    hard_plan.write_text(yaml.safe_dump(data, sort_keys=False))
    return hard_plan


@pytest.mark.sim
def test_a_budget_ended_subtask_trains_again_from_its_frozen_copy(hard_then_easy, tmp_path):
    run = tmp_path / "run"
    config = small_config(hard_then_easy, run, steps=1280, eval_every=128,
                          freeze_subtasks=True, revisit_stages=True)
    result = train(config, show_progress=False)
    first, second = result.stages
    assert first["reason"] == "budget" and second["reason"] == "mastered"
    assert first["revisit_from"] is not None and first["revisit_reason"] == "budget"
    assert first["steps"] > first["revisit_from"]  # it trained again
    assert second["revisit_from"] is not None  # then the last subtask trained again
    stages = [h["curriculum/stage"] for h in json.loads((run / "history.json").read_text())]
    back = stages.index(0.0, stages.index(1.0))  # back to the first subtask after the second
    assert stages[-1] == 1.0 and 1.0 in stages[back:]  # ... and to the second after it
    policy = load_run_policy(run)
    assert set(policy.frozen) == {0}  # the subtask training again acts with the live policy

    progress = read_checkpoint(latest_checkpoint(run))[2]
    assert progress["takes_over"] is None and progress["frozen"] == [0]
    live_before = _weights(policy.live)
    resume(run, steps=1536, show_progress=False)
    after = load_run_policy(run)
    assert set(after.frozen) == {0}
    assert any(not np.array_equal(a, b)
               for a, b in zip(_weights(after.live), live_before, strict=True))
    for a, b in zip(_weights(after.frozen[0]), _weights(policy.frozen[0]), strict=True):
        np.testing.assert_array_equal(a, b)
