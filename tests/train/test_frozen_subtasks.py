"""freeze_subtasks: each subtask keeps the policy it ended its stage with, for chained episodes."""

from __future__ import annotations

import pickle
import shutil

import numpy as np
import pytest
import torch
from gymnasium import spaces
from stable_baselines3.common.policies import ActorCriticPolicy

from leacl.train.checkpoint import latest_checkpoint, read_checkpoint
from leacl.train.config import TrainConfig, parse_settings
from leacl.train.evaluate import evaluate_run, load_run_policy
from leacl.train.subtask_policies import SubtaskPolicies, frozen_copy, load_frozen, save_frozen
from leacl.train.trainer import resume, train

from .conftest import add_second_subtask
from .test_train_e2e import UNREACHABLE_TARGET, small_config

N_STAGES, GOAL_DIM, STATE_DIM = 2, 3, 4  # goal slot: one-hot of 2 subtasks + 1 parameter


def tiny_policy(seed: int) -> ActorCriticPolicy:
    torch.manual_seed(seed)
    obs = spaces.Box(-np.inf, np.inf, (STATE_DIM + GOAL_DIM,), dtype=np.float32)
    return ActorCriticPolicy(obs, spaces.Box(-1.0, 1.0, (3,), dtype=np.float32),
                             lambda _: 1e-3, net_arch=[8])


def observation(stage: int, rng: np.random.Generator) -> np.ndarray:
    goal = np.zeros(GOAL_DIM, dtype=np.float32)
    goal[stage], goal[-1] = 1.0, rng.random()
    return np.concatenate([rng.normal(size=STATE_DIM).astype(np.float32), goal])


def greedy(policy, obs: np.ndarray) -> np.ndarray:
    return policy.predict(obs, deterministic=True)[0]


def test_each_observation_is_acted_on_by_its_subtasks_policy():
    live = tiny_policy(0)
    frozen = frozen_copy(live)
    with torch.no_grad():  # train on: the live policy changes, its frozen copy must not
        for p in live.parameters():
            p.add_(0.5)
    acting = SubtaskPolicies(live, {0: frozen}, N_STAGES, GOAL_DIM)
    rng = np.random.default_rng(0)
    first, second = observation(0, rng), observation(1, rng)
    assert not np.allclose(greedy(live, first), greedy(frozen, first))
    np.testing.assert_allclose(greedy(acting, first), greedy(frozen, first))
    np.testing.assert_allclose(greedy(acting, second), greedy(live, second))
    batch = np.stack([second, first, first, second])
    np.testing.assert_allclose(greedy(acting, batch),
                               np.stack([greedy(acting, row) for row in batch]), rtol=1e-6)


def test_with_frozen_adds_policies_to_a_copy_and_leaves_the_original():
    live, other = tiny_policy(0), tiny_policy(1)
    acting = SubtaskPolicies(live, {}, N_STAGES, GOAL_DIM)
    mixed = acting.with_frozen({1: other})
    second = observation(1, np.random.default_rng(0))
    np.testing.assert_allclose(greedy(mixed, second), greedy(other, second))
    np.testing.assert_allclose(greedy(acting, second), greedy(live, second))
    assert acting.frozen == {} and mixed.policy_for(0) is live


def test_frozen_policies_are_saved_and_loaded_with_their_own_weights(tmp_path):
    live, other = tiny_policy(0), tiny_policy(1)
    (tmp_path / "subtask_0.pt").write_bytes(b"stale")  # not among the frozen: removed
    save_frozen(tmp_path, {1: frozen_copy(other)})
    assert [p.name for p in tmp_path.iterdir()] == ["subtask_1.pt"]
    loaded = load_frozen(tmp_path, live, {"frozen": [1]})
    assert set(loaded) == {1} and loaded[1].optimizer is None
    obs = observation(1, np.random.default_rng(3))
    np.testing.assert_allclose(greedy(loaded[1], obs), greedy(other, obs))
    assert not np.allclose(greedy(loaded[1], obs), greedy(live, obs))
    assert load_frozen(tmp_path, live, {}) == {}  # a record without frozen subtasks
    with pytest.raises(FileNotFoundError, match=r"subtasks \[0\]"):
        load_frozen(tmp_path, live, {"frozen": [0, 1]})


