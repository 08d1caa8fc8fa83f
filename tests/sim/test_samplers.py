"""Constructive init-state samplers: every literal family yields states where it holds.

Each sample is judged twice: by the predicate evaluator the env uses for goals
(`leacl.sim.predicates.compile_formula`) and by an independent check written here from
docs/task-language.md, Semantics (joint thresholds, eef distance, box containment, contact).
"""

from __future__ import annotations

from collections.abc import Iterator

import mujoco
import numpy as np
import pytest

from leacl.sim import samplers, state
from leacl.sim.predicates import compile_formula
from leacl.sim.samplers import ConstructionError, realize
from leacl.sim.scene import Scene, load_init_states
from leacl.spec.model import Formula
from leacl.spec.reader import parse_formula
from leacl.spec.vocabulary import PREDICATES, VIRTUAL_SITES

pytestmark = pytest.mark.sim

SEEDS = range(20)
ZERO_ACTION = np.zeros(7)


def literal(text: str) -> Formula:
    formula, diagnostics = parse_formula(text)
    assert formula is not None, diagnostics
    return formula


def holds(scene: Scene, text: str) -> bool:
    """The env's own predicate evaluator on the scene's current state."""
    problem = samplers.sampler_for(scene).problem
    return compile_formula(literal(text), scene.model, problem)(scene.data)


def build(key: str) -> Iterator[tuple[Scene, np.ndarray]]:
    scene = Scene.build(key)
    yield scene, load_init_states(key)[0]
    scene.close()


@pytest.fixture(scope="module")
def drawer() -> Iterator[tuple[Scene, np.ndarray]]:
    yield from build("drawer")


@pytest.fixture(scope="module")
def mug() -> Iterator[tuple[Scene, np.ndarray]]:
    yield from build("mug")


@pytest.fixture(scope="module")
def moka() -> Iterator[tuple[Scene, np.ndarray]]:
    yield from build("moka")


@pytest.fixture(scope="module")
def bowl() -> Iterator[tuple[Scene, np.ndarray]]:
    yield from build("bowl")


def joint(scene: Scene, name: str) -> float:
    return float(scene.data.qpos[scene.index.articulations[name].qpos_adr])


def eef(scene: Scene) -> np.ndarray:
    return scene.data.site_xpos[scene.index.eef_site_id].copy()


def handle_point(scene: Scene, fixture: str, site: str) -> np.ndarray:
    """A virtual handle site's centre, from the vocabulary's body offset."""
    spec = next(s for s in VIRTUAL_SITES if s.category == "wooden_cabinet" and s.name == site)
    body = mujoco.mj_name2id(scene.model, mujoco.mjtObj.mjOBJ_BODY, f"{fixture}_{spec.body}")
    rot = scene.data.xmat[body].reshape(3, 3)
    return scene.data.xpos[body] + rot @ np.array(spec.pos)


def touching(scene: Scene, a: str, b: str) -> bool:
    """Some contact joins a collision geom of object `a` with one of object `b`."""
    m, d = scene.model, scene.data
    body_a, body_b = (scene.index.objects[n].body_id for n in (a, b))
    owners = m.body_rootid[m.geom_bodyid[d.contact.geom[: d.ncon]]]
    return bool(np.any(((owners[:, 0] == body_a) & (owners[:, 1] == body_b))
                       | ((owners[:, 0] == body_b) & (owners[:, 1] == body_a))))


def sample(scene: Scene, base: np.ndarray, text: str, seed: int) -> None:
    state.soft_reset(scene, base)
    realize(scene, [literal(text)], np.random.default_rng(seed))


# --- articulations ----------------------------------------------------------------------------


def test_open_drawer_fraction_moves_only_the_bottom_drawer_past_the_threshold(drawer) -> None:
    scene, base = drawer
    text = "(Open wooden_cabinet_1_bottom_region 0.5)"
    adr = scene.index.articulations["wooden_cabinet_1_bottom_level"].qpos_adr
    state.soft_reset(scene, base)
    assert not holds(scene, text)
    before = scene.data.qpos.copy()
    values = []
    for seed in SEEDS:
        sample(scene, base, text, seed)
        assert holds(scene, text)
        q = joint(scene, "wooden_cabinet_1_bottom_level")
        assert -0.16 <= q < 0.5 * -0.14  # f·open edge + (1−f)·closed edge, within the range
        changed = np.flatnonzero(scene.data.qpos != before)
        assert changed.tolist() == [adr]
        values.append(q)
    assert np.ptp(values) > 0.03  # drawn across the interval, not pinned to one value


def test_close_microwave_stock_form(mug) -> None:
    scene, base = mug
    state.soft_reset(scene, base)
    assert not holds(scene, "(Close microwave_1)")  # LIBERO starts this task with the door open
    for seed in SEEDS:
        sample(scene, base, "(Close microwave_1)", seed)
        assert holds(scene, "(Close microwave_1)")
        assert -0.005 < joint(scene, "microwave_1_microjoint") <= 0.0


