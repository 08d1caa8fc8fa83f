"""Constructive initial-state samplers: make a subtask's init literals true by writing state.

A curriculum instance (:class:`leacl.spec.instance.Instance`) starts from a base state (LIBERO's
own initial state or the end state of the previous subtask) and asks for literals such as
``(Open wooden_cabinet_1_bottom_region 0.5)`` or ``(Reach robot0_gripper <handle> 0.1)`` to hold.
Rolling a policy out until they happen would be slow and would bias the start distribution, so
each literal family has a constructor that writes the state directly, drawing every random
choice from an injected ``np.random.Generator``:

* Open / Close / TurnOn / TurnOff: the mapped joint(s) get a value drawn uniformly from the
  interval where the literal holds (LIBERO+ thresholds from ``ARTICULATIONS``, joint range).
* Reach: a target point near the place, on the robot's side of it, then damped least-squares IK
  on the arm that keeps the hand's orientation; collisions and misses are rejected.
* On / In: the movable object is dropped a few millimetres above the surface found by ray casts
  inside the region / on the support, then settled with a few physics steps while everything
  else is held.
* Reset, GripperOut: the arm goes to its rest posture. True: nothing.

Every literal is checked with :func:`leacl.sim.predicates.compile_formula`, the same evaluator the
env uses for goals, so "constructed" means "the predicate holds". A literal that already holds is
left alone (the ``Instance`` contract), which keeps what a previous subtask achieved. The XML is
never reloaded; the state is finished with :func:`leacl.sim.state.commit` (``mj_forward`` plus a
controller resync), so no stale controller goal or gripper command survives.
"""

from __future__ import annotations

import weakref
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from leacl.sim import state
from leacl.sim.geometry import body_geoms, subtree_bodies
from leacl.sim.predicates import MIN_TOLERANCE, CompiledFormula, compile_formula
from leacl.sim.scene import Scene
from leacl.spec.diagnostics import SpecError
from leacl.spec.model import Atom, Formula, Name, Not, Number, Problem
from leacl.spec.printer import format_formula
from leacl.spec.reader import load_problem
from leacl.spec.validate import SceneNames, bind_arguments
from leacl.spec.vocabulary import ARTICULATIONS, PREDICATES, ArgKind, lookup, virtual_sites_for

Point = Callable[[mujoco.MjData], np.ndarray]

#: Order in which families are constructed: joints first (they change what the arm and objects
#: may collide with), then the arm's rest posture, then objects, then the arm pose that must
#: avoid them.
_ORDER = {"True": 0, "Open": 1, "Close": 1, "TurnOn": 1, "TurnOff": 1, "Reset": 2, "On": 3,
          "In": 3, "Reach": 4, "GripperOut": 5}
CONSTRUCTIBLE: tuple[str, ...] = tuple(_ORDER)
"""Predicates :func:`realize` can make true (the vocabulary's ``init_realizable`` ones)."""
_PENETRATION = 0.005
"""A joint write may leave at most this much interpenetration (m) between moved and other parts."""

# Reach: where the target lies and how IK runs.
_REACH_RADIUS = (0.5, 0.9)
"""Target distance from the place, as fractions of the tolerance (inside, never on the edge;
closer than half of it the open fingers mostly touch the handle or object itself)."""
_REACH_FRONT = 0.3
"""Minimum cosine between the target offset and the horizontal direction to the robot base."""
_REACH_SPREAD = 0.4
"""Std of the Gaussian added to the free direction before normalising (direction spread)."""
_REACH_MIN_Z = -0.1
"""Lowest z component of the unit offset: targets below a place mostly put fingers on the
table."""
_IK_CANDIDATES = 4
"""IK solutions (random target and hand turn each) per attempt; one costs ~1.5-4 ms."""
_IK_ITERS = 80
_IK_DAMPING = 0.05
_IK_MAX_STEP = 0.25
"""Largest joint-space step per IK iteration (rad), keeps DLS from overshooting."""
_IK_ROT_WEIGHT = 0.5
"""Weight of the orientation error relative to the position error (m vs rad)."""
_IK_TILT = (0.3, 0.7)
"""Blend of the approach axis from its start toward pointing at the place (1: straight at it).
Measured on the drawer handle at d = 0.05: 0 (kept) accepts ~5 % of IK solutions, 0.3-0.7 ~35 %."""
_IK_MAX_TURN = np.pi / 2
"""Largest turn (rad) of the hand about its approach axis; ±90° covers both finger spreads."""
_IK_POS_TOL = 1e-3
_IK_ROT_TOL = 0.05
_JOINT_MARGIN = 0.01
"""Distance (rad) kept from the arm's joint limits."""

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


