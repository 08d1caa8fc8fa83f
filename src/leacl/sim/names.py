"""One resolver from the names of a LIBERO scene to MuJoCo ids, for predicates and samplers.

A goal's predicates, the init-state samplers and the env (through both) see the same `Place`
for a name: an object or fixture is its root body (`<name>_main`, or the arena body of a table
or the floor) with the geoms of its subtree; a region is its site (owned by the entity it
targets); a handle or knob site that LIBERO+ added to its fork's XML is a box fixed to a body
(`spec.vocabulary.VIRTUAL_SITES`). `Place.box.position` is where a place is, the point Reach
measures from and aims at; `Place.box.aabb` is its extent.

Naming conventions of LIBERO's built models, relied on here: an object's root body is
`<name>_main`; a region is the site `<target>_<region>`; fixture joints and bodies carry the
fixture name as prefix (`wooden_cabinet_1_bottom_level`, `flat_stove_1_button`); the gripper
is robosuite's `gripper0_*`, the arm `robot0_joint1..7`.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from leacl.sim.geometry import GeomsBox, SiteBox, VirtualBox, body_geoms, subtree_bodies
from leacl.sim.robot import (
    ARM_JOINTS,
    EEF_SITE,
    FINGERPAD_GEOMS,
    FIRST_FINGER_JOINT,
    GRIPPER_ROOT_BODY,
    PANDA_INIT_QPOS,
)
from leacl.spec.diagnostics import Diagnostic, SpecError
from leacl.spec.libero_names import WORKSPACE_FIXTURES
from leacl.spec.model import Name, Problem
from leacl.spec.validate import SceneNames
from leacl.spec.vocabulary import ARTICULATIONS, Articulation, VirtualSite, virtual_sites_for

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


_BODY, _SITE, _JOINT, _GEOM = (mujoco.mjtObj.mjOBJ_BODY, mujoco.mjtObj.mjOBJ_SITE,
                               mujoco.mjtObj.mjOBJ_JOINT, mujoco.mjtObj.mjOBJ_GEOM)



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

    joint_ids: np.ndarray
    qpos_adr: np.ndarray
    articulation: Articulation
    active_inner: float
    rest_inner: float
    decreasing: bool

    def progress(self, data: mujoco.MjData) -> float:
        """How far its joints have moved from the rest edge towards the active edge: the
        furthest joint's share of that way, clipped to [0, 1] (0 at rest, 1 at LIBERO's open /
        turned-on threshold)."""
        span = self.active_inner - self.rest_inner
        return float(np.clip((data.qpos[self.qpos_adr] - self.rest_inner) / span, 0.0, 1.0).max())

    def threshold(self, active: bool, fraction: float | None) -> float:
        """The joint value an Open/TurnOn (`active`) or Close/TurnOff atom compares against:
        LIBERO's inner edge for the stock form (`fraction` None), else LIBERO+'s blend
        f·active + (1−f)·rest with f = fraction for Open, 1 − fraction for Close."""
        if fraction is None:
            return self.active_inner if active else self.rest_inner
        f = fraction if active else 1.0 - fraction
        return f * self.active_inner + (1.0 - f) * self.rest_inner


GRASP_RULES = ("contact", "pinch")
"""What "x is grasped" means: `contact`, both finger pads touch x (robosuite's `_check_grasp`,
LIBERO+'s semantics); `pinch`, and each pad presses x toward the other (docs/task-language.md,
"Grasped")."""


def checked_grasp_rule(rule: str) -> str:
    """``rule`` if it is one of `GRASP_RULES`; else a ValueError naming them."""
    if rule not in GRASP_RULES:
        raise ValueError(f"grasp_rule must be one of {GRASP_RULES}, got {rule!r}")
    return rule


class NameResolver:
    """Name → MuJoCo id resolution for one (model, problem) pair; places are cached.

    `table_top_z`: Lift's reference height when it has no reference place (default: the
    problem class's `workspace_offset[2]`). `robot_init_qpos`: Reset's target arm posture.
    `grasp_rule`: one of `GRASP_RULES`, for every predicate that asks whether x is grasped.
    """

    def __init__(self, model: mujoco.MjModel, problem: Problem, *,
                 table_top_z: float | None = None,
                 robot_init_qpos: tuple[float, ...] | np.ndarray = PANDA_INIT_QPOS,
                 grasp_rule: str = "contact"):
        self.grasp_rule = checked_grasp_rule(grasp_rule)
        self.model = model
        self.problem = problem
        self.names = SceneNames.of(problem)
        self.robot_init_qpos = np.asarray(robot_init_qpos, dtype=np.float64)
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

    def is_workspace(self, text: str) -> bool:
        """Whether `text` names a table or the floor (the arena, not an object to aim at)."""
        return self.problem.category_of(text) in WORKSPACE_FIXTURES

    def owner_body(self, text: str) -> int | None:
        """Root body of the object or fixture carrying a region or virtual site; None for an
        entity itself and for the regions of a table or the floor."""
        owner = self.names.regions.get(text) or self.names.sites.get(text)
        if owner is None or self.is_workspace(owner):
            return None
        return self.entity_body(Name(owner))

    def place(self, name: Name) -> Place:
        """The place `name` stands for (raises `SpecError` `not-in-model` if the model lacks
        its body or site)."""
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
        category = self.names.category_of(owner)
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
        ids = np.array(joint_ids, dtype=np.int64)
        return JointRule(ids, model.jnt_qposadr[ids].astype(np.int64), art, active_inner,
                         rest_inner, decreasing)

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
