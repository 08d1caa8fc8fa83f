"""Held-object starts (Grasp / Lift / Align / Proximity in :init) are physical holds.

For objects of different shapes in scenes inside and outside the five benchmark tasks: the
constructed state satisfies the literal by the env's own predicates; moving the arm up with the
gripper closed lifts the object; opening the gripper drops it; the closed finger command
survives the reset; impossible holds raise `ConstructionError` with the reason.
"""

from __future__ import annotations

from collections.abc import Iterator

import mujoco
import numpy as np
import pytest

from leacl.sim import state
from leacl.sim.samplers import ConstructionError, realize, sampler_for
from leacl.sim.scene import Scene, load_init_states
from leacl.spec.reader import parse_formula

pytestmark = pytest.mark.sim

OUTSIDE = "libero_object/pick_up_the_orange_juice_and_place_it_in_the_basket.bddl"
STUDY = "libero_90/STUDY_SCENE3_pick_up_the_red_mug_and_place_it_to_the_right_of_the_caddy.bddl"

# (scene, object, what it is): six objects of five shapes, five scenes, two of them outside the
# five tasks.
SHAPES = [
    ("bowl", "white_bowl_1", "bowl (rim grasp)"),
    (OUTSIDE, "butter_1", "flat box on the floor"),
    ("ketchup", "ketchup_1", "bottle (by its grasp region)"),
    (STUDY, "red_coffee_mug_1", "mug"),
    ("moka", "moka_pot_1", "pot (by its handle)"),
    ("mug", "white_yellow_mug_1", "mug (by its handle)"),
]


@pytest.fixture(scope="module")
def scenes() -> Iterator[dict[str, Scene]]:
    built: dict[str, Scene] = {}
    yield built
    for scene in built.values():
        scene.close()


def start(scenes: dict[str, Scene], key: str, literal: str, seed: int = 0) -> Scene:
    scene = scenes.get(key)
    if scene is None:
        scene = scenes[key] = Scene.build(key)
    state.soft_reset(scene, load_init_states(key)[seed % 10])
    state.settle(scene)  # as the env's initial states are: LIBERO's leave objects floating
    formula, diagnostics = parse_formula(literal)
    assert formula is not None, diagnostics
    realize(scene, [formula], np.random.default_rng(seed))
    return scene


def holds(scene: Scene, literal: str) -> bool:
    mujoco.mj_forward(scene.model, scene.data)
    return sampler_for(scene).compile(literal)(scene.data)


def object_z(scene: Scene, obj: str) -> float:
    return float(scene.data.xpos[scene.index.objects[obj].body_id][2])


def steps(scene: Scene, n: int, dz: float = 0.0, grip: float = 0.0) -> None:
    action = np.zeros(7)
    action[2], action[6] = dz, grip
    for _ in range(n):
        scene.step(action)


@pytest.mark.parametrize(("key", "obj", "shape"), SHAPES, ids=[s[2] for s in SHAPES])
def test_a_constructed_grasp_is_a_physical_hold(scenes, key, obj, shape) -> None:
    scene = start(scenes, key, f"(Lift {obj})")
    assert holds(scene, f"(Lift {obj})") and holds(scene, f"(Grasp {obj} 0.5)")
    # The reset keeps the fingers closed: idle steps (gripper action 0) keep the hold.
    steps(scene, 5)
    assert holds(scene, f"(Lift {obj})"), f"{shape}: dropped while idle"
    # Up with the gripper closed: the object comes along.
    before = object_z(scene, obj)
    steps(scene, 8, dz=0.5, grip=1.0)
    assert object_z(scene, obj) > before + 0.04, f"{shape}: did not rise with the hand"
    assert holds(scene, f"(Lift {obj})")
    # Open the gripper: the object falls.
    lifted = object_z(scene, obj)
    steps(scene, 15, grip=-1.0)
    assert object_z(scene, obj) < lifted - 0.02, f"{shape}: did not drop when released"
    assert not holds(scene, f"(Lift {obj})")


@pytest.mark.parametrize(("key", "obj", "shape"), SHAPES, ids=[s[2] for s in SHAPES])
def test_constructed_holds_are_pinches(key, obj, shape) -> None:
    """Under the `pinch` grasp rule the samplers build, verify and keep the same holds."""
    scene = Scene.build(key)
    try:
        scene.grasp_rule = "pinch"
        state.soft_reset(scene, load_init_states(key)[0])
        state.settle(scene)
        realize(scene, [parse_formula(f"(Lift {obj})")[0]], np.random.default_rng(0))
        assert sampler_for(scene).resolver.grasp_rule == "pinch"
        assert holds(scene, f"(Lift {obj})"), f"{shape}: the built hold is not a pinch"
        steps(scene, 8, dz=0.5, grip=1.0)
        assert holds(scene, f"(Lift {obj})"), f"{shape}: the pinch did not survive a lift"
    finally:
        scene.close()


@pytest.mark.parametrize("literal", ["(Grasp moka_pot_1_handle_region)",
                                     "(Grasp moka_pot_1)"])
def test_grasp_by_a_named_site_or_the_object(scenes, literal) -> None:
    scene = start(scenes, "moka", literal, seed=3)
    assert holds(scene, literal)


