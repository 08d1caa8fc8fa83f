"""Soft resets: state writes + mj_forward, with no stale controller or gripper memory."""

from __future__ import annotations

import time

import mujoco
import numpy as np
import pytest

from leacl.sim import state
from leacl.sim.scene import Scene, load_init_states

from .conftest import random_actions

pytestmark = pytest.mark.sim

KEY = "drawer"
FIRST_ACTION = np.array([0.3, -0.2, 0.1, 0.05, -0.05, 0.1, 1.0])


@pytest.fixture(scope="module")
def scene() -> Scene:
    built = Scene.build(KEY)
    yield built
    built.close()


@pytest.fixture(scope="module")
def init() -> np.ndarray:
    return load_init_states(KEY)[0]


def test_first_step_after_soft_reset_equals_first_step_after_fresh_build(scene, init) -> None:
    fresh = Scene.build(KEY)
    try:
        state.soft_reset(fresh, init)
        fresh.step(FIRST_ACTION)
        expected = state.get_flat_state(fresh)
        placement = {n: (f.default_pos, f.default_quat) for n, f in fresh.index.fixtures.items()}
    finally:
        fresh.close()

    # Dirty every piece of memory a reset must clear: motion, closed gripper, moved fixture.
    state.soft_reset(scene, init)
    for action in random_actions(30, seed=3):
        scene.step(np.concatenate([action[:6], [1.0]]))
    state.set_fixture_pose(scene, "wooden_cabinet_1", np.array([0.1, -0.1, 0.0]))
    assert np.abs(scene.controller.gripper_command).max() == 1.0

    state.soft_reset(scene, init)
    for name, (pos, quat) in placement.items():  # the fresh build sampled its own placement
        state.set_fixture_pose(scene, name, pos, quat)
    state.commit(scene)
    scene.step(FIRST_ACTION)
    np.testing.assert_allclose(state.get_flat_state(scene), expected, rtol=0, atol=1e-12)


def test_soft_reset_restores_build_time_fixture_placement(scene, init) -> None:
    fixture = scene.index.fixtures["wooden_cabinet_1"]
    state.set_fixture_pose(scene, fixture.name, fixture.default_pos + 0.05)
    state.soft_reset(scene, init)
    np.testing.assert_array_equal(scene.model.body_pos[fixture.body_id], fixture.default_pos)


def test_setters_compose_a_state_the_stock_predicates_see(scene, init) -> None:
    state.soft_reset(scene, init)
    assert not scene.check_goal()
    state.set_articulation(scene, "wooden_cabinet_1_bottom_level", -0.15)
    bowl = scene.index.objects["akita_black_bowl_1"]
    target = np.array([0.05, 0.1, 1.0])
    state.set_object_pose(scene, bowl.name, target, np.array([1.0, 0.0, 0.0, 0.0]))
    state.set_robot_joints(scene)
    state.commit(scene)
    assert scene.check_goal(), "drawer at -0.15 is Open for LIBERO"
    np.testing.assert_allclose(scene.data.xpos[bowl.body_id], target, atol=1e-12)
    np.testing.assert_allclose(scene.data.qpos[scene.index.arm_qpos_adr], scene.index.arm_init_qpos)
    np.testing.assert_array_equal(scene.controller.goal_pos,
                                  scene.data.site_xpos[scene.index.eef_site_id])


def test_bad_inputs_fail_loudly(scene, init) -> None:
    with pytest.raises(ValueError, match="needs"):
        state.restore_flat_state(scene, init[:-1])
    bad = init.copy()
    bad[3] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        state.restore_flat_state(scene, bad)
    with pytest.raises(KeyError, match="known"):
        state.set_articulation(scene, "no_such_joint", 0.0)
    with pytest.raises(KeyError, match="known"):
        state.set_object_pose(scene, "no_such_object", np.zeros(3))


def test_soft_reset_is_cheap(scene, init) -> None:
    times = []
    for _ in range(50):
        start = time.perf_counter()
        state.soft_reset(scene, init)
        times.append(time.perf_counter() - start)
    assert np.median(times) < 2e-3


def test_logged_controls_replayed_open_loop_give_the_same_trajectory(scene, init) -> None:
    """mj_step1/kernel/mj_step2 is exactly mj_step with the kernel's controls (bitwise)."""
    from mujoco import rollout

    m, d = scene.model, scene.data
    actions = random_actions(10, seed=4)
    log = np.zeros((len(actions), scene.index.n_substeps, m.nu))
    state.soft_reset(scene, init)
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    start = np.zeros(mujoco.mj_stateSize(m, spec))
    mujoco.mj_getState(m, d, start, spec)
    for i, action in enumerate(actions):
        scene.controller.step(action, ctrl_log=log[i])
    final = np.zeros_like(start)
    mujoco.mj_getState(m, d, final, spec)
    replayed = rollout.rollout(m, d, start, log.reshape(1, -1, m.nu))[0][0, -1]
    np.testing.assert_array_equal(replayed, final)
    with pytest.raises(ValueError, match="ctrl_log"):
        scene.controller.step(actions[0], ctrl_log=np.zeros((3, m.nu)))
