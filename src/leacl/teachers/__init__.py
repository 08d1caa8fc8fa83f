"""Plug-and-play automatic curriculum teachers (numpy only, no RL-library imports).

>>> from leacl.teachers import Dim, TaskSpace, make
>>> space = TaskSpace([Dim("gap", 0.0, 0.3, easy="low")], ladder=[[0.0], [0.1], [0.3]])
>>> teacher = make("ladder-adr", space, seed=0)
>>> task = teacher.sample()
>>> teacher.update(task.id, ret=1.0, success=True)

``available()`` lists the registered names; docs/teachers.md explains each algorithm and how to
add one (subclass :class:`Teacher`, then add the class to ``_REGISTRY``).
"""

from __future__ import annotations

from typing import Any

from leacl.teachers.adr import ADRTeacher
from leacl.teachers.alp_gmm import ALPGMMTeacher
from leacl.teachers.base import Task, Teacher
from leacl.teachers.covar_gmm import CovarGMMTeacher
from leacl.teachers.errors import MissingRequirementError, StateError, TaskIdError, TeacherError
from leacl.teachers.goal_gan import GoalGANTeacher
from leacl.teachers.ladder_adr import LadderADRTeacher
from leacl.teachers.plr import PLRTeacher
from leacl.teachers.random import RandomTeacher
from leacl.teachers.riac import RIACTeacher
from leacl.teachers.service import TeacherService
from leacl.teachers.setter_solver import SetterSolverTeacher
from leacl.teachers.space import Dim, TaskSpace
from leacl.teachers.spdl import SPDLTeacher

_REGISTRY: dict[str, type[Teacher]] = {
    cls.name: cls for cls in (RandomTeacher, ADRTeacher, LadderADRTeacher, ALPGMMTeacher,
                              CovarGMMTeacher, RIACTeacher, SPDLTeacher, PLRTeacher,
                              GoalGANTeacher, SetterSolverTeacher)
}


def available() -> dict[str, str]:
    """Registered teacher names with their one-line descriptions."""
    return {name: cls.description for name, cls in _REGISTRY.items()}


def teacher_class(name: str) -> type[Teacher]:
    """The class registered under ``name``; unknown names list the valid ones."""
    try:
        return _REGISTRY[name]
    except KeyError:
        raise ValueError(f"unknown teacher {name!r}; available: {sorted(_REGISTRY)}") from None


def make(name: str, space: TaskSpace, **hyperparameters: Any) -> Teacher:
    """Build the teacher registered under ``name`` (``seed``, ``signal``, ``return_range`` and
    the algorithm's own hyperparameters go in ``hyperparameters``)."""
    cls = teacher_class(name)
    try:
        return cls(space, **hyperparameters)
    except TypeError as exc:  # an unknown or missing hyperparameter
        raise ValueError(f"teacher {name!r}: {exc}") from None


__all__ = ["ADRTeacher", "ALPGMMTeacher", "CovarGMMTeacher", "Dim", "GoalGANTeacher",
           "LadderADRTeacher", "MissingRequirementError", "PLRTeacher", "RIACTeacher",
           "RandomTeacher", "SPDLTeacher", "SetterSolverTeacher", "StateError", "Task",
           "TaskIdError", "TaskSpace", "Teacher", "TeacherError", "TeacherService", "available",
           "make", "teacher_class"]
