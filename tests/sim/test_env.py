"""The ``leacl/LIBERO-v0`` Gymnasium env: contract, observation layout, resets, bad input."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import leacl.sim.env  # noqa: F401  (registers leacl/LIBERO-v0)
from leacl.sim import ENV_ID
from leacl.sim.env import LiberoEnv
from leacl.sim.scene import load_init_states

from .conftest import neutralise_stock

pytestmark = pytest.mark.sim

GOAL_DIM = 3


@pytest.fixture(scope="module")
def env() -> LiberoEnv:
    made = gym.make(ENV_ID, bddl="bowl", horizon=1000, goal_dim=GOAL_DIM)
    yield made.unwrapped
    made.close()


def test_check_env_passes(env) -> None:
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*infinity.*")
        check_env(env, skip_render_check=True)


def test_layout_tiles_the_vector_once_with_libero_names(env) -> None:
    covered = np.zeros(env.observation_space.shape[0], dtype=int)
    for field in env.layout.values():
        covered[field] += 1
    assert (covered == 1).all()
    for name in ("robot0_eef_pos", "robot0_joint_pos_cos", "robot0_gripper_qpos",
                 "white_bowl_1_to_robot0_eef_pos", "microwave_1_microjoint_qpos", "goal"):
        assert name in env.layout


def test_observation_matches_stock_libero_observables(env) -> None:
    flat = env.init_states[0]
    scene = env.scene
    neutralise_stock(scene, flat)
    action = np.array([0.2, 0.1, -0.1, 0.0, 0.1, 0.0, 1.0])
    for _ in range(3):
        stock, *_ = scene.control_env.step(action)
    obs, _ = env.reset(options={"sim_state": flat})
    for _ in range(3):
        obs, *_ = env.step(action)
    for name in ("robot0_joint_pos_cos", "robot0_joint_pos_sin", "robot0_joint_vel",
                 "robot0_eef_pos", "robot0_eef_quat", "robot0_gripper_qpos",
                 "robot0_gripper_qvel", "white_bowl_1_to_robot0_eef_pos",
                 "white_bowl_1_to_robot0_eef_quat"):
        np.testing.assert_allclose(obs[env.layout[name]], stock[name], atol=2e-5, err_msg=name)
    joint = scene.index.articulations["microwave_1_microjoint"].qpos_adr
    assert obs[env.layout["microwave_1_microjoint_qpos"]][0] == np.float32(scene.data.qpos[joint])


def test_reset_from_sim_state_and_seed_is_reproducible(env) -> None:
    obs_a, _ = env.reset(seed=5)
    start = env.get_sim_state()
    actions = np.random.default_rng(0).uniform(-1, 1, (5, 7))
    for a in actions:
        after_a, *_ = env.step(a)
    obs_b, _ = env.reset(options={"sim_state": start})
    for a in actions:
        after_b, *_ = env.step(a)
    np.testing.assert_array_equal(obs_a, obs_b)
    np.testing.assert_array_equal(after_a, after_b)


def test_goal_fn_and_encoding_via_options(env) -> None:
    obs, info = env.reset(options={"goal_fn": lambda scene: True, "goal_encoding": [1, 2, 3]})
    np.testing.assert_array_equal(obs[env.layout["goal"]], [1, 2, 3])
    obs, reward, terminated, truncated, info = env.step(np.zeros(7))
    assert (reward, terminated, truncated, info["is_success"]) == (1.0, True, False, True)
    np.testing.assert_array_equal(obs[env.layout["goal"]], [1, 2, 3])
    _, info = env.reset()
    assert env.goal_fn is env.default_goal_fn and not info["is_success"]


def test_truncates_at_horizon(env) -> None:
    env.reset(seed=0)
    env.horizon = 3
    try:
        flags = [env.step(np.zeros(7))[3] for _ in range(3)]
    finally:
        env.horizon = 1000
    assert flags == [False, False, True]


def test_bad_actions_raise(env) -> None:
    env.reset(seed=0)
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(6))
    with pytest.raises(ValueError, match="NaN"):
        env.step(np.array([0, 0, np.nan, 0, 0, 0, 0]))
    with pytest.raises(ValueError, match="unknown reset options"):
        env.reset(options={"sim_sate": None})


def test_unstable_sim_truncates_and_env_recovers(env, tmp_path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)  # MuJoCo appends its warning to ./MUJOCO_LOG.TXT
    env.reset(seed=0)
    env.scene.data.qvel[0] = 1e12  # MuJoCo flags and resets a diverged state
    _, reward, terminated, truncated, info = env.step(np.zeros(7))
    assert (reward, terminated, truncated, info["sim_unstable"]) == (0.0, False, True, True)
    obs, _ = env.reset(seed=0)
    _, _, _, truncated, info = env.step(np.zeros(7))
    assert not truncated and not info["sim_unstable"] and np.isfinite(obs).all()


def test_separately_built_envs_are_identical(env) -> None:
    """Same kwargs and seed in another build (another process, another run): same episode."""
    other = gym.make(ENV_ID, bddl="bowl", horizon=1000, goal_dim=GOAL_DIM).unwrapped
    try:
        for name, fixture in env.scene.index.fixtures.items():
            np.testing.assert_array_equal(other.scene.index.fixtures[name].default_pos,
                                          fixture.default_pos)
        obs_a, _ = env.reset(seed=3, options={"goal_encoding": np.zeros(GOAL_DIM)})
        obs_b, _ = other.reset(seed=3)
        np.testing.assert_array_equal(obs_a, obs_b)
        for action in np.random.default_rng(1).uniform(-1, 1, (10, 7)):
            np.testing.assert_array_equal(env.step(action)[0], other.step(action)[0])
    finally:
        other.close()


def test_initial_states_start_with_objects_at_rest():
    """LIBERO's living-room states sink the ketchup into the table (it would be launched ~60 cm
    up); the env's initial states are the settled ones, so nothing moves without an action."""
    from leacl.sim import state

    env = LiberoEnv("ketchup")
    try:
        raw = load_init_states("ketchup")
        ketchup = env.scene.index.objects["ketchup_1"]
        for flat, settled in zip(raw[:5], env.init_states[:5], strict=True):
            state.soft_reset(env.scene, settled)
            z = env.scene.data.xpos[ketchup.body_id][2]
            assert state.settle(env.scene) <= 2
            assert abs(env.scene.data.xpos[ketchup.body_id][2] - z) < 1e-3
            state.soft_reset(env.scene, flat)
            for _ in range(4):
                env.scene.step(np.zeros(7))
            assert env.scene.data.xpos[ketchup.body_id][2] > z + 0.1  # the raw state launches it
    finally:
        env.close()


def test_a_closed_env_frees_its_scene() -> None:
    """Nothing keeps a closed env's scene (MuJoCo model, robosuite objects: ~0.3 GB) alive, so
    a process that builds envs one after another (tests, evaluation) does not grow."""
    import gc
    import weakref

    from leacl.sim.samplers import sampler_for

    env = LiberoEnv("drawer")
    env.reset(seed=0)
    sampler_for(env.scene)  # per-scene caches must not hold the scene either
    scene = weakref.ref(env.scene)
    env.close()
    env.close()  # closing twice is harmless
    del env
    gc.collect()
    assert scene() is None
