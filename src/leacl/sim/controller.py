"""Panda OSC_POSE control with robosuite 1.4 semantics, fused into one numba kernel per substep.

robosuite spends most of an env step in Python glue: two extra ``mj_forward`` calls per substep,
a controller object that copies every array, and an observable system. The physics only needs,
per 2 ms substep: positions/velocities propagated (``mj_step1``), the end-effector Jacobian and the
mass matrix, the OSC torque, the gripper command, and the integration (``mj_step2``). This module
does exactly that, in one compiled loop over the 25 substeps, reproducing robosuite's arithmetic
(including the float32 ``quat2mat`` used for the rotation goal) with Cholesky solves and 3x3
closed forms in place of ``inv``/``pinv`` (equal for well-conditioned matrices; ``pinv`` is used
near singularity), so
trajectories match stock LIBERO to floating-point rounding.

Controller state that robosuite keeps across env steps, and which therefore must be reset with
the simulation state, is exactly: the orientation goal (kept when a step's rotation delta is zero),
and the gripper's integrated command. :meth:`OscController.resync` resets both.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import llvmlite.binding
import mujoco
import numba
import numpy as np
from numba import types


def _load_libmujoco() -> None:
    """Expose the MuJoCo C library that the ``mujoco`` bindings already loaded to numba.

    Compiled code then calls ``mj_step1``/``mj_step2``/``mj_jacSite``/``mj_fullM`` by symbol name
    (so ``cache=True`` stays valid across processes), and a whole env step runs without
    returning to Python: 25 substeps x 5 calls of Python glue cost ~10% of the physics.
    """
    package = Path(mujoco.__file__).parent
    candidates = sorted(package.glob("libmujoco.so*")) + sorted(package.glob("libmujoco*.dylib"))
    if not candidates:
        raise ImportError(f"MuJoCo's shared library was not found next to {mujoco.__file__}")
    llvmlite.binding.load_library_permanently(str(candidates[0]))


_load_libmujoco()
# Pointers travel as intp: same calling convention as `T*` on every platform MuJoCo supports.
_mj_step1 = types.ExternalFunction("mj_step1", types.void(types.intp, types.intp))
_mj_step2 = types.ExternalFunction("mj_step2", types.void(types.intp, types.intp))
_mj_jac_site = types.ExternalFunction(
    "mj_jacSite", types.void(types.intp, types.intp, types.intp, types.intp, types.intc))
_mj_full_m = types.ExternalFunction("mj_fullM", types.void(types.intp, types.intp, types.intp))

#: robosuite 1.4 ``controllers/config/osc_pose.json`` as LIBERO loads it (``OSC_POSE``).
OSC_POS_SCALE = 0.05
OSC_ROT_SCALE = 0.5
OSC_KP = 150.0
OSC_DAMPING_RATIO = 1.0
#: ``control_utils.nullspace_torques`` default gain.
NULLSPACE_KP = 10.0
#: ``PandaGripper.speed``: change of the normalised gripper command per substep.
GRIPPER_SPEED = 0.01

# Layout of the float parameter vector handed to the kernel (one array keeps dispatch cheap).
_P_KP, _P_KD, _P_Q0, _P_TLO, _P_THI, _P_GB, _P_GW, _P_END = 0, 6, 12, 19, 26, 33, 35, 37
# Layout of the controller state vector: goal position (3), goal orientation (9), gripper (2).
_S_POS, _S_ORI, _S_GRIP, _S_END = 0, 3, 12, 14
# Layout of the integer index vector: arm dofs (7), arm qpos (7), arm actuators (7), gripper
# actuators (2), eef site.
_I_DOF, _I_QPOS, _I_ACT, _I_GACT, _I_SITE, _I_END = 0, 7, 14, 21, 23, 24


@numba.njit(cache=True)
def _quat2mat_xyzw(quaternion: np.ndarray) -> np.ndarray:
    """robosuite ``transform_utils.quat2mat`` verbatim (float32 on purpose, as upstream)."""
    inds = np.array([3, 0, 1, 2])
    q = np.asarray(quaternion).copy().astype(np.float32)[inds]
    n = np.dot(q, q)
    if n < np.finfo(np.float64).eps * 4.0:
        return np.identity(3)
    q *= math.sqrt(2.0 / n)
    q2 = np.outer(q, q)
    return np.array(
        [
            [1.0 - q2[2, 2] - q2[3, 3], q2[1, 2] - q2[3, 0], q2[1, 3] + q2[2, 0]],
            [q2[1, 2] + q2[3, 0], 1.0 - q2[1, 1] - q2[3, 3], q2[2, 3] - q2[1, 0]],
            [q2[1, 3] - q2[2, 0], q2[2, 3] + q2[1, 0], 1.0 - q2[1, 1] - q2[2, 2]],
        ]
    )


@numba.njit(cache=True)
def _set_goal(
    action: np.ndarray, ee_pos: np.ndarray, ee_ori: np.ndarray, state: np.ndarray
) -> None:
    """robosuite ``OperationalSpaceController.set_goal`` for fixed impedance, delta control."""
    delta = np.empty(6)
    for k in range(6):
        a = min(max(action[k], -1.0), 1.0)
        delta[k] = a * (OSC_POS_SCALE if k < 3 else OSC_ROT_SCALE)
    # Upstream keeps the previous orientation goal when all rotation deltas are exactly zero.
    if delta[3] != 0.0 or delta[4] != 0.0 or delta[5] != 0.0:
        rot = delta[3:6]
        angle = np.sqrt(np.dot(rot, rot))
        quat = np.array([0.0, 0.0, 0.0, 1.0])
        if angle != 0.0:
            axis = rot / angle
            quat[3] = np.cos(angle / 2.0)
            quat[:3] = axis * np.sin(angle / 2.0)
        goal_ori = np.dot(_quat2mat_xyzw(quat), ee_ori)
        state[_S_ORI:_S_GRIP] = goal_ori.ravel()
    for k in range(3):
        state[_S_POS + k] = ee_pos[k] + delta[k]


@numba.njit(cache=True)
def _cholesky_inplace(a: np.ndarray) -> bool:
    """Lower Cholesky factor of a small SPD matrix, in place; False if not numerically SPD.

    A pivot below 1e-15 of the largest diagonal entry is where robosuite's ``pinv`` would start
    discarding singular values, so the caller falls back to ``pinv`` there.
    """
    n = a.shape[0]
    scale = 0.0
    for j in range(n):
        scale = max(scale, abs(a[j, j]))
    for j in range(n):
        s = a[j, j]
        for k in range(j):
            s -= a[j, k] * a[j, k]
        if not s > 1e-15 * scale:
            return False
        a[j, j] = math.sqrt(s)
        for i in range(j + 1, n):
            s = a[i, j]
            for k in range(j):
                s -= a[i, k] * a[j, k]
            a[i, j] = s / a[j, j]
    return True


@numba.njit(cache=True)
def _cholesky_solve(chol: np.ndarray, rhs: np.ndarray) -> None:
    """Solve ``A X = rhs`` in place for every column of ``rhs``, given A's lower factor."""
    n, m = rhs.shape
    for c in range(m):
        for i in range(n):
            s = rhs[i, c]
            for k in range(i):
                s -= chol[i, k] * rhs[k, c]
            rhs[i, c] = s / chol[i, i]
        for i in range(n - 1, -1, -1):
            s = rhs[i, c]
            for k in range(i + 1, n):
                s -= chol[k, i] * rhs[k, c]
            rhs[i, c] = s / chol[i, i]


