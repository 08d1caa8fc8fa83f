"""The PPO learner takes its settings from the run's TrainConfig."""

from __future__ import annotations

import math

import gymnasium as gym
import pytest
import torch
from stable_baselines3.common.vec_env import DummyVecEnv

from leacl.train.config import TrainConfig
from leacl.train.ppo import new_ppo


@pytest.mark.parametrize("log_std_init", [0.0, -1.0])
def test_initial_action_std_follows_log_std_init(log_std_init):
    config = TrainConfig(plan="unused", out="unused", envs=1, log_std_init=log_std_init,
                         net_arch=[8])
    env = DummyVecEnv([lambda: gym.make("Pendulum-v1")])
    try:
        model = new_ppo(config, env, None)
        std = model.policy.log_std.detach().exp()
        assert torch.allclose(std, torch.full_like(std, math.exp(log_std_init)))
        assert [m.out_features for m in model.policy.mlp_extractor.policy_net
                if isinstance(m, torch.nn.Linear)] == [8]
    finally:
        env.close()


def test_log_std_init_must_be_finite():
    with pytest.raises(ValueError, match="log_std_init must be a finite number"):
        TrainConfig(plan="unused", out="unused", log_std_init=float("nan"))