def test_open_microwave_fraction_from_closed(mug) -> None:
    scene, base = mug
    for seed in SEEDS:
        state.soft_reset(scene, base)
        state.set_articulation(scene, "microwave_1_microjoint", 0.0)
        state.commit(scene)
        assert not holds(scene, "(Open microwave_1 0.5)")
        built = realize(scene, [literal("(Open microwave_1 0.5)")], np.random.default_rng(seed))
        assert holds(scene, "(Open microwave_1 0.5)") and built == 1
        assert -2.094 <= joint(scene, "microwave_1_microjoint") < 0.5 * -1.3


def test_turn_on_stove_fraction(moka) -> None:
    scene, base = moka
    state.soft_reset(scene, base)
    assert not holds(scene, "(TurnOn flat_stove_1 0.5)")
    for seed in SEEDS:
        sample(scene, base, "(TurnOn flat_stove_1 0.5)", seed)
        assert holds(scene, "(TurnOn flat_stove_1 0.5)")
        assert 0.5 * 0.5 < joint(scene, "flat_stove_1_button") <= 2.1


def test_literal_that_already_holds_is_left_alone(mug) -> None:
    scene, base = mug
    state.soft_reset(scene, base)
    assert holds(scene, "(Open microwave_1 0.5)")
    before = state.get_flat_state(scene)
    built = realize(scene, [literal("(Open microwave_1 0.5)")], np.random.default_rng(0))
    np.testing.assert_array_equal(state.get_flat_state(scene), before)
    assert built == 0


def test_a_moving_start_keeps_its_motion_unless_a_literal_is_built(mug) -> None:
    """A start taken as an earlier subtask left it moves on, as the next subtask finds it in a
    chained episode; one with a literal built stands still."""
    scene, base = mug
    idx = scene.index
    moving = base.copy()
    moving[1 + idx.nq + idx.arm_dof_adr] = 0.5  # flat state: [time, qpos, qvel]
    state.soft_reset(scene, moving)
    before = state.get_flat_state(scene)
    assert realize(scene, [literal("(Open microwave_1 0.5)")], np.random.default_rng(0)) == 0
    np.testing.assert_array_equal(state.get_flat_state(scene), before)
    np.testing.assert_array_equal(scene.data.qvel[idx.arm_dof_adr], 0.5)

    state.soft_reset(scene, moving)
    assert realize(scene, [literal("(Close microwave_1)")], np.random.default_rng(0)) == 1
    np.testing.assert_array_equal(scene.data.qvel, 0.0)


# --- Reach ------------------------------------------------------------------------------------

REACH = "(Reach robot0_gripper wooden_cabinet_1_bottom_handle 0.05)"


def test_reach_handle_puts_eef_within_tolerance_without_collision(drawer) -> None:
    scene, base = drawer
    state.soft_reset(scene, base)
    assert not holds(scene, REACH)
    sampler = samplers.sampler_for(scene)
    arm = scene.index.arm_qpos_adr
    low, high = scene.model.jnt_range[: len(arm)].T
    for seed in SEEDS:
        sample(scene, base, REACH, seed)
        assert holds(scene, REACH)
        point = handle_point(scene, "wooden_cabinet_1", "bottom_handle")
        assert np.linalg.norm(eef(scene) - point) < 0.05
        assert not sampler.robot_collides()
        q = scene.data.qpos[arm]
        assert np.all((q >= low) & (q <= high))
        np.testing.assert_array_equal(scene.data.qvel, 0.0)


def test_reach_state_is_stable_under_zero_actions(drawer) -> None:
    """No stale controller goal or gripper command: holding still keeps the hand still."""
    scene, base = drawer
    for seed in range(3):
        sample(scene, base, REACH, seed)
        start = eef(scene)
        for _ in range(5):
            scene.step(ZERO_ACTION)
        assert np.all(np.isfinite(scene.data.qpos))
        assert np.linalg.norm(eef(scene) - start) < 0.01


def test_reach_out_of_reach_exhausts_attempts_and_rolls_back(drawer) -> None:
    scene, base = drawer
    state.soft_reset(scene, base)
    state.set_object_pose(scene, "plate_1", np.array([2.0, 2.0, 0.9]))
    state.commit(scene)
    before = state.get_flat_state(scene)
    with pytest.raises(ConstructionError, match=r"\(Reach robot0_gripper plate_1 0.05\) after 3 "
                       r"attempts.* missed the 0.05 m tolerance") as err:
        realize(scene, [literal("(Reach robot0_gripper plate_1 0.05)")],
                np.random.default_rng(0), max_attempts=3)
    assert err.value.attempts == 3
    np.testing.assert_array_equal(state.get_flat_state(scene), before)


