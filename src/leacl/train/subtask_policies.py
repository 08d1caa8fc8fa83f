"""The policy that acts for each subtask: the live one, or a copy frozen when its stage ended.

With ``freeze_subtasks`` (docs/training.md, "Frozen subtasks") the trainer keeps a copy of the
policy's weights at the moment a subtask's stage ends; the live policy trains on for the
subtasks after it and that subtask is no longer replayed. Chained episodes, the trainer's chain
check and `leacl evaluate` then act for each subtask with its frozen copy, and with the live
policy for subtasks not yet frozen. Which subtask an observation is for is read from its goal
slot, the last ``GoalEncoder.dim`` entries: ``[one-hot subtask, parameters]``.

Frozen weights are stored as ``subtask_<k>.pt`` (the policy's ``state_dict``) next to the
live model, in every checkpoint folder and in ``final/``; the folder's record (a checkpoint's
``progress.json``, ``final/summary.json``) lists them under ``"frozen"``, so a copy that went
missing is noticed instead of the live policy silently acting for its subtask.
"""

from __future__ import annotations

import copy
import io
import re
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np
import torch

from leacl.fileio import atomic_write_bytes

if TYPE_CHECKING:
    from leacl.train.stages import GoalEncoder

_FILE = re.compile(r"subtask_(\d+)\.pt")


class Predictor(Protocol):
    """Anything that acts like an SB3 policy's ``predict``: (actions, state) for observations."""

    def predict(self, observation: np.ndarray, *, deterministic: bool = ...) -> tuple[Any, Any]:
        ...


class SubtaskPolicies:
    """Acts like an SB3 policy's ``predict`` and dispatches each observation to the policy of
    its subtask: ``frozen[k]`` when subtask k has one, else ``live``.

    :param live: the policy that trains (an SB3 ``BasePolicy``).
    :param frozen: subtask index -> frozen policy of the same architecture.
    :param n_stages: subtasks in the goal encoding's one-hot.
    :param goal_dim: width of the goal slot at the end of the observation.
    """

    def __init__(self, live: Any, frozen: Mapping[int, Any], n_stages: int, goal_dim: int):
        if goal_dim < n_stages:
            raise ValueError(f"goal_dim ({goal_dim}) must be >= n_stages ({n_stages})")
        self.live = live
        self.frozen = dict(frozen)
        self.n_stages = n_stages
        self.goal_dim = goal_dim

    @classmethod
    def for_encoder(cls, live: Any, frozen: Mapping[int, Any], encoder: GoalEncoder
                    ) -> SubtaskPolicies:
        """Dispatch on the goal slot ``encoder`` writes (its subtasks' one-hot first)."""
        return cls(live, frozen, len(encoder.stages), encoder.dim)

    def with_frozen(self, extra: Mapping[int, Any]) -> SubtaskPolicies:
        """A copy in which ``extra`` (subtask index -> policy) acts for those subtasks too."""
        return SubtaskPolicies(self.live, {**self.frozen, **extra}, self.n_stages, self.goal_dim)

    def policy_for(self, k: int) -> Any:
        """The policy that acts for subtask ``k``: its frozen copy, else the live policy."""
        return self.frozen.get(k, self.live)

    def stage_of(self, observations: np.ndarray) -> np.ndarray:
        """The subtask index of an observation (0-D result) or of each row of a batch."""
        start = observations.shape[-1] - self.goal_dim
        return np.argmax(observations[..., start:start + self.n_stages], axis=-1)

    def predict(self, observation: np.ndarray, deterministic: bool = True
                ) -> tuple[np.ndarray, None]:
        """Actions for one observation or a batch, as ``BasePolicy.predict`` returns them."""
        obs = np.asarray(observation, dtype=np.float32)
        if not self.frozen:
            return self.live.predict(obs, deterministic=deterministic)[0], None
        if obs.ndim == 1:
            k = int(self.stage_of(obs))
            return self.policy_for(k).predict(obs, deterministic=deterministic)[0], None
        stages = self.stage_of(obs)
        actions: np.ndarray | None = None
        for k in np.unique(stages):
            rows = stages == k
            act = self.policy_for(int(k)).predict(obs[rows], deterministic=deterministic)[0]
            if actions is None:
                actions = np.zeros((len(obs), *act.shape[1:]), dtype=act.dtype)
            actions[rows] = act
        assert actions is not None
        return actions, None


def frozen_copy(policy: Any) -> Any:
    """A copy of ``policy`` that training of the original does not change, in eval mode,
    without the optimizer (a third of the pickled size, and a frozen copy never steps)."""
    clone = copy.deepcopy(policy, memo={id(policy.optimizer): None})
    clone.set_training_mode(False)
    return clone


def save_frozen(folder: Path, frozen: Mapping[int, Any]) -> None:
    """Make ``folder``'s ``subtask_<k>.pt`` files exactly ``frozen``'s weights: each written
    atomically, any other ``subtask_*.pt`` there removed."""
    for k, policy in frozen.items():
        buffer = io.BytesIO()
        torch.save(policy.state_dict(), buffer)
        atomic_write_bytes(_path(folder, k), buffer.getvalue())
    for path in folder.glob("subtask_*.pt"):
        match = _FILE.fullmatch(path.name)
        if match is not None and int(match.group(1)) not in frozen:
            path.unlink()


def missing_frozen(folder: Path, record: Mapping[str, Any]) -> list[int]:
    """The subtasks whose frozen copy ``record`` (the folder's progress or summary) lists but
    ``folder`` lacks."""
    return [int(k) for k in record.get("frozen", []) if not _path(folder, int(k)).is_file()]


def load_frozen(folder: Path, like: Any, record: Mapping[str, Any]) -> dict[int, Any]:
    """The frozen policies ``record`` lists, from ``folder``, each a copy of ``like`` (the live
    policy, same architecture) with its weights; FileNotFoundError when one is missing."""
    missing = missing_frozen(folder, record)
    if missing:
        raise FileNotFoundError(f"{folder} lacks the frozen policies of subtasks {missing} "
                                "(subtask_<k>.pt) that its record lists")
    frozen: dict[int, Any] = {}
    for k in map(int, record.get("frozen", [])):
        policy = frozen_copy(like)
        policy.load_state_dict(torch.load(_path(folder, k), map_location=policy.device,
                                          weights_only=True))
        frozen[k] = policy
    return frozen


def _path(folder: Path, k: int) -> Path:
    return folder / f"subtask_{k}.pt"
