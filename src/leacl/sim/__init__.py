"""Fast LIBERO simulation: scene built once, fused OSC stepping, soft resets, Gymnasium env.

Importing this package is cheap (no MuJoCo, no LIBERO); :func:`register_envs` registers
``leacl/LIBERO-v0`` with a string entry point so the simulator loads only on ``gymnasium.make``.
"""

from __future__ import annotations

ENV_ID = "leacl/LIBERO-v0"


def register_envs() -> None:
    """Register ``leacl/LIBERO-v0`` with Gymnasium (idempotent)."""
    import gymnasium

    if ENV_ID not in gymnasium.registry:
        gymnasium.register(id=ENV_ID, entry_point="leacl.sim.env:LiberoEnv")


__all__ = ["ENV_ID", "register_envs"]