@pytest.mark.parametrize("literal", [
    "(Align white_bowl_1 plate_1 0.05)",
    "(Proximity white_bowl_1 plate_1 0.08)",
    "(Lift white_bowl_1 plate_1 0.05)",
])
def test_carried_starts_hold_their_literal_and_are_seeded(scenes, literal) -> None:
    scene = start(scenes, "bowl", literal, seed=1)
    assert holds(scene, literal) and holds(scene, "(Grasp white_bowl_1)")
    first = state.get_flat_state(scene)
    scene = start(scenes, "bowl", literal, seed=1)
    assert np.array_equal(state.get_flat_state(scene), first)


def test_the_plates_center_region_is_its_middle(scenes) -> None:
    """`plate_1` counts a bowl held anywhere over the plate; `plate_1_center_region` only near
    its middle, where letting go sets the bowl down `On` the plate."""
    scene = start(scenes, "bowl", "(Proximity white_bowl_1 plate_1_center_region 0.03)", seed=2)
    assert holds(scene, "(Align white_bowl_1 plate_1_center_region 0.03)")
    steps(scene, 30, grip=-1.0)
    assert holds(scene, "(On white_bowl_1 plate_1)")
    off_centre = "(And (Align white_bowl_1 plate_1) (Lift white_bowl_1 plate_1 0.05))"
    scene = start(scenes, "bowl", "(Proximity white_bowl_1 plate_1 0.08)", seed=2)
    plate = scene.data.xpos[scene.index.objects["plate_1"].body_id].copy()
    for _ in range(40):  # move the hand until the bowl is over the plate's rim, 4.5 cm out
        bowl = scene.data.xpos[scene.index.objects["white_bowl_1"].body_id]
        error = plate + np.array([0.045, 0.0, 0.08]) - bowl
        scene.step(np.array([*np.clip(error * 20, -1, 1), 0, 0, 0, 1.0]))
    assert holds(scene, off_centre)
    assert not holds(scene, "(Align white_bowl_1 plate_1_center_region 0.03)")
    steps(scene, 30, grip=-1.0)
    assert not holds(scene, "(On white_bowl_1 plate_1)")


def test_an_object_out_of_reach_is_reported_and_rolled_back(scenes) -> None:
    scene = start(scenes, "bowl", "(True)")
    state.set_object_pose(scene, "plate_1", np.array([1.4, 0.0, 1.0]), np.array([1, 0, 0, 0.0]))
    state.commit(scene)
    before = state.get_flat_state(scene)
    formula, _ = parse_formula("(Grasp plate_1)")
    with pytest.raises(ConstructionError, match="no IK solution reaches a grasp pose") as err:
        realize(scene, [formula], np.random.default_rng(0), max_attempts=3)
    assert err.value.attempts == 3
    assert np.array_equal(state.get_flat_state(scene), before)


def test_an_episode_started_from_a_held_end_state_still_holds():
    """`start: previous`: the end state of a subtask that ended holding the object (with the
    finger command, `get_start_state`) starts the next episode holding it, whether or not its
    init literal (already true) is constructed again; the reset's info says whether a literal
    was constructed."""
    from leacl.sim.env import LiberoEnv
    from leacl.spec.instance import Instance

    env = LiberoEnv("bowl")
    try:
        lift, _ = parse_formula("(Lift white_bowl_1 0.02)")
        grasp, _ = parse_formula("(Grasp white_bowl_1)")
        info = env.reset(seed=0, options={"instance": Instance(goal=lift, init=(lift,))})[1]
        assert info["start_constructed"] == 1
        held = env.get_start_state()
        assert len(held) == env.scene.index.state_size + 2
        for init in ((), (grasp,)):
            info = env.reset(seed=1, options={"sim_state": held,
                                              "instance": Instance(goal=lift, init=init)})[1]
            assert info["start_constructed"] == 0  # the held end state already satisfies it
            for _ in range(5):
                env.step(np.zeros(7))
            assert holds(env.scene, "(Lift white_bowl_1)"), f"dropped (init {init})"
        # A plain LIBERO state of the same moment resets the finger command: the bowl falls.
        env.reset(seed=1, options={"sim_state": held[:-2]})
        for _ in range(8):
            env.step(np.zeros(7))
        assert not holds(env.scene, "(Lift white_bowl_1)")
    finally:
        env.close()


def test_a_closed_gripper_keeps_a_held_object_whatever_the_action_says():
    """``gripper_closed`` (a plan's ``gripper: closed``): actions that open the gripper leave
    a held bowl in the hand; once the lock is lifted mid-episode the same actions drop it, and
    the next reset without the option starts unlocked."""
    from leacl.sim.env import LiberoEnv
    from leacl.spec.instance import Instance

    env = LiberoEnv("bowl")
    opening = np.array([0, 0, 0, 0, 0, 0, -1.0])
    try:
        lift, _ = parse_formula("(Lift white_bowl_1 0.02)")
        env.reset(seed=0, options={"instance": Instance(goal=lift, init=(lift,)),
                                   "gripper_closed": True})
        assert env.gripper_closed
        for _ in range(10):
            env.step(opening)
        assert holds(env.scene, "(Lift white_bowl_1)"), "the locked gripper let go"
        assert np.abs(env.scene.controller.gripper_command) == pytest.approx([1.0, 1.0])
        env.set_gripper_closed(False)
        for _ in range(10):
            env.step(opening)
        assert not holds(env.scene, "(Lift white_bowl_1)"), "the unlocked gripper still holds"
        env.reset(seed=0, options={"instance": Instance(goal=lift, init=(lift,))})
        assert not env.gripper_closed
    finally:
        env.close()
