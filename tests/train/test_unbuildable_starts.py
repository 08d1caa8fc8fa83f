"""An unbuildable start: a skipped episode; a stage that never builds one: an error."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from leacl.plan import builtin_plan_for, load_plan
from leacl.sim.samplers.base import ConstructionError
from leacl.spec import parse_formula
from leacl.spec.instance import Instance
from leacl.train.curriculum import UNBUILT_LIMIT, Curriculum, UnbuildableStart
from leacl.train.episode_env import EpisodeEnv, EpisodeSpec
from leacl.train.stages import stages_for

DRAWER = "libero_90/KITCHEN_SCENE1_open_the_bottom_drawer_of_the_cabinet.bddl"
LITERAL = parse_formula("(Reach robot0_gripper wooden_cabinet_1_bottom_handle 0.02)")


class FlakyStarts(gym.Env):
    """Builds init literals only while ``buildable``; every episode succeeds at once."""

    observation_space = gym.spaces.Box(-1.0, 1.0, (2,))
    action_space = gym.spaces.Box(-1.0, 1.0, (1,))

    def __init__(self) -> None:
        self.buildable = True
        self.resets: list[tuple] = []

    def reset(self, *, seed=None, options=None):
        init = options["instance"].init
        self.resets.append(init)
        if init and not self.buildable:
            raise ConstructionError("(Reach ...)", "every IK solution touches the scene")
        return np.zeros(2, dtype=np.float32), {}

    def step(self, action):
        return np.zeros(2, dtype=np.float32), 1.0, True, False, {"is_success": True}

    def get_start_state(self):
        return np.zeros(3)


def spec(task_id: int | None = 0) -> EpisodeSpec:
    instance = Instance(goal=LITERAL, init=(LITERAL,), start="previous")
    return EpisodeSpec(instance, np.zeros(2, dtype=np.float32), 10, 1, task_id)


def test_a_rare_unbuildable_start_runs_without_its_literals_and_is_marked():
    inner = FlakyStarts()
    env = EpisodeEnv(inner)
    env.queue_episode(spec())
    env.reset()
    assert env.step(np.zeros(1))[4]["start_built"] is True
    inner.buildable = False
    env.queue_episode(spec())
    env.reset()
    info = env.step(np.zeros(1))[4]
    assert info["start_built"] is False
    assert "every IK solution touches the scene" in info["start_error"]
    assert inner.resets[-1] == ()  # the fallback episode ran without the init literal
    assert len(inner.resets) == 1 + 4 + 1  # first episode, four failed tries, the fallback


def drawer_curriculum() -> Curriculum:
    stages = stages_for(load_plan(builtin_plan_for(DRAWER)), "leacl")
    return Curriculum(stages, teacher="ladder-adr", teacher_hp={}, seed=0, replay_fraction=0.0,
                      start_buffer=4)


def unbuilt(task_id: int | None) -> dict:
    return {"stage": 0, "task_id": task_id, "is_success": False, "episode_steps": 5,
            "start_built": False, "start_error": "cannot construct (Reach ...): blocked"}


def test_the_curriculum_does_not_learn_from_an_unbuilt_start():
    cur = drawer_curriculum()
    episode = cur.next_episode()
    teacher = cur.teachers[0]
    assert teacher is not None and teacher.is_pending(episode.task_id)
    cur.report({"stage": 0, "task_id": episode.task_id, "is_success": True, "at_target": True,
                "end_state": np.ones(3), "episode_steps": 7, "start_built": False}, 1.0)
    record = cur.records[0]
    assert record.unbuilt == 1 and record.episodes == 0 and record.steps == 7
    assert not teacher.is_pending(episode.task_id) and teacher.n_updates == 0
    assert len(cur.buffers[0]) == 0 and not record.recent


def test_a_stage_whose_starts_are_never_built_stops_the_run_with_the_reason():
    cur = drawer_curriculum()
    for _ in range(UNBUILT_LIMIT - 1):
        cur.report(unbuilt(cur.next_episode().task_id), 0.0)
    with pytest.raises(UnbuildableStart, match=r"'reach_handle'.*Reach \.\.\.\): blocked"):
        cur.report(unbuilt(cur.next_episode().task_id), 0.0)


def test_unbuilt_starts_after_a_built_one_do_not_stop_the_run():
    cur = drawer_curriculum()
    cur.report({"stage": 0, "task_id": cur.next_episode().task_id, "is_success": False,
                "episode_steps": 5}, 0.0)
    for _ in range(2 * UNBUILT_LIMIT):
        cur.report(unbuilt(cur.next_episode().task_id), 0.0)
    assert cur.records[0].unbuilt == 2 * UNBUILT_LIMIT and cur.records[0].episodes == 1


class SuccessFrom(FlakyStarts):
    """Every step from ``first`` on reports success, except the steps in ``broken``."""

    def __init__(self, first: int, broken: tuple[int, ...] = ()) -> None:
        super().__init__()
        self.first, self.broken, self.t = first, broken, 0

    def reset(self, *, seed=None, options=None):
        self.t = 0
        return super().reset(seed=seed, options=options)

    def step(self, action):
        self.t += 1
        success = self.t >= self.first and self.t not in self.broken
        return np.zeros(2, dtype=np.float32), float(success), success, False, {
            "is_success": success}


def test_a_hold_counts_success_only_once_the_goal_held_that_many_steps_in_a_row():
    env = EpisodeEnv(SuccessFrom(first=2, broken=(4,)))
    held = EpisodeSpec(Instance(goal=LITERAL), np.zeros(2, dtype=np.float32), 20, 0, hold=3)
    env.queue_episode(held)
    env.reset()
    steps = [env.step(np.zeros(1)) for _ in range(7)]
    rewards = [s[1] for s in steps]
    ends = [s[2] for s in steps]
    # Goal holds at steps 2, 3, (breaks at 4), 5, 6, 7: three in a row first at step 7.
    assert rewards == [0.0] * 6 + [1.0] and ends == [False] * 6 + [True]
    assert steps[-1][4]["is_success"] and steps[-1][4]["episode_steps"] == 7
    assert not any(s[4]["is_success"] for s in steps[:-1])


class CountedStarts(FlakyStarts):
    """Says, as `LiberoEnv` does, whether its reset had to construct the init literals."""

    def __init__(self) -> None:
        super().__init__()
        self.satisfied = False

    def reset(self, *, seed=None, options=None):
        obs, info = super().reset(seed=seed, options=options)
        constructed = 0 if self.satisfied else len(options["instance"].init)
        return obs, {**info, "start_constructed": constructed}


def test_the_final_info_says_whether_the_start_was_constructed():
    inner = CountedStarts()
    env = EpisodeEnv(inner)
    seen = []
    for satisfied in (False, True):
        inner.satisfied = satisfied
        env.queue_episode(spec())
        env.reset()
        seen.append(env.step(np.zeros(1))[4]["start_constructed"])
    assert seen == [True, False]
