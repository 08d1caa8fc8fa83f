"""Predicates on raw MjData (`leacl.sim.predicates`) against LIBERO's own evaluation.

Each benchmark scene is built once per module through LIBERO's stock `ControlEnv`; our compiled
atoms and LIBERO's `_eval_predicate` then judge the very same `MjData`. States are sampled so
that both outcomes of every goal atom are common: articulations on, around and across their
thresholds, objects teleported into and onto regions and other objects (then left to settle
for a few steps), fixtures shifted and turned (which exercises LIBERO's R-vs-Rᵀ quirk), random
arm postures and objects placed between the fingers.
"""

from __future__ import annotations

import contextlib
import io
import math
from collections.abc import Iterator
from dataclasses import dataclass, replace
from typing import Any

import mujoco
import numpy as np
import pytest

from leacl.libero_setup import bddl_root, prepare_libero
from leacl.sim import geometry
from leacl.sim.names import TABLE_TOP_Z, NameResolver
from leacl.sim.predicates import _BUILDERS, CompiledFormula, compile_formula
from leacl.sim.robot import ARM_JOINTS, PANDA_INIT_QPOS
from leacl.spec.diagnostics import SpecError
from leacl.spec.libero_names import WORKSPACE_FIXTURES
from leacl.spec.model import Problem, Region, atoms
from leacl.spec.printer import format_formula
from leacl.spec.reader import load_problem, parse_formula
from leacl.spec.validate import SceneNames
from leacl.spec.vocabulary import ARTICULATIONS, PREDICATES, ArgKind

pytestmark = pytest.mark.sim

SCENES = {
    "drawer": "libero_90/KITCHEN_SCENE1_open_the_bottom_drawer_of_the_cabinet.bddl",
    "bowl": "libero_90/KITCHEN_SCENE7_put_the_white_bowl_on_the_plate.bddl",
    "ketchup": "libero_90/LIVING_ROOM_SCENE1_pick_up_the_ketchup_and_put_it_in_the_basket.bddl",
    "moka": "libero_10/KITCHEN_SCENE3_turn_on_the_stove_and_put_the_moka_pot_on_it.bddl",
    "mug": ("libero_10/KITCHEN_SCENE6_put_the_yellow_and_white_mug_in_the_microwave_and_close_it"
            ".bddl"),
}


@dataclass
class Ctx:
    """One built LIBERO scene with what the sampler needs, resolved once."""

    key: str
    env: Any  # libero ControlEnv
    spec: Problem
    model: mujoco.MjModel
    data: mujoco.MjData
    base_qpos: np.ndarray
    arm_adr: np.ndarray
    finger_adr: tuple[int, int]
    eef_site: int
    objects: dict[str, int]  # name -> qpos address of its free joint
    fixtures: dict[str, tuple[int, np.ndarray, np.ndarray]]  # name -> body, pos, quat
    joints: list[tuple[int, np.ndarray]]  # qpos address, values worth trying exactly
    joint_ranges: list[tuple[float, float]]
    targets: list[str]  # regions and entities objects get teleported to
    placements: list[tuple[str, str]]  # (object, support) of the goal's In/On atoms

    @property
    def libero(self) -> Any:
        return self.env.env

    def compile(self, text: str, grasp_rule: str = "contact") -> CompiledFormula:
        formula, diagnostics = parse_formula(text)
        assert formula is not None, diagnostics
        resolver = NameResolver(self.model, self.spec, grasp_rule=grasp_rule)
        return compile_formula(formula, self.model, self.spec, resolver=resolver)


def _build(key: str) -> Ctx:
    prepare_libero()
    with contextlib.redirect_stdout(io.StringIO()):
        from libero.libero.envs.env_wrapper import ControlEnv

        env = ControlEnv(bddl_file_name=str(bddl_root() / SCENES[key]), has_renderer=False,
                         has_offscreen_renderer=False, use_camera_obs=False, hard_reset=False)
        env.reset()
        for _ in range(20):  # let objects placed in the air land, as LIBERO's evaluation does
            env.step(np.zeros(7))
    problem = env.env
    model, data = problem.sim.model._model, problem.sim.data._data
    spec = load_problem(bddl_root() / SCENES[key])
    objects = {name: int(model.jnt_qposadr[model.joint(f"{name}_joint0").id])
               for name in problem.objects_dict}
    fixtures = {}
    joints, ranges = [], []
    for name in problem.fixtures_dict:
        body = model.body(f"{name}_main").id
        fixtures[name] = (body, model.body_pos[body].copy(), model.body_quat[body].copy())
        art = ARTICULATIONS[spec.category_of(name)]
        edges = [*art.active_range, *art.rest_range]
        for j in range(model.njnt):
            if model.jnt_bodyid[j] > body and model.body_rootid[model.jnt_bodyid[j]] == body:
                lo, hi = (float(x) for x in model.jnt_range[j])
                joints.append((int(model.jnt_qposadr[j]), np.array(edges + [lo, hi])))
                ranges.append((lo, hi))
    targets = [*problem.object_sites_dict, *problem.objects_dict, *problem.fixtures_dict]
    placements = [(a.args[0].text, a.args[1].text) for a in atoms(spec.goal)
                  if a.predicate in ("In", "On")]
    return Ctx(
        key=key, env=env, spec=spec, model=model, data=data, base_qpos=data.qpos.copy(),
        arm_adr=np.array([model.jnt_qposadr[model.joint(j).id] for j in ARM_JOINTS]),
        finger_adr=(int(model.joint("gripper0_finger_joint1").qposadr[0]),
                    int(model.joint("gripper0_finger_joint2").qposadr[0])),
        eef_site=model.site("gripper0_grip_site").id,
        objects=objects, fixtures=fixtures, joints=joints, joint_ranges=ranges, targets=targets,
        placements=placements,
    )


