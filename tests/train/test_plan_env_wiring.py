"""The plan's grasp rule, control mode and gripper settings reach every env a run builds:
training, stage checks, chains."""

from __future__ import annotations

import numpy as np
import pytest

from leacl.plan import builtin_plan_for, instantiate, load_plan
from leacl.sim.env import LiberoEnv
from leacl.sim.robot import ArmStops
from leacl.sim.samplers import sampler_for
from leacl.train.chain import ChainedEvaluator
from leacl.train.episode_env import EnvArgs, EpisodeSpec
from leacl.train.stages import GoalEncoder, stages_for

pytestmark = pytest.mark.sim

BOWL = "libero_90/KITCHEN_SCENE7_put_the_white_bowl_on_the_plate.bddl"


def test_a_pick_and_place_plans_envs_pinch_and_act_top_down():
    plan = load_plan(builtin_plan_for(BOWL))
    assert (plan.grasp_rule, plan.control) == ("pinch", "top-down")
    stages = stages_for(plan, "leacl")
    stops = ArmStops(wrist=0.3, elbow=0.7)
    evaluator = ChainedEvaluator(plan, stages, GoalEncoder(stages), stops=stops)
    env = EnvArgs.for_plan(plan, 10, 4, stops=stops).build()
    try:
        for libero_env in (evaluator.env, env.unwrapped):
            scene = libero_env.scene
            assert scene.grasp_rule == "pinch"
            assert sampler_for(scene).resolver.grasp_rule == "pinch"
            assert libero_env.control == "top-down"
            assert libero_env.action_space.shape == (5,)
            assert libero_env.wrist.margin == 0.3
            elbow = scene.model.joint(scene.index.arm_joint_names[3]).id
            assert scene.model.jnt_range[elbow][1] == pytest.approx(-0.0698 - 0.7, abs=1e-3)
        for closed in (True, False):  # a training episode's spec sets its gripper lock
            first = instantiate(stages[0].subtask)
            env.queue_episode(EpisodeSpec(first, np.zeros(4, np.float32), 10, 0,
                                          gripper_closed=closed))
            env.reset(seed=0)
            assert env.unwrapped.gripper_closed is closed
    finally:
        evaluator.close()
        env.close()


def test_an_unknown_grasp_rule_is_refused():
    with pytest.raises(ValueError, match="grasp_rule must be one of"):
        LiberoEnv(BOWL, grasp_rule="squeeze")
