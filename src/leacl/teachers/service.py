"""A thread-safe front for one teacher shared by parallel environment workers.

The trainer runs its environments' curriculum calls on several threads (a VecEnv wrapper asks
for a task at each reset and reports at each episode end). Teachers are plain single-threaded
objects, so :class:`TeacherService` serialises every call behind one lock; a teacher update is
microseconds, far below an episode, so the lock is never the bottleneck.

Unlike Syllabus's shared task queue, a task is handed to the environment that asked for it and
remembered per ``env_id``: if an environment asks again before reporting (its episode was cut
short, e.g. by a manual reset), the abandoned task is cancelled rather than left pending
forever, and the ``service/abandoned`` metric counts it.
"""

from __future__ import annotations

import threading
from collections.abc import Hashable, Mapping
from typing import Any

from leacl.teachers.base import Task, Teacher


class TeacherService:
    """Serialises ``request``/``report`` calls from many threads onto one teacher."""

    def __init__(self, teacher: Teacher) -> None:
        self.teacher = teacher
        self._lock = threading.Lock()
        self._by_env: dict[Hashable, int] = {}
        self._abandoned = 0

    def request(self, env_id: Hashable) -> Task:
        """Draw a task for environment ``env_id``, cancelling its unreported previous task."""
        with self._lock:
            previous = self._by_env.pop(env_id, None)
            if previous is not None and self.teacher.is_pending(previous):
                self.teacher.cancel(previous)
                self._abandoned += 1
            task = self.teacher.sample()
            self._by_env[env_id] = task.id
            return task

    def report(self, task_id: int | Task, ret: float, success: bool | None = None) -> None:
        """Feed back one finished episode; errors are the teacher's (e.g. ``TaskIdError``).

        Report before requesting the environment's next task: a request first would treat the
        finished task as abandoned.
        """
        with self._lock:
            self.teacher.update(task_id, ret, success)

    def metrics(self) -> dict[str, float]:
        """The teacher's metrics plus ``service/abandoned``, read consistently."""
        with self._lock:
            out = self.teacher.metrics()
            out["service/abandoned"] = float(self._abandoned)
            return out

    def state_dict(self) -> dict[str, Any]:
        """The teacher's state, taken between two calls (never mid-update)."""
        with self._lock:
            return self.teacher.state_dict()

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        """Restore the teacher; environment assignments start afresh."""
        with self._lock:
            self.teacher.load_state_dict(state)
            self._by_env.clear()
