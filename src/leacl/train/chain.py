"""Chained episodes of a plan's target task: the policy runs subtask after subtask.

The policy is conditioned on subtask 1 at its target parameters; once subtask k's goal has held
its plan's ``hold`` steps in a row (1: the step it holds) it switches to k+1; an episode
succeeds when the target's LIBERO goal holds within the total horizon (the plan's summed
subtask horizons). With recovery on, a subtask whose start
condition is lost (the object slipped out of the hand) hands back to the latest earlier subtask
that can start again (docs/training.md, "Chained evaluation"). Used by the final evaluation
(`evaluate.py`) and by the trainer's check that the chain works before it stops early.
"""

from __future__ import annotations

from collections.abc import Callable, Collection, Iterator, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from leacl.plan import Plan, instantiate
from leacl.sim.robot import ArmStops
from leacl.spec.model import And
from leacl.train.stages import GoalEncoder, Stage
from leacl.train.subtask_policies import Predictor

ARM_NOISE = 0.02
"""Half-width (rad) of the uniform noise on the arm joints for starts beyond LIBERO's file."""


def greedy_policy(model: Predictor) -> Callable[[np.ndarray], np.ndarray]:
    """The deterministic action of an SB3 model or policy (anything with SB3's ``predict``), as
    a function of the observation."""

    def policy(observation: np.ndarray) -> np.ndarray:
        return model.predict(observation, deterministic=True)[0]

    return policy


@dataclass
class ChainedEpisode:
    success: bool
    steps: int
    reached: int  # the furthest subtask count whose goals were reached, in order
    switch_steps: list[int]  # env step of each forward switch (again after a recovery)
    frames: list[np.ndarray]
    recoveries: int = 0  # times the chain went back to an earlier subtask


def chained_episode(env: Any, policy: Callable[[np.ndarray], np.ndarray], obs: np.ndarray,
                    goals: Sequence[Callable[[Any], bool]], codes: list[np.ndarray], horizon: int,
                    *, record: bool = False,
                    starts: Sequence[Callable[[Any], bool]] | None = None,
                    recover_after: int = 0,
                    holds: Sequence[int] | None = None,
                    grips: Sequence[bool] | None = None) -> ChainedEpisode:
    """Run one episode conditioned on subtask k, moving to k+1 once k's goal has held
    ``holds[k]`` steps in a row (its plan's ``hold``; None: 1 each, the step it holds).

    `env` is a `LiberoEnv` whose goal test is the target's goal (so `terminated` = success);
    `goals[k]` tests subtask k's goal on `env.scene.data`; `codes[k]` is its goal encoding.
    Several subtasks may complete on the same step (each goal is checked in turn). A policy
    may also do a subtask's work without its goal ever holding (open a drawer without the grasp
    predicate holding): when a later subtask j's goal becomes true (it did not hold at the
    start) and what the subtask after j needs at its start holds too (`starts[j + 1]`: its
    init literals at the target; the end of the plan needs nothing), the subtasks up to j count
    as passed and the chain goes on after j. Without `starts`, no subtask is skipped.

    Recovery (`recover_after` > 0, needs `starts`): when subtask k > 0's start condition
    (`starts[k]`) has failed for `recover_after` consecutive steps, the chain goes back to the
    latest earlier subtask j whose start condition holds and whose goal does not (the bowl
    slipped back onto the microwave: grasp again); with no such j it stays at k. The patience
    must outlast a release the subtask makes itself (the object falls onto its target and the
    episode ends): 10 steps (0.5 s at 20 Hz) do for the team plans.

    ``grips[k]``: whether subtask k's steps command the gripper closed (its plan's ``gripper:
    closed``; `env.set_gripper_closed` is called whenever the chain conditions on a subtask,
    from the first step on); None leaves the env's setting alone.
    """
    k, frames, switches, t, furthest, recoveries, lost = 0, [], [], 0, 0, 0, 0
    streak = 0  # steps in a row subtask k's goal has held
    needed = list(holds) if holds is not None else [1] * len(goals)
    held_at_start = [goal(env.scene.data) for goal in goals]

    def can_skip_to(j: int) -> bool:
        if starts is None or held_at_start[j] or not goals[j](env.scene.data):
            return False
        return j + 1 == len(goals) or starts[j + 1](env.scene.data)

    def condition_on(j: int) -> None:
        env.set_goal_encoding(codes[j])
        obs[env.layout["goal"]] = codes[j]
        if grips is not None:
            env.set_gripper_closed(grips[j])

    def recovery_target(starts: Sequence[Callable[[Any], bool]]) -> int | None:
        return next((j for j in range(k - 1, -1, -1)
                     if starts[j](env.scene.data) and not goals[j](env.scene.data)), None)

    if grips is not None:
        env.set_gripper_closed(grips[0])
    for t in range(1, horizon + 1):
        obs, _, terminated, truncated, _ = env.step(policy(obs))
        if record:
            frames.append(env.render())
        ahead = next((j for j in range(len(goals) - 1, k, -1) if can_skip_to(j)), None)
        if ahead is not None:
            switches += [t] * (ahead - k)
            k, lost, streak = ahead, 0, 0
            condition_on(k)
        while k < len(goals):
            if not goals[k](env.scene.data):
                streak = 0
                break
            streak += 1
            if streak < needed[k]:
                break
            switches.append(t)
            k, lost, streak = k + 1, 0, 0
            if k < len(goals):
                condition_on(k)
        furthest = max(furthest, k)
        if terminated or truncated:
            return ChainedEpisode(bool(terminated), t, furthest, switches, frames, recoveries)
        if recover_after and starts is not None and 0 < k < len(goals):
            lost = 0 if starts[k](env.scene.data) else lost + 1
            back = recovery_target(starts) if lost >= recover_after else None
            if back is not None:
                k, lost, recoveries, streak = back, 0, recoveries + 1, 0
                condition_on(k)
    return ChainedEpisode(False, t, furthest, switches, frames, recoveries)