@numba.njit(cache=True)
def _matmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Small dense product by plain loops (BLAS call overhead dominates at 7x6)."""
    out = np.zeros((a.shape[0], b.shape[1]))
    for i in range(a.shape[0]):
        for k in range(a.shape[1]):
            aik = a[i, k]
            for j in range(b.shape[1]):
                out[i, j] += aik * b[k, j]
    return out


@numba.njit(cache=True)
def _spd_inverse(a: np.ndarray) -> np.ndarray:
    """Inverse of a small SPD matrix; ``pinv`` (robosuite's choice) when near singular."""
    n = a.shape[0]
    chol = a.copy()
    if not _cholesky_inplace(chol):
        return np.ascontiguousarray(np.linalg.pinv(a))
    inv = np.eye(n)
    _cholesky_solve(chol, inv)
    return inv


@numba.njit(cache=True)
def _spd_inverse3(a: np.ndarray) -> np.ndarray:
    """Closed-form inverse of a symmetric 3x3 matrix; ``pinv`` when near singular."""
    c00 = a[1, 1] * a[2, 2] - a[1, 2] * a[2, 1]
    c01 = a[1, 2] * a[2, 0] - a[1, 0] * a[2, 2]
    c02 = a[1, 0] * a[2, 1] - a[1, 1] * a[2, 0]
    det = a[0, 0] * c00 + a[0, 1] * c01 + a[0, 2] * c02
    scale = max(abs(a[0, 0]), abs(a[1, 1]), abs(a[2, 2]))
    if not det > 1e-15 * scale * scale * scale:
        return np.ascontiguousarray(np.linalg.pinv(a))
    inv = np.empty((3, 3))
    inv[0, 0], inv[1, 0], inv[2, 0] = c00 / det, c01 / det, c02 / det
    inv[0, 1] = (a[0, 2] * a[2, 1] - a[0, 1] * a[2, 2]) / det
    inv[1, 1] = (a[0, 0] * a[2, 2] - a[0, 2] * a[2, 0]) / det
    inv[2, 1] = (a[0, 1] * a[2, 0] - a[0, 0] * a[2, 1]) / det
    inv[0, 2] = (a[0, 1] * a[1, 2] - a[0, 2] * a[1, 1]) / det
    inv[1, 2] = (a[0, 2] * a[1, 0] - a[0, 0] * a[1, 2]) / det
    inv[2, 2] = (a[0, 0] * a[1, 1] - a[0, 1] * a[1, 0]) / det
    return inv


@numba.njit(cache=True)
def _osc_substep(
    new_goal: bool,
    action: np.ndarray,
    jac: np.ndarray,
    full_m: np.ndarray,
    qpos: np.ndarray,
    qvel: np.ndarray,
    qfrc_bias: np.ndarray,
    site_xpos: np.ndarray,
    site_xmat: np.ndarray,
    ctrl: np.ndarray,
    state: np.ndarray,
    params: np.ndarray,
    idx: np.ndarray,
) -> None:
    """One robosuite control call: optional ``set_goal``, ``run_controller``, torque clip, gripper.

    Reads the kinematics left by ``mj_step1`` plus ``jac`` (``mj_jacSite``, rows 0-2 translational,
    3-5 rotational) and ``full_m`` (``mj_fullM``); writes ``ctrl`` for the arm and the fingers.
    The linear algebra of ``control_utils.opspace_matrices`` is done with small hand-written
    loops and Cholesky solves instead of ``inv``/``pinv``/``dot`` calls into LAPACK/BLAS, whose
    call overhead at these sizes costs more than the physics.
    """
    site = idx[_I_SITE]
    ee_pos = site_xpos[site]
    ee_ori = site_xmat[site].reshape((3, 3))
    if new_goal:
        _set_goal(action, ee_pos, ee_ori, state)

    n = _I_QPOS - _I_DOF
    nv = qvel.shape[0]
    j_full = np.empty((6, n))
    mass = np.empty((n, n))
    vel = np.zeros(6)
    for r in range(6):
        s = 0.0
        for c in range(nv):
            s += jac[r, c] * qvel[c]
        vel[r] = s
        for c in range(n):
            j_full[r, c] = jac[r, idx[_I_DOF + c]]
    for r in range(n):
        for c in range(n):
            mass[r, c] = full_m[idx[_I_DOF + r], idx[_I_DOF + c]]

    desired = np.empty(6)
    for k in range(3):
        # orientation_error: 0.5 * sum_i cross(current[:, i], goal[:, i])
        a, b = (k + 1) % 3, (k + 2) % 3
        ori_error = 0.0
        for i in range(3):
            ori_error += (ee_ori[a, i] * state[_S_ORI + 3 * b + i]
                          - ee_ori[b, i] * state[_S_ORI + 3 * a + i])
        ori_error *= 0.5
        desired[k] = ((state[_S_POS + k] - ee_pos[k]) * params[_P_KP + k]
                      + (-vel[k]) * params[_P_KD + k])
        desired[3 + k] = ori_error * params[_P_KP + 3 + k] + (-vel[3 + k]) * params[_P_KD + 3 + k]

    # control_utils.opspace_matrices: X = M^-1 J^T, Lambda^-1 = J X, blocks for pos / ori.
    chol = mass.copy()
    x = np.ascontiguousarray(j_full.T)
    if _cholesky_inplace(chol):
        _cholesky_solve(chol, x)
    else:
        x = np.ascontiguousarray(np.dot(np.linalg.inv(mass), j_full.T.copy()))
    lambda_full_inv = _matmul(j_full, x)
    lambda_full = _spd_inverse(lambda_full_inv)
    lambda_pos = _spd_inverse3(lambda_full_inv[0:3, 0:3])
    lambda_ori = _spd_inverse3(lambda_full_inv[3:6, 3:6])
    j_bar = _matmul(x, lambda_full)
    # nullspace = I - Jbar J ; decoupled wrench = [Lambda_pos F, Lambda_ori T]
    nullspace = _matmul(j_bar, j_full)
    for r in range(n):
        for c in range(n):
            nullspace[r, c] = (1.0 if r == c else 0.0) - nullspace[r, c]
    wrench = np.empty(6)
    for r in range(3):
        f, t = 0.0, 0.0
        for c in range(3):
            f += lambda_pos[r, c] * desired[c]
            t += lambda_ori[r, c] * desired[3 + c]
        wrench[r], wrench[3 + r] = f, t

    # control_utils.nullspace_torques (critically damped joint PD towards the rest pose)
    joint_kv = np.sqrt(NULLSPACE_KP) * 2
    err = np.empty(n)
    for c in range(n):
        err[c] = (NULLSPACE_KP * (params[_P_Q0 + c] - qpos[idx[_I_QPOS + c]])
                  - joint_kv * qvel[idx[_I_DOF + c]])
    pose_torques = np.zeros(n)
    for r in range(n):
        for c in range(n):
            pose_torques[r] += mass[r, c] * err[c]
    for c in range(n):
        tau = 0.0
        for r in range(6):
            tau += j_full[r, c] * wrench[r]
        tau += qfrc_bias[idx[_I_DOF + c]]
        for r in range(n):
            tau += nullspace[r, c] * pose_torques[r]
        ctrl[idx[_I_ACT + c]] = min(max(tau, params[_P_TLO + c]), params[_P_THI + c])

    # PandaGripper.format_action + Manipulator.grip_action
    sign = np.sign(action[6])
    for k in range(2):
        step = (-1.0 if k == 0 else 1.0) * GRIPPER_SPEED * sign
        g = min(max(state[_S_GRIP + k] + step, -1.0), 1.0)
        state[_S_GRIP + k] = g
        ctrl[idx[_I_GACT + k]] = params[_P_GB + k] + params[_P_GW + k] * g


@numba.njit(cache=True)
def _control_step(
    model_ptr: int,
    data_ptr: int,
    n_substeps: int,
    action: np.ndarray,
    jac: np.ndarray,
    full_m: np.ndarray,
    qpos: np.ndarray,
    qvel: np.ndarray,
    qfrc_bias: np.ndarray,
    site_xpos: np.ndarray,
    site_xmat: np.ndarray,
    ctrl: np.ndarray,
    state: np.ndarray,
    params: np.ndarray,
    idx: np.ndarray,
    ctrl_log: np.ndarray,
) -> None:
    """One env step: per substep ``mj_step1`` -> Jacobian + mass matrix -> OSC -> ``mj_step2``.

    The array arguments are views of the ``MjData`` behind ``data_ptr`` (or our buffers), so the
    kernel reads what the C calls just computed. ``ctrl_log`` (``n_substeps x nu``, or 0 rows
    for none) receives each substep's controls.
    """
    nv = qvel.shape[0]
    jacp = jac.ctypes.data
    jacr = jacp + 3 * nv * jac.itemsize
    site = idx[_I_SITE]
    for i in range(n_substeps):
        _mj_step1(model_ptr, data_ptr)  # type: ignore[call-overload]
        _mj_jac_site(model_ptr, data_ptr, jacp, jacr, site)  # type: ignore[call-overload]
        _mj_full_m(model_ptr, data_ptr, full_m.ctypes.data)  # type: ignore[call-overload]
        _osc_substep(i == 0, action, jac, full_m, qpos, qvel, qfrc_bias, site_xpos, site_xmat,
                     ctrl, state, params, idx)
        if ctrl_log.shape[0] > 0:
            ctrl_log[i, :] = ctrl
        _mj_step2(model_ptr, data_ptr)  # type: ignore[call-overload]


@dataclass(frozen=True)
class ArmSpec:
    """Ids and limits the controller needs: it knows joints, not tasks."""

    arm_dof_adr: np.ndarray
    """dof (qvel) addresses of the 7 arm joints."""
    arm_qpos_adr: np.ndarray
    """qpos addresses of the 7 arm joints."""
    arm_actuator_ids: np.ndarray
    """torque actuators of the arm, in joint order."""
    torque_low: np.ndarray
    torque_high: np.ndarray
    nullspace_target: np.ndarray
    """joint configuration the nullspace term pulls towards (robot ``init_qpos``, as robosuite)."""
    gripper_actuator_ids: np.ndarray
    gripper_ctrl_range: np.ndarray
    """(2, 2) ctrlrange rows of the finger actuators."""
    eef_site_id: int


class OscController:
    """Steps an ``MjModel``/``MjData`` pair by one 20 Hz action with per-substep OSC_POSE.

    Array views into ``data`` and the struct addresses are cached at construction; ``data``
    must therefore never be replaced (state is restored by writing into it, see
    :mod:`leacl.sim.state`). A MuJoCo *error* (not a warning) inside the compiled loop cannot
    be turned into a Python exception; MuJoCo raises those only for broken models or an
    exhausted arena (LIBERO's arena is 5000 contacts).
    """

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, arm: ArmSpec, n_substeps: int):
        if n_substeps < 1:
            raise ValueError(f"n_substeps must be >= 1, got {n_substeps}")
        self.model = model
        self.data = data
        self.n_substeps = n_substeps
        kp = np.full(6, OSC_KP)
        kd = 2.0 * np.sqrt(kp) * OSC_DAMPING_RATIO
        ctrl_range = np.asarray(arm.gripper_ctrl_range, dtype=np.float64)
        self._params = np.concatenate(
            [
                kp,
                kd,
                np.asarray(arm.nullspace_target, dtype=np.float64),
                np.asarray(arm.torque_low, dtype=np.float64),
                np.asarray(arm.torque_high, dtype=np.float64),
                0.5 * (ctrl_range[:, 1] + ctrl_range[:, 0]),
                0.5 * (ctrl_range[:, 1] - ctrl_range[:, 0]),
            ]
        )
        self._idx = np.concatenate(
            [
                arm.arm_dof_adr,
                arm.arm_qpos_adr,
                arm.arm_actuator_ids,
                arm.gripper_actuator_ids,
                [arm.eef_site_id],
            ]
        ).astype(np.int64)
        if self._params.shape != (_P_END,) or self._idx.shape != (_I_END,):
            raise ValueError("ArmSpec must describe a 7-joint arm with a 2-finger gripper")
        self._site = int(arm.eef_site_id)
        self.state = np.zeros(_S_END)
        self._jac = np.zeros((6, model.nv))
        self._full_m = np.zeros((model.nv, model.nv))
        self._action = np.zeros(7)
        self._no_log = np.zeros((0, model.nu))
        # Cached views: MjData attribute access allocates a new numpy wrapper each time.
        self._qpos = data.qpos
        self._qvel = data.qvel
        self._qfrc_bias = data.qfrc_bias
        self._site_xpos = data.site_xpos
        self._site_xmat = data.site_xmat
        self._ctrl = data.ctrl
        # Raw struct addresses for the compiled loop; valid while model/data live (self holds them).
        self._model_ptr = model._address
        self._data_ptr = data._address
        self.resync()

    @property
    def goal_pos(self) -> np.ndarray:
        return self.state[_S_POS:_S_ORI]

    @property
    def goal_ori(self) -> np.ndarray:
        return self.state[_S_ORI:_S_GRIP].reshape(3, 3)

    @property
    def gripper_command(self) -> np.ndarray:
        """The integrated, normalised finger command (robosuite ``gripper.current_action``)."""
        return self.state[_S_GRIP:_S_END]

    def resync(self) -> None:
        """Reset controller memory to the current pose; call after any state write + ``mj_forward``.

        Equivalent to robosuite's ``controller.update(force=True); controller.reset_goal()`` plus a
        fresh gripper (``current_action = 0``), which stock LIBERO only does on a hard reset.
        """
        self.state[_S_POS:_S_ORI] = self._site_xpos[self._site]
        self.state[_S_ORI:_S_GRIP] = self._site_xmat[self._site]
        self.state[_S_GRIP:_S_END] = 0.0

    def step(self, action: np.ndarray, ctrl_log: np.ndarray | None = None) -> None:
        """Apply one 7-D action (validated by the caller) for ``n_substeps`` physics steps.

        ``ctrl_log``, if given (``n_substeps x nu`` float64), receives every substep's controls,
        e.g. to replay the exact trajectory open loop (the benchmark's physics ceiling).
        """
        if ctrl_log is None:
            ctrl_log = self._no_log
        elif ctrl_log.shape != (self.n_substeps, self.model.nu) or ctrl_log.dtype != np.float64:
            shape = (self.n_substeps, self.model.nu)
            raise ValueError(f"ctrl_log must be float64 of shape {shape}")
        self._action[:] = action
        _control_step(
            self._model_ptr, self._data_ptr, self.n_substeps, self._action, self._jac,
            self._full_m, self._qpos, self._qvel, self._qfrc_bias, self._site_xpos,
            self._site_xmat, self._ctrl, self.state, self._params, self._idx, ctrl_log,
        )