def test_the_acting_policy_survives_pickling_for_the_episode_workers():
    live = tiny_policy(0)
    frozen = frozen_copy(tiny_policy(1))
    acting = pickle.loads(pickle.dumps(SubtaskPolicies(live, {1: frozen}, N_STAGES, GOAL_DIM)))
    rng = np.random.default_rng(5)
    for stage, expected in ((0, live), (1, frozen)):
        obs = observation(stage, rng)
        np.testing.assert_allclose(greedy(acting, obs), greedy(expected, obs), rtol=1e-6)


def test_the_setting_takes_true_or_false_only():
    assert parse_settings(["freeze_subtasks=true"]) == {"freeze_subtasks": True}
    with pytest.raises(ValueError, match="freeze_subtasks takes true or false"):
        parse_settings(["freeze_subtasks=1"])
    with pytest.raises(ValueError, match="freeze_subtasks must be true or false"):
        TrainConfig(plan="drawer", out="x", freeze_subtasks="yes")  # type: ignore[arg-type]


def _weights(policy) -> list[np.ndarray]:
    return [p.detach().numpy().copy() for p in policy.parameters()]


@pytest.mark.sim
def test_a_finished_subtask_is_frozen_not_replayed_and_kept_across_resume(easy_plan, tmp_path):
    """Stage 1 holds from the start and is mastered; stage 2 trains to its budget (the target
    never holds). Stage 1's copy is taken when it ends, and with replay asked for, no episode
    of stage 1 runs after that. A resumed run keeps the copy as it was; a checkpoint that lost
    it is refused."""
    plan = add_second_subtask(easy_plan, UNREACHABLE_TARGET)
    run = tmp_path / "run"
    result = train(small_config(plan, run, steps=768, eval_every=256, freeze_subtasks=True,
                                replay_fraction=0.5), show_progress=False)
    first, second = result.stages
    assert first["reason"] == "mastered" and second["reason"] == "budget"
    stage_start = read_checkpoint(latest_checkpoint(run))[2]["stage_start"]
    assert 0 < stage_start <= 768 - 256
    assert first["steps"] <= stage_start + 20  # an episode in flight at the switch, no replays
    policy = load_run_policy(run)
    assert set(policy.frozen) == {0}
    frozen_before, live_before = _weights(policy.frozen[0]), _weights(policy.live)
    assert any(not np.array_equal(a, b) for a, b in zip(frozen_before, live_before,
                                                       strict=True))
    assert evaluate_run(run, 2, seed=1).frozen_subtasks == ["near_handle"]

    damaged = tmp_path / "damaged"
    shutil.copytree(run, damaged)
    for path in damaged.glob("checkpoints/step_*/subtask_0.pt"):
        path.unlink()
    with pytest.raises(FileNotFoundError, match=r"subtask_0\.pt \(a frozen subtask policy\) is "
                                                r"missing"):
        resume(damaged, steps=896, show_progress=False)
    (damaged / "final" / "subtask_0.pt").unlink()
    with pytest.raises(FileNotFoundError, match=r"frozen policies of subtasks \[0\]"):
        load_run_policy(damaged)

    resume(run, steps=896, show_progress=False)
    for after in (load_run_policy(run), load_run_policy(run, latest_checkpoint(run))):
        for a, b in zip(_weights(after.frozen[0]), frozen_before, strict=True):
            np.testing.assert_array_equal(a, b)
    after = load_run_policy(run)
    assert any(not np.array_equal(a, b) for a, b in zip(_weights(after.live), live_before,
                                                       strict=True))
