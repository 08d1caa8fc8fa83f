"""Arm inverse kinematics for the samplers: damped least squares on the eef site (all of
leacl's IK maths is here), and the small rotation helpers the samplers aim the hand with."""

from __future__ import annotations

import mujoco
import numpy as np

from leacl.sim.samplers.base import _joint_id
from leacl.sim.scene import Scene

_IK_ITERS = 80
_IK_DAMPING = 0.05
_IK_MAX_STEP = 0.25
"""Largest joint-space step per IK iteration (rad), keeps DLS from overshooting."""
_IK_ROT_WEIGHT = 0.5
"""Weight of the orientation error relative to the position error (m vs rad)."""
IK_POS_TOL = 1e-3
IK_ROT_TOL = 0.05
_JOINT_MARGIN = 0.01
"""Distance (rad) kept from the arm's joint limits."""


class ArmIK:
    """Moves the 7 arm joints of one scene so the eef site reaches a pose (fingers untouched)."""

    def __init__(self, scene: Scene):
        self.scene = scene
        model, index = scene.model, scene.index
        self.site = index.eef_site_id
        self.hand = index.eef_body_id
        self.qpos_adr = index.arm_qpos_adr
        self.dof_adr = index.arm_dof_adr
        ids = [_joint_id(model, n) for n in index.arm_joint_names]
        limits = model.jnt_range[ids]
        self._low = limits[:, 0] + _JOINT_MARGIN
        self._high = limits[:, 1] - _JOINT_MARGIN
        self.base_body = int(model.jnt_bodyid[ids[0]])
        """The arm's first link: where the robot stands."""
        self._rest = np.clip(index.arm_init_qpos, self._low, self._high)
        self._jacp = np.zeros((3, model.nv))
        self._jacr = np.zeros((3, model.nv))

    def solve(self, target: np.ndarray, goal_rot: np.ndarray) -> bool:
        """Damped least squares toward ``target`` / ``goal_rot`` (in place, kinematics only),
        from the current arm qpos and, if that does not converge (a far or awkward start), once
        more from the arm's rest posture; whether it converged within the tolerances."""
        if self._descend(target, goal_rot):
            return True
        self.scene.data.qpos[self.qpos_adr] = self._rest
        return self._descend(target, goal_rot)

    def _descend(self, target: np.ndarray, goal_rot: np.ndarray) -> bool:
        """One damped-least-squares run from the current arm qpos."""
        m, d = self.scene.model, self.scene.data
        site, qadr, dof = self.site, self.qpos_adr, self.dof_adr
        weight = np.array([1.0, 1.0, 1.0, _IK_ROT_WEIGHT, _IK_ROT_WEIGHT, _IK_ROT_WEIGHT])
        damping = _IK_DAMPING ** 2 * np.eye(6)
        for _ in range(_IK_ITERS):
            mujoco.mj_kinematics(m, d)
            pos_err = target - d.site_xpos[site]
            rot_err = orientation_error(d.site_xmat[site].reshape(3, 3), goal_rot)
            if np.linalg.norm(pos_err) < IK_POS_TOL and np.linalg.norm(rot_err) < IK_ROT_TOL:
                return True
            mujoco.mj_comPos(m, d)
            mujoco.mj_jacSite(m, d, self._jacp, self._jacr, site)
            jac = np.vstack([self._jacp[:, dof], self._jacr[:, dof]]) * weight[:, None]
            err = np.concatenate([pos_err, rot_err]) * weight
            step = jac.T @ np.linalg.solve(jac @ jac.T + damping, err)
            size = np.linalg.norm(step)
            if size > _IK_MAX_STEP:
                step *= _IK_MAX_STEP / size
            d.qpos[qadr] = np.clip(d.qpos[qadr] + step, self._low, self._high)
        mujoco.mj_kinematics(m, d)
        return False


def orientation_error(rot: np.ndarray, goal_rot: np.ndarray) -> np.ndarray:
    """The rotation error ½ Σᵢ rot[:, i] × goal_rot[:, i] (the axis times the sine of the angle
    that takes ``rot`` to ``goal_rot``), computed as the vee of the skew part of
    goal_rot · rotᵀ (one 3×3 product, not three ``np.cross`` calls: this runs in every IK
    iteration of every constructed start)."""
    a = goal_rot @ rot.T
    return 0.5 * np.array([a[2, 1] - a[1, 2], a[0, 2] - a[2, 0], a[1, 0] - a[0, 1]])


def rotation_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The smallest rotation taking unit vector ``a`` to unit vector ``b`` (not antiparallel)."""
    axis = np.cross(a, b)
    sin = np.linalg.norm(axis)
    if sin < 1e-9:
        return np.eye(3)
    return axis_angle(axis / sin, float(np.arctan2(sin, a @ b)))


def axis_angle(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rodrigues' rotation matrix about a unit axis."""
    k = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    return np.eye(3) + np.sin(angle) * k + (1.0 - np.cos(angle)) * (k @ k)
