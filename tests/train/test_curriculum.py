"""Curriculum bookkeeping without a simulator: episodes, reports, stages, resumable state."""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml

from leacl.plan import builtin_plan_for, dump_plan, load_plan, plan_from_dict
from leacl.train.config import TrainConfig
from leacl.train.curriculum import Curriculum
from leacl.train.stages import GoalEncoder, stages_for

DRAWER = "libero_90/KITCHEN_SCENE1_open_the_bottom_drawer_of_the_cabinet.bddl"


@pytest.fixture(scope="module")
def plan():
    return load_plan(builtin_plan_for(DRAWER))


def make(plan, method="leacl", **kw):
    defaults = dict(teacher="ladder-adr", teacher_hp={"queue_len": 4}, seed=3,
                    replay_fraction=0.1, start_buffer=10)
    defaults.update(kw)
    return Curriculum(stages_for(plan, method), **defaults)


def play(cur, n, rng, success_p=0.8):
    for _ in range(n):
        spec = cur.next_episode()
        ok = bool(rng.random() < success_p)
        info = {"stage": spec.stage, "task_id": spec.task_id, "is_success": ok,
                "at_target": spec.at_target}
        if ok:
            info["end_state"] = np.full(3, float(spec.stage))
        cur.report(info, float(ok))


def test_methods_define_their_stages(plan):
    assert [s.name for s in stages_for(plan, "leacl")] == ["reach_handle", "open_drawer"]
    assert all(s.use_teacher for s in stages_for(plan, "leacl"))
    assert not any(s.use_teacher for s in stages_for(plan, "no-acl"))
    sparse = stages_for(plan, "sparse")
    assert len(sparse) == 1 and sparse[0].horizon == plan.total_horizon
    assert sparse[0].subtask.goal == plan.problem.goal


def test_goal_encoding_is_one_hot_plus_unit_params(plan):
    enc = GoalEncoder(stages_for(plan, "leacl"))
    assert enc.dim == 2 + 2
    code = enc.encode(1, {"f": 1.0})
    assert code.tolist() == [0.0, 1.0, 1.0, 0.0]  # f = 1 is the hard end -> unit 1
    assert enc.encode(0, {"d": 0.3, "r": 0.05}).tolist() == [1.0, 0.0, 0.0, 0.0]  # easy corner


def test_teacher_learns_from_reports_and_no_acl_uses_targets(plan):
    cur = make(plan)
    play(cur, 200, np.random.default_rng(0), success_p=1.0)
    assert cur.teachers[0].n_updates > 0
    assert cur.teachers[0].frontier > 0  # all successes push the ladder frontier out
    fixed = make(plan, method="no-acl")
    spec = fixed.next_episode()
    assert spec.task_id is None and spec.params == {"d": 0.02, "r": 1.0}


def test_only_target_successes_become_start_states(plan):
    cur = make(plan)
    easy = cur.episode_for(0, {"d": 0.3, "r": 0.1})
    target = cur.episode_for(0, None)
    assert not easy.at_target and target.at_target
    for spec in (easy, target):
        cur.report({"stage": 0, "task_id": None, "is_success": True,
                    "at_target": spec.at_target, "end_state": np.ones(3)}, 1.0)
    assert len(cur.buffers[0]) == 1


def test_later_stage_starts_from_earlier_successes_and_replays(plan):
    cur = make(plan, method="no-acl", replay_fraction=0.5)
    play(cur, 30, np.random.default_rng(1))
    assert len(cur.buffers[0]) == 10  # bounded by start_buffer
    cur.advance("mastered", 0.95)
    specs = [cur.next_episode() for _ in range(200)]
    stage1 = [s for s in specs if s.stage == 1]
    replays = [s for s in specs if s.stage == 0]
    assert stage1 and all(s.sim_state is not None and s.sim_state[0] == 0.0 for s in stage1)
    assert 0.35 < len(replays) / len(specs) < 0.65
    assert all(s.task_id is None and s.params == {"d": 0.02, "r": 1.0} for s in replays)


