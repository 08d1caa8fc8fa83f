"""Control modes: what a policy's action commands (`leacl.sim.actions`, `LiberoEnv(control=)`)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from leacl.sim.actions import Wrist, action_size, levelling_rotation, pose_action
from leacl.sim.env import LiberoEnv
from leacl.sim.robot import ELBOW_MARGIN, WRIST_MARGIN, ArmStops

BOWL = "libero_90/KITCHEN_SCENE7_put_the_white_bowl_on_the_plate.bddl"
DOWN = np.array([0.0, 0.0, -1.0])


def _approach(xmat: np.ndarray) -> np.ndarray:
    return np.asarray(xmat).reshape(3, 3)[:, 2]


@pytest.mark.parametrize("tilt", [0.0, 0.3, 1.2, 2.5])
def test_levelling_rotation_turns_the_approach_axis_down_and_keeps_yaw(tilt):
    rng = np.random.default_rng(int(tilt * 10))
    down = Rotation.from_euler("x", np.pi)  # approach axis (z) pointing down
    yaw = Rotation.from_euler("z", rng.uniform(-np.pi, np.pi))
    axis = np.array([*rng.normal(size=2), 0.0])
    frame = Rotation.from_rotvec(axis / np.linalg.norm(axis) * tilt) * yaw * down
    rotvec = levelling_rotation(frame.as_matrix())
    assert rotvec[2] == pytest.approx(0.0, abs=1e-12)
    levelled = Rotation.from_rotvec(rotvec) * frame  # world-frame delta, as OSC applies it
    assert _approach(levelled.as_matrix()) == pytest.approx(DOWN, abs=1e-9)
    assert np.linalg.norm(rotvec) == pytest.approx(tilt, abs=1e-9)


def test_top_down_actions_map_onto_pose_actions():
    level = Rotation.from_euler("x", np.pi).as_matrix()
    action = np.array([0.1, -0.2, 0.3, 0.4, -1.0])
    full = pose_action("top-down", action, level)
    assert full.tolist() == pytest.approx([0.1, -0.2, 0.3, 0.0, 0.0, 0.4, -1.0])
    tipped = Rotation.from_euler("y", 1.0) * Rotation.from_euler("x", np.pi)
    assert np.abs(pose_action("top-down", action, tipped.as_matrix())[3:5]).max() == 1.0
    pose = np.arange(7.0)
    assert pose_action("pose", pose, level) is pose
    assert (action_size("pose"), action_size("top-down")) == (7, 5)
    with pytest.raises(ValueError, match="control must be one of"):
        action_size("joint")


@pytest.mark.sim
def test_top_down_control_keeps_the_gripper_pointing_down():
    """Random actions tip the gripper under pose control; under top-down the same random
    position/yaw/gripper actions leave it within a few degrees of straight down."""
    tilts = {}
    for control in ("pose", "top-down"):
        env = LiberoEnv(BOWL, horizon=40, control=control)
        try:
            assert env.action_space.shape == (action_size(control),)
            env.reset(seed=0)
            rng = np.random.default_rng(0)
            worst = 0.0
            for _ in range(40):
                env.step(rng.uniform(-1.0, 1.0, size=env.action_space.shape))
                approach = _approach(env.scene.data.site_xmat[env.scene.index.eef_site_id])
                worst = max(worst, float(np.degrees(np.arccos(np.clip(approach @ DOWN, -1, 1)))))
            tilts[control] = worst
            with pytest.raises(ValueError, match="shape"):
                env.step(np.zeros(12 - action_size(control)))
        finally:
            env.close()
    assert tilts["pose"] > 30.0
    assert tilts["top-down"] < 8.0


def test_top_down_yaw_is_clipped_to_the_room_the_wrist_has():
    level = Rotation.from_euler("x", np.pi).as_matrix()
    action = np.array([0.0, 0.0, 0.0, 0.8, 1.0])
    assert pose_action("top-down", action, level, (-1.0, 1.0))[5] == pytest.approx(0.8)
    assert pose_action("top-down", action, level, (-1.0, 0.1))[5] == pytest.approx(0.2)
    assert pose_action("top-down", -action, level, (0.0, 1.0))[5] == pytest.approx(0.0)


class _Data:
    def __init__(self, angle: float, axis_z: float):
        self.qpos = np.array([angle])
        self.xaxis = np.array([[0.0, 0.0, axis_z]])


@pytest.mark.parametrize("axis_z", [1.0, -1.0])
def test_wrist_yaw_room_stops_short_of_either_end_and_never_pushes_back(axis_z):
    wrist = Wrist(joint_id=0, qpos_adr=0, low=-2.0, high=2.0, margin=WRIST_MARGIN)
    low, high = wrist.yaw_room(_Data(1.0, axis_z))
    forward = (-2.0 + WRIST_MARGIN - 1.0, 2.0 - WRIST_MARGIN - 1.0)  # joint-angle room
    assert (low, high) == pytest.approx(forward if axis_z > 0 else (-forward[1], -forward[0]))
    for angle in (2.0, 2.0 - WRIST_MARGIN / 2, -2.0):  # at or inside the margin of an end
        low, high = wrist.yaw_room(_Data(angle, axis_z))
        assert low <= 0.0 <= high
        turn = high if (axis_z > 0) == (angle > 0) else low  # the yaw toward that end
        assert turn == 0.0


class _Model:
    """The joint lookups `Wrist.of` makes, for one joint of range [-2, 2]."""

    jnt_range = np.array([[-2.0, 2.0]])
    jnt_qposadr = np.array([0])

    def joint(self, name: str):
        return type("Joint", (), {"id": 0})()


def test_wrist_margin_must_leave_the_joint_a_range():
    assert Wrist.of(_Model(), "j", 0.0).margin == 0.0
    assert Wrist.of(_Model(), "j", None).yaw_room(_Data(2.0, 1.0)) == (-np.inf, np.inf)
    for margin in (-0.1, 2.0, 3.0):
        with pytest.raises(ValueError, match="wrist_margin must be >= 0 and below half"):
            Wrist.of(_Model(), "j", margin)


@pytest.mark.sim
def test_top_down_yaw_does_not_turn_the_wrist_onto_its_stop():
    """Full yaw one way for 120 steps (the controller turns ~0.06 rad a step: more than the
    wrist's range from LIBERO's initial posture either way) reaches the end of the wrist's
    range under pose control and under top-down with a margin of 0 or none, and stops the
    margin short of it otherwise (`WRIST_MARGIN` by default)."""
    margins = {}
    for label, control, yaw_at, margin in (("top-down", "top-down", 3, WRIST_MARGIN),
                                           ("top-down 0.4", "top-down", 3, 0.4),
                                           ("top-down 0", "top-down", 3, 0.0),
                                           ("top-down free", "top-down", 3, None),
                                           ("pose", "pose", 5, WRIST_MARGIN)):
        env = LiberoEnv(BOWL, horizon=500, control=control, stops=ArmStops(wrist=margin))
        try:
            wrist = env.wrist
            closest = np.inf
            for sign in (1.0, -1.0):
                env.reset(seed=0)
                action = np.zeros(action_size(control))
                action[yaw_at] = sign
                for _ in range(120):
                    env.step(action)
                    angle = env.scene.data.qpos[wrist.qpos_adr]
                    closest = min(closest, angle - wrist.low, wrist.high - angle)
            margins[label] = closest
        finally:
            env.close()
    assert margins["pose"] < 0.02
    assert margins["top-down 0"] < 0.02
    assert margins["top-down free"] < 0.02
    assert margins["top-down"] == pytest.approx(WRIST_MARGIN, abs=0.03)
    assert margins["top-down 0.4"] == pytest.approx(0.4, abs=0.03)


@pytest.mark.sim
def test_top_down_keeps_the_elbow_bent_and_the_hand_can_always_come_back_in():
    """The hand pushed away from the robot for 120 steps straightens the arm onto LIBERO's
    elbow stop under pose control and under top-down without a margin; under top-down with
    one the elbow stops `ELBOW_MARGIN` short, and pulling the hand back in bends it again."""
    results = {}
    for label, control, elbow_margin in (("kept", "top-down", ELBOW_MARGIN),
                                         ("free", "top-down", None),
                                         ("pose", "pose", ELBOW_MARGIN)):
        env = LiberoEnv(BOWL, horizon=500, control=control, stops=ArmStops(elbow=elbow_margin))
        try:
            env.reset(seed=0)
            model, data = env.scene.model, env.scene.data
            joint = model.joint(env.scene.index.arm_joint_names[3]).id
            angle_at = model.jnt_qposadr[joint]
            hand = data.site_xpos[env.scene.index.eef_site_id]
            away = hand[:2] - data.xpos[model.body("robot0_base").id][:2]
            action = np.zeros(action_size(control))
            action[:2] = away / np.linalg.norm(away)  # away from the robot, level
            action[-1] = -1.0
            straightest = -np.inf
            for _ in range(120):
                env.step(action)
                straightest = max(straightest, float(data.qpos[angle_at]))
            action[:2] = -action[:2]
            for _ in range(20):
                env.step(action)
            results[label] = (straightest, float(data.qpos[angle_at]))
        finally:
            env.close()
    libero_stop = -0.0698
    assert results["pose"][0] > libero_stop - 0.05
    assert results["free"][0] > libero_stop - 0.05
    assert results["kept"][0] == pytest.approx(libero_stop - ELBOW_MARGIN, abs=0.03)
    assert results["kept"][1] < results["kept"][0] - 0.5  # the hand came back in


@pytest.mark.sim
def test_the_panda_arm_reaches_furthest_short_of_its_elbow_stop():
    """Why the elbow's stop moves in (docs/simulator.md, "Control modes"): the shoulder-wrist
    distance peaks near -0.45 rad and shrinks by over 1 cm toward LIBERO's stop (-0.07), where
    pulling the hand in would turn the elbow into its stop."""
    import mujoco

    env = LiberoEnv(BOWL, horizon=10)
    try:
        env.reset(seed=0)
        model, data = env.scene.model, env.scene.data
        names = env.scene.index.arm_joint_names
        elbow = model.joint(names[3]).id
        angles = np.linspace(-2.0, float(model.jnt_range[elbow][1]), 200)
        reach = []
        for angle in angles:
            data.qpos[model.jnt_qposadr[elbow]] = angle
            mujoco.mj_kinematics(model, data)
            shoulder, wrist = (data.xanchor[model.joint(n).id] for n in (names[1], names[5]))
            reach.append(float(np.linalg.norm(wrist - shoulder)))
    finally:
        env.close()
    peak = int(np.argmax(reach))
    assert -0.6 < angles[peak] < -0.3
    assert reach[-1] < reach[peak] - 0.01
