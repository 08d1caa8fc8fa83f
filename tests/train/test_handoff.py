"""Hand-off value: a replayed success of subtask k earns w · V(end state as a start of k+1)."""

from __future__ import annotations

import numpy as np
import pytest
from gymnasium import spaces
from stable_baselines3.common.vec_env import VecEnv

from leacl.plan import builtin_plan_for, load_plan
from leacl.train.config import TrainConfig
from leacl.train.curriculum import Curriculum
from leacl.train.stages import stages_for
from leacl.train.vec import CurriculumVecEnv

BOWL = "libero_90/KITCHEN_SCENE7_put_the_white_bowl_on_the_plate.bddl"
N = 4


class ScriptedVecEnv(VecEnv):
    """Returns the queued (obs, rewards, dones, infos) of each step; records queued episodes."""

    def __init__(self, obs_dim: int):
        box = spaces.Box(-np.inf, np.inf, (obs_dim,), np.float32)
        super().__init__(N, box, spaces.Box(-1, 1, (7,), np.float32))
        self.obs_dim, self.next_step = obs_dim, None

    def reset(self):
        return np.zeros((N, self.obs_dim), np.float32)

    def step_async(self, actions):
        pass

    def step_wait(self):
        return self.next_step

    def env_method(self, *args, indices=None, **kwargs):
        return [None] * N

    def close(self):
        pass

    def get_attr(self, name, indices=None):
        return [None] * N

    def set_attr(self, name, value, indices=None):
        pass

    def env_is_wrapped(self, wrapper_class, indices=None):
        return [False] * N


@pytest.fixture()
def lifting():
    """The bowl plan's curriculum while its third subtask (lift) trains."""
    curriculum = Curriculum(stages_for(load_plan(builtin_plan_for(BOWL)), "leacl"),
                            teacher="ladder-adr", teacher_hp={"queue_len": 4}, seed=0,
                            replay_fraction=0.1, start_buffer=10)
    curriculum.stage = 2
    return curriculum


def _step(curriculum, weight, value):
    dim = 10 + curriculum.encoder.dim
    venv = ScriptedVecEnv(dim)
    asked: list[np.ndarray] = []

    def value_fn(obs):
        asked.append(obs.copy())
        return np.full(len(obs), value)

    cvenv = CurriculumVecEnv(venv, curriculum, handoff_weight=weight)
    cvenv.value_fn = value_fn
    cvenv.reset()
    end = np.arange(dim, dtype=np.float32)
    infos = [
        {"stage": 1, "is_success": True, "terminal_observation": end},   # grasp replay, success
        {"stage": 1, "is_success": False, "terminal_observation": end},  # grasp replay, failure
        {"stage": 2, "is_success": True, "terminal_observation": end},   # lift itself, success
        {},                                                              # still running
    ]
    venv.next_step = (np.zeros((N, dim), np.float32), np.array([1, 0, 1, 0], np.float32),
                      np.array([True, True, True, False]), infos)
    _, rewards, _, _ = cvenv.step_wait()
    return rewards, asked, end


def test_a_replayed_success_earns_the_next_subtasks_value_of_its_end(lifting):
    rewards, asked, end = _step(lifting, 0.5, 0.6)
    np.testing.assert_allclose(rewards, [1.3, 0.0, 1.0, 0.0], rtol=1e-6)
    (batch,) = asked
    assert batch.shape[0] == 1  # only the replayed success is valued
    dim = lifting.encoder.dim
    lift_target = lifting.encoder.encode(2, lifting.stages[2].subtask.target_params)
    np.testing.assert_array_equal(batch[0, -dim:], lift_target)   # conditioned on the lift
    np.testing.assert_array_equal(batch[0, :-dim], end[:-dim])    # in the grasp's end state
    # Teachers and records count the success, not the bonus.
    assert lifting.records[1].successes == 1 and lifting.records[2].successes == 1


def test_the_value_is_clipped_to_a_success_and_off_by_default(lifting):
    rewards, _, _ = _step(lifting, 1.0, 1.7)
    np.testing.assert_allclose(rewards, [2.0, 0.0, 1.0, 0.0])
    rewards, asked, _ = _step(lifting, 0.0, 0.6)
    np.testing.assert_allclose(rewards, [1.0, 0.0, 1.0, 0.0])
    assert asked == []


def test_a_negative_weight_is_refused():
    with pytest.raises(ValueError, match="handoff_weight must be >= 0"):
        TrainConfig(plan="p", out="o", handoff_weight=-0.1)