_CACHE: dict[str, Ctx] = {}


@pytest.fixture(scope="module")
def scenes() -> Iterator[dict[str, Ctx]]:
    """Scenes built lazily, once per module; fixture placement restored at the end."""
    yield _CACHE
    for ctx in _CACHE.values():
        for body, pos, quat in ctx.fixtures.values():
            ctx.model.body_pos[body], ctx.model.body_quat[body] = pos, quat
        ctx.env.close()
    _CACHE.clear()


def scene(scenes: dict[str, Ctx], key: str) -> Ctx:
    if key not in scenes:
        scenes[key] = _build(key)
    return scenes[key]


# --- state sampling -----------------------------------------------------------------------


def _yaw_quat(yaw: float) -> np.ndarray:
    return np.array([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)])


def _target_point(ctx: Ctx, target: str, rng: np.random.Generator,
                  spread: float = 1.0) -> np.ndarray:
    """A point in, on or near `target` (a site box or an entity's origin); `spread` < 1
    keeps it closer to where In/On hold."""
    m, d = ctx.model, ctx.data
    site = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, target)
    if site >= 0:
        half = m.site_size[site]
        local = np.array([rng.uniform(-1.3, 1.3) * half[0] * spread,
                          rng.uniform(-1.3, 1.3) * half[1] * spread,
                          rng.uniform(-1.2 * half[2], half[2] + 0.1 * spread)])
        return d.site_xpos[site] + d.site_xmat[site].reshape(3, 3) @ local
    body = m.body(f"{target}_main").id
    return d.xpos[body] + np.array([rng.uniform(-0.04, 0.04) * spread,
                                    rng.uniform(-0.04, 0.04) * spread,
                                    rng.uniform(0.0, 0.12 * spread)])


def _set_joints(ctx: Ctx, rng: np.random.Generator) -> None:
    for (adr, exact), (lo, hi) in zip(ctx.joints, ctx.joint_ranges, strict=False):
        u = rng.random()
        if u < 0.3:
            ctx.data.qpos[adr] = rng.choice(exact)
        elif u < 0.6:
            ctx.data.qpos[adr] = rng.choice(exact) + rng.uniform(-0.01, 0.01)
        else:
            ctx.data.qpos[adr] = rng.uniform(lo - 0.02, hi + 0.02)


def sample_state(ctx: Ctx, rng: np.random.Generator) -> None:
    """Write a random but physically meaningful state into `ctx.data` (kinematics current)."""
    m, d = ctx.model, ctx.data
    d.qpos[:] = ctx.base_qpos
    d.qvel[:] = 0.0
    d.ctrl[:] = 0.0
    d.qacc_warmstart[:] = 0.0
    for body, pos, quat in ctx.fixtures.values():
        m.body_pos[body] = pos + np.r_[rng.uniform(-0.01, 0.01, 2), 0.0]
        turned = rng.random() < 0.3
        m.body_quat[body] = _yaw_quat(rng.uniform(-0.6, 0.6)) if turned else quat
    d.qpos[ctx.arm_adr] = np.asarray(PANDA_INIT_QPOS) + rng.normal(0.0, 0.25, 7)
    width = rng.uniform(0.0, 0.04)
    d.qpos[ctx.finger_adr[0]], d.qpos[ctx.finger_adr[1]] = width, -width
    _set_joints(ctx, rng)
    mujoco.mj_forward(m, d)
    held = None
    for name, adr in ctx.objects.items():
        u = rng.random()
        if u < 0.5:
            target = ctx.targets[rng.integers(len(ctx.targets))]
            if target != name:
                d.qpos[adr:adr + 3] = _target_point(ctx, target, rng)
        elif u < 0.6 and held is None:
            held = name
            d.qpos[adr:adr + 3] = d.site_xpos[ctx.eef_site] + rng.normal(0.0, 0.01, 3)
        if rng.random() < 0.2:
            d.qpos[adr + 3:adr + 7] = _yaw_quat(rng.uniform(-math.pi, math.pi))
    directed = rng.random() < 0.4
    if directed:  # aim at the goal's In/On atoms and one other pair, then let them settle
        names = list(ctx.objects)
        extra = (names[rng.integers(len(names))], ctx.targets[rng.integers(len(ctx.targets))])
        for obj, support in [extra, *ctx.placements]:
            if obj == support:
                continue
            adr = ctx.objects[obj]
            d.qpos[adr:adr + 3] = _target_point(ctx, support, rng, spread=0.5)
            d.qpos[adr + 3:adr + 7] = ctx.base_qpos[adr + 3:adr + 7]
    mujoco.mj_forward(m, d)
    steps = int(rng.choice([0, 30, 60] if directed else [0, 0, 3, 15, 40]))
    if steps:
        mujoco.mj_step(m, d, nstep=steps)
        if rng.random() < 0.5:
            _set_joints(ctx, rng)
        mujoco.mj_forward(m, d)


# --- atoms compared with LIBERO -----------------------------------------------------------


