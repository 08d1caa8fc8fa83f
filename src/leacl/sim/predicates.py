"""Goal formulas compiled to fast tests on a raw `mujoco.MjData`.

`compile_formula(formula, model, problem)` validates the formula against the problem's scene,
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

Naming conventions of LIBERO's built models, relied on here: an object's root body is
`<name>_main`; a region is the site `<target>_<region>`; fixture joints and bodies carry the
fixture name as prefix (`wooden_cabinet_1_bottom_level`, `flat_stove_1_button`); the gripper
is robosuite's `gripper0_*`, the arm `robot0_joint1..7`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

import mujoco
import numpy as np

from leacl.sim.geometry import (
    GeomsBox,
    SiteBox,
    VirtualBox,
    any_contact,
    body_geoms,
    codes_except,
    contact_pairs,
    inside,
    libero_in_box,
    libero_under,
    pair_codes,
    subtree_bodies,
)
from leacl.sim.robot import (
    ARM_JOINTS,
    EEF_SITE,
    FINGERPAD_GEOMS,
    FIRST_FINGER_JOINT,
    GRIPPER_ROOT_BODY,
    PANDA_INIT_QPOS,
)
from leacl.spec.diagnostics import Diagnostic, SpecError, errors
from leacl.spec.libero_names import WORKSPACE_FIXTURES
from leacl.spec.model import And, Atom, Formula, Name, Not, Number, Or, Problem
from leacl.spec.printer import format_formula
from leacl.spec.validate import SceneNames, bind_arguments, validate
from leacl.spec.vocabulary import (
    ARTICULATIONS,
    ArgKind,
    Articulation,
    VirtualSite,
    lookup,
    virtual_sites_for,
)

Test = Callable[[mujoco.MjData], bool]


TABLE_TOP_Z: dict[str, float] = {
    "libero_kitchen_tabletop_manipulation": 0.90,
    "libero_living_room_tabletop_manipulation": 0.41,
    "libero_study_tabletop_manipulation": 0.867,
    "libero_tabletop_manipulation": 0.90,
    "libero_coffee_table_manipulation": 0.41,
    "libero_floor_manipulation": -0.035,
}
"""`workspace_offset[2]` of each LIBERO problem class: Lift's reference height without a
reference object. Lives only in LIBERO's Python classes, hence a table (checked in the tests)."""

_WORKSPACE_BODIES = {"kitchen_table": "table", "table": "table", "study_table": "study_table",
                     "living_room_table": "living_room_table", "coffee_table": "coffee_table",
                     "floor": "floor"}
"""Arena body of each workspace-fixture category (the arena, not a `<name>_main` object)."""

_GRASP_OPEN, _GRASP_CLOSED = 0.038, 0.002
"""Inner edges of the first finger's open [0.038, 0.04] and closed [0, 0.002] ranges."""
MIN_TOLERANCE = 0.01
"""LIBERO+ never asks for a distance below 1 cm: `max(d, 0.01)`."""
_GOAL_LEVEL_CODES = frozenset({"unsatisfiable-goal", "contradiction", "empty-goal"})
"""Validator findings about what a goal means, not about whether it can be compiled."""

_BODY, _SITE, _JOINT, _GEOM = (mujoco.mjtObj.mjOBJ_BODY, mujoco.mjtObj.mjOBJ_SITE,
                               mujoco.mjtObj.mjOBJ_JOINT, mujoco.mjtObj.mjOBJ_GEOM)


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
    table_top_z: float | None = None,
    robot_init_qpos: tuple[float, ...] | np.ndarray = PANDA_INIT_QPOS,
) -> CompiledFormula:
    """Compile `formula` over the scene of `problem`, whose built model is `model`.

    Raises `SpecError` with the validator's diagnostics if the formula does not fit the scene
    (unknown name, wrong arity, unbound `?slot`, ...), and with a `not-in-model` diagnostic if a
    name the scene declares has no body/site/joint in `model`.

    `table_top_z`: Lift's reference height when it has no reference place (default: the
    problem class's `workspace_offset[2]`). `robot_init_qpos`: Reset's target arm posture.
    """
    found = errors(validate(replace(problem, init=(), goal=formula)))
    found = [d for d in found if d.code not in _GOAL_LEVEL_CODES]
    if found:
        raise SpecError(found)
    scene = _Scene(model, problem, table_top_z, np.asarray(robot_init_qpos, dtype=np.float64))
    atoms: list[tuple[str, Test]] = []
    test = _compile_node(formula, scene, atoms)
    return CompiledFormula(formula, test, atoms)


