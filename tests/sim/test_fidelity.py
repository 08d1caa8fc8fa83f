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
