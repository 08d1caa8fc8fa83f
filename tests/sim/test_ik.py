"""The samplers' arm IK reaches a reachable pose from any arm configuration it starts in."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from leacl.sim.samplers.ik import IK_POS_TOL, ArmIK
from leacl.sim.scene import Scene

pytestmark = pytest.mark.sim


def test_ik_reaches_the_rest_pose_from_awkward_arm_configurations() -> None:
    """A policy may leave the arm anywhere (stretched up, twisted); a start built on such an
    end state must still find the arm pose it needs, so a failed descent restarts from rest."""
    scene = Scene.build("bowl")
    try:
        m, d, ik = scene.model, scene.data, ArmIK(scene)
        d.qpos[ik.qpos_adr] = scene.index.arm_init_qpos
        mujoco.mj_kinematics(m, d)
        target = d.site_xpos[ik.site].copy()
        goal_rot = d.site_xmat[ik.site].reshape(3, 3).copy()
        rng = np.random.default_rng(0)
        low, high = ik._low, ik._high
        for _ in range(10):
            d.qpos[ik.qpos_adr] = rng.uniform(low, high)
            assert ik.solve(target, goal_rot)
            mujoco.mj_kinematics(m, d)
            assert np.linalg.norm(d.site_xpos[ik.site] - target) < IK_POS_TOL
    finally:
        scene.close()


def test_orientation_error_is_half_the_summed_column_cross_products():
    from leacl.sim.samplers.ik import axis_angle, orientation_error

    rng = np.random.default_rng(0)
    for _ in range(50):
        axes = rng.normal(size=(2, 3))
        rot = axis_angle(axes[0] / np.linalg.norm(axes[0]), float(rng.uniform(-3, 3)))
        goal = axis_angle(axes[1] / np.linalg.norm(axes[1]), float(rng.uniform(-3, 3)))
        expected = 0.5 * sum(np.cross(rot[:, i], goal[:, i]) for i in range(3))
        np.testing.assert_allclose(orientation_error(rot, goal), expected, atol=1e-12)
    small = axis_angle(np.array([0.0, 0.0, 1.0]), 0.01)
    np.testing.assert_allclose(orientation_error(np.eye(3), small), [0, 0, np.sin(0.01)],
                               atol=1e-12)
