"""The team-written plans for the five benchmark tasks load, and their starts can be built.

Each subtask's easiest and target rungs are instantiated and reset in the task's scene: the
init literals (held-object starts included) are constructed, as the trainer builds them (a start
that cannot be built on one initial state is tried on the next, up to `START_TRIES`), and the
goal of a rung whose start is constructed close to it is not what every start already satisfies.
"""

from __future__ import annotations

import numpy as np
import pytest

from leacl.plan import instantiate, load_plan, resolve_plan
from leacl.sim.samplers.base import ConstructionError
from leacl.sim.scene import BENCHMARK_SCENES
from leacl.train.episode_env import START_TRIES

TASKS = sorted(BENCHMARK_SCENES)
SUBTASK_COUNTS = {"drawer": 2, "bowl": 6, "ketchup": 6, "moka": 5, "mug": 7}
"""The paper's human experts used 2, 5, 6, 4 and 5 (bowl: the descent over the plate is a
subtask of its own, docs/plans.md "Easy rungs"; moka: reaching into the handle is one too,
benchmarks/results/moka_proof_run1.md; ketchup: a descent towards the basket's inside
in place of a release, which LIBERO's In does not need; mug: a lift, and the way into the
microwave as a subtask of its own, docs/plans.md "Task 5")."""


@pytest.mark.parametrize("task", TASKS)
def test_every_benchmark_task_has_a_team_plan_that_loads(task):
    plan = load_plan(resolve_plan(BENCHMARK_SCENES[task]))
    assert plan.spec.author == "team"
    assert len(plan.subtasks) == SUBTASK_COUNTS[task]
    assert plan.subtasks[0].spec.start == "reset"
    assert all(s.spec.start == "previous" for s in plan.subtasks[1:])


@pytest.mark.sim
@pytest.mark.parametrize("task", TASKS)
def test_every_subtask_start_builds_at_both_ends_of_its_ladder(task):
    from leacl.sim.env import LiberoEnv

    plan = load_plan(resolve_plan(BENCHMARK_SCENES[task]))
    env = LiberoEnv(BENCHMARK_SCENES[task], grasp_rule=plan.grasp_rule)
    try:
        for sub in plan.subtasks:
            rungs = [sub.spec.ladder[0], sub.spec.ladder[-1]] if sub.spec.ladder else [{}]
            for rung in rungs:
                instance = instantiate(sub, dict(rung))
                at_start = [_built_start(env, instance, seed) for seed in range(3)]
                assert np.isfinite(env.scene.data.qpos).all()
                if sub.spec.params and rung is rungs[-1]:
                    assert not all(at_start), f"{sub.name} {rung}: the goal holds at the start"
    finally:
        env.close()


def _built_start(env, instance, seed: int) -> bool:
    """Reset to ``instance`` from initial state ``seed``, or the next ones as the trainer
    would; whether its goal holds at the start."""
    states = env.init_states

    def reset(attempt: int) -> bool:
        state = states[(seed + attempt) % len(states)]
        return env.reset(seed=seed, options={"sim_state": state,
                                             "instance": instance})[1]["is_success"]

    for attempt in range(START_TRIES - 1):
        try:
            return reset(attempt)
        except ConstructionError:
            continue
    return reset(START_TRIES - 1)  # the last try: its error fails the test
