"""The per-scene sampler: resolves each literal once into its family's constructor and builds
all of an instance's literals in order."""

from __future__ import annotations

from collections.abc import Sequence

import mujoco
import numpy as np

from leacl.sim import state
from leacl.sim.geometry import any_contact, body_geoms, codes_except, contact_pairs, subtree_bodies
from leacl.sim.names import NameResolver
from leacl.sim.predicates import MIN_TOLERANCE, CompiledFormula, compile_formula
from leacl.sim.samplers.base import (
    _ORDER,
    ConstructionError,
    Point,
    _Constructor,
    _joint_id,
)
from leacl.sim.samplers.hold import _HoldConstructor
from leacl.sim.samplers.joints import _JointConstructor
from leacl.sim.samplers.place import _PlaceConstructor
from leacl.sim.samplers.posture import _RestPostureConstructor
from leacl.sim.samplers.reach import _ReachConstructor
from leacl.sim.scene import Scene
from leacl.spec.diagnostics import SpecError
from leacl.spec.model import Atom, Formula, Name, Not, Number, Problem
from leacl.spec.printer import format_formula
from leacl.spec.reader import load_problem, parse_formula
from leacl.spec.validate import SceneNames, bind_arguments
from leacl.spec.vocabulary import PREDICATES, ArgKind, lookup


def constructible_signatures() -> list[str]:
    """``(Open x [f])``-style signatures of every literal family :func:`realize` handles."""
    return [p.signature() for p in PREDICATES if p.name in _ORDER]


def realize(scene: Scene, literals: Sequence[Formula], rng: np.random.Generator, *,
            max_attempts: int = 20) -> int:
    """Modify ``scene``'s state so that every literal holds; see :class:`InitSampler`. Returns
    how many literals had to be constructed (0: the state already satisfied them all).

    Uses one :class:`InitSampler` per scene (names resolved once, kept while the scene lives).
    """
    return sampler_for(scene).realize(literals, rng, max_attempts=max_attempts)


def sampler_for(scene: Scene) -> InitSampler:
    """The scene's :class:`InitSampler`, built on first use (it parses the scene's BDDL) and kept
    in ``scene.derived``, so it is freed with the scene."""
    sampler = scene.derived.get(InitSampler)
    if sampler is None:
        sampler = InitSampler(scene)
        scene.derived[InitSampler] = sampler
    return sampler


class InitSampler:
    """Constructs init literals on one scene; resolves each literal's names once and caches it."""

    def __init__(self, scene: Scene, problem: Problem | None = None):
        self.scene = scene
        self.problem = problem if problem is not None else load_problem(scene.index.bddl_path)
        self.names = SceneNames.of(self.problem)
        self.resolver = NameResolver(scene.model, self.problem, grasp_rule=scene.grasp_rule)
        """The names of this scene, resolved as the goal predicates resolve them."""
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
                max_attempts: int = 20) -> int:
        """Make every literal hold, then ``mj_forward`` and resync the controller; return how
        many literals were constructed (0: the base state already satisfied them all).

        Literals that already hold are left alone, and when none had to be built the base
        state keeps its velocities: a start taken from an earlier subtask's end state moves as
        that subtask left it, as the next subtask finds it in a chained episode; a state with
        anything built stands still (velocities, controls and applied forces zeroed).
        Families are constructed in a fixed order (joints, Reset, On/In, Reach or a hold,
        GripperOut) and all literals are re-checked at the end, so one that a later
        construction undid is reported, not silently returned. A constructed hold gets its
        closed finger command; otherwise the base state's is kept. On any
        ``ConstructionError`` the state is rolled back to the base state before re-raising.
        """
        if max_attempts < 1:
            raise ValueError(f"max_attempts must be >= 1, got {max_attempts}")
        constructors = sorted((self.constructor(lit) for lit in literals),
                              key=lambda c: _ORDER[c.family])
        scene, d = self.scene, self.scene.data
        base_qpos, base_qvel, base_time = d.qpos.copy(), d.qvel.copy(), d.time
        fingers = scene.controller.gripper_command.copy()
        built: list[_Constructor] = []
        try:
            for c in constructors:
                if not c.holds(d):
                    c.construct(rng, max_attempts)
                    built.append(c)
            if built:  # a built state stands still; one taken as it was keeps its motion
                state.clear_dynamics(scene)
            mujoco.mj_forward(scene.model, d)
            for c in constructors:
                if not c.holds(d):
                    raise ConstructionError(c.text, "it was constructed, but a literal built "
                                            "after it undid it; the literals may conflict")
        except ConstructionError:
            d.qpos[:], d.qvel[:], d.time = base_qpos, base_qvel, base_time
            state.commit(scene)
            scene.controller.gripper_command[:] = fingers
            raise
        state.commit(scene)
        # The finger command of the base state is kept (a hold in it stays a hold), unless a
        # hold was constructed now: then its closed command.
        scene.controller.gripper_command[:] = fingers
        for c in built:
            if c.gripper_command is not None:
                scene.controller.gripper_command[:] = c.gripper_command
        return len(built)

    def compile(self, text: str) -> CompiledFormula:
        """A formula written in the task language, compiled on this scene."""
        formula, diagnostics = parse_formula(text)
        if formula is None:
            raise SpecError(diagnostics)
        return compile_formula(formula, self.scene.model, self.problem, resolver=self.resolver)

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
            test = compile_formula(literal, self.scene.model, self.problem,
                                   resolver=self.resolver)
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
                                     self.resolver.owner_body(names["x"]), d)
        if family in ("On", "In"):
            support = names["support" if family == "On" else "region"]
            return _PlaceConstructor(self, family, text, test, names["x"], support)
        if family in ("Grasp", "Lift", "Align", "Proximity"):
            return _HoldConstructor(self, family, text, test, names, numbers)
        return _RestPostureConstructor(self, family, text, test)  # Reset, GripperOut

    def _point(self, name: str, text: str) -> Point:
        """Where a place is, as the predicates measure it (`Place.box.position`)."""
        if self.resolver.is_workspace(name):
            raise ConstructionError(text, f"'{name}' is a table or the floor, not a place to "
                                    "aim at; name an object, fixture or region")
        try:
            return self.resolver.place(Name(name)).box.position
        except SpecError as err:
            raise ConstructionError(text, f"it does not fit this scene: {err}") from err

    # --- shared helpers -----------------------------------------------------------------

    def robot_collides(self, held: np.ndarray | None = None) -> bool:
        """Whether an arm-borne geom touches a non-robot geom (after ``mj_forward``), other
        than the geoms of a ``held`` object (a geom mask)."""
        ignored = self.robot_geoms if held is None else self.robot_geoms | held
        return any_contact(contact_pairs(self.scene.data), codes_except(self.arm_geoms, ignored))


