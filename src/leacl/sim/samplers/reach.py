"""Reach: a target near the place, then the arm's IK (`ik.py`)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import mujoco
import numpy as np

from leacl.sim.predicates import CompiledFormula
from leacl.sim.samplers.base import ConstructionError, Point, _Constructor
from leacl.sim.samplers.ik import ArmIK, axis_angle, rotation_between

if TYPE_CHECKING:
    from leacl.sim.samplers.sampler import InitSampler


# Reach: where the target lies and how IK runs.
_REACH_RADIUS = (0.8, 0.97)
"""Target distance from the place, as fractions of the tolerance (inside, never on the edge).
Near the place the open fingers touch the handle or object itself: Reach within 2 cm of the
drawer handle from 50 of LIBERO's initial states built 6 starts with (0.5, 0.9) and tilt
(0.3, 0.7), 31 with these values (2.5 cm: 33 and 50; benchmarks/results/reach_starts.md)."""
_REACH_FRONT = 0.3
"""Minimum cosine between the target offset and the horizontal direction to the robot base."""
_REACH_SPREAD = 0.4
"""Std of the Gaussian added to the free direction before normalising (direction spread)."""
_REACH_MIN_Z = -0.1
"""Lowest z component of the unit offset: targets below a place mostly put fingers on the
table."""
_IK_CANDIDATES = 4
"""IK solutions (random target and hand turn each) per attempt; one costs ~1.5-4 ms."""
_IK_TILT = (0.6, 1.0)
"""Blend of the approach axis from its start toward pointing at the place (1: straight at it).
Measured on the drawer handle at d = 0.05: 0 (kept) accepts ~5 % of IK solutions, 0.3-0.7 ~35 %;
at d = 0.02 tilting further builds more starts (with the radius above: see there)."""
_IK_MAX_TURN = np.pi / 2
"""Largest turn (rad) of the hand about its approach axis; ±90° covers both finger spreads."""

# --- Reach ------------------------------------------------------------------------------------


class _ReachConstructor(_Constructor):
    """Puts the end effector within ``d`` of a place by IK on the arm.

    The target is drawn at a random distance inside the tolerance, on the free side of the place:
    away from the fixture that carries it (in front of a handle or knob, not inside the cabinet),
    or above and toward the robot for an object. The hand keeps its start orientation up to two
    sampled changes that decide whether it fits in front of a fixture at all: its approach axis is
    tilted part of the way toward pointing at the place, and it is turned about that axis (a
    gripper pointing straight down at the drawer handle 5 cm above the table hits the cabinet in
    ~95 % of IK solutions, see ``_IK_TILT``). Damped least squares on
    ``mj_jacSite`` of the eef site moves the 7 arm joints within their limits; fingers are
    untouched. A solution is rejected if the arm touches the scene or the predicate still fails.
    """

    def __init__(self, sampler: InitSampler, family: str, text: str, test: CompiledFormula,
                 point: Point, owner_body: int | None, tolerance: float):
        super().__init__(family, text, test)
        self._sampler = sampler
        self._point = point
        self._owner_body = owner_body
        self._tolerance = tolerance
        self._ik = ArmIK(sampler.scene)
        self._site, self._hand = self._ik.site, self._ik.hand
        self._qadr, self._dof, self._base = self._ik.qpos_adr, self._ik.dof_adr, self._ik.base_body

    def construct(self, rng: np.random.Generator, max_attempts: int) -> None:
        m, d = self._sampler.scene.model, self._sampler.scene.data
        start = d.qpos[self._qadr].copy()
        start_rot = d.site_xmat[self._site].reshape(3, 3).copy()
        approach = d.site_xpos[self._site] - d.xpos[self._hand]
        approach /= max(np.linalg.norm(approach), 1e-9)
        place = self._point(d).copy()
        outward = self._outward(d, place)
        misses = collisions = 0
        for _ in range(max_attempts * _IK_CANDIDATES):
            offset = self._offset(rng, outward)
            goal_rot = _turned(start_rot, approach, -offset / np.linalg.norm(offset), rng)
            d.qpos[self._qadr] = start
            self._ik.solve(place + offset, goal_rot)
            d.qvel[self._dof] = 0.0
            mujoco.mj_forward(m, d)
            if self._sampler.robot_collides():
                collisions += 1
            elif not self.holds(d):
                misses += 1
            else:
                return
        d.qpos[self._qadr] = start
        mujoco.mj_forward(m, d)
        raise ConstructionError(self.text, f"of {_IK_CANDIDATES} IK solutions per attempt, "
                                f"{collisions} left the arm touching the scene and {misses} "
                                f"missed the {self._tolerance:g} m tolerance", max_attempts)

    def _outward(self, d: mujoco.MjData, place: np.ndarray) -> np.ndarray:
        """Unit direction of free space at the place: horizontally away from the fixture that
        carries it, or (object, or a place at its fixture's origin) up and toward the robot."""
        if self._owner_body is not None:
            away = place - d.xpos[self._owner_body]
            away[2] = 0.0
            if np.linalg.norm(away) > 0.01:
                return away / np.linalg.norm(away)
        toward = d.xpos[self._base] - place
        toward[2] = 0.0
        toward /= max(np.linalg.norm(toward), 1e-9)
        up = toward + np.array([0.0, 0.0, 2.0])
        return up / np.linalg.norm(up)

    def _offset(self, rng: np.random.Generator, outward: np.ndarray) -> np.ndarray:
        """A random offset inside the tolerance, in the cone around ``outward``."""
        while True:
            direction = outward + rng.normal(0.0, _REACH_SPREAD, 3)
            norm = np.linalg.norm(direction)
            if (norm > 1e-9 and direction @ outward >= _REACH_FRONT * norm
                    and direction[2] >= _REACH_MIN_Z * norm):
                break
        radius = rng.uniform(*_REACH_RADIUS) * self._tolerance
        return direction / norm * radius


def _turned(start_rot: np.ndarray, approach: np.ndarray, at_place: np.ndarray,
            rng: np.random.Generator) -> np.ndarray:
    """``start_rot`` with its approach axis tilted a random part of the way toward ``at_place``
    and then turned by a random angle about the new approach axis."""
    tilt = rng.uniform(*_IK_TILT)
    new_axis = (1.0 - tilt) * approach + tilt * at_place
    new_axis /= max(float(np.linalg.norm(new_axis)), 1e-9)
    tilt_rot = rotation_between(approach, new_axis)
    turn = axis_angle(new_axis, rng.uniform(-_IK_MAX_TURN, _IK_MAX_TURN))
    return turn @ tilt_rot @ start_rot
