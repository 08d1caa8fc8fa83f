"""Fast LIBERO simulation: scene built once, fused OSC stepping, soft resets, Gymnasium env.

Importing this package is cheap (no MuJoCo, no LIBERO); :func:`register_envs` registers
``leacl/LIBERO-v0`` with a string entry point, and :mod:`leacl.sim.env` calls it when imported,
so ``gymnasium.make("leacl.sim.env:leacl/LIBERO-v0", ...)`` works without any other import.
"""

from __future__ import annotations

import os

# MuJoCo binds its GL backend when `mujoco` is first imported, and every leacl.sim module
# imports it; default to headless EGL here (as prepare_libero does) so offscreen rendering works
# without a display. An explicit MUJOCO_GL / PYOPENGL_PLATFORM (e.g. osmesa) is kept.
os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", os.environ["MUJOCO_GL"])

ENV_ID = "leacl/LIBERO-v0"


def register_envs() -> None:
    """Register ``leacl/LIBERO-v0`` with Gymnasium (idempotent)."""
    import gymnasium

    if ENV_ID not in gymnasium.registry:
        gymnasium.register(id=ENV_ID, entry_point="leacl.sim.env:LiberoEnv")


__all__ = ["ENV_ID", "register_envs"]
