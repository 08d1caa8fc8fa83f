"""Trainer-side VecEnv wrapper: hands finished episodes to the curriculum, queues the next.

Each env always has one episode running and one queued (see `episode_env`). When an env reports
done, the episode that just started there is the one queued before, so we queue a fresh one for
after it. Returns are summed here (rewards are sparse, so the return is the success flag).
On a `LiberoVecEnv` the queueing rides on the next step's message to the worker
(`queue_env_method`) instead of costing a round trip per finished episode. For teachers that
need the learner's value estimate of an episode's start (SPDL, PLR), `value_fn` maps the first
observations of new episodes to values, and the estimate goes with the episode's report.

Hand-off value (``handoff_weight`` w > 0): a success of an earlier subtask k (a replay, once
subtask k+1 has begun training) earns, on top of its success reward, w times the learner's
value of its end state as a start of subtask k+1 (the end observation conditioned on k+1 at its
target, clipped to [0, 1]), so that subtask k learns to end where the next one can go on (a
grasp that holds the object, not a touch; docs/training.md, "Hand-off value"). Teachers and
records still see the success alone.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper
from stable_baselines3.common.vec_env.base_vec_env import VecEnvObs, VecEnvStepReturn

from leacl.train.curriculum import Curriculum


class CurriculumVecEnv(VecEnvWrapper):
    def __init__(self, venv: VecEnv, curriculum: Curriculum, handoff_weight: float = 0.0):
        super().__init__(venv)
        self.curriculum = curriculum
        self.handoff_weight = handoff_weight
        self._returns = np.zeros(self.num_envs, dtype=np.float64)
        self.value_fn: Callable[[np.ndarray], np.ndarray] | None = None
        """First observations -> the learner's value estimates (set by the trainer)."""
        self._start_values = np.zeros(self.num_envs, dtype=np.float64)
        self.episode_lengths: list[int] = []
        queue = getattr(venv, "queue_env_method", None)
        self._queue = queue if queue is not None else venv.env_method

    def reset(self) -> VecEnvObs:
        for i in range(self.num_envs):
            self._queue("queue_episode", self.curriculum.next_episode(), indices=[i])
        obs = self.venv.reset()
        for i in range(self.num_envs):
            self._queue("queue_episode", self.curriculum.next_episode(), indices=[i])
        self._returns[:] = 0.0
        self._note_start_values(obs, np.arange(self.num_envs))
        return obs

    def _note_start_values(self, obs: VecEnvObs, envs: np.ndarray) -> None:
        """Value estimates of the episodes starting in ``envs`` (only when a teacher needs
        them)."""
        if not self._values_noted or not len(envs):
            return
        assert self.value_fn is not None and isinstance(obs, np.ndarray)
        self._start_values[envs] = self.value_fn(obs[envs])

    @property
    def _values_noted(self) -> bool:
        """Whether start values are computed and reported (a teacher needs them and the
        trainer gave ``value_fn``); otherwise no report carries ``start_value``."""
        return self.value_fn is not None and self.curriculum.needs_value

    def _handoff_bonus(self, done: np.ndarray, infos: list[dict]) -> np.ndarray:
        """w · V(end observation as a start of subtask k+1) for each finished success of a
        subtask k < the current one; 0 elsewhere."""
        bonus = np.zeros(self.num_envs, dtype=np.float32)
        if not self.handoff_weight or self.value_fn is None:
            return bonus
        stages, encoder = self.curriculum.stages, self.curriculum.encoder
        rows, envs = [], []
        for i in done:
            k = int(infos[i]["stage"])
            if infos[i].get("is_success") and k < self.curriculum.stage and k + 1 < len(stages):
                start = np.array(infos[i]["terminal_observation"], dtype=np.float32)
                start[-encoder.dim:] = encoder.encode(k + 1, stages[k + 1].subtask.target_params)
                rows.append(start)
                envs.append(i)
        if rows:
            values = np.clip(self.value_fn(np.stack(rows)), 0.0, 1.0)
            bonus[envs] = self.handoff_weight * values
        return bonus

    def step_wait(self) -> VecEnvStepReturn:
        obs, rewards, dones, infos = self.venv.step_wait()
        self._returns += rewards
        done = np.flatnonzero(dones)
        rewards = rewards + self._handoff_bonus(done, infos)
        for i in done:
            info = infos[i]
            if self._values_noted:
                info["start_value"] = float(self._start_values[i])
            self.curriculum.report(info, float(self._returns[i]))
            self.episode_lengths.append(int(info.get("episode_steps", 0)))
            info.pop("end_state", None)  # large and only the curriculum needs it
            self._returns[i] = 0.0
            self._queue("queue_episode", self.curriculum.next_episode(), indices=[int(i)])
        self._note_start_values(obs, done)
        return obs, rewards, dones, infos

    def requeue(self) -> None:
        """Replace every env's queued episode (after the stage changed)."""
        for i in range(self.num_envs):
            self._queue("queue_episode", self.curriculum.next_episode(), indices=[i])
