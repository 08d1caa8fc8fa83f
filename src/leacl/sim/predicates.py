"""Goal formulas compiled to fast tests on a raw `mujoco.MjData`.

`compile_formula(formula, model, problem)` validates the formula against the problem's resolver,
resolves every name to MuJoCo ids once, and returns a `CompiledFormula` whose call reads only
`MjData` arrays. It needs no LIBERO object, so it plugs into any scene built from a LIBERO BDDL
file (the stock problem env, or leacl's own simulator); the caller must have run `mj_forward`
or `mj_step` so positions and contacts are current, as LIBERO's own checks assume.

Semantics:

* Atoms without numeric arguments are stock LIBERO (docs/task-language.md, Semantics), quirks
  included:
  In uses the root-body origin against the site box ± |R·size| with the floor lowered by 1 cm;
  On(x, region) uses `under()` (R, not Rᵀ) plus contact with the region's owner; Open/Close and
  TurnOn/TurnOff use LIBERO's strict/non-strict comparisons, "any joint" for Open/TurnOn and
  "all joints" for Close/TurnOff, and LIBERO's site→joint mapping (including the parts it
  cannot see, whose regions then have no joint at all).
* Atoms with a fraction, and every LIBERO+ predicate, follow the LIBERO+ code's semantics:
  Open/TurnOn(x, f) compare strictly against f·open-edge + (1−f)·closed-edge, and
  Close/TurnOff(x, f) = not Open/TurnOn(x, 1−f). With f = 1 they differ from the stock
  one-argument forms only exactly on a threshold: a drawer at 0.0 is `(Close x 1)` but not
  `(Close x)`; a knob at 0.5 is `(TurnOn x)` but not `(TurnOn x 1)`. Stock goals keep stock
  answers because the one-argument forms are LIBERO's.
* `PrintJointState` returns True, as LIBERO's does (without printing).

Names resolve through `leacl.sim.names.NameResolver`, the one resolver the samplers use too.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

import mujoco
import numpy as np

from leacl.sim.geometry import (
    GeomsBox,
    SiteBox,
    VirtualBox,
    any_contact,
    codes_except,
    contact_pairs,
    inside,
    libero_in_box,
    libero_under,
    pair_codes,
    pinches,
)
from leacl.sim.names import NameResolver, Place
from leacl.spec.diagnostics import SpecError, errors
from leacl.spec.model import And, Atom, Formula, Name, Not, Number, Or, Problem
from leacl.spec.printer import format_formula
from leacl.spec.validate import bind_arguments, validate
from leacl.spec.vocabulary import (
    ArgKind,
    lookup,
)

Test = Callable[[mujoco.MjData], bool]


_GRASP_OPEN, _GRASP_CLOSED = 0.038, 0.002
"""Inner edges of the first finger's open [0.038, 0.04] and closed [0, 0.002] ranges."""
MIN_TOLERANCE = 0.01
"""LIBERO+ never asks for a distance below 1 cm: `max(d, 0.01)`."""
_GOAL_LEVEL_CODES = frozenset({"unsatisfiable-goal", "contradiction", "empty-goal"})
"""Validator findings about what a goal means, not about whether it can be compiled."""

class CompiledFormula:
    """A goal formula bound to one MuJoCo model; evaluate it on any `MjData` of that model."""

    def __init__(self, formula: Formula, test: Test, atoms: list[tuple[str, Test]]):
        self.formula = formula
        self._test = test
        self._atoms = atoms

    def __call__(self, data: mujoco.MjData) -> bool:
        """Whether the formula holds (And/Or short-circuit, left to right)."""
        return self._test(data)

    def atoms_status(self, data: mujoco.MjData) -> list[tuple[str, bool]]:
        """Every atom, depth first, with its current truth value (for logs and reward terms)."""
        return [(text, test(data)) for text, test in self._atoms]


def compile_formula(
    formula: Formula,
    model: mujoco.MjModel,
    problem: Problem,
    *,
    resolver: NameResolver | None = None,
) -> CompiledFormula:
    """Compile `formula` over the scene of `problem`, whose built model is `model`.

    Raises `SpecError` with the validator's diagnostics if the formula does not fit the scene
    (unknown name, wrong arity, unbound `?slot`, ...), and with a `not-in-model` diagnostic if a
    name the scene declares has no body/site/joint in `model`.

    `resolver`: the scene's `NameResolver` to share (its places are cached), built for
    `model` and `problem`; by default a fresh one with the default table height and arm posture.
    """
    found = errors(validate(replace(problem, init=(), goal=formula)))
    found = [d for d in found if d.code not in _GOAL_LEVEL_CODES]
    if found:
        raise SpecError(found)
    if resolver is None:
        resolver = NameResolver(model, problem)
    elif resolver.model is not model or resolver.problem != problem:
        raise ValueError("the resolver was built for another model or problem")
    atoms: list[tuple[str, Test]] = []
    test = _compile_node(formula, resolver, atoms)
    return CompiledFormula(formula, test, atoms)