class ConstructionError(RuntimeError):
    """A literal cannot be made true here: wrong family, impossible, or out of attempts."""

    def __init__(self, literal: str, reason: str, attempts: int | None = None):
        self.literal = literal
        self.reason = reason
        self.attempts = attempts
        tried = f" after {attempts} attempts" if attempts is not None else ""
        super().__init__(f"cannot construct {literal}{tried}: {reason}")


def constructible_signatures() -> list[str]:
    """``(Open x [f])``-style signatures of every literal family :func:`realize` handles."""
    return [p.signature() for p in PREDICATES if p.name in _ORDER]


def realize(scene: Scene, literals: Sequence[Formula], rng: np.random.Generator, *,
            max_attempts: int = 20) -> None:
    """Modify ``scene``'s state so that every literal holds; see :class:`InitSampler`.

    Uses one :class:`InitSampler` per scene (names resolved once, kept while the scene lives).
    """
    sampler_for(scene).realize(literals, rng, max_attempts=max_attempts)


_SAMPLERS: weakref.WeakKeyDictionary[Scene, InitSampler] = weakref.WeakKeyDictionary()


def sampler_for(scene: Scene) -> InitSampler:
    """The scene's :class:`InitSampler`, built on first use (it parses the scene's BDDL)."""
    sampler = _SAMPLERS.get(scene)
    if sampler is None:
        sampler = InitSampler(scene)
        _SAMPLERS[scene] = sampler
    return sampler