def stock_atoms(ctx: Ctx) -> list[str]:
    """Every goal atom plus In/On of each object against each region and entity, On of each
    fixture on each object, Up of each object, and the open/close (on/off) pair of each
    articulated fixture and its regions."""
    lib, spec = ctx.libero, ctx.spec
    assert spec.goal is not None
    texts = [format_formula(a) for a in atoms(spec.goal)]
    entities = [*lib.objects_dict, *lib.fixtures_dict]
    for obj in lib.objects_dict:
        texts.append(f"(Up {obj})")
        for region in lib.object_sites_dict:
            texts += [f"(In {obj} {region})", f"(On {obj} {region})"]
        texts += [f"(On {obj} {other})" for other in entities if other != obj]
    for fixture in lib.fixtures_dict:  # fixtures are entities too
        texts += [f"(On {fixture} {obj})" for obj in lib.objects_dict]
    for fixture in lib.fixtures_dict:
        art = ARTICULATIONS[spec.category_of(fixture)]
        active, rest = art.predicates
        texts += [f"({active} {fixture})", f"({rest} {fixture})"]
        if art.mode == "open_close":  # LIBERO's site states have no turn_on/turn_off
            for region in lib.object_sites_dict:
                if region.startswith(f"{fixture}_"):
                    texts += [f"(Open {region})", f"(Close {region})"]
    return list(dict.fromkeys(texts))


def libero_state(text: str) -> list[str]:
    """The `[predicate, arg, ...]` list LIBERO's `_eval_predicate` takes for an atom."""
    formula, _ = parse_formula(text)
    assert formula is not None
    (atom,) = atoms(formula)
    return [atom.predicate.lower(), *(a.text for a in atom.args)]


def check_agreement(ctx: Ctx, n_states: int, seed: int) -> dict[str, list[int]]:
    """Compare every stock atom and the whole goal on `n_states` states; returns, per atom,
    how often it was [false, true]. Fails on the first disagreement, naming the state."""
    rng = np.random.default_rng(seed)
    texts = stock_atoms(ctx)
    compiled = {t: (ctx.compile(t), libero_state(t)) for t in texts}
    assert ctx.spec.goal is not None
    goal = compile_formula(ctx.spec.goal, ctx.model, ctx.spec)
    counts = {t: [0, 0] for t in texts}
    for i in range(n_states):
        sample_state(ctx, rng)
        for text, (test, state) in compiled.items():
            ours, theirs = test(ctx.data), bool(ctx.libero._eval_predicate(state))
            assert ours == theirs, (
                f"{ctx.key} state {i} (seed {seed}): {text} is {ours}, LIBERO says {theirs}; "
                f"qpos={ctx.data.qpos.tolist()}")
            counts[text][ours] += 1
        assert goal(ctx.data) == bool(ctx.libero._check_success()), f"{ctx.key} state {i}"
    return counts


@pytest.mark.parametrize("key", list(SCENES))
def test_agrees_with_libero_on_1000_states(scenes: dict[str, Ctx], key: str) -> None:
    ctx = scene(scenes, key)
    counts = check_agreement(ctx, n_states=1000, seed=1)
    assert ctx.spec.goal is not None
    for atom in atoms(ctx.spec.goal):
        false, true = counts[format_formula(atom)]
        assert false >= 10 and true >= 10, f"{format_formula(atom)}: {false} false, {true} true"


@pytest.mark.slow
@pytest.mark.parametrize("key", list(SCENES))
def test_agrees_with_libero_on_5000_states(scenes: dict[str, Ctx], key: str) -> None:
    ctx = scene(scenes, key)
    counts = check_agreement(ctx, n_states=5000, seed=2)
    both = sum(1 for false, true in counts.values() if false and true)
    assert both >= len(counts) // 2, counts


# --- contact masks --------------------------------------------------------------------------


def _brute_force(data: mujoco.MjData, a: set[int], b: set[int]) -> bool:
    for i in range(data.ncon):
        g1, g2 = int(data.contact[i].geom1), int(data.contact[i].geom2)
        if (g1 in a and g2 in b) or (g2 in a and g1 in b):
            return True
    return False


def _mask(model: mujoco.MjModel, ids: set[int]) -> np.ndarray:
    mask = np.zeros(model.ngeom, dtype=bool)
    mask[list(ids)] = True
    return mask


@pytest.mark.parametrize("key", ["ketchup", "bowl"])
def test_contact_masks_match_a_loop_over_contacts(scenes: dict[str, Ctx], key: str) -> None:
    ctx = scene(scenes, key)
    m, d, lib = ctx.model, ctx.data, ctx.libero
    rng = np.random.default_rng(3)
    gripper = lib.robots[0].gripper
    groups = {name: {m.geom(g).id for g in obj.contact_geoms}
              for name, obj in {**lib.objects_dict, **lib.fixtures_dict}.items()}
    groups["gripper"] = {m.geom(g).id for g in gripper.contact_geoms}
    names = list(groups)
    hand_bodies = geometry.subtree_bodies(m, m.body("gripper0_right_gripper").id)
    hand = set(np.flatnonzero(hand_bodies[m.geom_bodyid]).tolist())
    contact = {name: ctx.compile(f"(Contact {name})") for name in lib.objects_dict}
    hits = 0
    for _ in range(150):
        sample_state(ctx, rng)
        pairs = geometry.contact_pairs(d)
        for _ in range(6):
            a, b = rng.choice(names, 2, replace=False)
            expected = _brute_force(d, groups[a], groups[b])
            codes = geometry.pair_codes(_mask(m, groups[a]), _mask(m, groups[b]))
            assert geometry.any_contact(pairs, codes) == expected
            hits += expected
            union = groups[a] | groups[b]  # overlapping sets: contacts inside b count too
            codes = geometry.pair_codes(_mask(m, union), _mask(m, groups[b]))
            assert geometry.any_contact(pairs, codes) == _brute_force(d, union, groups[b])
        for name in lib.objects_dict:
            assert contact[name](d) == lib.check_contact(gripper, lib.get_object(name))
            others = set(range(m.ngeom)) - hand
            codes = geometry.codes_except(_mask(m, groups[name]), _mask(m, hand))
            assert geometry.any_contact(pairs, codes) == _brute_force(d, groups[name], others)
    assert hits > 20


