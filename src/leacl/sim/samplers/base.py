"""What every literal family shares: the constructor base class, the error, the order in
which families are built, and small model helpers."""

from __future__ import annotations

from collections.abc import Callable

import mujoco
import numpy as np

from leacl.sim.predicates import CompiledFormula

Point = Callable[[mujoco.MjData], np.ndarray]
"""Where a place is in a given state (a world position)."""

#: Order in which families are constructed: joints first (they change what the arm and objects
#: may collide with), then the arm's rest posture, then objects, then the arm pose that must
#: avoid them.
_ORDER = {"True": 0, "Open": 1, "Close": 1, "TurnOn": 1, "TurnOff": 1, "Reset": 2, "On": 3,
          "In": 3, "Reach": 4, "Grasp": 4, "Lift": 4, "Align": 4, "Proximity": 4,
          "GripperOut": 5}
CONSTRUCTIBLE: tuple[str, ...] = tuple(_ORDER)
"""Predicates :func:`realize` can make true (the vocabulary's ``init_realizable`` ones)."""


class ConstructionError(RuntimeError):
    """A literal cannot be made true here: wrong family, impossible, or out of attempts."""

    def __init__(self, literal: str, reason: str, attempts: int | None = None):
        self.literal = literal
        self.reason = reason
        self.attempts = attempts
        tried = f" after {attempts} attempts" if attempts is not None else ""
        super().__init__(f"cannot construct {literal}{tried}: {reason}")


class _Constructor:
    """One literal bound to a scene: its predicate test and (in subclasses) how to make it hold.

    The base class is the trivial family (True), which always holds.
    """

    def __init__(self, family: str, text: str, test: CompiledFormula):
        self.family = family
        self.text = text
        self._test = test
        self.gripper_command: np.ndarray | None = None
        """Set by a construction that leaves the fingers holding something: the controller's
        finger command to keep (a reset's controller resync would otherwise open them)."""

    def holds(self, data: mujoco.MjData) -> bool:
        return self._test(data)

    def construct(self, rng: np.random.Generator, max_attempts: int) -> None:
        """Write a state where the literal holds, followed by ``mj_forward``; or raise."""
        raise ConstructionError(self.text, "it does not hold and has no way to be made true")



# --- model helpers ----------------------------------------------------------------------------


def _joint_id(model: mujoco.MjModel, name: str) -> int:
    idx = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
    if idx < 0:
        raise KeyError(f"joint {name!r} not in the model")
    return idx


def _aabb(model: mujoco.MjModel, d: mujoco.MjData,
          geoms: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """World axis-aligned box of geoms from MuJoCo's per-geom local boxes (tight for meshes)."""
    rot = d.geom_xmat[geoms].reshape(-1, 3, 3)
    local = model.geom_aabb[geoms]
    centre = d.geom_xpos[geoms] + np.einsum("nij,nj->ni", rot, local[:, :3])
    extent = np.einsum("nij,nj->ni", np.abs(rot), local[:, 3:])
    return (centre - extent).min(axis=0), (centre + extent).max(axis=0)


def _fit(rng: np.random.Generator, low: float, high: float, rel_low: float,
         rel_high: float) -> float:
    """A coordinate in (low, high) for the origin; the whole footprint inside when it fits."""
    fit_low, fit_high = low - rel_low, high - rel_high
    if fit_low < fit_high:
        return float(rng.uniform(fit_low, fit_high))
    margin = 0.1 * (high - low)
    return float(rng.uniform(low + margin, high - margin))