# --- On / In ----------------------------------------------------------------------------------

ON_PLATE = "(On white_bowl_1 plate_1)"
IN_MICROWAVE = "(In white_yellow_mug_1 microwave_1_heating_region)"


def test_on_bowl_plate_rests_on_the_plate(bowl) -> None:
    scene, base = bowl
    state.soft_reset(scene, base)
    assert not holds(scene, ON_PLATE)
    bowl_body = scene.index.objects["white_bowl_1"].body_id
    plate_body = scene.index.objects["plate_1"].body_id
    for seed in SEEDS:
        sample(scene, base, ON_PLATE, seed)
        assert holds(scene, ON_PLATE)
        top, bottom = scene.data.xpos[bowl_body], scene.data.xpos[plate_body]
        assert bottom[2] <= top[2] and np.linalg.norm(top[:2] - bottom[:2]) < 0.03
        assert touching(scene, "white_bowl_1", "plate_1")


def test_in_mug_heating_region_is_inside_the_box(mug) -> None:
    scene, base = mug
    state.soft_reset(scene, base)
    assert not holds(scene, IN_MICROWAVE)
    site = scene.index.sites["microwave_1_heating_region"]
    body = scene.index.objects["white_yellow_mug_1"].body_id
    positions = []
    for seed in SEEDS:
        sample(scene, base, IN_MICROWAVE, seed)
        assert holds(scene, IN_MICROWAVE)
        centre, half = scene.data.site_xpos[site], scene.model.site_size[site]
        origin = scene.data.xpos[body]
        assert np.all(np.abs(origin[:2] - centre[:2]) < half[:2])
        assert centre[2] - half[2] - 0.01 < origin[2] < centre[2] + half[2]
        positions.append(origin[:2].copy())
    assert np.ptp(np.array(positions), axis=0).max() > 0.005  # not one fixed spot


def settled(scene: Scene, base: np.ndarray) -> np.ndarray:
    """``base`` after 30 zero-action steps. LIBERO's shipped initial states hold the movable
    objects ~7 cm above the table (they drop on the first steps), which the samplers keep as
    they are; a settled base shows whether the placed object itself is at rest."""
    state.soft_reset(scene, base)
    for _ in range(30):
        scene.step(ZERO_ACTION)
    return state.get_flat_state(scene)


@pytest.mark.parametrize("key, text", [("bowl", ON_PLATE), ("mug", IN_MICROWAVE)])
def test_placed_object_is_settled(key, text, request) -> None:
    """Released at rest on a real surface: ten zero-action steps later the literal still holds
    and the object has not moved by more than a few millimetres."""
    scene, base = request.getfixturevalue(key)
    base = settled(scene, base)
    name = text.split()[1]
    body = scene.index.objects[name].body_id
    for seed in range(3):
        sample(scene, base, text, seed)
        placed = scene.data.xpos[body].copy()
        for _ in range(10):
            scene.step(ZERO_ACTION)
        assert holds(scene, text)
        assert np.linalg.norm(scene.data.xpos[body] - placed) < 0.005


# --- Reset / True -----------------------------------------------------------------------------


def test_reset_returns_the_arm_to_rest_and_true_changes_nothing(drawer) -> None:
    scene, base = drawer
    sample(scene, base, REACH, 0)
    fingers = scene.data.qpos[scene.index.gripper_qpos_adr].copy()
    assert not holds(scene, "(Reset)")
    before = state.get_flat_state(scene)
    realize(scene, [literal("(True)")], np.random.default_rng(0))
    np.testing.assert_array_equal(state.get_flat_state(scene), before)
    realize(scene, [literal("(Reset)")], np.random.default_rng(0))
    assert holds(scene, "(Reset)")
    np.testing.assert_allclose(scene.data.qpos[scene.index.arm_qpos_adr],
                               scene.index.arm_init_qpos, atol=1e-12)
    np.testing.assert_array_equal(scene.data.qpos[scene.index.gripper_qpos_adr], fingers)


# --- several literals, determinism, errors ----------------------------------------------------


def test_literals_are_built_in_dependency_order(drawer) -> None:
    """Reach is listed first but built after the drawer moved, so it reaches the moved handle."""
    scene, base = drawer
    texts = ["(Reach robot0_gripper wooden_cabinet_1_bottom_handle 0.2)",
             "(Open wooden_cabinet_1_bottom_region 0.3)"]
    for seed in range(5):
        state.soft_reset(scene, base)
        realize(scene, [literal(t) for t in texts], np.random.default_rng(seed))
        assert all(holds(scene, t) for t in texts)


