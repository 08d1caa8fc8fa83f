"""What a policy's action means: the control modes a `LiberoEnv` offers.

- ``pose`` (LIBERO's own): 7 numbers, OSC_POSE deltas of the end effector's position (x, y, z,
  1 = 5 cm) and orientation (axis-angle in the world frame, 1 = 0.5 rad), then the gripper
  (−1 open, +1 closed).
- ``top-down``: 5 numbers, position (x, y, z), yaw (rotation about the world's vertical) and the
  gripper. Roll and pitch are not the policy's: every step the env commands the rotation that
  turns the gripper's approach axis back to pointing straight down, as at LIBERO's initial arm
  posture. A held object then cannot be tipped by the wrist, the usual action space of
  tabletop pick-and-place learning (docs/simulator.md, "Control modes"). The yaw stops a
  margin (`leacl.sim.robot.WRIST_MARGIN` unless told) short of the ends of the wrist joint's
  range (`Wrist`): a policy whose yaw is noise would otherwise turn the wrist onto its stop and
  leave it there.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from leacl.sim.controller import OSC_ROT_SCALE
from leacl.sim.robot import WRIST_MARGIN

CONTROLS: tuple[str, ...] = ("pose", "top-down")
_SIZES = {"pose": 7, "top-down": 5}
_DOWN = np.array([0.0, 0.0, -1.0])
_NO_LIMIT = (-np.inf, np.inf)


@dataclass(frozen=True)
class Wrist:
    """The arm's last joint, which a ``top-down`` yaw turns: its ids, range and the margin
    (rad) the yaw keeps from either end of it (0: the yaw turns it up to its stop and no
    further; None: the yaw is never cut and may push the joint against its stop)."""

    joint_id: int
    qpos_adr: int
    low: float
    high: float
    margin: float | None

    @classmethod
    def of(cls, model: Any, name: str, margin: float | None = WRIST_MARGIN) -> Wrist:
        """The joint ``name`` of ``model`` (the Panda's ``robot0_joint7``); a ValueError when
        ``margin`` is negative or leaves the joint no range."""
        joint = model.joint(name)
        low, high = (float(x) for x in model.jnt_range[joint.id])
        if margin is not None and not 0.0 <= margin < (high - low) / 2:
            raise ValueError(f"wrist_margin must be >= 0 and below half the range of {name} "
                             f"({(high - low) / 2:.2f} rad), got {margin}")
        return cls(int(joint.id), int(model.jnt_qposadr[joint.id]), low, high,
                   None if margin is None else float(margin))

    def yaw_room(self, data: Any) -> tuple[float, float]:
        """The world yaw (rad about +z; lowest, highest) a step may command before the joint
        comes within `margin` of an end of its range (any, with no margin). Never a push back
        inside: the interval always holds 0."""
        if self.margin is None:
            return _NO_LIMIT
        angle = float(data.qpos[self.qpos_adr])
        below = min(0.0, self.low + self.margin - angle)  # joint-angle change allowed
        above = max(0.0, self.high - self.margin - angle)
        if data.xaxis[self.joint_id][2] >= 0.0:  # yaw about +z turns the joint forward
            return below, above
        return -above, -below


def bend_elbow_stop(model: Any, elbow: str, margin: float | None) -> None:
    """Move the high end of the joint ``elbow``'s range (straight; the Panda's
    ``robot0_joint4``) ``margin`` rad in, in ``model`` (None: leave it). The Panda's elbow is
    offset: the shoulder-wrist distance peaks near −0.45 rad, the arm's singular posture, and
    between it and LIBERO's stop (−0.07) pulling the hand in would turn the elbow past that
    stop, so the controller cannot; a stop on the bent side of the peak keeps the arm where it
    always can (docs/simulator.md, "Control modes"). A ValueError when ``margin`` is negative
    or wider than the range."""
    if margin is None:
        return
    joint = model.joint(elbow).id
    low, high = (float(x) for x in model.jnt_range[joint])
    if not 0.0 <= margin < high - low:
        raise ValueError(f"elbow_margin must be >= 0 and below the range of {elbow} "
                         f"({high - low:.2f} rad), got {margin}")
    model.jnt_range[joint, 1] = high - margin


def checked_control(control: str) -> str:
    """``control`` if it is one of `CONTROLS`; a ValueError naming them otherwise."""
    if control not in CONTROLS:
        raise ValueError(f"control must be one of {', '.join(CONTROLS)}, got {control!r}")
    return control


def action_size(control: str) -> int:
    """Length of the policy's action under ``control``."""
    return _SIZES[checked_control(control)]


def levelling_rotation(eef_xmat: np.ndarray) -> np.ndarray:
    """The world-frame axis-angle (rad) that turns the end effector's approach axis (the third
    column of its site frame ``eef_xmat``, 3×3) onto straight down; its vertical component is
    0, so it changes no yaw."""
    approach = np.asarray(eef_xmat, dtype=np.float64).reshape(3, 3)[:, 2]
    axis = np.cross(approach, _DOWN)
    sine = float(np.linalg.norm(axis))
    angle = float(np.arctan2(sine, float(np.dot(approach, _DOWN))))
    if sine < 1e-12:
        # Already down (angle 0), or exactly up: any horizontal axis turns it down.
        return np.zeros(3) if angle < 1.0 else np.array([np.pi, 0.0, 0.0])
    return axis / sine * angle


def pose_action(control: str, action: np.ndarray, eef_xmat: np.ndarray,
                yaw_room: tuple[float, float] = _NO_LIMIT) -> np.ndarray:
    """The 7-number OSC_POSE action that ``action`` (the policy's, under ``control``) commands
    when the end effector's site frame is ``eef_xmat``. ``top-down``: position and gripper as
    given, roll/pitch from :func:`levelling_rotation` (scaled down to at most one step's
    0.5 rad), yaw as given but clipped to ``yaw_room`` (rad, `Wrist.yaw_room`); the
    controller turns by the combined axis-angle, so a large tilt levels over a few steps."""
    if checked_control(control) == "pose":
        return action
    full = np.empty(7, dtype=np.float64)
    full[:3] = action[:3]
    level = levelling_rotation(eef_xmat)[:2] / OSC_ROT_SCALE
    full[3:5] = level / max(1.0, float(np.linalg.norm(level)))
    full[5] = np.clip(action[3], yaw_room[0] / OSC_ROT_SCALE, yaw_room[1] / OSC_ROT_SCALE)
    full[6] = action[4]
    return full