# --- formula tree ---------------------------------------------------------------------------


def _compile_node(node: Formula, resolver: NameResolver, atoms: list[tuple[str, Test]]) -> Test:
    if isinstance(node, Atom):
        test = _compile_atom(node, resolver)
        atoms.append((format_formula(node), test))
        return test
    if isinstance(node, Not):
        child = _compile_node(node.child, resolver, atoms)
        return lambda data: not child(data)
    children = tuple(_compile_node(c, resolver, atoms) for c in node.children)
    if len(children) == 1:
        return children[0]
    if isinstance(node, And):
        def conjunction(data: mujoco.MjData) -> bool:
            for child_test in children:
                if not child_test(data):
                    return False
            return True
        return conjunction
    assert isinstance(node, Or)

    def disjunction(data: mujoco.MjData) -> bool:
        for child_test in children:
            if child_test(data):
                return True
        return False
    return disjunction


def bind_atom(atom: Atom) -> tuple[dict[str, Name], dict[str, float], bool]:
    """A validated atom's names and numbers by parameter (numbers' defaults filled in), and
    whether a number was written."""
    pred = lookup(atom.predicate)
    assert pred is not None  # validated
    binding = bind_arguments(pred, atom.args)
    assert binding is not None  # validated
    names: dict[str, Name] = {}
    numbers: dict[str, float] = {}
    explicit = any(param.kind is ArgKind.NUMBER for param, _ in binding)
    for param, arg in binding:
        if param.kind is ArgKind.NUMBER:
            assert isinstance(arg, Number)  # validated: no unbound ?slots
            numbers[param.name] = arg.value
        elif param.kind is not ArgKind.EFFECTOR:
            assert isinstance(arg, Name)
            names[param.name] = arg
    for param in pred.number_params:
        if param.name not in numbers:
            assert param.number is not None
            numbers[param.name] = param.number.default
    return names, numbers, explicit


def _compile_atom(atom: Atom, resolver: NameResolver) -> Test:
    names, numbers, explicit = bind_atom(atom)
    pred = lookup(atom.predicate)
    assert pred is not None  # validated
    return _BUILDERS[pred.name](resolver, names, numbers, explicit)


# --- predicate builders ---------------------------------------------------------------------
# Each builder gets the resolver, the bound names and numbers (defaults filled in), and whether a
# number was written; it returns the test for one atom.

Builder = Callable[[NameResolver, dict[str, Name], dict[str, float], bool], Test]


def _true(resolver: NameResolver, names: dict[str, Name],
          numbers: dict[str, float], explicit: bool) -> Test:
    return lambda data: True


def _false(resolver: NameResolver, names: dict[str, Name], numbers: dict[str, float],
           explicit: bool) -> Test:
    return lambda data: False


def _in_test(resolver: NameResolver, obj: Name, region: Name) -> Test:
    body = resolver.entity_body(obj)
    box = resolver.place(region).box
    assert isinstance(box, (SiteBox, VirtualBox))  # validated: a region

    def test(data: mujoco.MjData) -> bool:
        return libero_in_box(box.position(data), box.frame(data), box.half, data.xpos[body])
    return test


def _in(resolver: NameResolver, names: dict[str, Name],
        numbers: dict[str, float], explicit: bool) -> Test:
    """LIBERO In: a site's contact check always passes, so only `in_box` decides."""
    return _in_test(resolver, names["x"], names["region"])


def _on(resolver: NameResolver, names: dict[str, Name],
        numbers: dict[str, float], explicit: bool) -> Test:
    body = resolver.entity_body(names["x"])
    x_geoms = resolver.place(names["x"]).geoms
    support = resolver.place(names["support"])
    if support.is_site:
        box = support.box
        assert isinstance(box, (SiteBox, VirtualBox))
        if support.owner is None:
            def on_region(data: mujoco.MjData) -> bool:
                return libero_under(box.position(data), box.frame(data), box.half,
                                    data.xpos[body])
            return on_region
        owner = resolver.place(Name(support.owner, names["support"].span))
        codes = pair_codes(owner.geoms, x_geoms)

        def on_owned_region(data: mujoco.MjData) -> bool:
            return (libero_under(box.position(data), box.frame(data), box.half, data.xpos[body])
                    and any_contact(contact_pairs(data), codes))
        return on_owned_region
    support_body = resolver.entity_body(names["support"])
    codes = pair_codes(support.geoms, x_geoms)

    def on_entity(data: mujoco.MjData) -> bool:
        top, bottom = data.xpos[body], data.xpos[support_body]
        return bool(bottom[2] <= top[2]
                    and any_contact(contact_pairs(data), codes)
                    and np.linalg.norm(bottom[:2] - top[:2]) < 0.03)
    return on_entity