def test_grasp_matches_robosuite_check_grasp(scenes: dict[str, Ctx]) -> None:
    ctx = scene(scenes, "ketchup")
    m, d, lib = ctx.model, ctx.data, ctx.libero
    grasp = ctx.compile("(Grasp ketchup_1)")
    rng = np.random.default_rng(4)
    adr = ctx.objects["ketchup_1"]
    seen = [0, 0]
    for _ in range(100):
        sample_state(ctx, rng)
        d.qpos[adr:adr + 3] = d.site_xpos[ctx.eef_site] + rng.normal(0.0, 0.005, 3)
        width = rng.uniform(0.0, 0.04)
        d.qpos[ctx.finger_adr[0]], d.qpos[ctx.finger_adr[1]] = width, -width
        mujoco.mj_forward(m, d)
        grasped = lib._check_grasp(lib.robots[0].gripper, lib.get_object("ketchup_1"))
        assert grasp(d) == grasped  # the grip site is inside the bottle's box here
        seen[grasped] += 1
    assert min(seen) > 10, seen


def test_a_pinch_is_a_touch_that_presses_the_object_between_the_pads(
        scenes: dict[str, Ctx]) -> None:
    ctx = scene(scenes, "ketchup")
    m, d = ctx.model, ctx.data
    touch, pinch = ctx.compile("(Grasp ketchup_1)"), ctx.compile("(Grasp ketchup_1)", "pinch")
    rng = np.random.default_rng(4)
    adr = ctx.objects["ketchup_1"]
    touches = pinches = 0
    for _ in range(100):  # the bottle between the open fingers, as in the robosuite test
        sample_state(ctx, rng)
        d.qpos[adr:adr + 3] = d.site_xpos[ctx.eef_site] + rng.normal(0.0, 0.005, 3)
        width = rng.uniform(0.0, 0.04)
        d.qpos[ctx.finger_adr[0]], d.qpos[ctx.finger_adr[1]] = width, -width
        mujoco.mj_forward(m, d)
        assert touch(d) or not pinch(d)  # every pinch is a touch
        touches, pinches = touches + touch(d), pinches + pinch(d)
    assert touches > pinches > 10, (touches, pinches)  # some touches are not pinches

    # Fingertips resting on a plate from above: both pads touch it, neither presses it toward
    # the other pad.
    ctx = scene(scenes, "bowl")
    m, d = ctx.model, ctx.data
    touch, pinch = ctx.compile("(Grasp plate_1)"), ctx.compile("(Grasp plate_1)", "pinch")
    adr = ctx.objects["plate_1"]
    d.qpos[:] = ctx.base_qpos
    d.qpos[ctx.arm_adr] = PANDA_INIT_QPOS  # hand pointing down
    d.qpos[ctx.finger_adr[0]], d.qpos[ctx.finger_adr[1]] = 0.04, -0.04
    mujoco.mj_forward(m, d)
    above = d.site_xpos[ctx.eef_site].copy()
    for drop in np.arange(0.1, 0.0, -0.002):  # raise the plate until the pads first touch it
        d.qpos[adr:adr + 3], d.qpos[adr + 3:adr + 7] = above - [0.0, 0.0, drop], [1, 0, 0, 0]
        mujoco.mj_forward(m, d)
        if touch(d):
            break
    assert touch(d) and not pinch(d)


# --- LIBERO+ semantics on constructed states ----------------------------------------------


def _joint_adr(ctx: Ctx, joint: str) -> int:
    return int(ctx.model.jnt_qposadr[ctx.model.joint(joint).id])


def _settle(ctx: Ctx) -> None:
    """Back to the scene's reset state with fixtures at their placement, kinematics current."""
    ctx.data.qpos[:] = ctx.base_qpos
    ctx.data.qvel[:] = 0.0
    for body, pos, quat in ctx.fixtures.values():
        ctx.model.body_pos[body], ctx.model.body_quat[body] = pos, quat
    mujoco.mj_forward(ctx.model, ctx.data)


def test_open_fraction_of_drawer(scenes: dict[str, Ctx]) -> None:
    ctx = scene(scenes, "drawer")
    _settle(ctx)
    adr = _joint_adr(ctx, "wooden_cabinet_1_bottom_level")
    ctx.data.qpos[adr] = 0.5 * -0.14  # half of LIBERO's open threshold
    mujoco.mj_forward(ctx.model, ctx.data)
    region = "wooden_cabinet_1_bottom_region"
    assert ctx.compile(f"(Open {region} 0.4)")(ctx.data)
    assert not ctx.compile(f"(Open {region} 0.6)")(ctx.data)
    assert not ctx.compile(f"(Open {region})")(ctx.data)
    assert ctx.compile("(Open wooden_cabinet_1 0.4)")(ctx.data)  # any drawer
    assert not ctx.compile("(Open wooden_cabinet_1_top_region 0.4)")(ctx.data)
    ctx.data.qpos[adr] = -0.15
    assert ctx.compile(f"(Open {region})")(ctx.data) and ctx.compile(f"(Open {region} 1)")(
        ctx.data)


