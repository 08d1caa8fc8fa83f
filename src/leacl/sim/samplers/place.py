"""On / In: the object is dropped just above the surface found by ray casts, then settled."""

from __future__ import annotations

from typing import TYPE_CHECKING

import mujoco
import numpy as np

from leacl.sim import state
from leacl.sim.geometry import body_geoms, subtree_bodies
from leacl.sim.predicates import CompiledFormula
from leacl.sim.samplers.base import ConstructionError, _aabb, _Constructor, _fit

if TYPE_CHECKING:
    from leacl.sim.samplers.sampler import InitSampler


# Placement: how objects are put down.
_ENTITY_XY_RADIUS = 0.02
"""LIBERO's On(obj, obj) wants body origins within 3 cm in xy; sample inside 2 cm."""
_DROP_CLEARANCE = 0.003
"""Height (m) above the highest surface under the footprint at which the object is released."""
_MAX_LIFT = 0.015
"""Total height (m) a release pose may be raised to clear contacts the rays did not see."""
_RAY_START_ABOVE = 0.05
"""Rays for On start this far above the support's top."""
_FOOTPRINT_RAYS = np.array([[0.0, 0.0], [0.35, 0.35], [0.35, -0.35], [-0.35, 0.35], [-0.35, -0.35]])
"""Ray offsets as fractions of the object's xy half-extent: centre and four inner points. Bowls
and mugs stand on a base narrower than their box; rays near the box edge hit a plate's rim and
drop the object from too high (it lands tilted and rocks). Whatever the rays miss at the edge
is cleared by lifting (`_lift_clear`)."""
_CANDIDATES = 40
"""Cheap collision-checked pose candidates per attempt before one is settled."""
_SETTLE_MIN, _SETTLE_MAX = 40, 500
"""Physics substeps (2 ms) of settling: at least, at most."""
_SETTLE_SPEED = 0.03
"""The object counts as settled below this speed (m/s, rad/s); velocities are then zeroed."""


# --- On / In ----------------------------------------------------------------------------------