class InitSampler:
    """Constructs init literals on one scene; resolves each literal's names once and caches it."""

    def __init__(self, scene: Scene, problem: Problem | None = None):
        self.scene = scene
        self.problem = problem if problem is not None else load_problem(scene.index.bddl_path)
        self.names = SceneNames.of(self.problem)
        model = scene.model
        first_link = int(model.jnt_bodyid[_joint_id(model, scene.index.arm_joint_names[0])])
        robot_root = int(model.body_rootid[first_link])
        self.robot_geoms = body_geoms(model, subtree_bodies(model, robot_root))
        """Every robot geom (arm, gripper, mount): never an obstacle for the robot itself."""
        self.arm_geoms = body_geoms(model, subtree_bodies(model, first_link))
        """Geoms that move with the arm joints; these must not touch the scene."""
        self._cache: dict[Formula, _Constructor] = {}

    def constructor(self, literal: Formula) -> _Constructor:
        """The cached constructor of ``literal`` (raises ``ConstructionError`` if there is none)."""
        found = self._cache.get(literal)
        if found is None:
            found = self._build(literal)
            self._cache[literal] = found
        return found

    def realize(self, literals: Sequence[Formula], rng: np.random.Generator, *,
                max_attempts: int = 20) -> None:
        """Make every literal hold, then ``mj_forward`` and resync the controller.

        Literals that already hold are left alone. Families are constructed in a fixed order
        (joints, Reset, On/In, Reach, GripperOut) and all literals are re-checked at the end, so
        one that a later construction undid is reported, not silently returned. On any
        ``ConstructionError`` the state is rolled back to the base state before re-raising.
        """
        if max_attempts < 1:
            raise ValueError(f"max_attempts must be >= 1, got {max_attempts}")
        constructors = sorted((self.constructor(lit) for lit in literals),
                              key=lambda c: _ORDER[c.family])
        scene, d = self.scene, self.scene.data
        base_qpos, base_qvel, base_time = d.qpos.copy(), d.qvel.copy(), d.time
        try:
            for c in constructors:
                if not c.holds(d):
                    c.construct(rng, max_attempts)
            state.clear_dynamics(scene)
            mujoco.mj_forward(scene.model, d)
            for c in constructors:
                if not c.holds(d):
                    raise ConstructionError(c.text, "it was constructed, but a literal built "
                                            "after it undid it; the literals may conflict")
        except ConstructionError:
            d.qpos[:], d.qvel[:], d.time = base_qpos, base_qvel, base_time
            state.commit(scene)
            raise
        state.commit(scene)

    # --- literal -> constructor ---------------------------------------------------------

    def _build(self, literal: Formula) -> _Constructor:
        text = format_formula(literal)
        if isinstance(literal, Not):
            raise ConstructionError(text, "negated literals cannot be constructed; state what "
                                    "holds instead, e.g. (Close x) rather than (Not (Open x)). "
                                    f"Constructible: {', '.join(constructible_signatures())}")
        if not isinstance(literal, Atom):
            raise ConstructionError(text, "not a literal: list plain atoms, one per init entry")
        pred = lookup(literal.predicate)
        if pred is None or pred.name not in _ORDER:
            name = pred.name if pred is not None else literal.predicate
            raise ConstructionError(text, f"({name} ...) has no constructive sampler; only "
                                    f"{', '.join(constructible_signatures())} can be set up "
                                    "in an initial state (make it a goal instead)")
        try:
            test = compile_formula(literal, self.scene.model, self.problem)
        except SpecError as err:
            raise ConstructionError(text, f"it does not fit this scene: {err}") from err
        binding = bind_arguments(pred, literal.args)
        assert binding is not None  # compile_formula validated the arguments
        names = {p.name: a.text for p, a in binding
                 if isinstance(a, Name) and p.kind is not ArgKind.EFFECTOR}
        numbers = {p.name: a.value for p, a in binding if isinstance(a, Number)}
        family = pred.name
        if family == "True":
            return _Constructor(family, text, test)
        if family in ("Open", "Close", "TurnOn", "TurnOff"):
            return _JointConstructor(self, family, text, test, names["x"], numbers.get("f"))
        if family == "Reach":
            d = max(numbers.get("d", 0.0), MIN_TOLERANCE)
            return _ReachConstructor(self, family, text, test, self._point(names["x"], text),
                                     self._owner_body(names["x"]), d)
        if family in ("On", "In"):
            support = names["support" if family == "On" else "region"]
            return _PlaceConstructor(self, family, text, test, names["x"], support)
        return _RestPostureConstructor(self, family, text, test)  # Reset, GripperOut

    def _point(self, name: str, text: str) -> Point:
        """Where a place is: entity root body, region site or virtual site (body + offset)."""
        model, index = self.scene.model, self.scene.index
        if name in index.objects or name in index.fixtures:
            ref = index.objects.get(name) or index.fixtures[name]
            body = ref.body_id
            return lambda data: data.xpos[body]
        if name in index.sites:
            site = index.sites[name]
            return lambda data: data.site_xpos[site]
        if name in self.names.sites:
            owner = self.names.sites[name]
            spec = next(s for s in virtual_sites_for(self.names.fixtures[owner])
                        if f"{owner}_{s.name}" == name)
            body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, f"{owner}_{spec.body}")
            if body < 0:
                raise ConstructionError(text, f"body '{owner}_{spec.body}' of site '{name}' is "
                                        "not in the model")
            offset = np.array(spec.pos, dtype=np.float64)
            return lambda data: data.xpos[body] + data.xmat[body].reshape(3, 3) @ offset
        raise ConstructionError(text, f"'{name}' has no body or site in this scene to aim at "
                                "(workspace fixtures such as tables are not targets)")

    def _owner_body(self, name: str) -> int | None:
        """Root body of the fixture or object carrying a region or virtual site (None for an
        entity itself and for table regions)."""
        index = self.scene.index
        owner = self.names.regions.get(name) or self.names.sites.get(name)
        ref = index.fixtures.get(owner or "") or index.objects.get(owner or "")
        return None if ref is None else ref.body_id

    # --- shared helpers -----------------------------------------------------------------

    def robot_collides(self) -> bool:
        """Whether an arm-borne geom touches a non-robot geom (after ``mj_forward``)."""
        pairs = self.scene.data.contact.geom[: self.scene.data.ncon]
        if pairs.shape[0] == 0:
            return False
        a, b = pairs[:, 0], pairs[:, 1]
        arm, robot = self.arm_geoms, self.robot_geoms
        return bool(np.any((arm[a] & ~robot[b]) | (arm[b] & ~robot[a])))


class _Constructor:
    """One literal bound to a scene: its predicate test and (in subclasses) how to make it hold.

    The base class is the trivial family (True), which always holds.
    """

    def __init__(self, family: str, text: str, test: CompiledFormula):
        self.family = family
        self.text = text
        self._test = test

    def holds(self, data: mujoco.MjData) -> bool:
        return self._test(data)

    def construct(self, rng: np.random.Generator, max_attempts: int) -> None:
        """Write a state where the literal holds, followed by ``mj_forward``; or raise."""
        raise ConstructionError(self.text, "it does not hold and has no way to be made true")


# --- Open / Close / TurnOn / TurnOff --------------------------------------------------------


@dataclass(frozen=True)
class _JointInterval:
    """Where one joint may be put: [low, high], inside its range; the strict end of a LIBERO
    threshold is excluded by re-checking the predicate after the draw."""

    qpos_adr: int
    dof_adr: int
    low: float
    high: float