def test_same_seed_gives_identical_state(mug, drawer) -> None:
    for (scene, base), texts in (
        (mug, ["(Close microwave_1 0.5)", IN_MICROWAVE]),
        (drawer, ["(Open wooden_cabinet_1_bottom_region 0.5)",
                  "(Reach robot0_gripper wooden_cabinet_1_bottom_handle 0.2)"]),
    ):
        runs = []
        for seed in (7, 7, 8):
            state.soft_reset(scene, base)
            realize(scene, [literal(t) for t in texts], np.random.default_rng(seed))
            runs.append(scene.data.qpos.copy())
        np.testing.assert_array_equal(runs[0], runs[1])
        assert not np.array_equal(runs[0], runs[2])


def test_conflicting_literals_are_reported_and_rolled_back(drawer) -> None:
    """Reset is built before Reach, which moves the arm away from rest: the final check catches
    it, and the scene is back in its base state."""
    scene, base = drawer
    state.soft_reset(scene, base)
    before = state.get_flat_state(scene)
    with pytest.raises(ConstructionError, match=r"cannot construct \(Reset\): .*undid it"):
        realize(scene, [literal("(Reset)"), literal(REACH)], np.random.default_rng(0))
    np.testing.assert_array_equal(state.get_flat_state(scene), before)


def test_unconstructible_literal_names_it_and_lists_the_constructible_ones(drawer) -> None:
    scene, base = drawer
    state.soft_reset(scene, base)
    with pytest.raises(ConstructionError) as err:
        realize(scene, [literal("(Contact wooden_cabinet_1_bottom_handle)")],
                np.random.default_rng(0))
    message = str(err.value)
    assert "(Contact wooden_cabinet_1_bottom_handle)" in message
    for signature in ("(Open x [f])", "(Reach [effector] x [d])", "(On x support)",
                      "(In x region)", "(Grasp x [a])", "(Lift x [reference] [h])"):
        assert signature in message
    with pytest.raises(ConstructionError, match="negated literals"):
        realize(scene, [literal("(Not (Open wooden_cabinet_1_bottom_region))")],
                np.random.default_rng(0))
    with pytest.raises(ConstructionError, match="does not fit this scene"):
        realize(scene, [literal("(Open microwave_1)")], np.random.default_rng(0))


def test_constructible_families_match_the_vocabulary() -> None:
    """The validator lets exactly these predicates into :init; the sampler must build them all."""
    assert set(samplers.CONSTRUCTIBLE) == {p.name for p in PREDICATES if p.init_realizable}


def test_samplers_goals_and_instances_share_one_name_resolver(drawer) -> None:
    from leacl.sim.instances import InstanceApplier
    from leacl.spec.model import Name

    scene, flat = drawer
    sampler = samplers.sampler_for(scene)
    resolver = sampler.resolver
    assert InstanceApplier(scene)._resolver is resolver
    # The point Reach aims at is the place the predicate measures from, for every kind of name.
    state.soft_reset(scene, flat)
    for name in ("wooden_cabinet_1", "wooden_cabinet_1_bottom_region",
                 "wooden_cabinet_1_bottom_handle"):
        point = sampler._point(name, f"(Reach {name})")(scene.data)
        assert np.array_equal(point, resolver.place(Name(name)).box.position(scene.data))
    other = Scene.build("mug")
    try:
        with pytest.raises(ValueError, match="another model"):
            compile_formula(literal("(Open wooden_cabinet_1_bottom_region)"), other.model,
                            sampler.problem, resolver=resolver)
    finally:
        other.close()


def test_task2_init_literal_never_holds_and_in_is_its_substitute() -> None:
    """Task 2's BDDL says (On white_bowl_1 microwave_1_top_side), but the region's site sits
    1.3 cm above the microwave's roof and LIBERO's On wants the bowl's origin (its base) above
    the site: false on every settled initial state, for LIBERO's own check too. The bowl does
    rest inside that region's box, so (In white_bowl_1 microwave_1_top_side) holds there and is
    what a plan can construct instead."""
    from leacl.sim.env import LiberoEnv

    env = LiberoEnv("bowl")
    try:
        scene = env.scene
        for seed in range(3):
            env.reset(seed=seed)
            assert not holds(scene, "(On white_bowl_1 microwave_1_top_side)")
            assert not scene.problem._eval_predicate(["on", "white_bowl_1",
                                                      "microwave_1_top_side"])
            assert holds(scene, "(In white_bowl_1 microwave_1_top_side)")
        realize(scene, [literal("(On white_bowl_1 plate_1)")], np.random.default_rng(0))
        assert not holds(scene, "(In white_bowl_1 microwave_1_top_side)")
        realize(scene, [literal("(In white_bowl_1 microwave_1_top_side)")],
                np.random.default_rng(0))
        assert holds(scene, "(In white_bowl_1 microwave_1_top_side)")
    finally:
        env.close()