def test_close_is_not_open_of_the_complement(scenes: dict[str, Ctx]) -> None:
    rng = np.random.default_rng(5)
    for key, target, joint in [("drawer", "wooden_cabinet_1_bottom_region",
                                "wooden_cabinet_1_bottom_level"),
                               ("mug", "microwave_1", "microwave_1_microjoint")]:
        ctx = scene(scenes, key)
        _settle(ctx)
        adr = _joint_adr(ctx, joint)
        lo, hi = ctx.model.jnt_range[ctx.model.joint(joint).id]
        for f in np.linspace(0.0, 1.0, 11):
            close, opened = (ctx.compile(f"(Close {target} {f:.2f})"),
                             ctx.compile(f"(Open {target} {1 - f:.2f})"))
            for q in rng.uniform(lo, hi, 20):
                ctx.data.qpos[adr] = q
                assert close(ctx.data) == (not opened(ctx.data))


def test_close_fraction_thresholds_of_microwave(scenes: dict[str, Ctx]) -> None:
    ctx = scene(scenes, "mug")
    _settle(ctx)
    adr = _joint_adr(ctx, "microwave_1_microjoint")
    # Close(x, f) holds iff q >= (1-f)·(-1.3) + f·(-0.005): door within that angle of shut.
    ctx.data.qpos[adr] = -0.5
    assert ctx.compile("(Close microwave_1 0.5)")(ctx.data)  # threshold -0.6525
    assert not ctx.compile("(Close microwave_1 0.7)")(ctx.data)  # threshold -0.3935
    assert not ctx.compile("(Close microwave_1)")(ctx.data)
    ctx.data.qpos[adr] = 0.0
    assert ctx.compile("(Close microwave_1)")(ctx.data)


def test_turn_on_fraction_of_stove(scenes: dict[str, Ctx]) -> None:
    ctx = scene(scenes, "moka")
    _settle(ctx)
    adr = _joint_adr(ctx, "flat_stove_1_button")
    ctx.data.qpos[adr] = 0.25
    assert ctx.compile("(TurnOn flat_stove_1 0.4)")(ctx.data)
    assert not ctx.compile("(TurnOn flat_stove_1 0.6)")(ctx.data)
    assert not ctx.compile("(TurnOn flat_stove_1)")(ctx.data)
    assert ctx.compile("(TurnOff flat_stove_1 0.4)")(ctx.data)  # = not TurnOn(x, 0.6)
    assert not ctx.compile("(TurnOff flat_stove_1 0.8)")(ctx.data)  # = not TurnOn(x, 0.2)
    ctx.data.qpos[adr] = 0.5  # exactly LIBERO's threshold: stock >=, LIBERO+ strict >
    assert ctx.compile("(TurnOn flat_stove_1)")(ctx.data)
    assert not ctx.compile("(TurnOn flat_stove_1 1)")(ctx.data)


def test_reach_tolerance_and_handle_box(scenes: dict[str, Ctx]) -> None:
    ctx = scene(scenes, "drawer")
    _settle(ctx)
    m, d = ctx.model, ctx.data
    handle = "wooden_cabinet_1_bottom_handle"
    body = m.body("wooden_cabinet_1_cabinet_bottom").id
    centre = d.xpos[body] + d.xmat[body].reshape(3, 3) @ np.array([-0.00278, -0.10161, 0.04114])
    dist = float(np.linalg.norm(d.site_xpos[ctx.eef_site] - centre))
    assert dist > 0.1
    assert ctx.compile(f"(Reach {handle} {dist + 0.002:.4f})")(d)
    assert ctx.compile(f"(Reach robot0_gripper {handle} {dist + 0.002:.4f})")(d)
    assert not ctx.compile(f"(Reach {handle} {dist - 0.002:.4f})")(d)
    # Move the cabinet so that the handle centre sits on the grip site: inside the box.
    cab, pos, _ = ctx.fixtures["wooden_cabinet_1"]
    m.body_pos[cab] = pos + (d.site_xpos[ctx.eef_site] - centre)
    mujoco.mj_forward(m, d)
    assert ctx.compile(f"(Reach {handle})")(d)
    assert not ctx.compile(f"(GripperOut {handle})")(d)
    m.body_pos[cab] = pos
    mujoco.mj_forward(m, d)
    assert ctx.compile(f"(GripperOut {handle})")(d)


def _hold(ctx: Ctx, obj: str, width: float) -> None:
    """Put `obj`'s origin on the grip site with the fingers `width` apart (0: closed through
    it, which makes both pads touch it: a grasp)."""
    _settle(ctx)
    d, adr = ctx.data, ctx.objects[obj]
    d.qpos[ctx.finger_adr[0]], d.qpos[ctx.finger_adr[1]] = width, -width
    mujoco.mj_forward(ctx.model, d)
    d.qpos[adr:adr + 3] = d.site_xpos[ctx.eef_site]
    mujoco.mj_forward(ctx.model, d)