def _up(resolver: NameResolver, names: dict[str, Name],
        numbers: dict[str, float], explicit: bool) -> Test:
    body = resolver.entity_body(names["x"])
    return lambda data: bool(data.xpos[body][2] >= 1.0)


def _joint_test(resolver: NameResolver, name: Name, active: bool,
                fraction: float | None) -> Test:
    """Open/TurnOn (`active`) or Close/TurnOff; stock rule if `fraction` is None."""
    rule = resolver.joints(name)
    adr, down = rule.qpos_adr, rule.decreasing
    threshold = rule.threshold(active, fraction)
    if fraction is None:
        # TurnOn is q >= 0.5 in LIBERO; every other stock comparison is strict.
        strict = rule.articulation.mode == "open_close" or not active
        toward_low = down if active else not down

        def stock(data: mujoco.MjData) -> bool:
            q = data.qpos[adr]
            if toward_low:
                past = q < threshold if strict else q <= threshold
            else:
                past = q > threshold if strict else q >= threshold
            return bool(past.any()) if active else bool(past.all())
        return stock
    # LIBERO+: Open(x, f) = some joint strictly past f·active + (1-f)·rest toward active;
    # Close(x, f) = not Open(x, 1 - f).

    def partial(data: mujoco.MjData) -> bool:
        q = data.qpos[adr]
        opened = bool((q < threshold).any() if down else (q > threshold).any())
        return opened if active else not opened
    return partial


def _articulation(active: bool) -> Builder:
    def build(resolver: NameResolver, names: dict[str, Name], numbers: dict[str, float],
              explicit: bool) -> Test:
        return _joint_test(resolver, names["x"], active, numbers["f"] if explicit else None)
    return build


PINCH_COS = 0.25
"""A pad presses an object toward the other pad when a contact normal is within arccos(0.25)
≈ 75° of the closing line (docs/task-language.md, "Grasped")."""


def grasped_test(resolver: NameResolver, place: Place) -> Test:
    """Each finger pad touches one of the place's geoms (robosuite's `_check_grasp`); under the
    resolver's `pinch` rule each pad also presses it toward the other (`geometry.pinches`)."""
    _, _, left, right = resolver.gripper()
    left_codes, right_codes = pair_codes(left, place.geoms), pair_codes(right, place.geoms)

    def touched(data: mujoco.MjData) -> bool:
        pairs = contact_pairs(data)
        return any_contact(pairs, left_codes) and any_contact(pairs, right_codes)
    if resolver.grasp_rule == "contact":
        return touched
    left_pad, right_pad = int(np.flatnonzero(left)[0]), int(np.flatnonzero(right)[0])
    target = place.geoms

    def pinched(data: mujoco.MjData) -> bool:
        return touched(data) and pinches(data, contact_pairs(data), left_pad, right_pad,
                                         target, PINCH_COS)
    return pinched


def _eef_inside(resolver: NameResolver, place: Place) -> Test:
    eef, box = resolver.eef_site, place.box

    def test(data: mujoco.MjData) -> bool:
        low, high = box.aabb(data)
        return inside(low, high, data.site_xpos[eef])
    return test


def _reach(resolver: NameResolver, names: dict[str, Name], numbers: dict[str, float],
           explicit: bool) -> Test:
    place = resolver.place(names["x"])
    eef, box = resolver.eef_site, place.box
    tolerance = max(numbers["d"], MIN_TOLERANCE)

    def test(data: mujoco.MjData) -> bool:
        point = data.site_xpos[eef]
        low, high = box.aabb(data)
        return inside(low, high, point) or bool(
            np.linalg.norm(point - box.position(data)) < tolerance)
    return test


def _grasp(resolver: NameResolver, names: dict[str, Name], numbers: dict[str, float],
           explicit: bool) -> Test:
    place = resolver.place(names["x"])
    at_place, grasped = _eef_inside(resolver, place), grasped_test(resolver, place)
    a = numbers["a"]
    if a > 0.99:
        return lambda data: at_place(data) and grasped(data)
    finger = resolver.finger_qpos_adr()
    closed_below = a * _GRASP_CLOSED + (1.0 - a) * _GRASP_OPEN

    def test(data: mujoco.MjData) -> bool:
        return at_place(data) and (grasped(data) or bool(data.qpos[finger] < closed_below))
    return test


