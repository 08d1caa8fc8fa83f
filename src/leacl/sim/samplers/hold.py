"""Grasp / Lift / Align / Proximity: a start with the object held in a closed two-finger grasp.

The hold is made physically, not written: the open hand is put around the object by IK, the
fingers close under the simulator for ``_CLOSE_STEPS`` control steps, and the object is carried
to where the literal wants it by the same OSC controller the policy drives. Whatever the start,
moving the arm with the gripper closed moves the object and opening the gripper drops it.

Grasp candidates, for the place ``x`` (an object, or a site such as a handle):

* a site, or an object narrow enough for the open gripper along one horizontal side: the eef
  goes to the box centre (the top part of an object), fingers across the narrow side;
* a wide object (a bowl, a mug with its handle, a plate): the eef goes to a point of its rim,
  fingers across the rim (radially), closing on the wall.

Movable places are approached from above; a fixture's site (a drawer handle) from its free
side, as Reach aims (away from the fixture's body).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import mujoco
import numpy as np

from leacl.sim import state
from leacl.sim.geometry import GeomsBox, any_contact, codes_except, contact_pairs
from leacl.sim.predicates import CompiledFormula
from leacl.sim.samplers.base import ConstructionError, _Constructor
from leacl.sim.samplers.ik import ArmIK
from leacl.sim.scene import Scene
from leacl.spec.model import Name

if TYPE_CHECKING:
    from leacl.sim.samplers.sampler import InitSampler

_CANDIDATES = 10
"""Grasp poses tried per attempt."""
_NARROW = 0.065
"""An object at most this wide (m) along one horizontal side is grasped across that side; a
wider one by its rim (the Panda's fingers open to 8 cm)."""
_RIM_INSET = (0.1, 0.25)
"""Rim grasps: the eef goes this fraction of the half-extent inside the box edge."""
_DEPTH = (0.008, 0.03)
"""How far (m) below an object's top the eef goes for a top grasp, within what the hand allows
(the palm stays above the top, the fingertips above the support)."""
_RIM_DEPTH = (0.006, 0.014)
"""The same for a rim grasp: the fingertips must stay above a bowl's or mug's floor."""
_FIXTURE_APPROACH = (0.0, 0.5, 1.0)
"""A fixture site is approached horizontally from its free side (0), from above (1) or at 45°."""
_HANDLE_BACKOFF = (0.002, 0.008)
"""A site grasp puts the eef this far (m) short of the site centre along the approach, so the
fingertips stop before the surface behind a handle."""
_RAY_ABOVE_GOAL = 0.3
"""The ray for the surface under a goal region starts this far (m) above the region: a region
may lie inside its fixture's body (a stove's cooking area)."""
_MARGIN = 0.003
"""Gap (m) kept between the palm and an object's top, and the fingertips and the support."""
_CLOSE_STEPS = 10
"""Control steps (50 ms) with the gripper closing: the command reaches 'closed' after 4, the
fingers then squeeze."""
_SETTLE_STEPS = 20
"""At most this many control steps with the fingers closed after a carry, until the object
rests in the hand (a pot held by its handle swings)."""
_REST_SPEED = 0.02
"""The held object rests below this speed (m/s)."""
_CLEARANCE = (0.02, 0.06)
"""Lift/Align: how far (m) the object's bottom is carried above the reference or goal top."""
_GOAL_FRACTION = 0.8
"""Align/Proximity: the object is carried within this fraction of the tolerance."""
_MAX_SPEED = 1.0
"""An object moving faster than this (m/s) after the fingers closed was knocked, not held."""
OPEN_COMMAND = np.array([1.0, -1.0])
CLOSED_COMMAND = np.array([-1.0, 1.0])
"""The controller's integrated finger command when fully open / closed."""


class _HoldConstructor(_Constructor):
    """Grasp(x [a]), Lift(x [reference] [h]), Align(x goal [d]), Proximity(x goal [d])."""

    def __init__(self, sampler: InitSampler, family: str, text: str, test: CompiledFormula,
                 names: dict[str, str], numbers: dict[str, float]):
        super().__init__(family, text, test)
        self._sampler = sampler
        scene, resolver = sampler.scene, sampler.resolver
        self._ik = ArmIK(scene)
        grip = names["x"]
        if family != "Grasp":
            grip = _grasp_site_of(sampler, grip) or grip
        self._grip = resolver.place(Name(grip))
        owner = self._grip.owner if self._grip.is_site else grip
        movable = owner in sampler.names.objects
        self._movable = movable
        self._object = resolver.entity_body(Name(owner)) if owner is not None else None
        if movable:
            assert owner is not None
            self._object_qpos = scene.index.objects[owner].qpos_adr
            self._object_geoms = resolver.place(Name(owner)).geoms
            self._object_touching = codes_except(self._object_geoms, sampler.robot_geoms)
        self._owner_body = resolver.owner_body(grip)
        self._full_grasp = sampler.compile(f"(Grasp {grip})")
        """A real two-finger grasp of the gripped place, whatever the literal's `a`."""
        self._names, self._numbers = names, numbers
        self._table_top = resolver.table_top_z
        gripper, _, left, right = resolver.gripper()
        self._pads = (int(np.flatnonzero(left)[0]), int(np.flatnonzero(right)[0]))
        index = scene.index
        self._finger_adr = index.gripper_qpos_adr
        self._finger_open = np.array([r[1] if abs(r[1]) > abs(r[0]) else r[0]
                                      for r in scene.model.jnt_range[_finger_joints(scene)]])
        self._tip, self._palm = _hand_reach(scene, gripper)

    def construct(self, rng: np.random.Generator, max_attempts: int) -> None:
        scene = self._sampler.scene
        d = scene.data
        base_qpos, base_qvel, base_time = d.qpos.copy(), d.qvel.copy(), d.time
        self.gripper_command = None
        reasons: dict[str, int] = {}
        for _ in range(max_attempts):
            d.qpos[:], d.qvel[:], d.time = base_qpos, base_qvel, base_time
            state.commit(scene)
            why = self._attempt(rng)
            if why is None:
                self.gripper_command = scene.controller.gripper_command.copy()
                return
            reasons[why] = reasons.get(why, 0) + 1
        d.qpos[:], d.qvel[:], d.time = base_qpos, base_qvel, base_time
        state.commit(scene)
        summary = ", ".join(f"{n}× {why}" for why, n in sorted(reasons.items(),
                                                                key=lambda kv: -kv[1]))
        raise ConstructionError(self.text, summary or "no attempt", max_attempts)

    # --- one attempt --------------------------------------------------------------------

    def _attempt(self, rng: np.random.Generator) -> str | None:
        """Grasp (unless the base state already holds the object: then that grasp is kept),
        then carry; None on success, else why the attempt failed."""
        held = self.family != "Grasp" and self._full_grasp(self._sampler.scene.data)
        why = None if held else self._grasp(rng)
        if why is not None or self.family == "Grasp":
            return why
        return self._carry(rng)

    def _grasp(self, rng: np.random.Generator) -> str | None:
        scene, ik = self._sampler.scene, self._ik
        m, d = scene.model, scene.data
        base_qpos, base_time = d.qpos.copy(), d.time
        start_rot = d.site_xmat[ik.site].reshape(3, 3).copy()
        approach_local, finger_local = self._hand_axes(d, start_rot)
        outcome = "no IK solution reaches a grasp pose (out of reach or joint limits)"
        for _ in range(_CANDIDATES):
            # Every candidate from the attempt's base state: a failed close may have moved
            # the object (and the sampler's view of it).
            d.qpos[:], d.time = base_qpos, base_time
            d.qvel[:] = 0.0
            mujoco.mj_forward(m, d)
            target, approach, finger = self._candidate(rng, d)
            goal_rot = _frame(approach, finger) @ _frame(approach_local, finger_local).T
            d.qpos[self._finger_adr] = self._finger_open
            reached = ik.solve(target, goal_rot)
            d.qvel[:] = 0.0
            mujoco.mj_forward(m, d)
            if not reached:
                continue
            if self._sampler.robot_collides():
                outcome = "the open hand touches the scene at every grasp pose tried"
                continue
            if self._close():
                return None
            outcome = "the closed fingers did not hold the object"
        return outcome

    def _close(self) -> bool:
        """Close the fingers under physics; whether both pads then hold the place."""
        scene = self._sampler.scene
        state.commit(scene)
        scene.controller.gripper_command[:] = OPEN_COMMAND
        close = np.zeros(7)
        close[6] = 1.0
        for _ in range(_CLOSE_STEPS):
            scene.step(close)
        if not np.isfinite(scene.data.qpos).all():
            return False
        mujoco.mj_forward(scene.model, scene.data)  # contacts of the final state
        if self._object is not None and self._movable and self._speed() > _MAX_SPEED:
            return False
        return self._full_grasp(scene.data)

    def _carry(self, rng: np.random.Generator) -> str | None:
        """Move the held object to where the literal wants it: the hand goes there by IK with
        the object fixed in it (the grasp made under physics is kept as a rigid transform),
        then the closed fingers settle it under physics."""
        scene, resolver = self._sampler.scene, self._sampler.resolver
        d = scene.data
        assert self._object is not None
        box = resolver.place(Name(self._names["x"])).box
        eef = d.site_xpos[self._ik.site].copy()
        low, _ = box.aabb(d)
        bottom_below_eef = eef[2] - low[2]
        clearance = rng.uniform(*_CLEARANCE)
        if self.family == "Lift":
            ref = self._names.get("reference")
            top = resolver.place(Name(ref)).box.aabb(d)[1][2] if ref else self._table_top
            h = self._numbers.get("h", 0.0)
            # Off its support in any case (Lift wants it touching nothing but the gripper).
            target = eef.copy()
            target[2] = max(low[2], top + h) + clearance + bottom_below_eef
        else:
            goal = resolver.place(Name(self._names["goal"])).box
            reach = _GOAL_FRACTION * max(self._numbers.get("d", 0.0), 0.01)
            goal_top = goal.aabb(d)[1][2]
            if self.family == "Align":
                offset = _in_disc(rng, reach)
                z = goal_top + clearance + bottom_below_eef
            else:  # Proximity: the object's origin within the tolerance of the goal's, in 3-D
                centre = goal.position(d)
                origin_above_bottom = d.xpos[self._object][2] - low[2]
                # Its bottom stays above an entity goal's top (a plate), or above a region's
                # floor and the surface under the region (a stove's cooking area); inside a
                # covered region (a microwave) its top stays below the cover.
                highest = reach
                if isinstance(goal, GeomsBox):
                    floor = goal_top
                else:
                    surface, cover = self._surfaces_at(d, centre, goal.aabb(d))
                    floor = max(goal.aabb(d)[0][2], surface)
                    if cover is not None:
                        top_above_origin = box.aabb(d)[1][2] - d.xpos[self._object][2]
                        highest = min(reach, cover - _MARGIN - top_above_origin - centre[2])
                lowest = max(floor + _MARGIN + origin_above_bottom - centre[2], -reach)
                if lowest >= highest:
                    return (f"the object's origin cannot come within {reach / _GOAL_FRACTION:g}"
                            " m of the goal's without touching it or its surroundings")
                rise = rng.uniform(lowest, highest)
                offset = _in_disc(rng, float(np.sqrt(max(reach ** 2 - rise ** 2, 0.0))))
                z = goal.position(d)[2] + rise - origin_above_bottom + bottom_below_eef
            object_to_eef = eef[:2] - box.position(d)[:2]
            target = np.array([*(goal.position(d)[:2] + offset + object_to_eef), z])
        if not self._teleport(target):
            return "the arm cannot hold the object there (out of reach, or it would collide)"
        state.commit(scene)
        scene.controller.gripper_command[:] = CLOSED_COMMAND
        hold = np.zeros(7)
        hold[6] = 1.0
        still = 0
        for _ in range(_SETTLE_STEPS):  # until the object rests in the hand (it may swing)
            scene.step(hold)
            still = still + 1 if self._speed() < _REST_SPEED else 0
            if still >= 2:
                break
        mujoco.mj_forward(scene.model, d)  # contacts of the final state
        if not self._full_grasp(d):
            return "the object slipped out of the fingers when carried"
        return None if self.holds(d) else "the carried object missed the literal"

    def _teleport(self, target: np.ndarray) -> bool:
        """IK the eef to ``target`` (orientation kept), the object moved rigidly with it;
        whether that pose is reachable and free of collisions."""
        scene, ik = self._sampler.scene, self._ik
        m, d = scene.model, scene.data
        assert self._object is not None
        hand_rot = d.site_xmat[ik.site].reshape(3, 3).copy()
        rel_pos = hand_rot.T @ (d.xpos[self._object] - d.site_xpos[ik.site])
        rel_rot = hand_rot.T @ d.xmat[self._object].reshape(3, 3)
        if not ik.solve(target, hand_rot):
            return False
        new_rot = d.site_xmat[ik.site].reshape(3, 3)
        quat = np.zeros(4)
        mujoco.mju_mat2Quat(quat, (new_rot @ rel_rot).ravel())
        adr = self._object_qpos
        d.qpos[adr:adr + 3] = d.site_xpos[ik.site] + new_rot @ rel_pos
        d.qpos[adr + 3:adr + 7] = quat
        d.qvel[:] = 0.0
        mujoco.mj_forward(m, d)
        return (not self._sampler.robot_collides(held=self._object_geoms)
                and not self._object_collides())

    def _object_collides(self) -> bool:
        """Whether the held object touches anything but the robot."""
        return any_contact(contact_pairs(self._sampler.scene.data), self._object_touching)

    # --- grasp geometry -----------------------------------------------------------------

    def _hand_axes(self, d: mujoco.MjData, rot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The approach axis (hand → eef) and the finger axis (one pad → the other) in the eef
        site's frame."""
        approach = d.site_xpos[self._ik.site] - d.xpos[self._ik.hand]
        finger = d.geom_xpos[self._pads[0]] - d.geom_xpos[self._pads[1]]
        return rot.T @ _unit(approach), rot.T @ _unit(finger)

    def _candidate(self, rng: np.random.Generator,
                   d: mujoco.MjData) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(eef target, approach axis, finger axis) of one grasp pose, in world coordinates."""
        low, high = self._grip.box.aabb(d)
        centre, half = (low + high) / 2, (high - low) / 2
        down = np.array([0.0, 0.0, -1.0])
        if self._grip.is_site:
            approach = down
            if not self._movable and self._owner_body is not None:
                # A fixture's handle or knob: from its free side, from above, or in between.
                outward = centre - d.xpos[self._owner_body]
                outward[2] = 0.0
                if np.linalg.norm(outward) > 0.01:
                    blend = rng.choice(_FIXTURE_APPROACH)
                    approach = _unit((1.0 - blend) * -_unit(outward) + blend * down)
            target = centre + rng.uniform(-0.3, 0.3, 3) * half
            target -= approach * rng.uniform(*_HANDLE_BACKOFF)
            return target, approach, self._narrow_axis(rng, half, approach)
        approach = down
        height = high[2] - low[2]
        if 2 * min(half[0], half[1]) <= _NARROW:
            xy = centre[:2] + rng.uniform(-0.2, 0.2, 2) * half[:2]
            above_support = high[2] - self._support_z(d, xy, high[2])
            deepest = min(_DEPTH[1], self._palm - _MARGIN, above_support - self._tip - _MARGIN)
            # Too low an object leaves the pads little to hold; take what there is (at least
            # 2 mm below the top).
            depth = rng.uniform(min(_DEPTH[0], deepest), deepest) if deepest > 0.002 else 0.002
            target = np.array([*xy, high[2] - depth])
            return target, approach, self._narrow_axis(rng, half, approach)
        angle = rng.uniform(0.0, 2 * np.pi)
        radial = np.array([np.cos(angle), np.sin(angle), 0.0])
        inset = 1.0 - rng.uniform(*_RIM_INSET)
        z = high[2] - min(rng.uniform(*_RIM_DEPTH), 0.6 * height)
        target = np.array([*(centre[:2] + inset * half[:2] * radial[:2]), z])
        return target, approach, radial

    def _narrow_axis(self, rng: np.random.Generator, half: np.ndarray,
                     approach: np.ndarray) -> np.ndarray:
        """The box axis perpendicular to the approach with the smallest extent, turned by up to
        15° at random: the fingers close across the narrow side."""
        across = sorted(np.eye(3), key=lambda a: abs(float(a @ approach)))[:2]
        axis = min(across, key=lambda a: float(half @ np.abs(a)))
        axis = _unit(axis - (axis @ approach) * approach)
        turn = rng.uniform(-np.pi / 12, np.pi / 12)
        side = np.cross(approach, axis)
        return _unit(np.cos(turn) * axis + np.sin(turn) * side)

    def _support_z(self, d: mujoco.MjData, xy: np.ndarray, top: float) -> float:
        """Height of the highest surface below ``top`` at ``xy``, the held object excluded (a
        ray cast down)."""
        distance = self._cast(d, np.array([xy[0], xy[1], top + 0.01]), -1.0)
        return top - 0.5 if distance is None else top + 0.01 - distance

    def _surfaces_at(self, d: mujoco.MjData, centre: np.ndarray,
                     box: tuple[np.ndarray, np.ndarray]) -> tuple[float, float | None]:
        """(the surface an object in a region rests on, the height of what covers the region
        or None). Covered — something above the centre cuts the region's box, as a
        microwave's roof does its heating region: the surface is found by a ray down from the
        centre. Otherwise from above, since a thin region may lie inside its fixture's body (a
        stove's cooking area, under the burner's top)."""
        up = self._cast(d, centre, 1.0)
        if up is not None and centre[2] + up < box[1][2] + _MARGIN:
            return self._support_z(d, centre[:2], float(centre[2]) - 0.01), float(centre[2]) + up
        return self._support_z(d, centre[:2], float(centre[2]) + _RAY_ABOVE_GOAL), None

    def _cast(self, d: mujoco.MjData, start: np.ndarray, dz: float) -> float | None:
        """Distance to the first geom straight down (dz = -1) or up (dz = 1) from ``start``
        within ``_RAY_ABOVE_GOAL``, the held object excluded; None if there is none."""
        geom = np.zeros(1, dtype=np.int32)
        exclude = -1 if self._object is None else self._object
        distance = mujoco.mj_ray(self._sampler.scene.model, d, start, np.array([0.0, 0.0, dz]),
                                 None, 1, exclude, geom)
        return None if distance < 0 or (dz > 0 and distance > _RAY_ABOVE_GOAL) else distance

    def _speed(self) -> float:
        assert self._object is not None
        velocity = np.zeros(6)
        mujoco.mj_objectVelocity(self._sampler.scene.model, self._sampler.scene.data,
                                 mujoco.mjtObj.mjOBJ_BODY, self._object, velocity, 0)
        return float(np.linalg.norm(velocity[3:]))


def _grasp_site_of(sampler: InitSampler, obj: str) -> str | None:
    """The object's named grasp place (a virtual `*_grasp_region` or `*_handle_region`), if any."""
    for site, owner in sampler.names.sites.items():
        if owner == obj and site.endswith(("_grasp_region", "_handle_region")):
            return site
    return None


def _finger_joints(scene: Scene) -> list[int]:
    return [mujoco.mj_name2id(scene.model, mujoco.mjtObj.mjOBJ_JOINT, n)
            for n in scene.index.gripper_joint_names]


def _hand_reach(scene: Scene, gripper_geoms: np.ndarray) -> tuple[float, float]:
    """(how far the fingertips reach past the eef site along the approach axis, how far the palm
    stays behind it), from the gripper's collision geoms in the current state."""
    m, d = scene.model, scene.data
    site, hand = scene.index.eef_site_id, scene.index.eef_body_id
    approach = _unit(d.site_xpos[site] - d.xpos[hand])
    tip, palm = 0.0, np.inf
    for g in np.flatnonzero(gripper_geoms):
        centre = (d.geom_xpos[g] - d.site_xpos[site]) @ approach
        reach = np.abs(d.geom_xmat[g].reshape(3, 3).T @ approach) @ m.geom_aabb[g][3:]
        tip = max(tip, centre + reach)
        if centre + reach < 0.0:  # wholly behind the site: the palm
            palm = min(palm, -(centre + reach))
    return float(tip), float(palm if np.isfinite(palm) else 0.02)


def _frame(first: np.ndarray, second: np.ndarray) -> np.ndarray:
    """An orthonormal frame (columns) whose first axis is ``first`` and whose second lies in
    the plane of ``first`` and ``second``."""
    a = _unit(first)
    b = _unit(second - (second @ a) * a)
    return np.column_stack([a, b, np.cross(a, b)])


def _unit(v: np.ndarray) -> np.ndarray:
    return v / max(float(np.linalg.norm(v)), 1e-12)


def _in_disc(rng: np.random.Generator, radius: float) -> np.ndarray:
    """A uniform point of the horizontal disc of ``radius``."""
    r = radius * np.sqrt(rng.uniform())
    angle = rng.uniform(0.0, 2 * np.pi)
    return np.array([r * np.cos(angle), r * np.sin(angle)])