def test_grasp_fraction(scenes: dict[str, Ctx]) -> None:
    ctx = scene(scenes, "ketchup")
    _hold(ctx, "ketchup_1", 0.0)
    assert ctx.compile("(Grasp ketchup_1)")(ctx.data)
    _hold(ctx, "ketchup_1", 0.04)  # open fingers: the pads do not both touch
    assert not ctx.compile("(Grasp ketchup_1)")(ctx.data)
    assert not ctx.compile("(Grasp ketchup_1 0.5)")(ctx.data)  # 0.04 >= 0.02
    ctx.data.qpos[ctx.finger_adr[0]] = 0.015  # only the reading changes, not the contacts
    assert ctx.compile("(Grasp ketchup_1 0.5)")(ctx.data)  # 0.015 < 0.5·0.002 + 0.5·0.038
    assert not ctx.compile("(Grasp ketchup_1 1)")(ctx.data)
    ctx.data.qpos[ctx.objects["ketchup_1"] + 2] += 0.3  # the eef is no longer inside the bottle
    mujoco.mj_forward(ctx.model, ctx.data)
    assert not ctx.compile("(Grasp ketchup_1 0.5)")(ctx.data)


def test_lift_align_proximity_on_a_held_object(scenes: dict[str, Ctx]) -> None:
    ctx = scene(scenes, "ketchup")
    _hold(ctx, "ketchup_1", 0.0)
    d = ctx.data
    assert ctx.compile("(Contact ketchup_1)")(d)
    bottom = ctx.compile("(Lift ketchup_1)")  # the held bottle is above the 0.41 m table
    assert bottom(d)
    lo_z = float(_bbox(ctx, "ketchup_1")[0][2])
    assert ctx.compile(f"(Lift ketchup_1 {lo_z - 0.41 - 0.01:.3f})")(d)
    assert not ctx.compile(f"(Lift ketchup_1 {min(lo_z - 0.41 + 0.01, 0.5):.3f})")(d)
    basket = "basket_1_contain_region"
    eef = d.site_xpos[ctx.eef_site]
    centre = d.site_xpos[ctx.model.site(basket).id]
    xy = float(np.linalg.norm(eef[:2] - centre[:2]))
    xyz = float(np.linalg.norm(d.xpos[ctx.model.body("ketchup_1_main").id] - centre))
    assert ctx.compile(f"(Align ketchup_1 {basket} {xy + 0.01:.3f})")(d)
    assert not ctx.compile(f"(Align ketchup_1 {basket} {xy - 0.01:.3f})")(d)
    assert ctx.compile(f"(Proximity ketchup_1 {basket} {xyz + 0.01:.3f})")(d)
    assert not ctx.compile(f"(Proximity ketchup_1 {basket} {xyz - 0.01:.3f})")(d)
    _hold(ctx, "ketchup_1", 0.04)  # not grasped: none of them holds
    for text in ("(Lift ketchup_1 -0.15)", f"(Align ketchup_1 {basket} 1)",
                 f"(Proximity ketchup_1 {basket} 1)"):
        assert not ctx.compile(text)(d), text


def _bbox(ctx: Ctx, obj: str) -> tuple[np.ndarray, np.ndarray]:
    m = ctx.model
    body = m.body(f"{obj}_main").id
    geoms = geometry.body_geoms(m, geometry.subtree_bodies(m, body))
    return geometry.GeomsBox(m, body, geoms).aabb(ctx.data)


def test_place_in_needs_the_object_released(scenes: dict[str, Ctx]) -> None:
    ctx = scene(scenes, "ketchup")
    _settle(ctx)
    d, m = ctx.data, ctx.model
    adr = ctx.objects["ketchup_1"]
    d.qpos[adr:adr + 3] = d.site_xpos[m.site("basket_1_contain_region").id]
    mujoco.mj_forward(m, d)
    place_in = ctx.compile("(PlaceIn ketchup_1 basket_1_contain_region)")
    assert ctx.compile("(In ketchup_1 basket_1_contain_region)")(d)
    assert place_in(d) == (not ctx.compile("(Contact ketchup_1)")(d))
    assert place_in(d)


def test_reset_and_constants(scenes: dict[str, Ctx]) -> None:
    ctx = scene(scenes, "drawer")
    _settle(ctx)
    reset = ctx.compile("(Reset)")
    ctx.data.qpos[ctx.arm_adr] = PANDA_INIT_QPOS
    assert reset(ctx.data)
    ctx.data.qpos[ctx.arm_adr[0]] += 0.05
    assert not reset(ctx.data)
    assert ctx.compile("(Persist)")(ctx.data) is False
    assert ctx.compile("(And (True) (Not (False)))")(ctx.data)
    np.testing.assert_allclose(ctx.libero.robots[0].init_qpos, PANDA_INIT_QPOS, atol=1e-8)


@pytest.mark.parametrize("key", ["drawer", "ketchup"])
def test_table_top_height_is_libero_workspace_offset(scenes: dict[str, Ctx], key: str) -> None:
    ctx = scene(scenes, key)
    assert TABLE_TOP_Z[ctx.spec.problem_class.lower()] == ctx.libero.workspace_offset[2]


# --- compilation: tree, logging, errors -----------------------------------------------------


def test_nested_formula_and_atoms_status(scenes: dict[str, Ctx]) -> None:
    ctx = scene(scenes, "mug")
    _settle(ctx)
    d = ctx.data
    adr = _joint_adr(ctx, "microwave_1_microjoint")
    d.qpos[adr] = 0.0
    text = ("(And (Or (In white_yellow_mug_1 microwave_1_heating_region) (Close microwave_1)) "
            "(Not (Open microwave_1 0.5)))")
    formula = ctx.compile(text)
    assert formula(d)
    assert formula.atoms_status(d) == [
        ("(In white_yellow_mug_1 microwave_1_heating_region)", False),
        ("(Close microwave_1)", True),
        ("(Open microwave_1 0.5)", False),
    ]
    d.qpos[adr] = -1.5
    assert not formula(d)


