"""Offscreen rendering gives a real (non-blank) frame headless."""

from __future__ import annotations

import numpy as np
import pytest

from leacl.sim import state
from leacl.sim.scene import Scene, load_init_states

pytestmark = pytest.mark.sim


def test_agentview_frame_is_not_blank() -> None:
    scene = Scene.build("drawer")
    try:
        state.soft_reset(scene, load_init_states("drawer")[0])
        from leacl.sim.render import FrameRenderer

        try:
            renderer = FrameRenderer(scene.model, 128, 128)
        except Exception as err:  # no usable GL backend on this machine
            pytest.skip(f"no offscreen GL backend (MUJOCO_GL): {type(err).__name__}: {err}")
        with renderer:
            frame = renderer.render(scene.data, "agentview")
            with pytest.raises(KeyError, match="agentview"):
                renderer.render(scene.data, "no_such_camera")
        assert frame.shape == (128, 128, 3) and frame.dtype == np.uint8
        assert frame.std() > 10, "a blank or single-colour frame"
        assert len(np.unique(frame.reshape(-1, 3), axis=0)) > 100
    finally:
        scene.close()
