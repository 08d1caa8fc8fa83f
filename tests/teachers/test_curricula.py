"""Each teacher against synthetic students: assertions a uniform sampler would fail."""

from __future__ import annotations

import numpy as np
import pytest

from leacl.teachers import make
from leacl.teachers.toy_students import BandStudent, mean_dim, toy_space, train


def uniform_baseline(episodes: int, warmup: int, **student) -> dict[str, float]:
    return train(make("random", toy_space(), seed=0), BandStudent(7, **student), episodes, warmup)


# ---------------------------------------------------------------- ADR


def test_adr_expands_to_the_target_for_a_learning_student() -> None:
    teacher = make("adr", toy_space(), seed=0)
    student = BandStudent(1, rate=0.002)
    stats = train(teacher, student, 4000)
    lo, hi = teacher.bounds
    assert hi.tolist() == [1.0, 1.0] and lo.tolist() == [0.0, 0.0]
    assert student.level == 1.0
    # Uniform sampling wastes ~40 % of episodes on hopeless tasks for the same student.
    assert stats["hopeless"] < 0.25 * uniform_baseline(4000, 0, rate=0.002)["hopeless"]


def test_adr_does_not_grow_for_a_failing_student() -> None:
    teacher = make("adr", toy_space(), seed=0)
    train(teacher, BandStudent(1, mode="never"), 2000)
    lo, hi = teacher.bounds
    assert hi.tolist() == [0.0, 0.0]


def test_adr_contracts_back_when_the_student_starts_failing() -> None:
    teacher = make("adr", toy_space(), seed=0)
    train(teacher, BandStudent(1, mode="always"), 1500)
    grown = teacher.bounds[1]
    assert np.all(grown >= 0.5)
    train(teacher, BandStudent(2, mode="never"), 3000)
    assert teacher.bounds[1].tolist() == [0.0, 0.0]  # back to the initial point, not below


def test_adr_boundary_results_from_a_moved_bound_are_stale() -> None:
    teacher = make("adr", toy_space(), seed=0, queue_len=2, boundary_prob=1.0)
    early = teacher.sample_batch(6)  # all evaluate a boundary at the initial point
    by_side = {}
    for task in early:
        by_side.setdefault((task.meta["dim"], task.meta["side"]), []).append(task)
    key, tasks = max(by_side.items(), key=lambda kv: len(kv[1]))
    assert len(tasks) >= 3
    for task in tasks:
        teacher.update(task.id, 1.0, True)
    assert teacher.metrics()["teacher/adr/stale"] == len(tasks) - 2


# ---------------------------------------------------------------- Ladder ADR


def test_ladder_adr_climbs_to_the_target_and_reports_mastery() -> None:
    teacher = make("ladder-adr", toy_space(), seed=0)
    student = BandStudent(1, rate=0.002, difficulty=mean_dim)
    stats = train(teacher, student, 4000)
    assert teacher.frontier == 4.0
    assert teacher.mastered and teacher.target_reached
    assert teacher.metrics()["teacher/ladder_adr/frontier"] == 4.0
    assert stats["hopeless"] < 0.01
    # Every task lies on the ladder's diagonal path.
    task = teacher.sample()
    assert task.unit[0] == pytest.approx(task.unit[1])


def test_ladder_adr_stays_at_the_first_rung_for_a_failing_student() -> None:
    teacher = make("ladder-adr", toy_space(), seed=0)
    train(teacher, BandStudent(1, mode="never", difficulty=mean_dim), 2000)
    assert teacher.frontier == 0.0 and not teacher.mastered
    task = teacher.sample()
    assert task.params == teacher.space.ladder[0]


def test_ladder_adr_contracts_and_loses_mastery_when_the_student_fails() -> None:
    teacher = make("ladder-adr", toy_space(), seed=0)
    train(teacher, BandStudent(1, mode="always", difficulty=mean_dim), 2000)
    assert teacher.mastered
    train(teacher, BandStudent(2, mode="never", difficulty=mean_dim), 200)
    assert teacher.frontier < 4.0 and not teacher.mastered
    train(teacher, BandStudent(2, mode="never", difficulty=mean_dim), 2000)
    assert teacher.frontier == 0.0


def test_ladder_adr_samples_the_unlocked_part_only() -> None:
    teacher = make("ladder-adr", toy_space(), seed=0, queue_len=1, boundary_prob=1.0)
    for _ in range(6):  # six successful boundary decisions: frontier 1.5
        task = teacher.sample()
        teacher.update(task.id, 1.0, True)
    assert teacher.frontier == 1.5
    positions = [teacher.sample().meta["position"] for _ in range(300)]
    assert max(positions) == 1.5 and min(positions) >= 0.0


# ---------------------------------------------------------------- learning-progress teachers

# A slow learner with a narrow band: uniform sampling puts ~10 % of tasks in the band.
SLOW = {"rate": 0.0005, "band": 0.1}


