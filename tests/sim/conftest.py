"""Shared helpers for simulator tests: neutralised stock stepping and scene builders."""

from __future__ import annotations

import numpy as np

from leacl.sim.scene import Scene


def neutralise_stock(scene: Scene, flat: np.ndarray) -> None:
    """Put stock LIBERO in the same start state as a leacl soft reset (docs/simulator.md,
    "Fidelity guarantees").

    ``set_init_state`` alone leaves the controller's cached pose from before the restore and the
    gripper's integrated command from the previous episode; force an update, reset the goal to
    the current pose and recreate the gripper command.
    """
    env = scene.control_env
    env.set_init_state(flat)
    robot = env.env.robots[0]
    robot.controller.update(force=True)
    robot.controller.reset_goal()
    robot.gripper.current_action = np.zeros(robot.gripper.dof)
    scene.data.qacc_warmstart[:] = 0.0


def random_actions(n: int, seed: int) -> np.ndarray:
    """Uniform actions in [-1, 1]; every 7th has zero rotation (robosuite keeps the old goal)."""
    actions = np.random.default_rng(seed).uniform(-1.0, 1.0, size=(n, 7))
    actions[::7, 3:6] = 0.0
    return actions
