"""Behaviour every teacher shares: id-matched feedback, requirements, seeding, state."""

from __future__ import annotations

import json

import numpy as np
import pytest

from leacl.teachers import (
    Dim,
    MissingRequirementError,
    StateError,
    TaskIdError,
    TaskSpace,
    available,
    make,
    teacher_class,
)
from leacl.teachers.toy_students import toy_space

ALL = sorted(available())
# Small refit/split sizes so every algorithm's model is active within a few hundred episodes.
FAST_HP = {"alp-gmm": {"fit_rate": 40, "potential_ks": (2, 3, 4)},
           "covar-gmm": {"fit_rate": 40, "potential_ks": (2, 3, 4)},
           "riac": {"max_region_size": 40, "nb_split_attempts": 10},
           "adr": {"queue_len": 5}, "ladder-adr": {"queue_len": 5},
           "spdl": {"update_every": 20}, "plr": {"min_levels": 5},
           "goal-gan": {"update_every": 40, "gan_steps": 10},
           "setter-solver": {"update_every": 40, "steps": 10}}


def build(name: str, seed: int | None = 0, **extra):
    return make(name, toy_space(), seed=seed, **{**FAST_HP.get(name, {}), **extra})


def feedback(unit: np.ndarray) -> tuple[float, bool, float]:
    """Deterministic, position-dependent (return, success, value) (no RNG, so replays are
    exact); teachers that do not need a value estimate ignore the third."""
    ret = float(np.sin(7.0 * unit[0]) * np.cos(3.0 * unit[1]))
    return ret, bool(unit[0] < 0.5), float(1.0 - unit[0])


def run(teacher, steps: int, lag: int = 3) -> list[list[float]]:
    """Sample/update with ``lag`` tasks outstanding, reporting oldest first."""
    drawn, queue = [], []
    for _ in range(steps):
        task = teacher.sample()
        drawn.append(task.unit.tolist())
        queue.append(task)
        if len(queue) > lag:
            done = queue.pop(0)
            teacher.update(done.id, *feedback(done.unit))
    return drawn


@pytest.mark.parametrize("name", ALL)
def test_same_seed_gives_same_tasks(name: str) -> None:
    assert run(build(name, seed=0), 300) == run(build(name, seed=0), 300)


@pytest.mark.parametrize("name", ALL)
def test_seed_zero_is_a_real_seed(name: str) -> None:
    """TeachMyAgent's ``if not seed`` made 0 mean "random"; here 0 and 1 differ and 0 repeats."""
    zero = run(build(name, seed=0), 100)
    assert zero != run(build(name, seed=1), 100)
    assert zero == run(build(name, seed=0), 100)


@pytest.mark.parametrize("name", ALL)
def test_state_dict_round_trip_continues_exactly(name: str) -> None:
    teacher = build(name, seed=3)
    run(teacher, 250)
    outstanding = teacher.sample_batch(4)
    state = json.loads(json.dumps(teacher.state_dict()))
    resumed = build(name, seed=99)  # a different seed: everything must come from the state
    resumed.load_state_dict(state)
    assert resumed.pending() == teacher.pending()
    for t in (teacher, resumed):  # tasks issued before the snapshot can still be reported
        for task in outstanding:
            t.update(task.id, *feedback(task.unit))
    assert run(resumed, 250) == run(teacher, 250)
    assert resumed.metrics() == teacher.metrics()


@pytest.mark.parametrize("name", ALL)
def test_units_are_in_the_cube_and_params_match(name: str) -> None:
    teacher = build(name)
    space = teacher.space
    for _ in range(200):
        task = teacher.sample()
        assert task.unit.shape == (space.ndim,)
        assert np.all((task.unit >= 0.0) & (task.unit <= 1.0))
        assert task.params == space.from_unit(task.unit)
        teacher.update(task, *feedback(task.unit))
    assert all(isinstance(v, float) for v in teacher.metrics().values())


@pytest.mark.parametrize("name", ALL)
def test_unknown_and_duplicate_ids_raise(name: str) -> None:
    teacher = build(name)
    task = teacher.sample()
    with pytest.raises(TaskIdError, match="never issued"):
        teacher.update(task.id + 1, 0.0, False, value=0.0)
    with pytest.raises(TaskIdError, match="never issued"):
        teacher.update("abc", 0.0, False, value=0.0)  # type: ignore[arg-type]
    teacher.update(task.id, 0.0, False, value=0.0)
    with pytest.raises(TaskIdError, match="already reported"):
        teacher.update(task.id, 0.0, False, value=0.0)
    assert teacher.n_updates == 1


def test_out_of_order_updates_and_cancel() -> None:
    teacher = build("adr")
    tasks = teacher.sample_batch(50)
    assert len({t.id for t in tasks}) == 50
    for task in reversed(tasks[10:]):
        teacher.update(task.id, 1.0, True)
    teacher.cancel(tasks[0].id)
    assert teacher.pending() == tuple(t.id for t in tasks[1:10])
    with pytest.raises(TaskIdError):
        teacher.update(tasks[0].id, 1.0, True)
    assert teacher.metrics()["teacher/updates"] == 40.0
    assert teacher.metrics()["teacher/pending"] == 9.0


