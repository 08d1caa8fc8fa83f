"""Flat float32 observation of a scene, computed by one numba kernel from ``MjData``.

Field names follow LIBERO/robosuite (``robot0_eef_pos``, ``<obj>_to_robot0_eef_pos`` …) and
quaternions use robosuite's ``xyzw`` order, so a policy trained here reads like one trained on
stock LIBERO. Unlike LIBERO's flattened dict, no field appears twice, and articulated fixture
joints (drawers, doors, knobs), which LIBERO does not observe, are included.

Kinematic fields come from ``MjData`` as ``mj_step2`` leaves it, i.e. exactly what robosuite's
observables read after a step.
"""

from __future__ import annotations

from collections.abc import Sequence

import numba
import numpy as np

from leacl.sim.scene import SceneIndex

ROBOT_FIELDS: tuple[tuple[str, int], ...] = (
    ("robot0_joint_pos_cos", 7),
    ("robot0_joint_pos_sin", 7),
    ("robot0_joint_vel", 7),
    ("robot0_eef_pos", 3),
    ("robot0_eef_quat", 4),
    ("robot0_gripper_qpos", 2),
    ("robot0_gripper_qvel", 2),
)
GOAL_FIELD = "goal"


def default_observed_bodies(index: SceneIndex) -> tuple[str, ...]:
    """Task-relevant bodies: BDDL ``obj_of_interest`` objects or fixtures, else all objects."""
    named = tuple(n for n in index.objects_of_interest if n in index.objects or n in index.fixtures)
    return named or tuple(index.objects)


class ObservationLayout:
    """Maps field names to slices of the flat vector and holds the ids the kernel reads."""

    def __init__(self, index: SceneIndex, bodies: Sequence[str] | None = None, goal_dim: int = 0):
        if goal_dim < 0:
            raise ValueError(f"goal_dim must be >= 0, got {goal_dim}")
        self.bodies = tuple(default_observed_bodies(index) if bodies is None else bodies)
        body_ids = []
        for name in self.bodies:
            if name in index.objects:
                body_ids.append(index.objects[name].body_id)
            elif name in index.fixtures:
                body_ids.append(index.fixtures[name].body_id)
            else:
                raise KeyError(
                    f"cannot observe {name!r}: not an object or fixture of this scene "
                    f"({sorted(index.objects) + sorted(index.fixtures)})"
                )
        self.articulations = tuple(index.articulations)
        fields = list(ROBOT_FIELDS)
        for name in self.bodies:
            fields += [(f"{name}_to_robot0_eef_pos", 3), (f"{name}_to_robot0_eef_quat", 4)]
        fields += [(f"{joint}_qpos", 1) for joint in self.articulations]
        if goal_dim:
            fields.append((GOAL_FIELD, goal_dim))
        self.slices: dict[str, slice] = {}
        start = 0
        for name, width in fields:
            self.slices[name] = slice(start, start + width)
            start += width
        self.size = start
        self.goal_dim = goal_dim
        self.goal_slice = self.slices.get(GOAL_FIELD, slice(start, start))
        # ints: arm qpos (7), arm dof (7), gripper qpos (2), gripper dof (2), eef site, eef body,
        # then observed body ids, then articulation qpos addresses.
        self.ids = np.concatenate(
            [
                index.arm_qpos_adr, index.arm_dof_adr, index.gripper_qpos_adr,
                index.gripper_dof_adr, [index.eef_site_id, index.eef_body_id],
                np.asarray(body_ids, dtype=np.int64),
                np.asarray([index.articulations[j].qpos_adr for j in self.articulations],
                           dtype=np.int64),
            ]
        ).astype(np.int64)
        self.n_bodies = len(body_ids)


@numba.njit(cache=True)
def fill_observation(
    out: np.ndarray,
    qpos: np.ndarray,
    qvel: np.ndarray,
    xquat: np.ndarray,
    xpos: np.ndarray,
    site_xpos: np.ndarray,
    ids: np.ndarray,
    n_bodies: int,
) -> None:
    """Write robot, relative body poses and articulation values into ``out`` (goal untouched)."""
    k = 0
    for j in range(7):
        out[k + j] = np.cos(qpos[ids[j]])
        out[k + 7 + j] = np.sin(qpos[ids[j]])
        out[k + 14 + j] = qvel[ids[7 + j]]
    k = 21
    site, hand = ids[18], ids[19]
    ex, ey, ez = site_xpos[site, 0], site_xpos[site, 1], site_xpos[site, 2]
    qw, qx, qy, qz = xquat[hand, 0], xquat[hand, 1], xquat[hand, 2], xquat[hand, 3]
    out[k], out[k + 1], out[k + 2] = ex, ey, ez
    out[k + 3], out[k + 4], out[k + 5], out[k + 6] = qx, qy, qz, qw
    k += 7
    for j in range(2):
        out[k + j] = qpos[ids[14 + j]]
        out[k + 2 + j] = qvel[ids[16 + j]]
    k += 4
    # Rotation matrix of the hand (from its quaternion, like robosuite's pose2mat).
    r00 = 1 - 2 * (qy * qy + qz * qz)
    r01 = 2 * (qx * qy - qz * qw)
    r02 = 2 * (qx * qz + qy * qw)
    r10 = 2 * (qx * qy + qz * qw)
    r11 = 1 - 2 * (qx * qx + qz * qz)
    r12 = 2 * (qy * qz - qx * qw)
    r20 = 2 * (qx * qz - qy * qw)
    r21 = 2 * (qy * qz + qx * qw)
    r22 = 1 - 2 * (qx * qx + qy * qy)
    for b in range(n_bodies):
        body = ids[20 + b]
        dx, dy, dz = xpos[body, 0] - ex, xpos[body, 1] - ey, xpos[body, 2] - ez
        out[k] = r00 * dx + r10 * dy + r20 * dz
        out[k + 1] = r01 * dx + r11 * dy + r21 * dz
        out[k + 2] = r02 * dx + r12 * dy + r22 * dz
        # conj(q_hand) * q_body, reported xyzw with w >= 0 (robosuite's mat2quat convention)
        bw, bx, by, bz = xquat[body, 0], xquat[body, 1], xquat[body, 2], xquat[body, 3]
        rw = qw * bw + qx * bx + qy * by + qz * bz
        rx = qw * bx - qx * bw - qy * bz + qz * by
        ry = qw * by + qx * bz - qy * bw - qz * bx
        rz = qw * bz - qx * by + qy * bx - qz * bw
        s = 1.0 if rw >= 0.0 else -1.0
        out[k + 3], out[k + 4], out[k + 5], out[k + 6] = s * rx, s * ry, s * rz, s * rw
        k += 7
    for a in range(ids.shape[0] - 20 - n_bodies):
        out[k + a] = qpos[ids[20 + n_bodies + a]]
