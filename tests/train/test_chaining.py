"""Chained evaluation switches subtasks exactly when their goals hold."""

from __future__ import annotations

import numpy as np

from leacl.train.chain import chained_episode
from leacl.train.evaluate import wilson_interval


class CountingEnv:
    """A stand-in with the LiberoEnv surface `chained_episode` uses; `data` is the step count."""

    def __init__(self, target_at: int | None, horizon: int = 50):
        self.layout = {"goal": slice(1, 3)}
        self.encoding = np.zeros(2, dtype=np.float32)
        self.target_at = target_at
        self.horizon = horizon
        self.t = 0
        self.seen_codes: list[np.ndarray] = []

    @property
    def scene(self):
        return self

    @property
    def data(self):
        return self.t

    def set_goal_encoding(self, values):
        self.encoding = np.asarray(values, dtype=np.float32)

    def set_gripper_closed(self, closed):
        self.gripper_closed = closed

    def step(self, action):
        self.t += 1
        obs = np.concatenate([[self.t], self.encoding]).astype(np.float32)
        done = self.target_at is not None and self.t >= self.target_at
        return obs, float(done), done, self.t >= self.horizon and not done, {}


CODES = [np.array([1, 0], np.float32), np.array([0, 1], np.float32)]


def test_switches_the_step_each_goal_holds():
    env = CountingEnv(target_at=20)
    env.set_goal_encoding(CODES[0])  # as reset(options={"goal_encoding": ...}) does
    seen = []

    def policy(obs):
        seen.append(obs[1:3].copy())
        return np.zeros(7)

    goals = [lambda t: t >= 5, lambda t: t >= 12]
    ep = chained_episode(env, policy, np.array([0, 1, 0], np.float32), goals, CODES, 50)
    assert ep.success and ep.steps == 20
    assert ep.switch_steps == [5, 12] and ep.reached == 2
    # The policy saw subtask 1's code for steps 1..5 and subtask 2's from step 6 on.
    assert all((c == CODES[0]).all() for c in seen[:5])
    assert all((c == CODES[1]).all() for c in seen[5:])


def test_several_goals_on_one_step_and_no_early_switch():
    env = CountingEnv(target_at=None, horizon=10)
    goals = [lambda t: t >= 3, lambda t: t >= 3]
    ep = chained_episode(env, lambda o: np.zeros(7), np.zeros(3, np.float32), goals, CODES, 10)
    assert ep.switch_steps == [3, 3] and not ep.success and ep.steps == 10


def test_goal_never_reached_keeps_the_first_code():
    env = CountingEnv(target_at=None, horizon=8)
    ep = chained_episode(env, lambda o: np.zeros(7), np.zeros(3, np.float32),
                         [lambda t: False, lambda t: True], CODES, 8)
    assert ep.reached == 0 and ep.switch_steps == []
    assert (env.encoding == 0).all()  # never told to switch


def test_wilson_interval():
    lo, hi = wilson_interval(180, 200)
    assert 0.85 < lo < 0.9 < hi < 0.94
    assert wilson_interval(0, 10)[0] == 0.0 and wilson_interval(10, 10)[1] == 1.0


def test_a_later_goal_that_becomes_true_skips_the_subtasks_before_it():
    env = CountingEnv(target_at=None, horizon=20)
    codes = [*CODES, np.array([1, 1], np.float32)]
    # Subtask 1's goal never holds, subtask 2's from step 6, subtask 3's only at the start
    # (it held there, so it cannot pull the chain forward).
    goals = [lambda t: False, lambda t: t >= 6, lambda t: t == 0]
    always = [lambda t: True] * 3
    ep = chained_episode(env, lambda o: np.zeros(7), np.zeros(3, np.float32), goals, codes, 20,
                         starts=always)
    assert ep.switch_steps == [6, 6] and ep.reached == 2
    assert (env.encoding == codes[2]).all()


def test_no_skip_past_a_subtask_whose_effect_the_next_one_needs():
    # Subtask 2's goal holds from step 6, but subtask 3 needs (say) the stove on, which only
    # subtask 1 does: the chain stays on subtask 1 until its own goal holds (step 9).
    env = CountingEnv(target_at=None, horizon=20)
    codes = [*CODES, np.array([1, 1], np.float32)]
    goals = [lambda t: t >= 9, lambda t: t >= 6, lambda t: False]
    starts = [lambda t: True, lambda t: True, lambda t: t >= 9]
    ep = chained_episode(env, lambda o: np.zeros(7), np.zeros(3, np.float32), goals, codes, 20,
                         starts=starts)
    assert ep.switch_steps == [9, 9] and ep.reached == 2


CODES3 = [*CODES, np.array([1, 1], np.float32)]
# reach holds from step 2; the grasp holds on steps 4-7 (then the object slips) and again from
# step 20; the lift's start condition is the grasp; the lift succeeds from step 25.
REACH, LIFT = (lambda t: t >= 2), (lambda t: t >= 25)