# --- formula tree ---------------------------------------------------------------------------


def _compile_node(node: Formula, scene: _Scene, atoms: list[tuple[str, Test]]) -> Test:
    if isinstance(node, Atom):
        test = _compile_atom(node, scene)
        atoms.append((format_formula(node), test))
        return test
    if isinstance(node, Not):
        child = _compile_node(node.child, scene, atoms)
        return lambda data: not child(data)
    children = tuple(_compile_node(c, scene, atoms) for c in node.children)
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


def _compile_atom(atom: Atom, scene: _Scene) -> Test:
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
    builder = _BUILDERS[pred.name]
    return builder(scene, names, numbers, explicit)


# --- scene resolution -----------------------------------------------------------------------


@dataclass(frozen=True)
class Place:
    """A named thing a predicate can point at: an entity (object/fixture) or a site.

    `box` gives its position and axis-aligned box; `geoms` are the collision geoms that count
    as touching it (an entity's whole subtree; for a site, the body carrying the site); `owner`
    is, for a site, the entity whose contact LIBERO's On checks (None for table regions).
    """

    name: str
    box: GeomsBox | SiteBox | VirtualBox
    geoms: np.ndarray
    owner: str | None = None

    @property
    def is_site(self) -> bool:
        return not isinstance(self.box, GeomsBox)


@dataclass(frozen=True)
class JointRule:
    """The joints an Open/Close/TurnOn/TurnOff atom reads and LIBERO's thresholds for them.

    `active_inner` / `rest_inner` are the edges of the open (turn-on) and close (turn-off)
    ranges that face each other; `decreasing` says the joint opens toward lower values.
    """

    qpos_adr: np.ndarray
    articulation: Articulation
    active_inner: float
    rest_inner: float
    decreasing: bool


