"""The fast paths change where work runs, never what is computed.

- Rollouts: PPO on SB3's in-process ``DummyVecEnv`` (the reference stepping path) and on
  ``LiberoVecEnv`` with one env per worker or several (episode queueing riding on step
  messages) collects identical observations, actions, rewards and episode starts, and ends with
  identical weights.
- Held-out episodes: the process pool gives the same chained episodes and stage-check results as
  running them one after another in this process.
"""

from __future__ import annotations

from functools import partial

import numpy as np
import pytest
import torch
from stable_baselines3.common.vec_env import DummyVecEnv, VecMonitor

from leacl.plan import load_plan
from leacl.sim.robot import DEFAULT_STOPS
from leacl.sim.vec_env import LiberoVecEnv
from leacl.train.callbacks import stage_success
from leacl.train.chain import ChainedEvaluator, greedy_policy
from leacl.train.config import TrainConfig
from leacl.train.curriculum import Curriculum
from leacl.train.episode_env import EnvArgs
from leacl.train.episode_pool import EpisodePool
from leacl.train.ppo import fast_distributions, new_ppo
from leacl.train.stages import GoalEncoder, stages_for
from leacl.train.vec import CurriculumVecEnv

pytestmark = pytest.mark.sim

N_ENVS = 4
N_STEPS = 24


def _rollouts(plan_path, venv_for) -> dict[str, np.ndarray]:
    """Two rollouts and one PPO update on the vector env ``venv_for(factories)`` builds."""
    plan = load_plan(plan_path)
    stages = stages_for(plan, "leacl")
    curriculum = Curriculum(stages, teacher="ladder-adr", teacher_hp={"queue_len": 4},
                            seed=0, replay_fraction=0.1, start_buffer=100)
    horizon = max(s.horizon for s in stages)
    factory = EnvArgs(str(plan.bddl_path), horizon, curriculum.encoder.dim).build
    cvenv = CurriculumVecEnv(VecMonitor(venv_for([factory] * N_ENVS)), curriculum)
    config = TrainConfig(plan=str(plan_path), out="unused", envs=N_ENVS, n_steps=N_STEPS,
                         batch_size=32)
    try:
        model = new_ppo(config, cvenv, None)
        with fast_distributions():
            model.learn(total_timesteps=2 * N_STEPS * N_ENVS)
        buf = model.rollout_buffer
        return {"observations": buf.observations.copy(), "actions": buf.actions.copy(),
                "rewards": buf.rewards.copy(), "episode_starts": buf.episode_starts.copy(),
                "weights": torch.cat([p.detach().flatten() for p in model.policy.parameters()]
                                     ).numpy(),
                "episodes": np.array([r.episodes for r in curriculum.records])}
    finally:
        cvenv.close()


@pytest.mark.parametrize("plan_name", ["easy_plan", "hard_plan"])
def test_rollouts_are_identical_on_every_stepping_path(plan_name, request):
    """easy: every episode ends after one step (a queued episode per env per step);
    hard: episodes run to their horizon and truncate mid-rollout."""
    plan = request.getfixturevalue(plan_name)
    reference = _rollouts(plan, DummyVecEnv)
    assert reference["episodes"].sum() > 0  # episodes ended, so queueing was exercised
    for per_worker in (1, 2, N_ENVS):
        fast = _rollouts(plan, partial(LiberoVecEnv, envs_per_worker=per_worker,
                                       start_method="fork"))
        for key, expected in reference.items():
            np.testing.assert_array_equal(fast[key], expected,
                                          err_msg=f"{key}, {per_worker} envs per worker")


def _random_policy(plan_path):
    """An untrained policy with the plan's observation and action spaces."""
    plan = load_plan(plan_path)
    stages = stages_for(plan, "leacl")
    encoder = GoalEncoder(stages)
    env = DummyVecEnv([EnvArgs(str(plan.bddl_path), stages[0].horizon, encoder.dim).build])
    try:
        model = new_ppo(TrainConfig(plan=str(plan_path), out="unused", envs=1), env, None)
    finally:
        env.close()
    return plan, stages, encoder, model


def test_pooled_chained_episodes_equal_sequential_ones(hard_plan):
    plan, stages, encoder, model = _random_policy(hard_plan)
    evaluator = ChainedEvaluator(plan, stages, encoder, stops=DEFAULT_STOPS)
    try:
        with fast_distributions():
            sequential = list(evaluator.episodes(greedy_policy(model), 5, seed=3,
                                                 exact_starts=False, recover_after=3))
    finally:
        evaluator.close()
    pool = EpisodePool(2)
    try:
        pooled = pool.chained_episodes(model.policy, (plan, stages, encoder, DEFAULT_STOPS), 5, 3,
                                       exact_starts=False, recover_after=3)
    finally:
        pool.close()
    as_tuples = [(e.success, e.steps, e.reached, e.switch_steps, e.recoveries)
                 for e in sequential]
    assert [(e.success, e.steps, e.reached, e.switch_steps, e.recoveries)
            for e in pooled] == as_tuples


def test_pooled_stage_check_equals_running_it_in_process(easy_plan):
    """Episode i resets with seed + i in both; successes and the start states they add match."""
    plan, stages, encoder, model = _random_policy(easy_plan)
    args = EnvArgs.for_plan(plan, stages[0].horizon, encoder.dim, stops=DEFAULT_STOPS)

    def curriculum() -> Curriculum:
        return Curriculum(stages, teacher="ladder-adr", teacher_hp={}, seed=0,
                          replay_fraction=0.1, start_buffer=100)

    reference, env = curriculum(), args.build()
    wins, policy = 0, greedy_policy(model)
    try:
        with fast_distributions():
            for i in range(6):
                env.queue_episode(reference.episode_for(0, None))
                obs, _ = env.reset(seed=50 + i)
                while True:
                    obs, _, terminated, truncated, info = env.step(policy(obs))
                    if terminated or truncated:
                        wins += bool(info.get("is_success"))
                        if info.get("is_success"):
                            reference.add_start_state(0, info["end_state"])
                        break
    finally:
        env.close()
    pooled, pool = curriculum(), EpisodePool(2)
    try:
        rate = stage_success(model.policy, pool, args, pooled, 0, 6, 50)
    finally:
        pool.close()
    assert rate == wins / 6 and wins > 0
    np.testing.assert_array_equal(np.array(pooled.buffers[0]), np.array(reference.buffers[0]))
