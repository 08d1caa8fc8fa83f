"""Ladder ADR, leacl's default teacher: ADR along the LLM's difficulty-ordered ladder.

The LEACL paper's difficulty measure is a sequence of D parameter vectors ordered from easiest
to the real target (paper, section "Difficulty measure"). Instead of growing a box per
dimension, Ladder ADR grows a single scalar *frontier* ``f`` on the ladder, ``f`` in
``[0, D-1]``, where position ``s`` means linear interpolation (in unit coordinates) between rung
``floor(s)`` and the next one. This keeps every task on the path the LLM declared sensible;
a box around the rungs would mix parameter combinations nobody vouched for.

* with probability ``boundary_prob`` the task is the frontier itself (a boundary evaluation);
  otherwise the position is uniform over the unlocked part ``[0, f]``, which keeps rehearsing
  earlier rungs and so guards against forgetting;
* boundary results go to one queue; when it holds ``queue_len`` results their mean moves the
  frontier up by ``step_size`` if it is at least ``high_threshold``, down if it is at most
  ``low_threshold`` (never below rung 0, the initial range), as in ADR (see ``adr.py``);
* results that return after the frontier moved are stale and dropped;
* :attr:`mastered` says the frontier reached the target rung *and* the last boundary queue
  completed there had a mean of at least ``high_threshold``: the signal to move on to the
  next subtask.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from leacl.teachers.adr import check_adr_hyperparameters
from leacl.teachers.base import Task, Teacher
from leacl.teachers.space import TaskSpace


class LadderADRTeacher(Teacher):
    """ADR with a scalar frontier on the difficulty ladder.

    :param step_size: frontier move per decision, in rungs. Default 0.25 (leacl choice): a rung
        is unlocked after four successful queues, so interpolated tasks bridge large rung gaps.
    :param boundary_prob: probability of evaluating the frontier. Default 0.5 (TMA ADR Class).
    :param queue_len: boundary results per decision. Default 20 (see ``ADRTeacher``).
    :param low_threshold: retreat at or below this mean performance. Default 0.2 (leacl choice).
    :param high_threshold: advance at or above it. Default 0.7 (LIBERO+ stage scheduler).
    """

    name = "ladder-adr"
    description = "leacl default: ADR on a scalar frontier along the difficulty ladder " \
                  "(easy -> target)."
    requires = ("ladder", "success|return_range")
    default_signal = "success"

    def __init__(self, space: TaskSpace, *, step_size: float = 0.25, boundary_prob: float = 0.5,
                 queue_len: int = 20, low_threshold: float = 0.2, high_threshold: float = 0.7,
                 **kwargs: Any) -> None:
        super().__init__(space, **kwargs)
        assert space.ladder is not None  # checked by the base class
        self._top = float(len(space.ladder) - 1)
        check_adr_hyperparameters(self.name, step_size, boundary_prob, queue_len, low_threshold,
                                  high_threshold, max_step=self._top)
        self.config = {"step_size": step_size, "boundary_prob": boundary_prob,
                       "queue_len": int(queue_len), "low_threshold": low_threshold,
                       "high_threshold": high_threshold}
        self._frontier = 0.0
        self._queue: list[float] = []
        self._epoch = 0
        self._stale = 0
        self._last_mean: float | None = None
        self._final_mean: float | None = None  # last queue mean completed at the target rung

    @property
    def frontier(self) -> float:
        """Unlocked ladder position in [0, D-1]."""
        return self._frontier

    @property
    def mastered(self) -> bool:
        """Frontier on the target rung and the last boundary queue there >= high_threshold."""
        return (self._frontier >= self._top and self._final_mean is not None
                and self._final_mean >= self.config["high_threshold"])

    @property
    def target_reached(self) -> bool:
        """Alias of :attr:`mastered`, phrased for the subtask-chaining loop."""
        return self.mastered

    def _propose(self) -> tuple[np.ndarray, dict[str, Any]]:
        if self._rng.random() < self.config["boundary_prob"]:
            position = self._frontier
            meta: dict[str, Any] = {"position": position, "boundary": True,
                                    "epoch": self._epoch}
        else:
            position = float(self._rng.random()) * self._frontier
            meta = {"position": position}
        return self.space.ladder_point(position), meta

    def _observe(self, task: Task, performance: float) -> None:
        if not task.meta.get("boundary"):
            return
        if task.meta["epoch"] != self._epoch:
            self._stale += 1
            return
        self._queue.append(performance)
        if len(self._queue) < self.config["queue_len"]:
            return
        mean = sum(self._queue) / len(self._queue)
        self._queue.clear()
        self._last_mean = mean
        old = self._frontier
        if mean >= self.config["high_threshold"]:
            self._frontier = min(old + self.config["step_size"], self._top)
        elif mean <= self.config["low_threshold"]:
            self._frontier = max(old - self.config["step_size"], 0.0)
        if self._frontier != old:
            self._epoch += 1
            self._final_mean = None
        elif self._frontier >= self._top:
            self._final_mean = mean

    def _metrics(self) -> dict[str, float]:
        out = {"ladder_adr/frontier": self._frontier,
               "ladder_adr/frontier_fraction": self._frontier / self._top,
               "ladder_adr/mastered": float(self.mastered),
               "ladder_adr/stale": float(self._stale)}
        if self._last_mean is not None:
            out["ladder_adr/boundary_performance"] = self._last_mean
        return out

    def _algo_state(self) -> dict[str, Any]:
        return {"frontier": self._frontier, "queue": list(self._queue), "epoch": self._epoch,
                "stale": self._stale, "last_mean": self._last_mean,
                "final_mean": self._final_mean}

    def _load_algo_state(self, state: Mapping[str, Any]) -> None:
        self._frontier = float(state["frontier"])
        self._queue = [float(v) for v in state["queue"]]
        self._epoch = int(state["epoch"])
        self._stale = int(state["stale"])
        self._last_mean = state["last_mean"]
        self._final_mean = state["final_mean"]
