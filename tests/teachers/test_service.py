"""The thread-safe service: no update lost under concurrent request/report."""

from __future__ import annotations

import threading

import pytest
from teacher_toys import toy_space

from leacl.teachers import TaskIdError, TeacherService, make


@pytest.mark.parametrize("name", ["ladder-adr", "alp-gmm"])
def test_two_threads_lose_no_update(name: str) -> None:
    service = TeacherService(make(name, toy_space(), seed=0))
    per_thread = 10_000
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
    metrics = service.metrics()
    assert metrics["teacher/updates"] == 2 * per_thread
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
