"""The PPO learner: Stable-Baselines3's PPO, built and loaded with the paper's settings.

The algorithm is SB3's, unchanged. Two settings only make it cheaper on a CPU:
- Adam runs as torch's fused kernel where the installed torch has it on CPU (>= 2.4), else its
  multi-tensor ``foreach`` form: the same update rule in fewer, larger operations.
- :func:`fast_distributions` turns off ``torch.distributions`` argument validation (a check of
  every Gaussian's parameters each time SB3 builds one, per rollout step and per minibatch) while
  training and evaluating run.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import torch
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import VecEnv

from leacl.train.config import TrainConfig


def adam_kwargs() -> dict[str, bool]:
    """The fastest exact Adam variant the installed torch offers on CPU."""
    major, minor = (int(x) for x in torch.__version__.split(".")[:2])
    return {"fused": True} if (major, minor) >= (2, 4) else {"foreach": True}


def new_ppo(config: TrainConfig, env: VecEnv, tensorboard_dir: Path | None) -> PPO:
    """A fresh PPO for ``config`` (lr, n_steps, minibatch, net_arch, log_std_init, seed,
    device)."""
    return PPO(
        "MlpPolicy", env, learning_rate=config.learning_rate, n_steps=config.n_steps,
        batch_size=config.batch_size, seed=config.seed, device=config.device, verbose=0,
        tensorboard_log=str(tensorboard_dir) if tensorboard_dir is not None else None,
        policy_kwargs={"net_arch": {"pi": list(config.net_arch), "vf": list(config.net_arch)},
                       "log_std_init": config.log_std_init, "optimizer_kwargs": adam_kwargs()},
    )


def load_ppo(path: Path, env: VecEnv | None, device: str,
             tensorboard_dir: Path | None = None) -> PPO:
    """A saved PPO (model.zip), attached to ``env`` when given; with ``tensorboard_dir`` it
    logs there (a saved model remembers the directory of the run it came from)."""
    if tensorboard_dir is None:
        return PPO.load(path, env=env, device=device)
    return PPO.load(path, env=env, device=device, tensorboard_log=str(tensorboard_dir))


@contextmanager
def fast_distributions() -> Iterator[None]:
    """Skip ``torch.distributions`` argument validation inside the block (restored after)."""
    previous: Any = torch.distributions.Distribution._validate_args
    torch.distributions.Distribution.set_default_validate_args(False)
    try:
        yield
    finally:
        torch.distributions.Distribution.set_default_validate_args(previous)
