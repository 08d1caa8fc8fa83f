"""What GoalGAN and Setter-Solver share: a window of recent reports, a network fit every
``update_every`` reports, and tasks around the easy point until the first fit.

Subclasses set ``config`` with ``update_every``, ``window`` and ``init_std`` and implement
``_generate`` (a task from the fitted networks), ``_fit`` (train on the window; False when there
was nothing to learn from, so the teacher keeps its initial tasks) and the ``_model_state``
pair (the networks' weights).
"""

from __future__ import annotations

from abc import abstractmethod
from collections.abc import Mapping
from typing import Any

import numpy as np

from leacl.teachers.base import Task, Teacher


class GenerativeTeacher(Teacher):
    """Base of the teachers that learn a task generator from their recent reports."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self._tasks: list[list[float]] = []
        self._perf: list[float] = []
        self._since_fit = 0
        self._fits = 0

    @property
    def fitted(self) -> bool:
        """Whether the networks have been fitted at least once (until then: initial tasks)."""
        return self._fits > 0

    def window(self) -> tuple[np.ndarray, np.ndarray]:
        """The recent tasks (unit points, one per row) and their performances in [0, 1]."""
        return np.asarray(self._tasks), np.asarray(self._perf)

    def _propose(self) -> tuple[np.ndarray, dict[str, Any]]:
        if self.fitted:
            return self._generate()
        if self.space.initial_unit is None:
            return self._rng.random(self.space.ndim), {"source": "uniform"}
        noise = self.config["init_std"] * self._rng.standard_normal(self.space.ndim)
        return np.clip(self.space.initial_unit + noise, 0.0, 1.0), {"source": "initial"}

    def _observe(self, task: Task, performance: float) -> None:
        self._tasks.append(task.unit.tolist())
        self._perf.append(min(max(float(performance), 0.0), 1.0))
        window = self.config["window"]
        if len(self._tasks) > window:
            del self._tasks[:-window], self._perf[:-window]
        self._since_fit += 1
        if self._since_fit >= self.config["update_every"]:
            self._since_fit = 0
            self._fits += bool(self._fit())

    @abstractmethod
    def _generate(self) -> tuple[np.ndarray, dict[str, Any]]:
        """A task from the fitted networks (unit point, meta)."""

    @abstractmethod
    def _fit(self) -> bool:
        """Train on :meth:`window`; False if there was nothing to learn from."""

    @abstractmethod
    def _model_state(self) -> dict[str, Any]:
        """The networks' weights and statistics, JSON-able."""

    @abstractmethod
    def _load_model_state(self, state: Mapping[str, Any]) -> None:
        """Inverse of :meth:`_model_state`."""

    def _algo_state(self) -> dict[str, Any]:
        return {"tasks": self._tasks, "performance": self._perf, "since_fit": self._since_fit,
                "fits": self._fits, "model": self._model_state()}

    def _load_algo_state(self, state: Mapping[str, Any]) -> None:
        self._tasks = [list(t) for t in state["tasks"]]
        self._perf = [float(p) for p in state["performance"]]
        self._since_fit = int(state["since_fit"])
        self._fits = int(state["fits"])
        self._load_model_state(state["model"])
