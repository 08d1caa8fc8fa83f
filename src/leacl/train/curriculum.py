"""The trainer's curriculum state: which stage, its teacher, start states, episode results.

Lives in the trainer's process; vector-env workers only run the `EpisodeSpec`s it produces.
Everything here is resumable: `state_dict()` holds the stage, each teacher's state (with its RNG),
the start-state buffers and this object's own RNG.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Collection
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from leacl.plan import instantiate
from leacl.teachers import StateError, Teacher, make
from leacl.train.episode_env import START_TRIES, EpisodeSpec
from leacl.train.stages import GoalEncoder, Stage

REPLAY_FLOOR = 0.05
"""Replay weight every earlier stage keeps however well it does."""


UNBUILT_LIMIT = 16
"""Unbuilt starts, with none built yet, after which a stage is taken to be unbuildable (each
was already tried on `START_TRIES` base states; one built start proves the plan feasible)."""


_PLAN_CHANGED = ("the plan changed after the checkpoint: restore its plan.yaml or start a new "
                 "run")


class UnbuildableStart(RuntimeError):
    """No start of a subtask could be built: its plan asks for a state the scene cannot hold."""

    def __init__(self, subtask: str, episodes: int, reason: str):
        self.subtask = subtask
        super().__init__(f"subtask '{subtask}': none of its first {episodes} starts could be "
                         f"built, each tried on {START_TRIES} base states (last: {reason}); "
                         "change or loosen its init literals in the plan (docs/plans.md)")


@dataclass
class StageRecord:
    """What happened in one stage (kept in the run's progress file)."""

    name: str
    steps: int = 0
    episodes: int = 0
    successes: int = 0
    done: bool = False
    reason: str = ""  # "mastered" or "budget"
    eval_success: float | None = None
    recent: deque = field(default_factory=lambda: deque(maxlen=100))
    unbuilt: int = 0
    """Episodes whose start could not be built (run without their init literals, not
    learned from)."""
    constructed: int = 0
    """Episodes whose start had an init literal constructed, not taken as the base state was
    (an earlier subtask's end state, or LIBERO's initial state)."""
    recent_constructed: deque = field(default_factory=lambda: deque(maxlen=100))
    """The same, per episode, for the last 100 (1.0: constructed)."""
    revisit_from: int | None = None
    """``steps`` when the stage was taken up again after the last one (None: never;
    `Curriculum.revisit`)."""
    revisit_reason: str = ""
    """How the revisit ended: "mastered" or "budget" ("" while it runs)."""
    revisit_wanted: bool = False
    """Whether the stage is to be taken up again once the last stage is done: its budget ended
    it, or the chain check lost too many of the episodes that reached it (`Curriculum.revisit`)."""

    def as_dict(self) -> dict[str, Any]:
        return {"name": self.name, "steps": self.steps, "episodes": self.episodes,
                "successes": self.successes, "done": self.done, "reason": self.reason,
                "eval_success": self.eval_success, "recent": list(self.recent),
                "unbuilt": self.unbuilt, "constructed": self.constructed,
                "recent_constructed": list(self.recent_constructed),
                "revisit_from": self.revisit_from, "revisit_reason": self.revisit_reason,
                "revisit_wanted": self.revisit_wanted}

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> StageRecord:
        rec = cls(data["name"], data["steps"], data["episodes"], data["successes"], data["done"],
                  data["reason"], data["eval_success"], unbuilt=int(data.get("unbuilt", 0)),
                  constructed=int(data.get("constructed", 0)),
                  revisit_from=data.get("revisit_from"),
                  revisit_reason=str(data.get("revisit_reason", "")),
                  revisit_wanted=bool(data.get("revisit_wanted", data["reason"] == "budget")))
        rec.recent.extend(data["recent"])
        rec.recent_constructed.extend(data.get("recent_constructed", []))
        return rec


def stage_ending(record: dict[str, Any]) -> str:
    """How a stage ended, for tables: its reason, then its revisit's ("budget; revisited:
    mastered"), "-" while it runs."""
    ending = record["reason"] or "-"
    if record.get("revisit_from") is not None:
        ending += f"; revisited: {record.get('revisit_reason') or '-'}"
    return ending


class Curriculum:
    """Produces the next episode for the current stage and consumes finished ones.

    Stages run in order; with revisits (`revisit`), once the last stage is done the stages
    its budget ended, and those the chain loses too often at, are taken up again, earliest
    first, then the last stage once more (its starts are the revisited stages' end states
    now), and the curriculum is finished after it."""

    def __init__(self, stages: list[Stage], *, teacher: str, teacher_hp: dict[str, Any],
                 seed: int, replay_fraction: float, start_buffer: int, shaping: float = 0.0,
                 start_half_life: float = 0.0):
        self.stages = stages
        self.shaping = shaping
        """LEAGUE's dense shaping weight for every training episode (0: sparse reward)."""
        self.encoder = GoalEncoder(stages)
        self.replay_fraction = replay_fraction
        self.rng = np.random.default_rng(seed)
        self.teachers: list[Teacher | None] = [
            make(teacher, s.subtask.space, seed=seed + s.index, **teacher_hp)
            if s.use_teacher and s.subtask.space is not None else None
            for s in stages
        ]
        self.buffers: list[deque[np.ndarray]] = [deque(maxlen=start_buffer) for _ in stages]
        self.start_half_life = start_half_life
        """Age, in end states, at which a start state is drawn half as often as the newest
        (0: every kept state alike; :meth:`start_index`)."""
        self.records = [StageRecord(s.name) for s in stages]
        self.stage = 0

    @property
    def needs_value(self) -> bool:
        """Whether a teacher needs the learner's value estimate of each episode's start
        (``info["start_value"]`` in :meth:`report`)."""
        return any(t is not None and t.needs_value for t in self.teachers)

    # --- episodes -----------------------------------------------------------------------

    @property
    def current(self) -> Stage:
        return self.stages[self.stage]

    @property
    def finished(self) -> bool:
        return self.stage >= len(self.stages)

    def next_episode(self) -> EpisodeSpec:
        """A training episode: mostly the current stage (teacher-chosen parameters), with
        probability ``replay_fraction`` an earlier stage at its target so the policy keeps
        what it learned (which one: :meth:`replay_weights`)."""
        k = min(self.stage, len(self.stages) - 1)
        if k > 0 and self.rng.random() < self.replay_fraction:
            return self.episode_for(self.replay_stage(k), None)
        teacher = self.teachers[k]
        if teacher is None:
            return self.episode_for(k, None)
        task = teacher.sample()
        return self.episode_for(k, task.params, task.id)

    def replay_weights(self, k: int) -> np.ndarray:
        """Replay probabilities of stages ``0..k-1``: each stage's recent failure rate (its
        last 100 episodes, replays included; 1 before any) plus ``REPLAY_FLOOR``, normalised,
        so a stage that is being forgotten is replayed most (docs/training.md, "Replay")."""
        failure = np.array([1.0 - float(np.mean(r.recent)) if r.recent else 1.0
                            for r in self.records[:k]])
        weights = failure + REPLAY_FLOOR
        return weights / weights.sum()

    def replay_stage(self, k: int) -> int:
        """An earlier stage (< k) to replay, drawn by :meth:`replay_weights`."""
        return int(self.rng.choice(k, p=self.replay_weights(k)))

    def episode_for(self, k: int, params: dict[str, float] | None,
                    task_id: int | None = None) -> EpisodeSpec:
        """Stage `k` at `params` (None: its target), starting where the plan says."""
        stage = self.stages[k]
        values = stage.subtask.target_params if params is None else dict(params)
        instance = instantiate(stage.subtask, values)
        sim_state = None
        if stage.subtask.spec.start == "previous" and k > 0 and self.buffers[k - 1]:
            pool = self.buffers[k - 1]
            sim_state = pool[self.start_index(len(pool))]
        at_target = values == stage.subtask.target_params
        return EpisodeSpec(instance, self.encoder.encode(k, values), stage.horizon, k, task_id,
                           sim_state, values, at_target, self.shaping, stage.hold,
                           stage.gripper_closed)

    def start_index(self, n: int) -> int:
        """Index into a start buffer of ``n`` states (oldest first) for the next start: uniform
        when ``start_half_life`` is 0, else the age a (0 = newest) drawn with weight
        2^(−a / half-life), truncated to the buffer, so starts follow what the previous subtask
        does now rather than what it did when its stage ended (docs/training.md, "Start
        states")."""
        if self.start_half_life == 0.0:
            return int(self.rng.integers(n))
        rate = np.log(2.0) / self.start_half_life
        # Inverse CDF of the exponential truncated to [0, n): ages in [a, a+1) map to a.
        u = self.rng.random() * -np.expm1(-rate * n)
        age = int(-np.log1p(-u) / rate)
        return n - 1 - min(age, n - 1)

    def report(self, info: dict[str, Any], ret: float) -> None:
        """Feed a finished episode's result to the stage's teacher and buffers."""
        k = int(info["stage"])
        success = bool(info.get("is_success", False))
        rec = self.records[k]
        rec.steps += int(info.get("episode_steps", 0))
        task_id = info.get("task_id")
        teacher = self.teachers[k]
        if not info.get("start_built", True):  # its start could not be built: not this task
            rec.unbuilt += 1
            if task_id is not None and teacher is not None and teacher.is_pending(task_id):
                teacher.cancel(task_id)
            if rec.episodes == 0 and rec.unbuilt >= UNBUILT_LIMIT:
                raise UnbuildableStart(rec.name, rec.unbuilt, str(info.get("start_error", "")))
            return
        rec.episodes += 1
        constructed = bool(info.get("start_constructed", False))
        rec.constructed += constructed
        rec.recent_constructed.append(float(constructed))
        rec.successes += success
        rec.recent.append(float(success))
        if success and info.get("at_target") and "end_state" in info:
            self.add_start_state(k, info["end_state"])
        if task_id is not None and teacher is not None and teacher.is_pending(task_id):
            teacher.update(task_id, ret, success, value=info.get("start_value"))

    def add_start_state(self, k: int, end_state: np.ndarray) -> None:
        """Keep an end state in which stage `k` succeeded at its target: stage k+1 may start
        there. Only target-level successes count, so later stages start where the real
        subtask, not an easier rung of it, was achieved."""
        self.buffers[k].append(np.asarray(end_state, dtype=np.float64))

    def target_reached(self) -> bool:
        """Whether the current stage's teacher says it trains at the target (no teacher: yes)."""
        teacher = self.teachers[self.stage]
        if teacher is None:
            return True
        return bool(getattr(teacher, "target_reached", True))

    def advance(self, reason: str, eval_success: float | None) -> None:
        """End the current stage (``reason``: "mastered" or "budget") and move to the next one:
        the next stage in order, or while revisiting the next stage to revisit."""
        rec = self.records[self.stage]
        if self.revisiting:
            rec.done, rec.revisit_reason = True, reason
            if eval_success is not None:
                rec.eval_success = eval_success
            self._next_revisit()
            return
        rec.done, rec.reason, rec.eval_success = True, reason, eval_success
        rec.revisit_wanted = reason == "budget"
        self.stage += 1

    @property
    def revisiting(self) -> bool:
        """Whether a stage trains again after the last one was done."""
        return not self.finished and any(r.revisit_from is not None for r in self.records)

    def revisit_candidates(self) -> list[int]:
        """Stages that are to be taken up again and were not yet, in order."""
        return [k for k, rec in enumerate(self.records)
                if rec.done and rec.revisit_wanted and rec.revisit_from is None]

    def revisit(self, eval_success: float | None, weak: Collection[int] = ()) -> int | None:
        """With the last stage running: mark the stages before it in ``weak`` (where the chain
        fails too often) to be taken up again, beside those their budget ended; when there is
        any, end the last stage as mastered and mark it to be taken up again after them, take
        up the earliest and return its index, else change nothing and return None."""
        if self.stage != len(self.stages) - 1:
            raise RuntimeError("revisit needs the last stage running")
        for k in weak:
            if k < self.stage:
                self.records[k].revisit_wanted = True
        if not self.revisit_candidates():
            return None
        self.advance("mastered", eval_success)  # finishes: the last stage was the current one
        self.records[-1].revisit_wanted = True
        self._next_revisit()
        return self.stage

    def _next_revisit(self) -> None:
        """Take up the first revisit candidate, or finish when none is left."""
        waiting = self.revisit_candidates()
        self.stage = waiting[0] if waiting else len(self.stages)
        if waiting:
            rec = self.records[self.stage]
            rec.done, rec.revisit_from = False, rec.steps

    def stages_left(self) -> int:
        """Stages still to run, the current one included (what the rest of the budget is
        split over)."""
        return len(self._stages_left())

    def budget_share(self) -> float:
        """The current stage's share of the training steps left: its `budget` weight over
        the weights of the stages left, itself included."""
        weights = [self.stages[k].budget for k in self._stages_left()]
        return weights[0] / sum(weights)

    def _stages_left(self) -> list[int]:
        """Indices of the stages still to run, the current one first."""
        if self.revisiting:
            return [self.stage, *self.revisit_candidates()]
        return list(range(self.stage, len(self.stages)))

    # --- logging and state --------------------------------------------------------------

    def metrics(self) -> dict[str, float]:
        out: dict[str, float] = {"curriculum/stage": float(self.stage)}
        for rec in self.records:
            if rec.recent:
                out[f"success/{rec.name}"] = float(np.mean(rec.recent))
            if rec.recent_constructed:
                out[f"starts_constructed/{rec.name}"] = float(np.mean(rec.recent_constructed))
        for stage, teacher in zip(self.stages, self.teachers, strict=True):
            if teacher is not None:
                out.update({f"teacher/{stage.name}/{k}": v for k, v in teacher.metrics().items()})
        return out

    def state_dict(self) -> dict[str, Any]:
        return {
            "stage": self.stage,
            "rng": self.rng.bit_generator.state,
            "teachers": [t.state_dict() if t is not None else None for t in self.teachers],
            "records": [r.as_dict() for r in self.records],
        }

    def buffers_arrays(self) -> dict[str, np.ndarray]:
        return {f"stage_{k}": np.array(list(buf)) for k, buf in enumerate(self.buffers)}

    def load_state_dict(self, state: dict[str, Any], buffers: dict[str, np.ndarray]) -> None:
        """Restore a checkpoint's curriculum; `StateError` naming the subtask when a teacher's
        saved state does not fit this plan (its subtasks, parameters or ladders changed)."""
        if len(state["teachers"]) != len(self.teachers):
            raise StateError(f"the checkpoint has {len(state['teachers'])} subtasks, the plan "
                             f"{len(self.teachers)}: {_PLAN_CHANGED}")
        self.stage = int(state["stage"])
        self.rng.bit_generator.state = state["rng"]
        for stage, teacher, saved in zip(self.stages, self.teachers, state["teachers"],
                                         strict=True):
            if teacher is not None and saved is not None:
                try:
                    teacher.load_state_dict(saved)
                except StateError as exc:
                    raise StateError(f"subtask {stage.name!r}: {exc}; {_PLAN_CHANGED}") from exc
                # Episodes in flight when the checkpoint was written never report back.
                for task_id in teacher.pending():
                    teacher.cancel(task_id)
        self.records = [StageRecord.from_dict(r) for r in state["records"]]
        for k, buf in enumerate(self.buffers):
            buf.clear()
            buf.extend(buffers.get(f"stage_{k}", np.zeros((0, 0))))
