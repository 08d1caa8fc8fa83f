"""Uniform task sampling: the baseline every curriculum must beat (TMA ``random_teacher.py``)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Literal

import numpy as np

from leacl.teachers.base import Task, Teacher
from leacl.teachers.space import TaskSpace


class RandomTeacher(Teacher):
    """Uniform over the unit cube, or uniform over the ladder's rungs.

    It ignores feedback, which is what makes it the control condition: any teacher whose
    results do not beat it on the same seeds has not earned its complexity.

    :param over: ``"space"`` (default) samples [0, 1]^d uniformly (hence the parameter box, and
        every int/categorical value equally); ``"ladder"`` picks one of the D rungs uniformly,
        the "LEACL w/o ACL" style of training on all LLM-proposed difficulties at once.
    """

    name = "random"
    description = "Uniform over the task space, or over the ladder rungs (over='ladder')."

    def __init__(self, space: TaskSpace, *, over: Literal["space", "ladder"] = "space",
                 **kwargs: Any) -> None:
        if over not in ("space", "ladder"):
            raise ValueError(f"random: over must be 'space' or 'ladder', got {over!r}")
        self.over = over
        super().__init__(space, **kwargs)
        self.config = {"over": over}

    def requirements(self) -> tuple[str, ...]:
        return ("ladder",) if self.over == "ladder" else ()

    def _propose(self) -> tuple[np.ndarray, dict[str, Any]]:
        if self.over == "ladder":
            assert self.space.ladder_unit is not None  # checked at construction
            rung = int(self._rng.integers(len(self.space.ladder_unit)))
            return self.space.ladder_unit[rung].copy(), {"rung": rung}
        return self._rng.random(self.space.ndim), {}

    def _observe(self, task: Task, performance: float) -> None:
        """Feedback does not change a uniform distribution."""

    def _algo_state(self) -> dict[str, Any]:
        return {}

    def _load_algo_state(self, state: Mapping[str, Any]) -> None:
        """Nothing beyond the base state (RNG, ids, pending tasks)."""
