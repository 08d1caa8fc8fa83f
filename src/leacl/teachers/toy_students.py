"""Synthetic students and a toy task space for judging teachers without a simulator.

A `BandStudent` masters every task up to its level and learns only where it practises (the
edge of its competence), so a teacher is better than uniform sampling exactly when it sends
the student there. Used by the teacher tests and `benchmarks/teacher_comparison.py`
(docs/teachers.md, "Comparison").
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from leacl.teachers import Dim, Task, TaskSpace, Teacher


def toy_space(ladder: bool = True) -> TaskSpace:
    """Two float dimensions, both easy at the low end, with a 5-rung diagonal ladder."""
    dims = [Dim("gap", 0.0, 0.4, easy="low"), Dim("tilt", -1.0, 1.0, easy="high")]
    rungs = [{"gap": 0.1 * k, "tilt": 1.0 - 0.5 * k} for k in range(5)] if ladder else None
    return TaskSpace(dims, ladder=rungs)


def first_dim(unit: np.ndarray) -> float:
    """Difficulty = the first unit coordinate; the second dimension is a distractor."""
    return float(unit[0])


def mean_dim(unit: np.ndarray) -> float:
    """Difficulty = mean unit coordinate, i.e. position along the toy ladder's diagonal."""
    return float(np.mean(unit))


class BandStudent:
    """A learner that masters everything up to ``level`` and nothing beyond ``level + band``.

    Success probability at difficulty ``x`` is 1 for ``x <= level``, falls linearly to 0 at
    ``level + band``, and is 0 beyond. Practising inside the band (the edge of competence)
    raises ``level`` by ``rate``: progress happens only where the teacher sends it.
    """

    def __init__(self, seed: int, *, level: float = 0.05, band: float = 0.1, rate: float = 0.004,
                 difficulty: Callable[[np.ndarray], float] = first_dim,
                 mode: str = "learn") -> None:
        self.rng = np.random.default_rng(seed)
        self.level, self.band, self.rate = level, band, rate
        self.difficulty = difficulty
        self.mode = mode  # "learn", "always" (always succeeds) or "never" (always fails)

    def p_success(self, unit: np.ndarray) -> float:
        if self.mode != "learn":
            return 1.0 if self.mode == "always" else 0.0
        x = self.difficulty(unit)
        return float(np.clip((self.level + self.band - x) / self.band, 0.0, 1.0))

    def in_band(self, unit: np.ndarray) -> bool:
        return self.level < self.difficulty(unit) <= self.level + self.band

    def episode(self, task: Task) -> tuple[float, bool]:
        """One episode: (return, success). The return is the success probability plus a little
        noise, a stand-in for a shaped return that varies smoothly with competence."""
        p = self.p_success(task.unit)
        success = bool(self.rng.random() < p)
        ret = p + 0.02 * float(self.rng.standard_normal())
        if self.mode == "learn" and self.in_band(task.unit):
            self.level = min(self.level + self.rate, 1.0)
        return ret, success


def train(teacher: Teacher, student: BandStudent, episodes: int,
          warmup: int = 0, *, sparse: bool = False, curve_every: int = 0) -> dict[str, Any]:
    """Run the teacher-student loop for ``warmup + episodes`` episodes.

    With ``sparse`` the return is the success flag (a sparse-reward episode). A teacher that
    needs value estimates gets the student's true success probability before the episode
    (a perfect critic). Returns, over the last ``episodes``, the share of tasks in the
    student's learning band (``band``), the share of hopeless ones (success probability 0,
    ``hopeless``), the student's final ``level`` and, with ``curve_every``, its level after
    every ``curve_every`` episodes (``curve``).
    """
    in_band = hopeless = 0
    curve: list[float] = []
    for i in range(warmup + episodes):
        task = teacher.sample()
        if i >= warmup:
            in_band += student.in_band(task.unit)
            hopeless += student.p_success(task.unit) == 0.0
        value = student.p_success(task.unit)
        ret, success = student.episode(task)
        teacher.update(task.id, float(success) if sparse else ret, success,
                       value=value if teacher.needs_value else None)
        if curve_every and (i + 1) % curve_every == 0:
            curve.append(student.level)
    return {"band": in_band / episodes, "hopeless": hopeless / episodes,
            "level": student.level, "curve": curve}
