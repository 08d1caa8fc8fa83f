"""Offscreen RGB frames of a scene for videos and debugging — never on the training hot path.

A frame costs ~60 ms on CPU (vertex-bound kitchen meshes; docs/simulator.md, Rendering), about
80 env steps, so render every k-th step into a separate :class:`FrameRenderer`. The GL backend
is whatever ``MUJOCO_GL`` selects (``prepare_libero`` defaults it to EGL; OSMesa needs the
``libosmesa6`` system package).
"""

from __future__ import annotations

from types import TracebackType

import mujoco
import numpy as np

#: robosuite puts collision geoms in group 0; drawing them paints the arm green.
COLLISION_GROUP = 0


class FrameRenderer:
    """A ``mujoco.Renderer`` with collision geoms and sites hidden; use as a context manager.

    :param model: the scene's ``MjModel``; its offscreen buffer (``<visual><global
        offwidth/offheight>``) bounds ``width``/``height``.
    """

    def __init__(self, model: mujoco.MjModel, width: int = 256, height: int = 256):
        self._renderer = mujoco.Renderer(model, height=height, width=width)
        self._option = mujoco.MjvOption()
        self._option.geomgroup[COLLISION_GROUP] = 0
        # Sites are markers (grip-site cylinder, region boxes) that stock LIBERO makes invisible.
        self._option.sitegroup[:] = 0
        self._model = model

    def render(self, data: mujoco.MjData, camera: str = "agentview",
               out: np.ndarray | None = None) -> np.ndarray:
        """RGB uint8 frame (height, width, 3) of ``camera`` for the current ``data``."""
        cam = mujoco.mj_name2id(self._model, mujoco.mjtObj.mjOBJ_CAMERA, camera)
        if cam < 0:
            names = [mujoco.mj_id2name(self._model, mujoco.mjtObj.mjOBJ_CAMERA, i)
                     for i in range(self._model.ncam)]
            raise KeyError(f"no camera {camera!r}; this scene has {names}")
        self._renderer.update_scene(data, camera=cam, scene_option=self._option)
        return self._renderer.render(out=out)

    def close(self) -> None:
        self._renderer.close()

    def __enter__(self) -> FrameRenderer:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()