class _PlaceConstructor(_Constructor):
    """Puts a movable object on a support or in a region and lets it settle.

    An xy position is drawn where the predicate wants the object's origin (inside the region's
    box, shrunk by the object's footprint where it fits; within 2 cm of a support object's
    origin). Rays cast down inside the footprint find the highest surface below, and the object
    is released ``_DROP_CLEARANCE`` above it in its current orientation. Poses that interpenetrate
    anything (walls of a container, the arm) are rejected cheaply; an accepted one is stepped
    with everything but the object held in place until it rests, then checked.
    """

    def __init__(self, sampler: InitSampler, family: str, text: str, test: CompiledFormula,
                 obj: str, support: str):
        super().__init__(family, text, test)
        self._sampler = sampler
        scene = sampler.scene
        model, index = scene.model, scene.index
        if obj not in index.objects:
            raise ConstructionError(text, f"'{obj}' is not a movable object of this scene; only "
                                    f"{sorted(index.objects)} can be placed")
        ref = index.objects[obj]
        self._qadr, self._dof, self._body = ref.qpos_adr, ref.dof_adr, ref.body_id
        self._geoms = body_geoms(model, subtree_bodies(model, ref.body_id))
        self._geom_ids = np.flatnonzero(self._geoms)
        self._inside = family == "In"
        self._site: int | None = index.sites.get(support)
        self._support_body: int | None = None
        self._support_geoms: np.ndarray | None = None
        if self._site is None:
            if support in index.objects or support in index.fixtures:
                body = (index.objects.get(support) or index.fixtures[support]).body_id
                self._support_body = body
                self._support_geoms = np.flatnonzero(body_geoms(model, subtree_bodies(model, body)))
            else:
                raise ConstructionError(text, f"'{support}' is not a region, object or fixture "
                                        "this sampler can place onto")
        hold_q = np.ones(model.nq, dtype=bool)
        hold_q[self._qadr : self._qadr + 7] = False
        hold_v = np.ones(model.nv, dtype=bool)
        hold_v[self._dof : self._dof + 6] = False
        self._hold_q, self._hold_v = hold_q, hold_v
        self._group = np.array([1, 0, 0, 0, 0, 0], dtype=np.uint8)  # collision geoms only
        self._hit = np.zeros(1, dtype=np.int32)

    def construct(self, rng: np.random.Generator, max_attempts: int) -> None:
        m, d = self._sampler.scene.model, self._sampler.scene.data
        original = d.qpos[self._qadr : self._qadr + 7].copy()
        mujoco.mj_forward(m, d)
        rel_low, rel_high = self._footprint(d)
        blocked = unsettled = 0
        for _ in range(max_attempts):
            pose = self._candidate(rng, original, rel_low, rel_high)
            if pose is None:
                blocked += 1
                continue
            d.qpos[self._qadr : self._qadr + 7] = pose
            if self._settle() and self.holds(d):
                return
            unsettled += 1
        d.qpos[self._qadr : self._qadr + 7] = original
        d.qvel[self._dof : self._dof + 6] = 0.0
        mujoco.mj_forward(m, d)
        raise ConstructionError(self.text, f"{blocked} attempts found no collision-free pose in "
                                f"{_CANDIDATES} candidates each; in {unsettled} the object did not "
                                "come to rest or the predicate was false where it rested (a "
                                "region may lie above the surface under it)", max_attempts)

    def _footprint(self, d: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
        """The object's world-axis bounding box relative to its origin, current orientation."""
        m = self._sampler.scene.model
        low, high = _aabb(m, d, self._geom_ids)
        origin = d.xpos[self._body]
        return low - origin, high - origin

    def _candidate(self, rng: np.random.Generator, original: np.ndarray, rel_low: np.ndarray,
                   rel_high: np.ndarray) -> np.ndarray | None:
        """A collision-free release pose (xyz + the object's quaternion), or None."""
        m, d = self._sampler.scene.model, self._sampler.scene.data
        quat = original[3:]
        for _ in range(_CANDIDATES):
            xy, ray_z = self._sample_xy(rng, d, rel_low, rel_high)
            d.qpos[self._qadr : self._qadr + 3] = (0.0, 0.0, -10.0)  # out of the rays' way
            mujoco.mj_kinematics(m, d)
            floor = self._surface(d, xy, ray_z, rel_low, rel_high)
            if floor is None:
                continue
            pose = np.concatenate([[xy[0], xy[1], floor - rel_low[2] + _DROP_CLEARANCE], quat])
            if self._lift_clear(pose):
                return pose
        d.qpos[self._qadr : self._qadr + 7] = original
        return None

    def _sample_xy(self, rng: np.random.Generator, d: mujoco.MjData, rel_low: np.ndarray,
                   rel_high: np.ndarray) -> tuple[np.ndarray, float]:
        """Origin xy where the predicate wants it, and the height rays start from."""
        m = self._sampler.scene.model
        if self._site is None:
            assert self._support_body is not None and self._support_geoms is not None
            centre = d.xpos[self._support_body][:2]
            radius = _ENTITY_XY_RADIUS * np.sqrt(rng.uniform())
            angle = rng.uniform(0.0, 2.0 * np.pi)
            top = _aabb(m, d, self._support_geoms)[1][2]
            xy = centre + radius * np.array([np.cos(angle), np.sin(angle)])
            return xy, float(top + _RAY_START_ABOVE)
        pos = d.site_xpos[self._site]
        frame = d.site_xmat[self._site].reshape(3, 3)
        size = m.site_size[self._site]
        if self._inside:
            # LIBERO's in_box: origin strictly inside pos ± |R·size| (world axes).
            half = np.abs(frame @ size)
            xy = np.array([_fit(rng, pos[k] - half[k], pos[k] + half[k], rel_low[k], rel_high[k])
                           for k in range(2)])
            return xy, float(pos[2])
        # LIBERO's under(): |R·(p − pos)|_xy < size_xy, i.e. a box in the site frame.
        local = np.array([_fit(rng, -size[k], size[k], rel_low[k], rel_high[k]) for k in range(2)])
        world = pos + frame.T @ np.array([local[0], local[1], 0.0])
        return world[:2], float(pos[2] + size[2] + _RAY_START_ABOVE)

    def _surface(self, d: mujoco.MjData, xy: np.ndarray, z: float, rel_low: np.ndarray,
                 rel_high: np.ndarray) -> float | None:
        """Highest collision surface hit by rays cast down inside the footprint, or None."""
        m = self._sampler.scene.model
        centre = 0.5 * (rel_low[:2] + rel_high[:2])
        half = 0.5 * (rel_high[:2] - rel_low[:2])
        down = np.array([0.0, 0.0, -1.0])
        best = None
        for frac in _FOOTPRINT_RAYS:
            start = np.array([*(xy + centre + frac * half), z])
            dist = mujoco.mj_ray(m, d, start, down, self._group, True, -1, self._hit)
            if dist < 0:
                return None  # over the edge of everything: nothing to stand on
            best = start[2] - dist if best is None else max(best, start[2] - dist)
        return best

    def _lift_clear(self, pose: np.ndarray) -> bool:
        """Raise ``pose`` (in place) out of any contact, by at most ``_MAX_LIFT`` in total.

        Rays only see visible geoms; an invisible collision geom (the stove's burner plate has
        alpha 0) shows up here as a shallow contact and is cleared by lifting. A deep or lateral
        overlap (a container wall) needs more than the allowance and rejects the pose.
        """
        m, d = self._sampler.scene.model, self._sampler.scene.data
        lifted = 0.0
        while True:
            d.qpos[self._qadr : self._qadr + 7] = pose
            d.qvel[self._dof : self._dof + 6] = 0.0
            mujoco.mj_forward(m, d)
            n = d.ncon
            pairs, dist = d.contact.geom[:n], d.contact.dist[:n]
            mine = self._geoms[pairs[:, 0]] | self._geoms[pairs[:, 1]]
            if not mine.any():
                return True
            raise_by = max(0.0, -float(dist[mine].min())) + _DROP_CLEARANCE
            lifted += raise_by
            if lifted > _MAX_LIFT:
                return False
            pose[2] += raise_by

    def _settle(self) -> bool:
        """Step physics with all but the object held until it rests; True if it came to rest."""
        m, d = self._sampler.scene.model, self._sampler.scene.data
        held_q = d.qpos[self._hold_q].copy()
        time = d.time
        state.clear_dynamics(self._sampler.scene)
        rested = False
        for i in range(_SETTLE_MAX):
            mujoco.mj_step(m, d)
            d.qpos[self._hold_q] = held_q
            d.qvel[self._hold_v] = 0.0
            if i >= _SETTLE_MIN and np.abs(d.qvel[self._dof : self._dof + 6]).max() < _SETTLE_SPEED:
                rested = True
                break
        d.time = time
        state.clear_dynamics(self._sampler.scene)
        mujoco.mj_forward(m, d)
        return rested and bool(np.all(np.isfinite(d.qpos)))