def test_state_round_trip_continues_identically(plan):
    cur = make(plan)
    play(cur, 120, np.random.default_rng(2))
    state = json.loads(json.dumps(cur.state_dict()))
    buffers = cur.buffers_arrays()
    restored = make(plan)
    restored.load_state_dict(state, buffers)
    assert restored.teachers[0].pending() == ()
    for _ in range(40):
        a, b = cur.next_episode(), restored.next_episode()
        assert a.params == b.params and a.stage == b.stage
        assert (a.sim_state is None) == (b.sim_state is None)


def test_replay_favours_the_earlier_stage_that_fails_most():
    bowl = load_plan(builtin_plan_for(
        "libero_90/KITCHEN_SCENE7_put_the_white_bowl_on_the_plate.bddl"))
    cur = make(bowl, method="no-acl", replay_fraction=0.5)
    cur.advance("mastered", 0.95)
    cur.advance("mastered", 0.95)
    cur.records[0].recent.extend([1.0] * 100)  # stage 0 holds; stage 1 is being forgotten
    cur.records[1].recent.extend([1.0] * 20 + [0.0] * 80)
    np.testing.assert_allclose(cur.replay_weights(2), [0.05 / 0.9, 0.85 / 0.9])
    replays = [s.stage for s in (cur.next_episode() for _ in range(2000)) if s.stage < 2]
    assert 0.35 < len(replays) / 2000 < 0.65
    assert 0.9 < replays.count(1) / len(replays) < 0.98


def test_start_half_life_draws_recent_starts_more_often(plan):
    """With a half-life h, a start h states older than the newest is drawn about half as often;
    without one, every kept state alike."""
    n, draws = 400, 40_000
    recent = make(plan, start_half_life=50.0)
    ages = np.array([n - 1 - recent.start_index(n) for _ in range(draws)])
    assert ages.min() >= 0 and ages.max() <= n - 1
    newest, at_half_life = np.mean(ages < 10), np.mean((ages >= 50) & (ages < 60))
    assert at_half_life / newest == pytest.approx(0.5, abs=0.08)
    assert np.mean(ages >= 300) < 0.03  # beyond six half-lives: ~1.2 %
    uniform = make(plan)
    ages = np.array([n - 1 - uniform.start_index(n) for _ in range(draws)])
    assert np.mean(ages >= 300) == pytest.approx(0.25, abs=0.02)


def test_start_half_life_picks_the_start_of_the_next_stage(plan):
    """Stage 1 starts from stage 0's buffer through `start_index`: with a short half-life
    nearly every start is one of the newest end states."""
    cur = make(plan, start_half_life=2.0, start_buffer=100)
    for i in range(100):
        cur.add_start_state(0, np.full(3, float(i)))
    cur.stage = 1
    starts = [cur.episode_for(1, None).sim_state[0] for _ in range(500)]
    assert np.mean(np.array(starts) >= 90) > 0.95


def test_start_half_life_must_not_be_negative():
    with pytest.raises(ValueError, match="start_half_life"):
        TrainConfig(plan="drawer", out="unused", start_half_life=-1.0)


def test_constructed_starts_are_counted_and_reported(plan):
    cur = make(plan)
    for i in range(10):
        spec = cur.next_episode()
        cur.report({"stage": spec.stage, "task_id": spec.task_id, "is_success": False,
                    "at_target": spec.at_target, "start_constructed": i < 3}, 0.0)
    rec = cur.records[0]
    assert (rec.episodes, rec.constructed) == (10, 3)
    assert cur.metrics()["starts_constructed/reach_handle"] == pytest.approx(0.3)
    restored = make(plan)
    restored.load_state_dict(json.loads(json.dumps(cur.state_dict())), cur.buffers_arrays())
    assert restored.records[0].constructed == 3
    assert restored.metrics()["starts_constructed/reach_handle"] == pytest.approx(0.3)


def test_a_subtask_with_a_closed_gripper_gets_episodes_that_say_so(plan):
    data = yaml.safe_load(dump_plan(plan))
    data["subtasks"][1]["gripper"] = "closed"
    cur = make(plan_from_dict(data))
    assert [cur.episode_for(k, None).gripper_closed for k in (0, 1)] == [False, True]