def grasped(t):
    return 4 <= t <= 7 or t >= 20


def recording_policy():
    """A policy that does nothing and records the goal code of every observation it sees."""
    seen: list[np.ndarray] = []

    def policy(obs):
        seen.append(obs[1:3].copy())
        return np.zeros(7)
    return policy, seen


def test_a_lost_start_condition_hands_back_to_the_earlier_subtask():
    env = CountingEnv(target_at=None, horizon=30)
    policy, seen = recording_policy()
    starts = [lambda t: True, lambda t: True, grasped]
    ep = chained_episode(env, policy, np.array([0, 1, 0], np.float32), [REACH, grasped, LIFT],
                         CODES3, 30, starts=starts, recover_after=3)
    # Lost on steps 8, 9, 10: back to the grasp after step 10, forward again at step 20.
    assert ep.recoveries == 1 and ep.reached == 3
    assert ep.switch_steps == [2, 4, 20, 25]
    assert all((c == CODES3[2]).all() for c in seen[4:10])   # steps 5..10: lift
    assert all((c == CODES3[1]).all() for c in seen[10:20])  # steps 11..20: grasp again
    assert (seen[20] == CODES3[2]).all()


def test_without_recovery_the_chain_stays_on_the_subtask_that_lost_its_start():
    env = CountingEnv(target_at=None, horizon=30)
    policy, seen = recording_policy()
    starts = [lambda t: True, lambda t: True, grasped]
    ep = chained_episode(env, policy, np.array([0, 1, 0], np.float32), [REACH, grasped, LIFT],
                         CODES3, 30, starts=starts)
    assert ep.recoveries == 0 and ep.switch_steps == [2, 4, 25]
    assert all((c == CODES3[2]).all() for c in seen[4:25])


def test_no_recovery_to_a_subtask_that_cannot_start_or_is_already_done():
    # The grasp's own start condition fails and the reach's goal still holds: nowhere to go.
    env = CountingEnv(target_at=None, horizon=30)
    starts = [lambda t: True, lambda t: t < 4, grasped]
    ep = chained_episode(env, lambda o: np.zeros(7), np.zeros(3, np.float32),
                         [REACH, grasped, LIFT], CODES3, 30, starts=starts, recover_after=3)
    assert ep.recoveries == 0 and ep.switch_steps == [2, 4, 25]


def test_a_release_that_ends_the_episode_within_the_patience_is_not_undone():
    # The last subtask opens the hand at step 8 (its start condition is lost) and the target
    # holds at step 11, before 5 steps of loss have passed.
    env = CountingEnv(target_at=11, horizon=30)
    starts = [lambda t: True, lambda t: True, grasped]
    ep = chained_episode(env, lambda o: np.zeros(7), np.zeros(3, np.float32),
                         [REACH, grasped, lambda t: False], CODES3, 30, starts=starts,
                         recover_after=5)
    assert ep.success and ep.steps == 11 and ep.recoveries == 0


def test_a_subtask_with_hold_switches_after_its_goal_held_that_many_steps_in_a_row():
    env = CountingEnv(target_at=None, horizon=30)
    # Subtask 1's goal holds at steps 3-4, breaks at 5, then holds from 6 on; hold 3 needs
    # steps 6, 7, 8. Subtask 2 (hold 1) then switches the first step its goal holds.
    goals = [lambda t: t in (3, 4) or t >= 6, lambda t: t >= 10]
    ep = chained_episode(env, lambda o: np.zeros(7), np.zeros(3, np.float32), goals, CODES, 30,
                         holds=[3, 1])
    assert ep.switch_steps == [8, 10]
    assert ep.reached == 2


def test_each_subtask_runs_with_its_own_gripper_setting():
    """``grips``: the env's gripper lock follows the subtask the chain is conditioned on, from
    the first step, forward switches and recoveries alike."""
    env = CountingEnv(target_at=None, horizon=30)
    codes = [np.eye(3, dtype=np.float32)[i][:2] for i in range(3)]
    locked_at: list[tuple[int, bool]] = []

    def policy(obs):
        locked_at.append((env.t + 1, env.gripper_closed))
        return np.zeros(7)

    goals = [lambda t: t >= 3, lambda t: t >= 6 and t < 10, lambda t: False]
    starts = [lambda t: True, lambda t: True, lambda t: t < 10]
    chained_episode(env, policy, np.zeros(3, np.float32), goals, codes, 20, starts=starts,
                    recover_after=2, grips=[False, True, False])
    seen = dict(locked_at)
    assert not seen[1] and not seen[3]  # subtask 0 (free) until its goal holds at step 3
    assert seen[4] and seen[6]  # subtask 1 (closed) from step 4
    assert not seen[7]  # subtask 2 (free) after subtask 1's goal held at step 6
    # Subtask 2's start fails from step 10: after 2 steps the chain goes back to subtask 1,
    # whose goal no longer holds, and the gripper is closed again.
    assert seen[13] and seen[20]