class _JointConstructor(_Constructor):
    """Draws the mapped joint(s) uniformly from the satisfying interval (LIBERO+ semantics).

    Open(x, f) / TurnOn(x, f) need *some* joint strictly past ``f·active + (1−f)·rest`` (inner
    edges of LIBERO's open/close ranges) toward the active side: one mapped joint, chosen at
    random, is drawn there. Close(x, f) = not Open(x, 1−f) needs *every* joint on the rest side
    of ``(1−f)·active + f·rest``; the one-argument stock forms use LIBERO's own thresholds. The
    mapping is LIBERO's: a fixture's joints, or a region's ``SiteObject.joints``.
    """

    def __init__(self, sampler: InitSampler, family: str, text: str, test: CompiledFormula,
                 name: str, fraction: float | None):
        super().__init__(family, text, test)
        self._sampler = sampler
        scene = sampler.scene
        model, index = scene.model, scene.index
        owner = sampler.names.articulation_of(name)
        assert owner is not None  # compile_formula validated an ARTICULATED argument
        if name == owner:
            joints = list(index.fixtures[owner].articulations)
        else:
            joints = list(getattr(scene.problem.object_sites_dict[name], "joints", None) or [])
        if not joints:
            raise ConstructionError(text, f"LIBERO maps '{name}' to no joint, so nothing can "
                                    f"make it hold; name the fixture '{owner}' or a region that "
                                    "carries a joint")
        art = ARTICULATIONS[sampler.names.fixtures[owner]]
        decreasing = max(art.active_range) <= min(art.rest_range)
        active_inner = max(art.active_range) if decreasing else min(art.active_range)
        rest_inner = min(art.rest_range) if decreasing else max(art.rest_range)
        self._any = family in ("Open", "TurnOn")
        if fraction is None:
            threshold = active_inner if self._any else rest_inner
        elif self._any:
            threshold = fraction * active_inner + (1.0 - fraction) * rest_inner
        else:
            threshold = (1.0 - fraction) * active_inner + fraction * rest_inner
        # Which side of the threshold satisfies the literal: active side for Open/TurnOn.
        low_side = decreasing if self._any else not decreasing
        self._intervals: list[_JointInterval] = []
        for joint in joints:
            ref = index.articulations[joint]
            lo, hi = ref.range
            low, high = (lo, min(hi, threshold)) if low_side else (max(lo, threshold), hi)
            if low >= high:
                raise ConstructionError(text, f"threshold {threshold:g} of joint '{joint}' is "
                                        f"outside its range [{lo:g}, {hi:g}]")
            self._intervals.append(_JointInterval(ref.qpos_adr, ref.dof_adr, low, high))
        moved = np.zeros(model.nbody, dtype=bool)
        for joint in joints:
            joint_body = int(model.jnt_bodyid[index.articulations[joint].joint_id])
            moved |= subtree_bodies(model, joint_body)
        self._moved_geoms = body_geoms(model, moved)
        self._owner_geoms = body_geoms(model, subtree_bodies(model, index.fixtures[owner].body_id))

    def construct(self, rng: np.random.Generator, max_attempts: int) -> None:
        m, d = self._sampler.scene.model, self._sampler.scene.data
        for _ in range(max_attempts):
            chosen = ([self._intervals[int(rng.integers(len(self._intervals)))]] if self._any
                      else self._intervals)
            saved = [d.qpos[j.qpos_adr] for j in chosen]
            for j in chosen:
                d.qpos[j.qpos_adr] = rng.uniform(j.low, j.high)
                d.qvel[j.dof_adr] = 0.0
            mujoco.mj_forward(m, d)
            if self.holds(d) and not self._penetrates(d):
                return
            for j, q in zip(chosen, saved, strict=False):
                d.qpos[j.qpos_adr] = q
        mujoco.mj_forward(m, d)
        raise ConstructionError(self.text, "no sampled joint value kept the moved part out of "
                                f"other bodies (overlap > {_PENETRATION * 1000:g} mm) while "
                                "satisfying the literal", max_attempts)

    def _penetrates(self, d: mujoco.MjData) -> bool:
        """A moved part (drawer, door, knob) sunk into something that is not its own fixture."""
        n = d.ncon
        if n == 0:
            return False
        pairs, dist = d.contact.geom[:n], d.contact.dist[:n]
        a, b = pairs[:, 0], pairs[:, 1]
        moved, own = self._moved_geoms, self._owner_geoms
        hit = (moved[a] & ~own[b]) | (moved[b] & ~own[a])
        return bool(np.any(hit & (dist < -_PENETRATION)))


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
        scene = sampler.scene
        model, index = scene.model, scene.index
        self._site = index.eef_site_id
        self._hand = index.eef_body_id
        self._qadr = index.arm_qpos_adr
        self._dof = index.arm_dof_adr
        ids = [_joint_id(model, n) for n in index.arm_joint_names]
        limits = model.jnt_range[ids]
        self._low = limits[:, 0] + _JOINT_MARGIN
        self._high = limits[:, 1] - _JOINT_MARGIN
        self._base = int(model.jnt_bodyid[ids[0]])
        self._jacp = np.zeros((3, model.nv))
        self._jacr = np.zeros((3, model.nv))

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
            self._solve(place + offset, goal_rot)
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

    def _solve(self, target: np.ndarray, goal_rot: np.ndarray) -> None:
        """Damped least squares from the current arm qpos toward ``target`` (in place)."""
        m, d = self._sampler.scene.model, self._sampler.scene.data
        site, qadr, dof = self._site, self._qadr, self._dof
        weight = np.array([1.0, 1.0, 1.0, _IK_ROT_WEIGHT, _IK_ROT_WEIGHT, _IK_ROT_WEIGHT])
        damping = _IK_DAMPING ** 2 * np.eye(6)
        for _ in range(_IK_ITERS):
            mujoco.mj_kinematics(m, d)
            pos_err = target - d.site_xpos[site]
            rot = d.site_xmat[site].reshape(3, 3)
            rot_err = 0.5 * (np.cross(rot[:, 0], goal_rot[:, 0])
                             + np.cross(rot[:, 1], goal_rot[:, 1])
                             + np.cross(rot[:, 2], goal_rot[:, 2]))
            if np.linalg.norm(pos_err) < _IK_POS_TOL and np.linalg.norm(rot_err) < _IK_ROT_TOL:
                return
            mujoco.mj_comPos(m, d)
            mujoco.mj_jacSite(m, d, self._jacp, self._jacr, site)
            jac = np.vstack([self._jacp[:, dof], self._jacr[:, dof]]) * weight[:, None]
            err = np.concatenate([pos_err, rot_err]) * weight
            step = jac.T @ np.linalg.solve(jac @ jac.T + damping, err)
            size = np.linalg.norm(step)
            if size > _IK_MAX_STEP:
                step *= _IK_MAX_STEP / size
            d.qpos[qadr] = np.clip(d.qpos[qadr] + step, self._low, self._high)


