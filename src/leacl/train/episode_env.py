"""Worker-side wrapper: start each episode from a queued specification.

SB3 vector envs reset a finished env inside `step`, before the trainer sees the result, so the
next episode must already be waiting in the worker. The trainer keeps one episode queued per
env (`queue_episode`); the wrapper starts it on reset, truncates at its horizon, counts a
success (reward 1, episode end) only once the goal has held ``hold`` steps in a row, and tags the
final `info` with the episode's task id, stage, whether it ran at the stage's target, whether
any init literal had to be constructed (``start_constructed``; False: the base state already
satisfied them, as an earlier subtask's end state often does) and — on success — its end
state, which later stages start from. A start whose init literals cannot be
built on its base state (a held object out of reach there) is retried on other initial states
of the task; if all fail, the episode runs from an initial state without the init literals and
is marked ``start_built = False`` with the sampler's reason (``start_error``), so the trainer
does not learn from it and can tell a rare failure from a subtask whose start is never built
(`Curriculum.report`; docs/training.md, "Episodes").
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

import gymnasium as gym
import numpy as np

from leacl.sim.robot import DEFAULT_STOPS, ArmStops
from leacl.sim.samplers.base import ConstructionError
from leacl.spec.instance import Instance

if TYPE_CHECKING:
    from leacl.plan import Plan
    from leacl.sim.env import LiberoEnv

START_TRIES = 4
"""Base states an episode's init literals are tried on (its own, then other initial states)
before it runs without them."""


@dataclass(frozen=True)
class EnvArgs:
    """How to build the env that runs a plan's episodes: picklable and hashable, so worker
    processes can build it and key the envs they keep by it."""

    bddl: str
    horizon: int
    goal_dim: int
    grasp_rule: str = "contact"
    """The plan's (`Plan.grasp_rule`)."""
    control: str = "pose"
    """The plan's (`Plan.control`)."""
    stops: ArmStops = DEFAULT_STOPS
    """The run's (`TrainConfig.arm_stops`)."""

    @classmethod
    def for_plan(cls, plan: Plan, horizon: int, goal_dim: int, *,
                 stops: ArmStops) -> EnvArgs:
        return cls(str(plan.bddl_path), horizon, goal_dim, plan.grasp_rule, plan.control,
                   stops)

    def libero_env(self, render_mode: str | None = None) -> LiberoEnv:
        """A `LiberoEnv` with these settings."""
        from leacl.sim.env import LiberoEnv

        return LiberoEnv(self.bddl, horizon=self.horizon, goal_dim=self.goal_dim,
                         render_mode=render_mode, grasp_rule=self.grasp_rule,
                         control=self.control, stops=self.stops)

    def build(self, render_mode: str | None = None) -> EpisodeEnv:
        """`libero_env`, wrapped to run queued episodes."""
        return EpisodeEnv(self.libero_env(render_mode))


@dataclass(frozen=True)
class EpisodeSpec:
    """What one episode is: the instance, where it starts, what the policy is told, its id."""

    instance: Instance
    goal_encoding: np.ndarray
    horizon: int
    stage: int
    task_id: int | None = None  # the teacher's id, None for replays and evaluation
    sim_state: np.ndarray | None = None
    params: dict[str, float] = field(default_factory=dict)
    at_target: bool = False  # the stage's real target parameters (not an easier rung)
    shaping: float = 0.0  # LEAGUE's dense shaping weight (0: sparse success reward only)
    hold: int = 1  # steps in a row the goal must hold for the episode to succeed
    gripper_closed: bool = False  # every step commands the gripper closed (plan key gripper)


class EpisodeEnv(gym.Wrapper):
    """Runs queued `EpisodeSpec`s on a `LiberoEnv` (in whatever process holds it)."""

    def __init__(self, env: gym.Env):
        super().__init__(env)
        self._queued: EpisodeSpec | None = None
        self.current: EpisodeSpec | None = None
        self._steps = 0
        self._start_built = True
        self._start_error = ""
        self._start_constructed = False
        self._streak = 0
        """Steps in a row the current episode's goal has held."""

    def queue_episode(self, spec: EpisodeSpec) -> None:
        """The episode the next reset starts (replacing any not yet started)."""
        self._queued = spec

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        if self._queued is not None:
            self.current, self._queued = self._queued, None
        if self.current is None:
            raise RuntimeError("no episode queued: call queue_episode(spec) before reset()")
        spec = self.current
        merged: dict[str, Any] = {"instance": spec.instance, "goal_encoding": spec.goal_encoding,
                                  "gripper_closed": spec.gripper_closed}
        if spec.sim_state is not None:
            merged["sim_state"] = spec.sim_state
        if spec.shaping:
            merged["shaping"] = spec.shaping
        merged.update(options or {})
        self._steps = 0
        self._streak = 0
        self._start_built = True
        self._start_error = ""
        for attempt in range(1, START_TRIES + 1):
            try:
                obs, info = self.env.reset(seed=seed, options=merged)
                break
            except ConstructionError as err:
                # A start the samplers could not build on this base state (they roll back):
                # draw another of the task's initial states, and after the last one run this
                # episode from an initial state without the init literals.
                merged.pop("sim_state", None)
                seed = None
                if attempt == START_TRIES:
                    merged["instance"] = replace(spec.instance, init=())
                    obs, info = self.env.reset(seed=seed, options=merged)
                    self._start_built, self._start_error = False, str(err)
        self._start_constructed = bool(info.get("start_constructed", 0))
        info["stage"] = spec.stage
        return obs, info

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        self._steps += 1
        spec = self.current
        assert spec is not None, "step() before reset()"
        self._streak = self._streak + 1 if info.get("is_success") else 0
        if info.get("is_success") and self._streak < spec.hold:
            # The goal holds, but not yet for `hold` steps in a row: no success, no reward.
            info["is_success"], terminated, reward = False, False, float(reward) - 1.0
        if not terminated and self._steps >= spec.horizon:
            truncated = True
        if terminated or truncated:
            info["task_id"] = spec.task_id
            info["stage"] = spec.stage
            info["episode_steps"] = self._steps
            info["at_target"] = spec.at_target
            info["start_built"] = self._start_built
            info["start_constructed"] = self._start_constructed
            if not self._start_built:
                info["start_error"] = self._start_error
            if info.get("is_success"):
                scene_env: Any = self.env.unwrapped
                info["end_state"] = scene_env.get_start_state()
        return obs, reward, terminated, truncated, info