@pytest.mark.parametrize(("name", "factor"), [("alp-gmm", 2.0), ("riac", 1.5)])
def test_progress_teachers_concentrate_on_the_learning_band(name: str, factor: float) -> None:
    uniform = uniform_baseline(2000, 1000, **SLOW)["band"]
    shares = [train(make(name, toy_space(), seed=seed), BandStudent(10 + seed, **SLOW), 2000,
                    warmup=1000)["band"] for seed in range(2)]
    assert min(shares) > factor * uniform, (shares, uniform)


def _moving_progress(name: str, seed: int, phase: int = 1500) -> float:
    """Performance improves over time in region A (x < 0.25) and is flat elsewhere.

    Returns the share of the teacher's tasks that fall in A over the second half of the run.
    """
    teacher = make(name, toy_space(), seed=seed)
    rng = np.random.default_rng(seed + 50)
    in_a = 0
    for episode in range(phase):
        task = teacher.sample()
        a = task.unit[0] < 0.25
        in_a += bool(a and episode >= phase // 2)
        ret = 0.2 + 0.6 * episode / phase if a else 0.5
        teacher.update(task.id, ret + 0.02 * float(rng.standard_normal()))
    return in_a / (phase - phase // 2)


@pytest.mark.parametrize("name", ["covar-gmm", "alp-gmm", "riac"])
def test_teachers_track_the_improving_region(name: str) -> None:
    uniform = _moving_progress("random", 0)
    assert 0.2 < uniform < 0.3
    for seed in range(2):
        assert _moving_progress(name, seed) > 0.5, name


# ---------------------------------------------------------------- SPDL, PLR, GoalGAN, Setter-Solver


@pytest.fixture(autouse=False)
def one_torch_thread():
    """The trainer runs teachers with one torch thread; so do these tests (two would fight
    over the cores with anything else running)."""
    import torch

    before = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(before)


@pytest.mark.parametrize(("name", "factor"), [("spdl", 2.5), ("plr", 3.0), ("goal-gan", 2.5),
                                              ("setter-solver", 2.5)])
def test_new_teachers_beat_uniform_on_a_student_that_learns_where_it_practises(
        name: str, factor: float, one_torch_thread) -> None:
    """Sparse returns; value teachers get the student's true success probability."""
    uniform = train(make("random", toy_space(), seed=0), BandStudent(7, **SLOW), 2000, 1000,
                    sparse=True)
    for seed in range(2):
        stats = train(make(name, toy_space(), seed=seed), BandStudent(10 + seed, **SLOW), 2000,
                      warmup=1000, sparse=True)
        assert stats["band"] > factor * uniform["band"], (name, seed, stats, uniform)
        assert stats["level"] > uniform["level"] + 0.2, (name, seed, stats, uniform)


def test_spdl_moves_to_the_target_for_a_student_that_always_succeeds() -> None:
    teacher = make("spdl", toy_space(), seed=0)
    assert not teacher.target_reached
    train(teacher, BandStudent(1, mode="always"), 6000)
    assert teacher.target_reached
    np.testing.assert_allclose(teacher.mean, [1.0, 1.0], atol=0.1)


def test_spdl_stays_near_the_easy_start_for_a_failing_student() -> None:
    teacher = make("spdl", toy_space(), seed=0)
    train(teacher, BandStudent(1, mode="never"), 2000)
    assert np.all(teacher.mean < 0.3) and not teacher.target_reached


def test_plr_replays_the_levels_with_the_largest_value_loss() -> None:
    teacher = make("plr", toy_space(), seed=0, min_levels=10, replay_prob=1.0)
    for _ in range(10):  # ten levels; the one nearest (0.5, 0.5) gets the largest loss
        task = teacher.sample()
        teacher.update(task.id, 1.0, value=1.0 - abs(task.unit[0] - 0.5))
    best = teacher.levels[int(np.argmax(teacher.scores))]
    replays = [teacher.sample() for _ in range(200)]
    share = np.mean([t.unit.tolist() == best for t in replays])
    assert share > 0.8  # rank^(1/0.1): the top level dominates, staleness keeps the rest alive
    assert all(t.meta["replay"] for t in replays)


@pytest.mark.parametrize("name", ["spdl", "plr"])
def test_value_teachers_refuse_an_update_without_a_value(name: str) -> None:
    teacher = make(name, toy_space(), seed=0)
    task = teacher.sample()
    with pytest.raises(ValueError, match="value estimate"):
        teacher.update(task.id, 1.0, True)
    with pytest.raises(ValueError, match="value estimate"):
        teacher.update(task.id, 1.0, True, value=float("nan"))
    teacher.update(task.id, 1.0, True, value=0.5)  # the refused reports consumed nothing
    assert teacher.needs_value and "value" in teacher.requirements()
