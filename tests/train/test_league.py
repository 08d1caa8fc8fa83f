"""The LEAGUE method: the plan's subtasks at their targets, with dense shaping rewards."""

from __future__ import annotations

import numpy as np
import pytest

from leacl.plan import builtin_plan_for, load_plan
from leacl.train.config import TrainConfig
from leacl.train.curriculum import Curriculum
from leacl.train.stages import stages_for

DRAWER = "libero_90/KITCHEN_SCENE1_open_the_bottom_drawer_of_the_cabinet.bddl"


def test_league_trains_every_subtask_at_its_target_with_shaped_episodes():
    plan = load_plan(builtin_plan_for(DRAWER))
    stages = stages_for(plan, "league")
    assert [s.name for s in stages] == [s.name for s in plan.subtasks]
    assert not any(s.use_teacher for s in stages)
    cur = Curriculum(stages, teacher="ladder-adr", teacher_hp={}, seed=0, replay_fraction=0.0,
                     start_buffer=4, shaping=0.5)
    spec = cur.next_episode()
    assert spec.shaping == 0.5 and spec.at_target and spec.task_id is None
    assert TrainConfig(plan="p", out="o", method="league").shaping_weight == 1.0


@pytest.mark.sim
def test_a_league_episode_pays_dense_rewards_and_a_leacl_one_does_not():
    from leacl.sim.env import LiberoEnv
    from leacl.train.episode_env import EpisodeEnv

    plan = load_plan(builtin_plan_for(DRAWER))
    env = EpisodeEnv(LiberoEnv(DRAWER, horizon=50, goal_dim=4))
    try:
        rewards = {}
        for shaping in (0.0, 1.0):
            cur = Curriculum(stages_for(plan, "league"), teacher="ladder-adr", teacher_hp={},
                             seed=0, replay_fraction=0.0, start_buffer=4, shaping=shaping)
            env.queue_episode(cur.next_episode())
            env.reset(seed=0)
            rng = np.random.default_rng(0)
            rewards[shaping] = [env.step(rng.uniform(-1, 1, 7).astype(np.float32))[1]
                                for _ in range(10)]
        assert rewards[0.0] == [0.0] * 10
        assert sum(r != 0.0 for r in rewards[1.0]) >= 8
    finally:
        env.close()
