"""LEAGUE's dense shaping: potentials grow as the state approaches the subtask goal; shaped
episodes still end on success, which still pays most."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from leacl.sim.env import LiberoEnv
from leacl.sim.samplers import realize, sampler_for
from leacl.sim.samplers.ik import ArmIK
from leacl.sim.shaping import GAMMA, compile_potential
from leacl.spec.instance import Instance
from leacl.spec.reader import parse_formula

pytestmark = pytest.mark.sim


def formula(text: str):
    parsed, diagnostics = parse_formula(text)
    assert parsed is not None, diagnostics
    return parsed


def potential(env: LiberoEnv, text: str):
    sampler = sampler_for(env.scene)
    return compile_potential(formula(text), env.scene.model, sampler.problem, sampler.resolver)


@pytest.fixture(scope="module")
def bowl():
    env = LiberoEnv("bowl")
    yield env
    env.close()


def test_reach_potential_grows_as_the_hand_approaches(bowl):
    bowl.reset(seed=0)
    phi = potential(bowl, "(Reach robot0_gripper white_bowl_1 0.0)")
    scene = bowl.scene
    ik = ArmIK(scene)
    target = scene.data.xpos[scene.index.objects["white_bowl_1"].body_id].copy()
    start = scene.data.site_xpos[ik.site].copy()
    rot = scene.data.site_xmat[ik.site].reshape(3, 3).copy()
    values = []
    for t in (0.0, 0.3, 0.6, 0.9):
        assert ik.solve(start + t * (target + [0, 0, 0.08] - start), rot)
        mujoco.mj_forward(scene.model, scene.data)
        values.append(phi(scene.data))
    assert values == sorted(values) and values[-1] - values[0] > 0.3


def test_closeness_keeps_a_slope_across_the_workspace():
    # robosuite's 1 - tanh(10 d) alone is flat where task 1's hand starts (~36 cm from the
    # handle: 0.0005 per cm); the widened closeness still rises by more than 0.004 per cm there.
    from leacl.sim.shaping import close

    distances = np.linspace(0.0, 1.5, 301)
    values = [close(float(d)) for d in distances]
    assert values[0] == 1.0 and all(a > b for a, b in zip(values, values[1:], strict=False))
    for d in (0.3, 0.36, 0.5):
        assert close(d - 0.01) - close(d) > 0.004, d


def test_the_drawer_reach_potential_rises_from_where_the_hand_starts():
    env = LiberoEnv("drawer")
    try:
        env.reset(seed=0)
        phi = potential(env, "(Reach robot0_gripper wooden_cabinet_1_bottom_handle 0.02)")
        scene = env.scene
        ik = ArmIK(scene)
        sampler = sampler_for(scene)
        handle = sampler.resolver.place(formula(
            "(Reach robot0_gripper wooden_cabinet_1_bottom_handle 0.0)").args[1]).box
        start = scene.data.site_xpos[ik.site].copy()
        rot = scene.data.site_xmat[ik.site].reshape(3, 3).copy()
        direction = handle.position(scene.data) - start
        assert np.linalg.norm(direction) > 0.3  # the hand starts far from the handle
        first = phi(scene.data)
        assert ik.solve(start + 0.05 / np.linalg.norm(direction) * direction, rot)
        mujoco.mj_forward(scene.model, scene.data)
        assert phi(scene.data) - first > 0.02  # 5 cm closer
    finally:
        env.close()


def test_held_object_potentials_reward_holding_then_progress(bowl):
    rng = np.random.default_rng(0)
    bowl.reset(seed=0)
    lift = potential(bowl, "(Lift white_bowl_1 microwave_1 0.05)")
    align = potential(bowl, "(Align white_bowl_1 plate_1 0.02)")
    on_roof = (lift(bowl.scene.data), align(bowl.scene.data))
    realize(bowl.scene, [formula("(Grasp white_bowl_1)")], rng)
    held = (lift(bowl.scene.data), align(bowl.scene.data))
    realize(bowl.scene, [formula("(Align white_bowl_1 plate_1 0.02)")], rng)
    over_plate = align(bowl.scene.data)
    assert held[0] > on_roof[0] and held[1] > on_roof[1]
    assert over_plate > held[1] + 0.2


def test_joint_potentials_follow_the_joint_and_opening_rewards_holding_the_handle():
    env = LiberoEnv("drawer")
    try:
        env.reset(seed=0)
        opened = potential(env, "(Open wooden_cabinet_1_bottom_region)")
        closed = potential(env, "(Close wooden_cabinet_1_bottom_region)")
        values = []
        for f in (0.2, 0.5, 0.9):
            env.reset(seed=0, options={"instance": Instance(
                goal=formula("(Reach robot0_gripper wooden_cabinet_1 1.0)"),
                init=(formula(f"(Open wooden_cabinet_1_bottom_region {f})"),))})
            values.append((opened(env.scene.data), closed(env.scene.data)))
        assert [v[0] for v in values] == sorted(v[0] for v in values)
        assert [v[1] for v in values] == sorted((v[1] for v in values), reverse=True)
        env.reset(seed=0)
        away = opened(env.scene.data)
        scene, ik = env.scene, ArmIK(env.scene)
        handle = sampler_for(scene).resolver.place(formula(
            "(Grasp wooden_cabinet_1_bottom_handle)").args[0]).box
        assert ik.solve(handle.position(scene.data), scene.data.site_xmat[ik.site].reshape(3, 3))
        mujoco.mj_forward(scene.model, scene.data)
        assert opened(env.scene.data) > away + 0.1  # the hand at the handle: ¼ close(d) rises
        assert closed(env.scene.data) == pytest.approx(1.0)  # closing is the joint alone
    finally:
        env.close()


def test_opening_is_shaped_towards_the_grip_on_the_moving_part_where_there_is_one():
    from leacl.sim.shaping import _grip_on_moving_part

    for task, x, grip in (("drawer", "wooden_cabinet_1_top_region", "wooden_cabinet_1_top_handle"),
                          ("drawer", "wooden_cabinet_1_bottom_region",
                           "wooden_cabinet_1_bottom_handle"),
                          ("mug", "microwave_1", "microwave_1_handle_region"),
                          ("moka", "flat_stove_1", "flat_stove_1_knob_region")):
        env = LiberoEnv(task)
        try:
            resolver = sampler_for(env.scene).resolver
            name = formula(f"(Open {x})").args[0]
            found = _grip_on_moving_part(resolver, name, resolver.joints(name).joint_ids)
            assert found is not None and found.name == grip, (task, x)
        finally:
            env.close()


def test_a_shaped_step_pays_the_scaled_potential_and_success_still_ends_it(bowl):
    goal = formula("(Reach robot0_gripper white_bowl_1 0.0)")
    phi = potential(bowl, "(Reach robot0_gripper white_bowl_1 0.0)")
    bowl.reset(seed=1, options={"instance": Instance(goal=goal), "shaping": 0.5})
    _, reward, terminated, _, info = bowl.step(np.array([0.0, 0.0, -1.0, 0, 0, 0, 0]))
    after = phi(bowl.scene.data)
    assert not info["is_success"] and not terminated
    assert reward == pytest.approx(0.5 * (1.0 - GAMMA) * after) and reward > 0.0
    easy = formula("(Reach robot0_gripper white_bowl_1 1.0)")
    bowl.reset(seed=1, options={"instance": Instance(goal=easy), "shaping": 0.5})
    _, reward, terminated, _, info = bowl.step(np.zeros(7))
    assert info["is_success"] and terminated and reward > 1.0 - 0.5
    bowl.reset(seed=1, options={"instance": Instance(goal=goal)})  # shaping off again
    _, reward, _, _, _ = bowl.step(np.array([0.0, 0.0, -1.0, 0, 0, 0, 0]))
    assert reward == 0.0
    with pytest.raises(ValueError, match="needs an 'instance'"):
        bowl.reset(seed=1, options={"shaping": 0.5})


def test_lingering_beside_the_goal_earns_less_than_reaching_it(bowl):
    """At weight 1 an episode that never reaches the goal returns, discounted, less than one that
    succeeds at its first step (reward ≥ 1), and would even with φ = 1 at every step."""
    goal = formula("(Reach robot0_gripper white_bowl_1 0.0)")
    phi = potential(bowl, "(Reach robot0_gripper white_bowl_1 0.0)")
    bowl.reset(seed=1, options={"instance": Instance(goal=goal), "shaping": 1.0})
    rewards = []
    truncated = False
    while not truncated:
        _, reward, terminated, truncated, _ = bowl.step(np.zeros(7))
        assert not terminated
        rewards.append(reward)
    assert min(rewards) > 0.0 and phi(bowl.scene.data) < 1.0
    lingering = sum(GAMMA ** t * r for t, r in enumerate(rewards))
    ceiling = sum(GAMMA ** t * (1.0 - GAMMA) for t in range(len(rewards)))  # φ = 1 throughout
    assert lingering < ceiling < 1.0