def _turned(start_rot: np.ndarray, approach: np.ndarray, at_place: np.ndarray,
            rng: np.random.Generator) -> np.ndarray:
    """``start_rot`` with its approach axis tilted a random part of the way toward ``at_place``
    and then turned by a random angle about the new approach axis."""
    tilt = rng.uniform(*_IK_TILT)
    new_axis = (1.0 - tilt) * approach + tilt * at_place
    new_axis /= max(float(np.linalg.norm(new_axis)), 1e-9)
    tilt_rot = _rotation_between(approach, new_axis)
    turn = _axis_angle(new_axis, rng.uniform(-_IK_MAX_TURN, _IK_MAX_TURN))
    return turn @ tilt_rot @ start_rot


def _rotation_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The smallest rotation taking unit vector ``a`` to unit vector ``b``."""
    axis = np.cross(a, b)
    sin = np.linalg.norm(axis)
    if sin < 1e-9:
        return np.eye(3)  # a blend with weight < 1 never reaches the antiparallel case
    return _axis_angle(axis / sin, float(np.arctan2(sin, a @ b)))


def _axis_angle(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rodrigues' rotation matrix about a unit axis."""
    k = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    return np.eye(3) + np.sin(angle) * k + (1.0 - np.cos(angle)) * (k @ k)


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


# --- Reset / GripperOut -----------------------------------------------------------------------


class _RestPostureConstructor(_Constructor):
    """Reset (arm at its rest ``init_qpos``) and GripperOut (eef not in a box): both are made
    true by putting the arm at rest, fingers untouched."""

    def __init__(self, sampler: InitSampler, family: str, text: str, test: CompiledFormula):
        super().__init__(family, text, test)
        self._sampler = sampler

    def construct(self, rng: np.random.Generator, max_attempts: int) -> None:
        scene = self._sampler.scene
        gripper = scene.data.qpos[scene.index.gripper_qpos_adr].copy()
        state.set_robot_joints(scene, scene.index.arm_init_qpos, gripper)
        mujoco.mj_forward(scene.model, scene.data)
        if not self.holds(scene.data):
            raise ConstructionError(self.text, "it does not hold with the arm at its rest "
                                    "posture either", 1)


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