def conversions(episodes: Sequence[ChainedEpisode], subtasks: int) -> list[float | None]:
    """Per subtask k, the share of the chained episodes that reached k (passed the subtasks
    before it) that also passed k; None where none reached k. A successful episode counts as
    passing every subtask (the target may hold before the last subtask's own goal)."""
    furthest = [subtasks if e.success else e.reached for e in episodes]
    out: list[float | None] = []
    for k in range(subtasks):
        reached = sum(f >= k for f in furthest)
        out.append(sum(f > k for f in furthest) / reached if reached else None)
    return out


class ChainedEvaluator:
    """One environment set up for a plan's chained episodes: the target's goal as its success
    test, every stage's compiled goal and target encoding, LIBERO's initial states.

    Episode ``e`` starts from init state ``e % N`` (N states in the task's file), exactly for
    ``e < N`` and with seeded arm noise beyond; ``exact_starts=False`` adds the noise to every
    episode, for checks that must not reuse the final evaluation's starts. ``stops``: the
    run's (`TrainConfig.arm_stops`), so its policy acts under the control it learned in.
    """

    def __init__(self, plan: Plan, stages: list[Stage], encoder: GoalEncoder, *,
                 stops: ArmStops, render: bool = False) -> None:
        from leacl.sim.instances import InstanceApplier
        from leacl.train.episode_env import EnvArgs

        self.horizon = plan.total_horizon
        self.env = EnvArgs.for_plan(plan, self.horizon, encoder.dim,
                                    stops=stops).libero_env(
            render_mode="rgb_array" if render else None)
        applier = InstanceApplier(self.env.scene)
        assert plan.problem.goal is not None
        target = applier.compiled(plan.problem.goal)
        self.env.set_goal_fn(lambda scene: target(scene.data))
        self.goals = [applier.compiled(instantiate(s.subtask).goal) for s in stages]
        self.starts = [applier.compiled(And(instantiate(s.subtask).init))
                       for s in stages]
        self.codes = [encoder.encode(k, s.subtask.target_params) for k, s in enumerate(stages)]
        self.holds = [s.hold for s in stages]
        self.grips = [s.gripper_closed for s in stages]
        self.init_states = (self.env.init_states if self.env.init_states is not None
                            else [self.env.get_sim_state()])

    def episodes(self, policy: Callable[[np.ndarray], np.ndarray], n: int, seed: int, *,
                 record: int = 0, exact_starts: bool = True,
                 only: Collection[int] | None = None,
                 recover_after: int = 0) -> Iterator[ChainedEpisode]:
        """``n`` chained episodes, the first ``record`` with frames. Arm noise comes from one
        generator seeded with ``seed``, drawn episode after episode (so a given seed always
        gives the same starts). ``only``: run just these episode indices (the noise stream is
        still drawn for the others, so episode ``e`` is the same in any subset).
        ``recover_after``: as `chained_episode` (0: the chain never goes back)."""
        from leacl.sim import state

        env, rng = self.env, np.random.default_rng(seed)
        wanted = None if only is None else set(only)
        n_arm = len(env.scene.index.arm_qpos_adr)
        for e in range(n):
            noisy = e >= len(self.init_states) or not exact_starts
            noise = rng.uniform(-ARM_NOISE, ARM_NOISE, n_arm) if noisy else None
            if wanted is not None and e not in wanted:
                continue
            obs, _ = env.reset(seed=seed + e, options={
                "sim_state": self.init_states[e % len(self.init_states)],
                "goal_encoding": self.codes[0]})
            if noise is not None:
                arm = env.scene.data.qpos[env.scene.index.arm_qpos_adr].copy()
                state.set_robot_joints(env.scene, arm + noise)
                state.commit(env.scene)
                obs = env._observe()
            yield chained_episode(env, policy, obs, self.goals, self.codes, self.horizon,
                                  starts=self.starts, record=e < record,
                                  recover_after=recover_after, holds=self.holds,
                                  grips=self.grips)

    def success_rate(self, policy: Callable[[np.ndarray], np.ndarray], n: int, seed: int, *,
                     exact_starts: bool = True, recover_after: int = 0) -> float:
        """Share of ``n`` chained episodes that reach the target goal."""
        return sum(ep.success for ep in self.episodes(
            policy, n, seed, exact_starts=exact_starts, recover_after=recover_after)) / n

    def close(self) -> None:
        self.env.close()