class _Scene:
    """Name → id resolution for one (model, problem) pair, done at compile time."""

    def __init__(self, model: mujoco.MjModel, problem: Problem, table_top_z: float | None,
                 robot_init_qpos: np.ndarray):
        self.model = model
        self.problem = problem
        self.names = SceneNames.of(problem)
        self.robot_init_qpos = robot_init_qpos
        self._table_top_z = table_top_z
        self._places: dict[str, Place] = {}
        self._gripper: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None = None

    # errors

    def missing(self, name: Name, what: str) -> SpecError:
        return SpecError([Diagnostic(
            "not-in-model", f"'{name.text}' is declared in the scene but its {what} is not in the "
            "compiled MuJoCo model", name.span, "rebuild the model from this problem's BDDL, or "
            "use a name of this scene")])

    def _id(self, kind: mujoco.mjtObj, text: str) -> int:
        return mujoco.mj_name2id(self.model, kind, text)

    def _require(self, kind: mujoco.mjtObj, text: str, what: str) -> int:
        idx = self._id(kind, text)
        if idx < 0:
            raise ValueError(f"the model has no {what} '{text}': is it a LIBERO scene with a "
                             "robosuite Panda?")
        return idx

    # places

    def entity_body(self, name: Name) -> int:
        """Root body of an object or fixture (arena body for a table or the floor)."""
        category = self.problem.category_of(name.text)
        body_name = (_WORKSPACE_BODIES.get(category or "", name.text)
                     if category in WORKSPACE_FIXTURES else f"{name.text}_main")
        body = self._id(_BODY, body_name)
        if body < 0:
            raise self.missing(name, f"body '{body_name}'")
        return body

    def place(self, name: Name) -> Place:
        cached = self._places.get(name.text)
        if cached is None:
            cached = self._resolve(name)
            self._places[name.text] = cached
        return cached

    def _resolve(self, name: Name) -> Place:
        model, text = self.model, name.text
        if text in self.names.objects or text in self.names.fixtures:
            body = self.entity_body(name)
            geoms = body_geoms(model, subtree_bodies(model, body))
            return Place(text, GeomsBox(model, body, geoms), geoms)
        site = self._id(_SITE, text)
        if text in self.names.regions and (site >= 0 or text not in self.names.sites):
            if site < 0:
                raise self.missing(name, "site")
            target = self.names.regions[text]
            owner = None if self.problem.category_of(target) in WORKSPACE_FIXTURES else target
            box = SiteBox(model, site)
            return Place(text, box, self._body_geoms(box.body), owner)
        # A virtual site; also a region that LIBERO+'s BDDL declares for its fork's XML (e.g.
        # `wooden_cabinet_1_bottom_handle`) but that the stock assets lack.
        body, spec = self._virtual_site(name)
        return Place(text, VirtualBox(body, spec.pos, spec.half_size), self._body_geoms(body),
                     self.names.sites[text])

    def _virtual_site(self, name: Name) -> tuple[int, VirtualSite]:
        owner = self.names.sites[name.text]
        category = self.names.fixtures[owner]
        spec = next(s for s in virtual_sites_for(category) if f"{owner}_{s.name}" == name.text)
        body = self._id(_BODY, f"{owner}_{spec.body}")
        if body < 0:
            raise self.missing(name, f"body '{owner}_{spec.body}'")
        return body, spec

    def _body_geoms(self, body: int) -> np.ndarray:
        only = np.zeros(self.model.nbody, dtype=bool)
        only[body] = True
        return body_geoms(self.model, only)

    # articulations

    def joints(self, name: Name) -> JointRule:
        """LIBERO's joints for an articulated fixture (all of its joints) or one of its regions
        (the joints of the part carrying the site, as `_load_sites_in_arena` finds them)."""
        model = self.model
        owner = self.names.articulation_of(name.text)
        assert owner is not None  # validated
        root = self.entity_body(Name(owner, name.span))
        if name.text == owner:
            bodies = subtree_bodies(model, root)
            joint_ids = [j for j in range(model.njnt) if bodies[model.jnt_bodyid[j]]]
        elif self._id(_SITE, name.text) >= 0 or name.text not in self.names.sites:
            site = self._id(_SITE, name.text)
            if site < 0:
                raise self.missing(name, "site")
            joint_ids = _libero_site_joints(model, root, site)
        else:  # a region standing for a virtual site: the joints of the body carrying it,
            # which is what LIBERO's mapping gives for the fork's handle and knob sites
            body, _ = self._virtual_site(name)
            joint_ids = [j for j in range(model.njnt) if model.jnt_bodyid[j] == body]
        joint_ids = [j for j in joint_ids if model.jnt_type[j] != mujoco.mjtJoint.mjJNT_FREE]
        art = ARTICULATIONS[self.names.fixtures[owner]]
        decreasing = max(art.active_range) <= min(art.rest_range)
        active_inner = max(art.active_range) if decreasing else min(art.active_range)
        rest_inner = min(art.rest_range) if decreasing else max(art.rest_range)
        adr = np.array([model.jnt_qposadr[j] for j in joint_ids], dtype=np.int64)
        return JointRule(adr, art, active_inner, rest_inner, decreasing)

    # robot

    @property
    def eef_site(self) -> int:
        return self._require(_SITE, EEF_SITE, "end-effector site")

    def gripper(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(collision geoms, all gripper geoms, left pad, right pad) as geom masks."""
        if self._gripper is None:
            model = self.model
            root = self._require(_BODY, GRIPPER_ROOT_BODY, "gripper body")
            bodies = subtree_bodies(model, root)
            pads = []
            for pad in FINGERPAD_GEOMS:
                mask = np.zeros(model.ngeom, dtype=bool)
                mask[self._require(_GEOM, pad, "finger pad geom")] = True
                pads.append(mask)
            whole, fingers = body_geoms(model, bodies), body_geoms(model, bodies, False)
            self._gripper = (whole, fingers, pads[0], pads[1])
        return self._gripper

    def finger_qpos_adr(self) -> int:
        return int(self.model.jnt_qposadr[self._require(_JOINT, FIRST_FINGER_JOINT, "finger")])

    def arm_qpos_adr(self) -> np.ndarray:
        ids = [self._require(_JOINT, j, "arm joint") for j in ARM_JOINTS]
        return np.array([self.model.jnt_qposadr[j] for j in ids], dtype=np.int64)

    @property
    def table_top_z(self) -> float:
        if self._table_top_z is not None:
            return self._table_top_z
        return TABLE_TOP_Z[self.problem.problem_class.lower()]


def _libero_site_joints(model: mujoco.MjModel, root: int, site: int) -> list[int]:
    """Replicates `_load_sites_in_arena`: walk the root's descendant bodies in document order;
    stop at the first one whose subtree has no site at all; a site takes the direct joints of
    the last body whose subtree contains it. A site seen by no body gets no joint."""
    joints: list[int] = []
    below_root = subtree_bodies(model, root)
    for part in range(root + 1, model.nbody):
        if not below_root[part]:
            continue
        in_part = subtree_bodies(model, part)[model.site_bodyid]
        if not in_part.any():
            break
        if in_part[site]:
            joints = [j for j in range(model.njnt) if model.jnt_bodyid[j] == part]
    return joints


# --- predicate builders ---------------------------------------------------------------------
# Each builder gets the scene, the bound names and numbers (defaults filled in), and whether a
# number was written; it returns the test for one atom.

Builder = Callable[[_Scene, dict[str, Name], dict[str, float], bool], Test]


def _true(scene: _Scene, names: dict[str, Name], numbers: dict[str, float], explicit: bool) -> Test:
    return lambda data: True


def _false(scene: _Scene, names: dict[str, Name], numbers: dict[str, float],
           explicit: bool) -> Test:
    return lambda data: False


def _in_test(scene: _Scene, obj: Name, region: Name) -> Test:
    body = scene.entity_body(obj)
    box = scene.place(region).box
    assert isinstance(box, (SiteBox, VirtualBox))  # validated: a region

    def test(data: mujoco.MjData) -> bool:
        return libero_in_box(box.position(data), box.frame(data), box.half, data.xpos[body])
    return test


def _in(scene: _Scene, names: dict[str, Name], numbers: dict[str, float], explicit: bool) -> Test:
    """LIBERO In: a site's contact check always passes, so only `in_box` decides."""
    return _in_test(scene, names["x"], names["region"])


def _on(scene: _Scene, names: dict[str, Name], numbers: dict[str, float], explicit: bool) -> Test:
    body = scene.entity_body(names["x"])
    x_geoms = scene.place(names["x"]).geoms
    support = scene.place(names["support"])
    if support.is_site:
        box = support.box
        assert isinstance(box, (SiteBox, VirtualBox))
        if support.owner is None:
            def on_region(data: mujoco.MjData) -> bool:
                return libero_under(box.position(data), box.frame(data), box.half,
                                    data.xpos[body])
            return on_region
        codes = pair_codes(scene.place(Name(support.owner, names["support"].span)).geoms, x_geoms)

        def on_owned_region(data: mujoco.MjData) -> bool:
            return (libero_under(box.position(data), box.frame(data), box.half, data.xpos[body])
                    and any_contact(contact_pairs(data), codes))
        return on_owned_region
    support_body = scene.entity_body(names["support"])
    codes = pair_codes(support.geoms, x_geoms)

    def on_entity(data: mujoco.MjData) -> bool:
        top, bottom = data.xpos[body], data.xpos[support_body]
        return bool(bottom[2] <= top[2]
                    and any_contact(contact_pairs(data), codes)
                    and np.linalg.norm(bottom[:2] - top[:2]) < 0.03)
    return on_entity


def _up(scene: _Scene, names: dict[str, Name], numbers: dict[str, float], explicit: bool) -> Test:
    body = scene.entity_body(names["x"])
    return lambda data: bool(data.xpos[body][2] >= 1.0)


def _joint_test(scene: _Scene, name: Name, active: bool, fraction: float | None) -> Test:
    """Open/TurnOn (`active`) or Close/TurnOff; stock rule if `fraction` is None."""
    rule = scene.joints(name)
    adr, down = rule.qpos_adr, rule.decreasing
    if fraction is None:
        if active:
            threshold = rule.active_inner
            strict = rule.articulation.mode == "open_close"  # TurnOn is q >= 0.5 in LIBERO
        else:
            threshold, strict = rule.rest_inner, True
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
    f = fraction if active else 1.0 - fraction
    threshold = f * rule.active_inner + (1.0 - f) * rule.rest_inner

    def partial(data: mujoco.MjData) -> bool:
        q = data.qpos[adr]
        opened = bool((q < threshold).any() if down else (q > threshold).any())
        return opened if active else not opened
    return partial


def _articulation(active: bool) -> Builder:
    def build(scene: _Scene, names: dict[str, Name], numbers: dict[str, float],
              explicit: bool) -> Test:
        return _joint_test(scene, names["x"], active, numbers["f"] if explicit else None)
    return build


def _grasped(scene: _Scene, place: Place) -> Test:
    """robosuite `_check_grasp`: each finger pad touches one of the place's geoms."""
    _, _, left, right = scene.gripper()
    left_codes, right_codes = pair_codes(left, place.geoms), pair_codes(right, place.geoms)

    def test(data: mujoco.MjData) -> bool:
        pairs = contact_pairs(data)
        return any_contact(pairs, left_codes) and any_contact(pairs, right_codes)
    return test


def _eef_inside(scene: _Scene, place: Place) -> Test:
    eef, box = scene.eef_site, place.box

    def test(data: mujoco.MjData) -> bool:
        low, high = box.aabb(data)
        return inside(low, high, data.site_xpos[eef])
    return test


def _reach(scene: _Scene, names: dict[str, Name], numbers: dict[str, float],
           explicit: bool) -> Test:
    place = scene.place(names["x"])
    eef, box = scene.eef_site, place.box
    tolerance = max(numbers["d"], MIN_TOLERANCE)

    def test(data: mujoco.MjData) -> bool:
        point = data.site_xpos[eef]
        low, high = box.aabb(data)
        return inside(low, high, point) or bool(
            np.linalg.norm(point - box.position(data)) < tolerance)
    return test


def _grasp(scene: _Scene, names: dict[str, Name], numbers: dict[str, float],
           explicit: bool) -> Test:
    place = scene.place(names["x"])
    at_place, grasped = _eef_inside(scene, place), _grasped(scene, place)
    a = numbers["a"]
    if a > 0.99:
        return lambda data: at_place(data) and grasped(data)
    finger = scene.finger_qpos_adr()
    closed_below = a * _GRASP_CLOSED + (1.0 - a) * _GRASP_OPEN

    def test(data: mujoco.MjData) -> bool:
        return at_place(data) and (grasped(data) or bool(data.qpos[finger] < closed_below))
    return test


def _lift(scene: _Scene, names: dict[str, Name], numbers: dict[str, float],
          explicit: bool) -> Test:
    place = scene.place(names["x"])
    grasped = _grasped(scene, place)
    _, gripper_all, _, _ = scene.gripper()
    touching_else = codes_except(place.geoms, gripper_all)
    box, h = place.box, numbers["h"]
    if "reference" in names:
        reference = scene.place(names["reference"]).box

        def reference_top(data: mujoco.MjData) -> float:
            return float(reference.aabb(data)[1][2])
    else:
        table = scene.table_top_z

        def reference_top(data: mujoco.MjData) -> float:
            return table

    def test(data: mujoco.MjData) -> bool:
        if any_contact(contact_pairs(data), touching_else) or not grasped(data):
            return False
        return bool(box.aabb(data)[0][2] - reference_top(data) > h)
    return test


def _align(scene: _Scene, names: dict[str, Name], numbers: dict[str, float],
           explicit: bool) -> Test:
    place = scene.place(names["x"])
    grasped, box = _grasped(scene, place), place.box
    goal = scene.place(names["goal"]).box
    tolerance = max(numbers["d"], MIN_TOLERANCE)

    def test(data: mujoco.MjData) -> bool:
        if not grasped(data):
            return False
        xy = box.position(data)[:2]
        low, high = goal.aabb(data)
        return inside(low[:2], high[:2], xy) or bool(
            np.linalg.norm(xy - goal.position(data)[:2]) < tolerance)
    return test


def _proximity(scene: _Scene, names: dict[str, Name], numbers: dict[str, float],
               explicit: bool) -> Test:
    place = scene.place(names["x"])
    grasped, box = _grasped(scene, place), place.box
    goal_place = scene.place(names["goal"])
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


def _contact_test(scene: _Scene, name: Name) -> Test:
    collision, _, _, _ = scene.gripper()
    codes = pair_codes(collision, scene.place(name).geoms)
    return lambda data: any_contact(contact_pairs(data), codes)


def _contact(scene: _Scene, names: dict[str, Name], numbers: dict[str, float],
             explicit: bool) -> Test:
    return _contact_test(scene, names["x"])


def _place_in(scene: _Scene, names: dict[str, Name], numbers: dict[str, float],
              explicit: bool) -> Test:
    contained = _in_test(scene, names["x"], names["region"])
    touched = _contact_test(scene, names["x"])
    return lambda data: contained(data) and not touched(data)


def _reset(scene: _Scene, names: dict[str, Name], numbers: dict[str, float],
           explicit: bool) -> Test:
    adr, target = scene.arm_qpos_adr(), scene.robot_init_qpos
    return lambda data: bool(np.linalg.norm(data.qpos[adr] - target) < 0.03)


def _gripper_out(scene: _Scene, names: dict[str, Name], numbers: dict[str, float],
                 explicit: bool) -> Test:
    at_place = _eef_inside(scene, scene.place(names["region"]))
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
