"""Our fused OSC stepping reproduces stock LIBERO ``ControlEnv`` trajectories exactly."""

from __future__ import annotations

import numpy as np
import pytest

from leacl.sim import state
from leacl.sim.scene import BENCHMARK_SCENES, Scene, load_init_states

from .conftest import neutralise_stock, random_actions

pytestmark = pytest.mark.sim

N_ACTIONS = 200
TOLERANCE_M = 1e-6


@pytest.mark.parametrize("key", sorted(BENCHMARK_SCENES))
def test_trajectory_matches_stock_controlenv(key: str) -> None:
    """Same init file state, same 200 random actions: qpos and eef within 1e-6 of stock."""
    scene = Scene.build(key)
    try:
        init = load_init_states(key)[0]
        actions = random_actions(N_ACTIONS, seed=1)
        eef = scene.index.eef_site_id

        neutralise_stock(scene, init)
        stock_qpos, stock_eef = [], []
        for action in actions:
            scene.control_env.step(action)
            stock_qpos.append(scene.data.qpos.copy())
            stock_eef.append(scene.data.site_xpos[eef].copy())

        state.soft_reset(scene, init)
        ours_qpos, ours_eef = [], []
        for action in actions:
            scene.step(action)
            ours_qpos.append(scene.data.qpos.copy())
            ours_eef.append(scene.data.site_xpos[eef].copy())

        moved = np.abs(np.array(stock_eef)[-1] - np.array(stock_eef)[0]).max()
        assert moved > 0.01, "random actions should move the end effector"
        assert np.abs(np.array(ours_qpos) - np.array(stock_qpos)).max() < TOLERANCE_M
        assert np.abs(np.array(ours_eef) - np.array(stock_eef)).max() < TOLERANCE_M
    finally:
        scene.close()


def _deviations(scene: Scene, start: np.ndarray, actions: np.ndarray) -> np.ndarray:
    """Per-step max |qpos| difference between stock LIBERO and us from the same start."""
    neutralise_stock(scene, start)
    stock = []
    for action in actions:
        scene.control_env.step(action)
        stock.append(scene.data.qpos.copy())
    return np.abs(_ours(scene, start, actions) - np.array(stock)).max(axis=1)


def _ours(scene: Scene, start: np.ndarray, actions: np.ndarray) -> np.ndarray:
    state.soft_reset(scene, start)
    ours = []
    for action in actions:
        scene.step(action)
        ours.append(scene.data.qpos.copy())
    return np.array(ours)


def test_singular_arm_start_matches_stock() -> None:
    """Arm straight up (all joints 0): near-singular operational-space inertia, same result."""
    scene = Scene.build("moka")
    try:
        start = load_init_states("moka")[0].copy()
        start[1 + scene.index.arm_qpos_adr] = 0.0
        assert _deviations(scene, start, random_actions(30, seed=2)).max() < TOLERANCE_M
    finally:
        scene.close()


@pytest.mark.slow
@pytest.mark.parametrize("key", sorted(BENCHMARK_SCENES))
def test_matches_stock_wherever_the_dynamics_are_predictable(key: str) -> None:
    """200 actions from three more init states per scene, compared up to the chaos horizon.

    Violent random actions drive some starts into contact bifurcations (a can tipping or not)
    where a 1e-15 change of the start changes the outcome by millimetres, in our simulator and
    in stock alike; no reimplementation that is not bitwise identical can agree past that point.
    So the horizon is measured (first step where a 1e-15-perturbed run of ours departs by 1e-9)
    and ours must match stock within 1e-6 m up to it, and for at least 100 steps.
    """
    scene = Scene.build(key)
    scene.control_env.env.ignore_done = True  # several runs exceed LIBERO's horizon
    try:
        inits = load_init_states(key)
        for seed, row in enumerate((5, 17, 42)):
            start, actions = inits[row], random_actions(N_ACTIONS, seed=seed)
            deviation = _deviations(scene, start, actions)
            nudged = start.copy()
            nudged[1] += 1e-15
            sensitivity = np.abs(_ours(scene, nudged, actions) - _ours(scene, start, actions))
            departed = np.flatnonzero(sensitivity.max(axis=1) > 1e-9)
            horizon = int(departed[0]) if departed.size else N_ACTIONS
            assert horizon >= 100, f"init {row}: chaotic after {horizon} steps"
            assert deviation[:horizon].max() < TOLERANCE_M, f"init {row}, horizon {horizon}"
    finally:
        scene.close()
