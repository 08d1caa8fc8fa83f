"""Prioritized Level Replay (PLR; Jiang, Grefenstette & Rocktäschel, ICML 2021) on a
continuous task space.

A *level* is a point of the unit cube. With probability ``replay_prob`` (once ``min_levels``
levels have been scored) the teacher replays a seen level, drawn from

    P = (1 - staleness_coef) * P_score + staleness_coef * P_staleness,
    P_score(i) ∝ (1 / rank(score_i)) ** (1 / temperature),
    P_staleness(i) ∝ episodes_so_far - last_drawn_i,

otherwise it draws a new level uniformly from the cube. A level's score is the L1 value loss
at its start, |return - V(s_0)|, averaged into the old score with weight ``alpha`` (1: the
latest episode's score, as in PLR). With sparse 0/1 returns its expectation is 2 p (1 - p) for
a critic that predicts the success rate p: the levels the learner solves about half of the
time score highest. The level buffer holds ``buffer_size`` levels; a new level replaces the
lowest-scoring one when it is full. docs/teachers.md, "PLR", says why this is not Syllabus's.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from leacl.teachers.base import Task, Teacher
from leacl.teachers.space import TaskSpace


class PLRTeacher(Teacher):
    """Replays the seen levels with the largest value loss; needs value estimates.

    :param buffer_size: levels kept.
    :param replay_prob: probability of replaying a seen level rather than drawing a new one.
    :param min_levels: scored levels needed before replaying starts.
    :param temperature: rank-prioritisation temperature beta (PLR: 0.1).
    :param staleness_coef: weight rho of the staleness distribution (PLR: 0.1).
    :param alpha: weight of the newest score in a level's running score (PLR: 1.0).
    """

    name = "plr"
    description = ("Prioritized Level Replay: replays seen tasks with the largest value loss "
                   "|return - V(s0)|, new ones uniform (Jiang et al. 2021).")
    requires = ("value",)

    def __init__(self, space: TaskSpace, *, buffer_size: int = 200, replay_prob: float = 0.5,
                 min_levels: int = 20, temperature: float = 0.1, staleness_coef: float = 0.1,
                 alpha: float = 1.0, **kwargs: Any) -> None:
        if buffer_size < 1 or min_levels < 1:
            raise ValueError(f"plr: buffer_size and min_levels must be >= 1, got "
                             f"{buffer_size}, {min_levels}")
        for key, value in (("replay_prob", replay_prob), ("staleness_coef", staleness_coef)):
            if not 0.0 <= value <= 1.0:
                raise ValueError(f"plr: {key} must be in [0, 1], got {value}")
        if not temperature > 0.0 or not 0.0 < alpha <= 1.0:
            raise ValueError(f"plr: temperature must be > 0 and alpha in (0, 1], got "
                             f"{temperature}, {alpha}")
        super().__init__(space, **kwargs)
        self.config = {"buffer_size": buffer_size, "replay_prob": replay_prob,
                       "min_levels": min_levels, "temperature": temperature,
                       "staleness_coef": staleness_coef, "alpha": alpha}
        self.levels: list[list[float]] = []
        self.scores: list[float] = []
        self.last_drawn: list[int] = []
        self._draws = 0
        self._replays = 0

    def replay_distribution(self) -> np.ndarray:
        """P over the buffer's levels (score rank mixed with staleness)."""
        cfg = self.config
        scores = np.asarray(self.scores)
        ranks = np.empty(len(scores))
        ranks[np.argsort(-scores, kind="stable")] = np.arange(1, len(scores) + 1)
        by_score = (1.0 / ranks) ** (1.0 / cfg["temperature"])
        by_score /= by_score.sum()
        stale = self._draws - np.asarray(self.last_drawn, dtype=float)
        by_staleness = stale / stale.sum() if stale.sum() > 0 else np.full(len(stale),
                                                                            1.0 / len(stale))
        rho = cfg["staleness_coef"]
        return (1.0 - rho) * by_score + rho * by_staleness

    def _propose(self) -> tuple[np.ndarray, dict[str, Any]]:
        self._draws += 1
        cfg = self.config
        if len(self.levels) >= cfg["min_levels"] and self._rng.random() < cfg["replay_prob"]:
            index = int(self._rng.choice(len(self.levels), p=self.replay_distribution()))
            self.last_drawn[index] = self._draws
            self._replays += 1
            return np.array(self.levels[index]), {"replay": True}
        return self._rng.random(self.space.ndim), {"replay": False}

    def _observe(self, task: Task, performance: float) -> None:
        score = abs(performance - self.last_value)
        point = task.unit.tolist()
        try:
            index = self.levels.index(point)
        except ValueError:
            index = -1
        if index >= 0:
            alpha = self.config["alpha"]
            self.scores[index] = (1.0 - alpha) * self.scores[index] + alpha * score
            return
        if len(self.levels) < self.config["buffer_size"]:
            self.levels.append(point)
            self.scores.append(score)
            self.last_drawn.append(self._draws)
            return
        lowest = int(np.argmin(self.scores))
        if score > self.scores[lowest]:
            self.levels[lowest], self.scores[lowest] = point, score
            self.last_drawn[lowest] = self._draws

    def _metrics(self) -> dict[str, float]:
        return {"plr/levels": float(len(self.levels)),
                "plr/replay_share": self._replays / max(self._draws, 1),
                "plr/mean_score": float(np.mean(self.scores)) if self.scores else 0.0}

    def _algo_state(self) -> dict[str, Any]:
        return {"levels": self.levels, "scores": self.scores, "last_drawn": self.last_drawn,
                "draws": self._draws, "replays": self._replays}

    def _load_algo_state(self, state: Mapping[str, Any]) -> None:
        self.levels = [list(level) for level in state["levels"]]
        self.scores = [float(s) for s in state["scores"]]
        self.last_drawn = [int(d) for d in state["last_drawn"]]
        self._draws = int(state["draws"])
        self._replays = int(state["replays"])
