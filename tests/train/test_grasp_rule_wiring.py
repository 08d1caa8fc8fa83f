"""The plan's grasp rule reaches every env a run builds: training, stage checks, chains."""

from __future__ import annotations

import pytest

from leacl.plan import builtin_plan_for, load_plan
from leacl.sim.env import LiberoEnv
from leacl.sim.samplers import sampler_for
from leacl.train.chain import ChainedEvaluator
from leacl.train.episode_env import EnvArgs
from leacl.train.stages import GoalEncoder, stages_for

pytestmark = pytest.mark.sim

BOWL = "libero_90/KITCHEN_SCENE7_put_the_white_bowl_on_the_plate.bddl"


def test_a_pinch_plans_envs_judge_grasps_by_pinch():
    plan = load_plan(builtin_plan_for(BOWL))
    assert plan.grasp_rule == "pinch"
    stages = stages_for(plan, "leacl")
    evaluator = ChainedEvaluator(plan, stages, GoalEncoder(stages))
    env = EnvArgs.for_plan(plan, 10, 4).build()
    try:
        for scene in (evaluator.env.scene, env.unwrapped.scene):
            assert scene.grasp_rule == "pinch"
            assert sampler_for(scene).resolver.grasp_rule == "pinch"
    finally:
        evaluator.close()
        env.close()


def test_an_unknown_grasp_rule_is_refused():
    with pytest.raises(ValueError, match="grasp_rule must be one of"):
        LiberoEnv(BOWL, grasp_rule="squeeze")
