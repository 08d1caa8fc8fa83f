"""Exceptions raised by teachers, so callers can catch curriculum mistakes precisely."""

from __future__ import annotations


class TeacherError(Exception):
    """Base class of every error a teacher raises on purpose."""


class MissingRequirementError(TeacherError, ValueError):
    """A teacher was built without something it needs (a ladder, an initial point, ...).

    Raised at construction, not hours into training when the missing piece is first used.
    """


class TaskIdError(TeacherError, LookupError):
    """Feedback named a task id the teacher never issued, or one that was already reported.

    Feedback is matched by id, never by parameter values, so this is the only way a report can
    be mismatched; it is loud because a silently dropped or double-counted episode biases the
    curriculum.
    """


class StateError(TeacherError, ValueError):
    """A `state_dict` cannot be loaded: wrong teacher, wrong version or inconsistent content."""