def test_every_vocabulary_predicate_has_a_builder() -> None:
    assert set(_BUILDERS) == {p.name for p in PREDICATES}


def test_unknown_names_raise_spec_error_with_the_validator_hint(scenes: dict[str, Ctx]) -> None:
    ctx = scene(scenes, "drawer")
    with pytest.raises(SpecError) as err:
        ctx.compile("(Open wooden_cabinet_1_botom_region)")
    assert err.value.diagnostics[0].code == "unknown-name"
    assert "wooden_cabinet_1_bottom_region" in err.value.diagnostics[0].hint
    with pytest.raises(SpecError, match="unbound-variable"):
        ctx.compile("(Open wooden_cabinet_1_bottom_region ?f)")
    with pytest.raises(SpecError, match="wrong-arity"):
        ctx.compile("(In akita_black_bowl_1)")


def test_a_declared_region_missing_from_the_model_is_a_spec_error(
        scenes: dict[str, Ctx]) -> None:
    ctx = scene(scenes, "drawer")
    spec = replace(ctx.spec, regions=(*ctx.spec.regions, Region("ghost_region", "plate_1")))
    formula, _ = parse_formula("(In akita_black_bowl_1 plate_1_ghost_region)")
    with pytest.raises(SpecError, match="not-in-model"):
        compile_formula(formula, ctx.model, spec)


def test_workspace_fixture_resolves_to_the_arena_table(scenes: dict[str, Ctx]) -> None:
    ctx = scene(scenes, "bowl")
    assert "kitchen_table" in WORKSPACE_FIXTURES
    contact = ctx.compile("(Contact kitchen_table)")
    gripper, rng, seen = ctx.libero.robots[0].gripper, np.random.default_rng(7), [0, 0]
    for _ in range(100):
        sample_state(ctx, rng)
        ctx.data.qpos[ctx.arm_adr[1]] += 0.8  # lean forward: the hand often meets the table
        mujoco.mj_forward(ctx.model, ctx.data)
        touching = ctx.libero.check_contact(gripper, ["table_collision"])
        assert contact(ctx.data) == touching
        seen[touching] += 1
    assert min(seen) > 0, seen


# --- LIBERO's quirks, reproduced on purpose -----------------------------------------------