def test_task_unit_is_read_only() -> None:
    task = build("random").sample()
    with pytest.raises(ValueError):
        task.unit[0] = 0.5


@pytest.mark.parametrize(("name", "space", "kwargs", "needs"), [
    ("ladder-adr", TaskSpace([Dim("x", 0.0, 1.0, easy="low")]), {}, "difficulty ladder"),
    ("random", TaskSpace([Dim("x", 0.0, 1.0)]), {"over": "ladder"}, "difficulty ladder"),
    ("adr", TaskSpace([Dim("x", 0.0, 1.0)]), {}, "easy initial point"),
    ("adr", TaskSpace([Dim("x", 0.0, 1.0, easy="low")]), {"signal": "return"}, "return_range"),
])
def test_missing_requirements_fail_at_construction(name, space, kwargs, needs) -> None:
    with pytest.raises(MissingRequirementError, match=needs):
        make(name, space, **kwargs)


def test_requirements_met_by_alternatives() -> None:
    space = TaskSpace([Dim("x", 0.0, 1.0, easy="low")])
    make("adr", space, signal="return", return_range=(0.0, 10.0))
    make("adr", TaskSpace([Dim("x", 0.0, 1.0)], initial={"x": 0.2}))


def test_success_signal_needs_success_and_finite_returns() -> None:
    teacher = build("ladder-adr")
    task = teacher.sample()
    with pytest.raises(ValueError, match="success=None"):
        teacher.update(task.id, 1.0)
    with pytest.raises(ValueError, match="non-finite"):
        teacher.update(task.id, float("nan"), True)
    teacher.update(task.id, 1.0, True)  # the failed reports did not consume the task


def test_return_range_normalises_performance() -> None:
    teacher = make("adr", TaskSpace([Dim("x", 0.0, 1.0, easy="low")]), signal="return",
                   return_range=(0.0, 10.0), queue_len=1, boundary_prob=1.0, step_size=0.5)
    task = teacher.sample()
    teacher.update(task.id, 8.0)  # 0.8 >= high threshold 0.7 -> expand
    assert teacher.bounds[1][0] == pytest.approx(0.5)
    task = teacher.sample()
    teacher.update(task.id, 50.0)  # clipped to 1.0
    assert teacher.bounds[1][0] == pytest.approx(1.0)


def test_load_state_checks_teacher_space_and_config() -> None:
    state = build("adr").state_dict()
    with pytest.raises(StateError, match="belongs to teacher"):
        build("ladder-adr").load_state_dict(state)
    with pytest.raises(StateError, match="hyperparameters differ"):
        build("adr", step_size=0.1).load_state_dict(state)
    other_space = make("adr", TaskSpace([Dim("x", 0.0, 1.0, easy="low")]), queue_len=5)
    with pytest.raises(StateError, match="different task space"):
        other_space.load_state_dict(state)
    with pytest.raises(StateError, match="version"):
        build("adr").load_state_dict({**state, "version": 999})


def test_registry() -> None:
    assert set(ALL) == {"random", "adr", "ladder-adr", "alp-gmm", "covar-gmm", "riac", "spdl",
                        "plr", "goal-gan", "setter-solver"}
    assert all(available().values())
    with pytest.raises(ValueError, match="unknown teacher 'nope'"):
        teacher_class("nope")


def test_teacher_modules_import_no_rl_library() -> None:
    """The core stays numpy (+ scipy and threadpoolctl from sklearn's stack). torch only where
    an algorithm learns a network (GoalGAN, Setter-Solver), imported inside their functions,
    so that importing the package never loads it; no SB3, gymnasium, tensorflow anywhere."""
    import ast
    import subprocess
    import sys
    from pathlib import Path

    import leacl.teachers

    banned = {"torch", "stable_baselines3", "gymnasium", "gym", "tensorflow"}
    learned = {"goal_gan.py", "setter_solver.py"}
    for path in Path(leacl.teachers.__file__).parent.glob("*.py"):
        tree = ast.parse(path.read_text())
        nested = {id(n) for f in ast.walk(tree) if isinstance(f, ast.FunctionDef)
                  for n in ast.walk(f)}
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                roots = {alias.name.split(".")[0] for alias in node.names}
            elif isinstance(node, ast.ImportFrom) and node.module:
                roots = {node.module.split(".")[0]}
            else:
                continue
            allowed = ({"torch"} if path.name == "_nets.py"
                       or (path.name in learned and id(node) in nested) else set())
            assert not roots & (banned - allowed), f"{path.name} imports {roots & banned}"
    probe = "import sys, leacl.teachers; print('torch' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "False"
