"""Soft resets: restore or compose a scene state by writing into ``MjData``/``MjModel``.

A reset never reloads XML (stock LIBERO's hard reset costs ~0.3 s). The recipe is: write the
pieces (any of the setters below, in any order), then :func:`commit`, which runs ``mj_forward``
and resynchronises the controller so no stale goal or gripper command leaks into the next episode.

What the state vector does not hold is handled explicitly: fixture placement lives in
``model.body_pos``/``body_quat`` (LIBERO re-samples it per reset), and the solver warm start,
controls and applied forces are cleared so a restored state steps exactly like a fresh one.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import mujoco
import numpy as np

if TYPE_CHECKING:
    from leacl.sim.scene import Scene


def clear_dynamics(scene: Scene) -> None:
    """Zero velocities, controls, activations, applied forces, warm start and warning counters."""
    d = scene.data
    d.qvel[:] = 0.0
    d.qacc_warmstart[:] = 0.0
    d.ctrl[:] = 0.0
    d.act[:] = 0.0
    d.qfrc_applied[:] = 0.0
    d.xfrc_applied[:] = 0.0
    for w in scene.warnings:
        w.number = 0


def get_flat_state(scene: Scene) -> np.ndarray:
    """The LIBERO/robosuite flat state ``[time, qpos, qvel]`` (a copy)."""
    d = scene.data
    return np.concatenate([[d.time], d.qpos, d.qvel])


def restore_flat_state(scene: Scene, flat: np.ndarray) -> None:
    """Write a flat LIBERO state (init file row or an earlier ``get_flat_state``); no commit.

    Raises ``ValueError`` if the length does not match this scene (a state of another task).
    """
    flat = np.asarray(flat, dtype=np.float64)
    idx = scene.index
    if flat.shape != (idx.state_size,):
        raise ValueError(
            f"flat state has shape {flat.shape}; this scene ({idx.bddl_path.name}) needs "
            f"({idx.state_size},) = 1 + nq {idx.nq} + nv {idx.nv}"
        )
    if not np.all(np.isfinite(flat)):
        raise ValueError("flat state contains NaN or inf")
    clear_dynamics(scene)
    d = scene.data
    d.time = flat[0]
    d.qpos[:] = flat[1 : 1 + idx.nq]
    d.qvel[:] = flat[1 + idx.nq :]


def set_robot_joints(
    scene: Scene, arm_qpos: np.ndarray | None = None, gripper_qpos: np.ndarray | None = None
) -> None:
    """Set the 7 arm joints and/or the 2 finger joints (defaults: robot's ``init_qpos``)."""
    idx, qpos = scene.index, scene.data.qpos
    qpos[idx.arm_qpos_adr] = idx.arm_init_qpos if arm_qpos is None else np.asarray(arm_qpos)
    qpos[idx.gripper_qpos_adr] = (
        idx.gripper_init_qpos if gripper_qpos is None else np.asarray(gripper_qpos)
    )
    scene.data.qvel[idx.arm_dof_adr] = 0.0
    scene.data.qvel[idx.gripper_dof_adr] = 0.0


def set_articulation(scene: Scene, joint_name: str, value: float) -> None:
    """Set a drawer/door/knob joint by name (e.g. ``wooden_cabinet_1_bottom_level``)."""
    try:
        ref = scene.index.articulations[joint_name]
    except KeyError:
        raise KeyError(
            f"no articulated joint {joint_name!r}; known: {sorted(scene.index.articulations)}"
        ) from None
    scene.data.qpos[ref.qpos_adr] = value
    scene.data.qvel[ref.dof_adr] = 0.0


def set_object_pose(
    scene: Scene, object_name: str, pos: np.ndarray, quat_wxyz: np.ndarray | None = None
) -> None:
    """Place a movable object's free joint (position, MuJoCo ``wxyz`` quaternion) at rest."""
    try:
        ref = scene.index.objects[object_name]
    except KeyError:
        known = sorted(scene.index.objects)
        raise KeyError(f"no movable object {object_name!r}; known: {known}") from None
    qpos = scene.data.qpos
    qpos[ref.qpos_adr : ref.qpos_adr + 3] = pos
    if quat_wxyz is not None:
        q = np.asarray(quat_wxyz, dtype=np.float64)
        qpos[ref.qpos_adr + 3 : ref.qpos_adr + 7] = q / np.linalg.norm(q)
    scene.data.qvel[ref.dof_adr : ref.dof_adr + 6] = 0.0


def set_fixture_pose(
    scene: Scene, fixture_name: str, pos: np.ndarray | None = None,
    quat_wxyz: np.ndarray | None = None,
) -> None:
    """Move a fixture's root body (``model.body_pos``/``body_quat``); defaults: build-time pose."""
    try:
        ref = scene.index.fixtures[fixture_name]
    except KeyError:
        known = sorted(scene.index.fixtures)
        raise KeyError(f"no fixture {fixture_name!r}; known: {known}") from None
    scene.model.body_pos[ref.body_id] = ref.default_pos if pos is None else pos
    scene.model.body_quat[ref.body_id] = ref.default_quat if quat_wxyz is None else quat_wxyz


def restore_fixture_placement(scene: Scene) -> None:
    """Put every fixture back where LIBERO placed it when the scene was built."""
    for name in scene.index.fixtures:
        set_fixture_pose(scene, name)


def commit(scene: Scene) -> None:
    """Finish a reset: ``mj_forward`` and controller resync (goal = current pose, gripper = 0)."""
    mujoco.mj_forward(scene.model, scene.data)
    scene.controller.resync()


def soft_reset(scene: Scene, flat: np.ndarray | None = None) -> None:
    """Restore ``flat`` (or the robot at rest, other state untouched) plus build-time fixtures."""
    restore_fixture_placement(scene)
    if flat is not None:
        restore_flat_state(scene, flat)
    else:
        clear_dynamics(scene)
        set_robot_joints(scene)
    commit(scene)


SETTLE_SPEED = 0.01
"""Objects count as at rest below this speed (m/s, rad/s)."""
SETTLE_MAX_STEPS = 60
"""At most this many control steps (3 s) of settling."""


def settle(scene: Scene, max_steps: int = SETTLE_MAX_STEPS) -> int:
    """Step the zero action (arm held, gripper command unchanged) until every movable object
    is at rest for two consecutive control steps; the number of steps taken.

    LIBERO's shipped initial states leave objects a few centimetres above their support (and
    in LIVING_ROOM scenes some below the table top, which launches them); stock evaluations
    step a few dummy actions before the policy starts for that reason.
    """
    dofs = np.concatenate([np.arange(r.dof_adr, r.dof_adr + 6)
                           for r in scene.index.objects.values()]) if scene.index.objects \
        else np.zeros(0, dtype=np.int64)
    still = 0
    action = np.zeros(7)
    for step in range(1, max_steps + 1):
        scene.step(action)
        moving = dofs.size and float(np.abs(scene.data.qvel[dofs]).max()) >= SETTLE_SPEED
        still = 0 if moving else still + 1
        if still >= 2:
            return step
    return max_steps
