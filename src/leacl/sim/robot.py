"""Names and constants of the robot in every LIBERO scene: robosuite 1.4's Panda on LIBERO's
mount, with its default gripper. One place for what the scene index, the predicates and the
samplers look up by name."""

from __future__ import annotations

import math
from dataclasses import dataclass

ARM_JOINTS = tuple(f"robot0_joint{i}" for i in range(1, 8))
"""The 7 arm joints, base to wrist."""
EEF_SITE = "gripper0_grip_site"
"""The point between the fingers; LIBERO+'s `get_gripper_site_pos`."""
GRIPPER_ROOT_BODY = "gripper0_right_gripper"
FINGERPAD_GEOMS = ("gripper0_finger1_pad_collision", "gripper0_finger2_pad_collision")
"""robosuite `_check_grasp`: both pads must touch the object."""
FIRST_FINGER_JOINT = "gripper0_finger_joint1"
PANDA_INIT_QPOS = (0.0, -0.161037389, 0.0, -2.44459747, 0.0, 2.2267522, math.pi / 4)
"""LIBERO's `MountedPanda.init_qpos` (not stored in the MjModel; a built scene reads the same
values from its robot, `SceneIndex.arm_init_qpos`): the target of Reset."""
ELBOW_MARGIN = 0.75
"""How far in (rad) from the high end of its range (straight, −0.07 rad) ``top-down`` control
moves the elbow's (`ARM_JOINTS[3]`) stop unless a run says otherwise
(`leacl.sim.actions.bend_elbow_stop`, `TrainConfig.elbow_margin`): −0.82 rad keeps it on the
bent side of the arm's singular posture (near −0.45 rad, where the shoulder-wrist distance
peaks)."""
WRIST_MARGIN = 0.15
"""Closest (rad) a ``top-down`` yaw brings the wrist (`ARM_JOINTS[-1]`) to an end of its range
unless a run says otherwise (`leacl.sim.actions.Wrist`, `TrainConfig.wrist_margin`)."""


@dataclass(frozen=True)
class ArmStops:
    """How far ``top-down`` control keeps two arm joints from their stops (rad; None: not
    kept): the wrist's yaw from either end of its range (`leacl.sim.actions.Wrist`), and the
    elbow from straight by a stop moved in (`leacl.sim.actions.bend_elbow_stop`). A run records
    its own (`TrainConfig.arm_stops`)."""

    wrist: float | None = WRIST_MARGIN
    elbow: float | None = ELBOW_MARGIN


DEFAULT_STOPS = ArmStops()
"""The stops a new run keeps."""