def _yaw_matrix(yaw: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def test_under_rotates_with_r_not_r_transpose() -> None:
    mat, size = _yaw_matrix(math.radians(25)), np.array([0.075, 0.075, 0.0025])
    angle = math.radians(20)
    point = np.array([0.09 * math.cos(angle), 0.09 * math.sin(angle), 0.05])
    # R·v lies on the box diagonal (inside); the true local offset Rᵀ·v is off the side.
    assert geometry.libero_under(np.zeros(3), mat, size, point)
    assert not geometry.libero_under(np.zeros(3), mat.T, size, point)


def test_in_box_uses_abs_of_r_times_size_not_the_rotated_extent() -> None:
    mat, size = _yaw_matrix(math.radians(45)), np.array([0.1, 0.01, 0.05])
    point = np.array([0.07, 0.0, 0.0])  # inside the rotated box's axis-aligned extent
    assert not geometry.libero_in_box(np.zeros(3), mat, size, point)
    assert geometry.inside(-np.abs(mat) @ size, np.abs(mat) @ size, point)
    below = np.array([0.0, 0.0, -0.055])  # the floor is lowered by 1 cm
    assert geometry.libero_in_box(np.zeros(3), np.eye(3), size, below)


def test_drawer_exactly_shut_is_neither_open_nor_closed(scenes: dict[str, Ctx]) -> None:
    ctx = scene(scenes, "drawer")
    _settle(ctx)
    region = "wooden_cabinet_1_bottom_region"
    ctx.data.qpos[_joint_adr(ctx, "wooden_cabinet_1_bottom_level")] = 0.0
    for text in (f"(Open {region})", f"(Close {region})"):
        assert ctx.compile(text)(ctx.data) is False
        assert ctx.libero._eval_predicate(libero_state(text)) is False
    assert ctx.compile(f"(Close {region} 1)")(ctx.data)  # LIBERO+: not Open(x, 0), q >= 0


def test_regions_follow_libero_joint_mapping(scenes: dict[str, Ctx]) -> None:
    """`top_side` sits on the cabinet base, which has no joint: never open, always closed; the
    microwave's heating region likewise sees no door joint."""
    ctx = scene(scenes, "drawer")
    _settle(ctx)
    for level in ("top", "middle", "bottom"):
        ctx.data.qpos[_joint_adr(ctx, f"wooden_cabinet_1_{level}_level")] = -0.15
    assert ctx.compile("(Open wooden_cabinet_1_top_region)")(ctx.data)
    assert not ctx.compile("(Open wooden_cabinet_1_top_side)")(ctx.data)
    assert ctx.compile("(Close wooden_cabinet_1_top_side)")(ctx.data)
    mug = scene(scenes, "mug")
    _settle(mug)
    mug.data.qpos[_joint_adr(mug, "microwave_1_microjoint")] = -1.5
    assert mug.compile("(Open microwave_1)")(mug.data)
    assert not mug.compile("(Open microwave_1_heating_region)")(mug.data)


def test_align_and_proximity_inside_the_goal_box(scenes: dict[str, Ctx]) -> None:
    ctx = scene(scenes, "ketchup")
    _hold(ctx, "ketchup_1", 0.0)
    m, d = ctx.model, ctx.data
    ketchup = d.xpos[m.body("ketchup_1_main").id].copy()
    region = m.site("basket_1_contain_region").id
    basket = ctx.objects["basket_1"]
    # Move the basket so that its contain region is centred on the held bottle's origin.
    d.qpos[basket:basket + 3] += ketchup - d.site_xpos[region]
    mujoco.mj_forward(m, d)
    assert ctx.compile("(Grasp ketchup_1)")(d)
    assert ctx.compile("(Align ketchup_1 basket_1_contain_region)")(d)
    assert ctx.compile("(Proximity ketchup_1 basket_1_contain_region)")(d)
    assert ctx.compile("(In ketchup_1 basket_1_contain_region)")(d)
    assert not ctx.compile("(PlaceIn ketchup_1 basket_1_contain_region)")(d)  # still held
    # Lift over a reference: the bottle's bottom is below the basket's top here.
    assert not ctx.compile("(Lift ketchup_1 basket_1 0)")(d)


def test_contact_and_reach_on_a_handle_site(scenes: dict[str, Ctx]) -> None:
    """A site's geoms are those of the body that carries it (here the bottom drawer)."""
    ctx = scene(scenes, "drawer")
    _settle(ctx)
    m, d = ctx.model, ctx.data
    handle = "wooden_cabinet_1_bottom_handle"
    cab, pos, _ = ctx.fixtures["wooden_cabinet_1"]
    handle_geom = m.geom("wooden_cabinet_1_g40").id  # the handle's collision box
    m.body_pos[cab] = pos + (d.site_xpos[ctx.eef_site] - d.geom_xpos[handle_geom])
    mujoco.mj_forward(m, d)
    assert ctx.compile(f"(Contact {handle})")(d)
    assert ctx.compile("(Contact wooden_cabinet_1)")(d)
    gripper = ctx.libero.robots[0].gripper
    for level in ("top", "bottom"):
        drawer = m.body(f"wooden_cabinet_1_cabinet_{level}").id
        names = [m.geom(g).name for g in range(m.ngeom)
                 if m.geom_bodyid[g] == drawer and m.geom_group[g] == 0]
        assert ctx.compile(f"(Contact wooden_cabinet_1_{level}_handle)")(d) == (
            ctx.libero.check_contact(gripper, names))
    assert ctx.compile(f"(Reach robot0_gripper {handle})")(d)
    m.body_pos[cab] = pos


@pytest.mark.parametrize("key", list(SCENES))
def test_every_predicate_compiles_on_every_kind_of_name(scenes: dict[str, Ctx], key: str) -> None:
    """Each predicate with each name of the scene its first parameter accepts (others fixed to
    the first fitting name), numbers at their defaults and at a mid value: compiles, and
    evaluates to a bool on a sampled state."""
    ctx = scene(scenes, key)
    names = SceneNames.of(ctx.spec)
    sample_state(ctx, np.random.default_rng(6))
    compiled = 0
    for pred in PREDICATES:
        named = [p for p in pred.params if p.kind not in (ArgKind.NUMBER, ArgKind.EFFECTOR)]
        pools = [names.names_of_kind(p.kind) for p in named]
        if any(not pool for pool in pools):
            continue
        numbers = [p.number for p in pred.params if p.number is not None]
        for first in pools[0] if pools else [None]:
            args = [first, *(pool[0] for pool in pools[1:])] if pools else []
            for values in ([], [(n.low + n.high) / 2 for n in numbers]):
                text = "(" + " ".join([pred.name, *args, *(f"{v:g}" for v in values)]) + ")"
                formula, _ = parse_formula(text)
                assert formula is not None, text
                try:
                    test = compile_formula(formula, ctx.model, ctx.spec)
                except SpecError as err:  # e.g. (TurnOn cabinet): the validator's business
                    assert all(d.code == "wrong-kind" for d in err.diagnostics), text
                    continue
                assert isinstance(test(ctx.data), bool), text
                compiled += 1
    assert compiled > 50


def test_a_region_declared_for_libero_plus_handles_uses_the_virtual_site(
        scenes: dict[str, Ctx]) -> None:
    """LIBERO+'s BDDLs declare handle regions that only its fork's XML has; with the stock
    assets they resolve to leacl's virtual site, joints included."""
    ctx = scene(scenes, "drawer")
    _settle(ctx)
    spec = replace(ctx.spec, regions=(*ctx.spec.regions,
                                      Region("bottom_handle", "wooden_cabinet_1")))

    def holds(text: str) -> bool:
        formula, _ = parse_formula(text)
        assert formula is not None
        return compile_formula(formula, ctx.model, spec)(ctx.data)

    handle = "wooden_cabinet_1_bottom_handle"
    ctx.data.qpos[_joint_adr(ctx, "wooden_cabinet_1_bottom_level")] = -0.1
    assert holds(f"(Open {handle} 0.5)") and not holds(f"(Open {handle} 0.8)")
    assert holds(f"(Reach {handle} 1)") and not holds(f"(Reach {handle})")
    assert not holds(f"(In akita_black_bowl_1 {handle})")
