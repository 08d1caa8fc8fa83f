"""Scenes of every LIBERO problem class build through LIBERO and index their names correctly."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from leacl.sim import state
from leacl.sim.scene import Scene, resolve_bddl

pytestmark = pytest.mark.sim

# One BDDL per problem class / scene family not covered by the fidelity test's five tasks.
OTHER_SCENES = [
    "libero_90/STUDY_SCENE3_pick_up_the_red_mug_and_place_it_to_the_right_of_the_caddy.bddl",
    "libero_90/LIVING_ROOM_SCENE6_put_the_chocolate_pudding_to_the_left_of_the_plate.bddl",
    "libero_object/pick_up_the_orange_juice_and_place_it_in_the_basket.bddl",
    "libero_spatial/pick_up_the_black_bowl_on_the_stove_and_place_it_on_the_plate.bddl",
    "libero_goal/open_the_middle_drawer_of_the_cabinet.bddl",
]


def _check_index(scene: Scene) -> None:
    m, idx = scene.model, scene.index
    assert [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, int(np.flatnonzero(
        m.jnt_qposadr == a)[0])) for a in idx.arm_qpos_adr] == list(idx.arm_joint_names)
    assert mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_SITE, idx.eef_site_id) == "gripper0_grip_site"
    assert list(m.actuator_trnid[idx.arm_actuator_ids, 0]) == [
        mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n) for n in idx.arm_joint_names]
    for obj in idx.objects.values():
        joint = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, obj.joint_name)
        assert m.jnt_type[joint] == mujoco.mjtJoint.mjJNT_FREE
        assert m.jnt_bodyid[joint] == obj.body_id and m.jnt_qposadr[joint] == obj.qpos_adr
    for fix in idx.fixtures.values():
        np.testing.assert_array_equal(m.body_pos[fix.body_id], fix.default_pos)
        for joint in fix.articulations:
            assert idx.articulations[joint].owner == fix.name
    for art in idx.articulations.values():
        assert art.kind in ("slide", "hinge") and art.range[0] < art.range[1]
        assert 0 <= art.qpos_adr < idx.nq
    for name, site in idx.sites.items():
        assert mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_SITE, site) == name
    assert idx.goal, "every LIBERO task has a goal"


@pytest.mark.parametrize("bddl", OTHER_SCENES, ids=lambda p: p.split("/")[0])
def test_any_problem_class_builds_indexes_and_steps(bddl: str) -> None:
    scene = Scene.build(bddl)
    try:
        _check_index(scene)
        start = state.get_flat_state(scene)
        eef = scene.index.eef_site_id
        before = scene.data.site_xpos[eef].copy()
        for _ in range(5):
            scene.step(np.array([0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -1.0]))
        assert scene.data.site_xpos[eef][2] > before[2] + 0.005, "+z action lifts the eef"
        state.soft_reset(scene, start)
        np.testing.assert_allclose(scene.data.site_xpos[eef], before, atol=1e-9)
    finally:
        scene.close()


def test_resolve_bddl_rejects_unknown_names() -> None:
    with pytest.raises(FileNotFoundError, match="drawer"):
        resolve_bddl("no_such_task.bddl")


def test_building_a_scene_prints_no_robosuite_macro_notice():
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-c", "from leacl.sim.scene import Scene; "
                          "Scene.build('drawer'); print('built')"],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0 and "built" in out.stdout, out.stderr
    assert "macro" not in out.stdout + out.stderr