def _lift(resolver: NameResolver, names: dict[str, Name], numbers: dict[str, float],
          explicit: bool) -> Test:
    place = resolver.place(names["x"])
    grasped = grasped_test(resolver, place)
    _, gripper_all, _, _ = resolver.gripper()
    touching_else = codes_except(place.geoms, gripper_all)
    box, h = place.box, numbers["h"]
    if "reference" in names:
        reference = resolver.place(names["reference"]).box

        def reference_top(data: mujoco.MjData) -> float:
            return float(reference.aabb(data)[1][2])
    else:
        table = resolver.table_top_z

        def reference_top(data: mujoco.MjData) -> float:
            return table

    def test(data: mujoco.MjData) -> bool:
        if any_contact(contact_pairs(data), touching_else) or not grasped(data):
            return False
        return bool(box.aabb(data)[0][2] - reference_top(data) > h)
    return test


def _align(resolver: NameResolver, names: dict[str, Name], numbers: dict[str, float],
           explicit: bool) -> Test:
    place = resolver.place(names["x"])
    grasped, box = grasped_test(resolver, place), place.box
    goal = resolver.place(names["goal"]).box
    tolerance = max(numbers["d"], MIN_TOLERANCE)

    def test(data: mujoco.MjData) -> bool:
        if not grasped(data):
            return False
        xy = box.position(data)[:2]
        low, high = goal.aabb(data)
        return inside(low[:2], high[:2], xy) or bool(
            np.linalg.norm(xy - goal.position(data)[:2]) < tolerance)
    return test


def _proximity(resolver: NameResolver, names: dict[str, Name], numbers: dict[str, float],
               explicit: bool) -> Test:
    place = resolver.place(names["x"])
    grasped, box = grasped_test(resolver, place), place.box
    goal_place = resolver.place(names["goal"])
    goal = goal_place.box
    tolerance = max(numbers["d"], MIN_TOLERANCE)

    def contained(data: mujoco.MjData, point: np.ndarray) -> bool:
        if isinstance(goal, GeomsBox):
            return False
        return libero_in_box(goal.position(data), goal.frame(data), goal.half, point)

    def test(data: mujoco.MjData) -> bool:
        if not grasped(data):
            return False
        point = box.position(data)
        if contained(data, point):
            return True
        low, high = goal.aabb(data)
        return inside(low, high, point) or bool(
            np.linalg.norm(point - goal.position(data)) < tolerance)
    return test


def _contact_test(resolver: NameResolver, name: Name) -> Test:
    collision, _, _, _ = resolver.gripper()
    codes = pair_codes(collision, resolver.place(name).geoms)
    return lambda data: any_contact(contact_pairs(data), codes)


def _contact(resolver: NameResolver, names: dict[str, Name], numbers: dict[str, float],
             explicit: bool) -> Test:
    return _contact_test(resolver, names["x"])


def _place_in(resolver: NameResolver, names: dict[str, Name], numbers: dict[str, float],
              explicit: bool) -> Test:
    contained = _in_test(resolver, names["x"], names["region"])
    touched = _contact_test(resolver, names["x"])
    return lambda data: contained(data) and not touched(data)


def _reset(resolver: NameResolver, names: dict[str, Name], numbers: dict[str, float],
           explicit: bool) -> Test:
    adr, target = resolver.arm_qpos_adr(), resolver.robot_init_qpos
    return lambda data: bool(np.linalg.norm(data.qpos[adr] - target) < 0.03)


def _gripper_out(resolver: NameResolver, names: dict[str, Name], numbers: dict[str, float],
                 explicit: bool) -> Test:
    at_place = _eef_inside(resolver, resolver.place(names["region"]))
    return lambda data: not at_place(data)


_BUILDERS: dict[str, Builder] = {
    "True": _true,
    "False": _false,
    "In": _in,
    "On": _on,
    "Up": _up,
    "PrintJointState": _true,  # LIBERO prints the joints and returns True; we only return True
    "Open": _articulation(active=True),
    "Close": _articulation(active=False),
    "TurnOn": _articulation(active=True),
    "TurnOff": _articulation(active=False),
    "Reach": _reach,
    "Grasp": _grasp,
    "Lift": _lift,
    "Align": _align,
    "Proximity": _proximity,
    "Contact": _contact,
    "PlaceIn": _place_in,
    "Reset": _reset,
    "GripperOut": _gripper_out,
    "Persist": _false,
}
"""One builder per vocabulary predicate (a test asserts the two tables agree)."""
