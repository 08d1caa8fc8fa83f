"""The thread-safe service: no update lost under concurrent request/report."""

from __future__ import annotations

import threading
import time

import pytest

from leacl.teachers import RandomTeacher, Task, TaskIdError, Teacher, TeacherService, make
from leacl.teachers.toy_students import toy_space


class RacyTeacher(RandomTeacher):
    """Counts updates with a read-modify-write that yields the GIL in the middle.

    Real teachers' critical sections are short enough that CPython rarely switches threads
    inside them, so a missing lock would pass unnoticed; this one loses counts without it.
    """

    name = "racy"

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.count = 0

    def _observe(self, task: Task, performance: float) -> None:
        seen = self.count
        time.sleep(0)
        self.count = seen + 1


def hammer(service: TeacherService, per_thread: int) -> None:
    """Two threads, each ``per_thread`` request/report pairs; re-raises worker errors."""
    errors: list[BaseException] = []
    start = threading.Barrier(2)

    def worker(env_id: int) -> None:
        try:
            start.wait()
            for i in range(per_thread):
                task = service.request(env_id)
                service.report(task.id, float(i % 2), bool(i % 2))
        except BaseException as err:  # surfaced below; a thread cannot fail the test itself
            errors.append(err)

    threads = [threading.Thread(target=worker, args=(env,)) for env in range(2)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert not errors


def test_the_lock_makes_racy_updates_exact() -> None:
    teacher = RacyTeacher(toy_space(), seed=0)
    hammer(TeacherService(teacher), 10_000)
    assert teacher.count == 20_000


@pytest.mark.parametrize("name", ["ladder-adr", "alp-gmm"])
def test_two_threads_lose_no_update(name: str) -> None:
    teacher: Teacher = make(name, toy_space(), seed=0)
    service = TeacherService(teacher)
    hammer(service, 10_000)
    metrics = service.metrics()
    assert teacher.n_updates == metrics["teacher/updates"] == 20_000
    assert metrics["teacher/pending"] == 0.0
    assert metrics["service/abandoned"] == 0.0


def test_a_new_request_cancels_the_envs_unreported_task() -> None:
    service = TeacherService(make("random", toy_space(), seed=0))
    first = service.request("env-0")
    other = service.request("env-1")
    second = service.request("env-0")  # env-0's episode was cut short
    assert service.metrics()["service/abandoned"] == 1.0
    with pytest.raises(TaskIdError):
        service.report(first.id, 1.0, True)
    service.report(second.id, 1.0, True)
    service.report(other.id, 1.0, True)
    assert service.metrics()["teacher/updates"] == 2.0


def test_state_round_trip_through_the_service() -> None:
    service = TeacherService(make("adr", toy_space(), seed=0))
    service.report(service.request(0).id, 1.0, True)
    state = service.state_dict()
    restored = TeacherService(make("adr", toy_space(), seed=5))
    restored.load_state_dict(state)
    assert restored.request(0).unit.tolist() == service.request(0).unit.tolist()
