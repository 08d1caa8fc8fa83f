"""The teacher interface every curriculum algorithm implements.

A teacher proposes points of the unit cube (0 = easy), the base class turns them into
:class:`Task` objects with a unique integer id, keeps them as *pending* until feedback arrives,
and routes the feedback to the algorithm. Three lessons from TeachMyAgent and Syllabus
(docs/teachers.md, "The interface" and "Pitfalls avoided") shape it:

* feedback is matched by task id, never by comparing parameter values, so any number of tasks
  may be outstanding and reports may arrive in any order;
* ``state_dict`` captures everything, RNG included, as JSON-able data, so a resumed run draws
  exactly the tasks the uninterrupted run would have drawn;
* requirements (a ladder, an initial point, a bounded performance signal) are declared and
  checked at construction.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Mapping
from typing import Any, ClassVar, Literal, NamedTuple

import numpy as np

from leacl.teachers.errors import MissingRequirementError, StateError, TaskIdError
from leacl.teachers.space import TaskSpace

Signal = Literal["success", "return"]

# What each requirement name means, phrased as the fix a user has to make.
_REQUIREMENT_HINTS = {
    "ladder": "a difficulty ladder: give the task space `ladder=[easiest, ..., target]` (D >= 2)",
    "initial": "an easy initial point: give every dimension an `easy` end, or the space an "
               "explicit `initial` point or a ladder",
    "success": "episode success flags: construct it with signal='success' and pass `success` "
               "to update()",
    "return_range": "the range of episode returns: pass return_range=(low, high) so returns "
                    "can be normalised to [0, 1]",
}
VALUE_HINT = ("the learner's value estimate of each task's start state: pass value=... to "
              "update() (the trainer does so for teachers that list 'value' in requirements())")


class Task(NamedTuple):
    """One task handed to an environment (immutable).

    A named tuple rather than a frozen dataclass: one is built per episode, and a tuple costs
    a third of the dataclass's ``__init__`` (0.25 against 0.64 us), which counts against the
    teachers' per-update budget.

    :param id: unique per teacher; the key that feedback must quote.
    :param params: parameter values by dimension name, plain Python values.
    :param unit: the same point in [0, 1]^d (0 = easy), read-only.
    :param meta: what the teacher wants to remember about the draw (e.g. an ADR boundary),
        JSON-able; it is logged, not interpreted by callers.
    """

    id: int
    params: dict[str, Any]
    unit: np.ndarray
    meta: dict[str, Any]


def _rng_state_to_plain(value: Any) -> Any:
    """Encode a bit-generator state so that any serializer keeps it exactly.

    PCG64 states are 128-bit integers; JSON keeps them but npz, TOML and many YAML loaders do
    not, so integers are written as hexadecimal strings.
    """
    if isinstance(value, dict):
        return {k: _rng_state_to_plain(v) for k, v in value.items()}
    if isinstance(value, (int, np.integer)) and not isinstance(value, bool):
        return hex(int(value))
    return value


def _rng_state_from_plain(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _rng_state_from_plain(v) for k, v in value.items()}
    if isinstance(value, str) and value.startswith(("0x", "-0x")):
        return int(value, 16)
    return value


class Teacher(ABC):
    """Base class: id bookkeeping, feedback routing, requirement checks and state.

    Subclasses implement :meth:`_propose`, :meth:`_observe`, and the ``_algo_state`` pair, and
    set :attr:`config` to their hyperparameters.

    :param space: the task space.
    :param seed: seed of the teacher's own ``numpy.random.Generator``. ``0`` is a seed like any
        other (TeachMyAgent's ``if not seed`` turned it into "random"); ``None`` draws fresh
        entropy.
    :param signal: what performance means: ``"success"`` (the 0/1 success flag passed to
        :meth:`update`) or ``"return"`` (the episode return, normalised to [0, 1] when
        ``return_range`` is given). ``None`` takes the teacher's :attr:`default_signal`.
    :param return_range: ``(low, high)`` bounds of episode returns, used to normalise them.
    """

    name: ClassVar[str]
    description: ClassVar[str]
    # Each entry is a requirement name or alternatives joined by "|" (any one suffices).
    requires: ClassVar[tuple[str, ...]] = ()
    default_signal: ClassVar[Signal] = "return"
    state_version: ClassVar[int] = 1

    def __init__(self, space: TaskSpace, *, seed: int | None = None, signal: Signal | None = None,
                 return_range: tuple[float, float] | None = None) -> None:
        if not isinstance(space, TaskSpace):
            raise TypeError(f"{self.name}: space must be a TaskSpace, got {type(space).__name__}")
        self.space = space
        self.signal: Signal = self.default_signal if signal is None else signal
        if self.signal not in ("success", "return"):
            raise ValueError(f"{self.name}: signal must be 'success' or 'return', "
                             f"got {self.signal!r}")
        self.return_range = None if return_range is None else self._check_range(return_range)
        self.seed = seed
        self._rng = np.random.default_rng(seed)
        self._next_id = 0
        self._n_updates = 0
        self._pending: dict[int, Task] = {}
        self._value = 0.0
        self.config: dict[str, Any] = {}
        self._check_requirements()

    def _check_range(self, return_range: tuple[float, float]) -> tuple[float, float]:
        low, high = (float(v) for v in return_range)
        if not (math.isfinite(low) and math.isfinite(high) and low < high):
            raise ValueError(f"{self.name}: return_range must be finite with low < high, "
                             f"got {return_range!r}")
        return low, high

    def requirements(self) -> tuple[str, ...]:
        """Requirements of this instance (may depend on its hyperparameters)."""
        return self.requires

    def _check_requirements(self) -> None:
        have = {"ladder": self.space.ladder is not None, "initial": self.space.has_initial,
                "success": self.signal == "success", "return_range": self.return_range is not None}
        for requirement in self.requirements():
            if requirement == "value":
                continue  # supplied with each update; checked there
            options = requirement.split("|")
            if not any(have[o] for o in options):
                needs = "; or ".join(_REQUIREMENT_HINTS[o] for o in options)
                raise MissingRequirementError(f"teacher {self.name!r} needs {needs}")

    # ----------------------------------------------------------------- sampling and feedback

    def sample(self) -> Task:
        """Draw one task; it stays pending until :meth:`update` or :meth:`cancel` names its id."""
        unit, meta = self._propose()
        unit.flags.writeable = False
        task = Task(self._next_id, self.space.from_unit(unit), unit, meta)
        self._next_id += 1
        self._pending[task.id] = task
        return task

    def sample_batch(self, n: int) -> list[Task]:
        """Draw ``n`` tasks, e.g. one per parallel environment; all stay pending."""
        return [self.sample() for _ in range(n)]

    def update(self, task_id: int | Task, ret: float, success: bool | None = None,
               value: float | None = None) -> None:
        """Report the outcome of a pending task's episode.

        :param value: the learner's value estimate of the episode's start state, for teachers
            whose :meth:`requirements` include ``"value"`` (others ignore it).
        :raises TaskIdError: the id was never issued, or was already reported or cancelled.
        :raises ValueError: the return or value is not finite, ``success`` is missing while the
            teacher uses ``signal="success"``, or ``value`` is missing while it needs one.
        """
        task = self._pending.get(task_id.id if isinstance(task_id, Task) else task_id)
        if task is None:
            task = self._pending_task(task_id)  # raises the precise TaskIdError
        performance = self._performance(task.id, ret, success)
        if self.needs_value:
            if value is None or not math.isfinite(float(value)):
                raise ValueError(f"teacher {self.name!r} needs {VALUE_HINT}; task {task.id} "
                                 f"got value={value!r}")
            self._value = float(value)
        del self._pending[task.id]
        self._n_updates += 1
        self._observe(task, performance)

    @property
    def needs_value(self) -> bool:
        """Whether :meth:`update` must be given the learner's value estimate."""
        return "value" in self.requirements()

    @property
    def last_value(self) -> float:
        """The value estimate passed with the update being observed (teachers needing one)."""
        return self._value

    def cancel(self, task_id: int | Task) -> None:
        """Forget a pending task without feedback (its episode was abandoned)."""
        del self._pending[self._pending_task(task_id).id]

    def is_pending(self, task_id: int) -> bool:
        """Whether ``task_id`` was issued and still awaits its report."""
        return task_id in self._pending

    def pending(self) -> tuple[int, ...]:
        """Ids of the tasks issued and not yet reported or cancelled, oldest first."""
        return tuple(self._pending)

    def _pending_task(self, task_id: int | Task) -> Task:
        """The pending task with this id, or a TaskIdError saying what is wrong with the id."""
        key = task_id.id if isinstance(task_id, Task) else task_id
        task = self._pending.get(key)
        if task is not None:
            return task
        if isinstance(key, (int, np.integer)) and 0 <= key < self._next_id:
            raise TaskIdError(f"teacher {self.name!r}: task {key} was already reported or "
                              "cancelled; each task takes exactly one update")
        raise TaskIdError(f"teacher {self.name!r}: task id {key!r} was never issued "
                          f"(issued ids are 0..{self._next_id - 1})")

    def _performance(self, task_id: int, ret: float, success: bool | None) -> float:
        """Turn feedback into the scalar the algorithm learns from."""
        ret = float(ret)
        if not math.isfinite(ret):
            raise ValueError(f"teacher {self.name!r}: return of task {task_id} is {ret}; "
                             "a non-finite return would corrupt the curriculum statistics")
        if self.signal == "success":
            if success is None:
                raise ValueError(f"teacher {self.name!r} uses signal='success' but update() of "
                                 f"task {task_id} got success=None")
            return 1.0 if success else 0.0
        if self.return_range is not None:
            low, high = self.return_range
            return min(max((ret - low) / (high - low), 0.0), 1.0)
        return ret

    def metrics(self) -> dict[str, float]:
        """Scalars for TensorBoard, keyed ``teacher/<name>``."""
        out = {"teacher/updates": float(self._n_updates),
               "teacher/pending": float(len(self._pending))}
        out.update({f"teacher/{k}": float(v) for k, v in self._metrics().items()})
        return out

    @property
    def n_updates(self) -> int:
        """Number of feedback reports consumed so far."""
        return self._n_updates

    # ----------------------------------------------------------------- state

    def state_dict(self) -> dict[str, Any]:
        """Everything needed to continue exactly, as JSON-able data (lists, floats, str)."""
        return {
            "teacher": self.name,
            "version": self.state_version,
            "space": self.space.to_dict(),
            "config": self._plain_config(),
            "rng": _rng_state_to_plain(self._rng.bit_generator.state),
            "next_id": self._next_id,
            "n_updates": self._n_updates,
            "pending": [[t.id, t.unit.tolist(), t.meta] for t in self._pending.values()],
            "algo": self._algo_state(),
        }

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        """Restore a :meth:`state_dict`; the teacher must have been built the same way."""
        if state.get("teacher") != self.name:
            raise StateError(f"state belongs to teacher {state.get('teacher')!r}, "
                             f"not {self.name!r}")
        if state.get("version") != self.state_version:
            raise StateError(f"teacher {self.name!r}: state version {state.get('version')!r} "
                             f"cannot be loaded by version {self.state_version}")
        if state["space"] != self.space.to_dict():
            raise StateError(f"teacher {self.name!r}: the state was saved for a different task "
                             "space")
        if state["config"] != self._plain_config():
            raise StateError(f"teacher {self.name!r}: hyperparameters differ from the saved "
                             f"ones: saved {state['config']}, here {self._plain_config()}")
        self._rng.bit_generator.state = _rng_state_from_plain(state["rng"])
        self._next_id = int(state["next_id"])
        self._n_updates = int(state["n_updates"])
        self._pending = {}
        for task_id, unit, meta in state["pending"]:
            array = np.asarray(unit, dtype=float)
            array.flags.writeable = False
            self._pending[int(task_id)] = Task(int(task_id), self.space.from_unit(array), array,
                                               dict(meta))
        self._load_algo_state(state["algo"])

    def _plain_config(self) -> dict[str, Any]:
        """Hyperparameters, as they survive a JSON round trip (tuples become lists)."""
        config = {"signal": self.signal,
                  "return_range": None if self.return_range is None else list(self.return_range)}
        config.update({k: list(v) if isinstance(v, tuple) else v for k, v in self.config.items()})
        return config

    # ----------------------------------------------------------------- algorithm hooks

    @abstractmethod
    def _propose(self) -> tuple[np.ndarray, dict[str, Any]]:
        """Return a fresh float array in [0, 1]^d and a JSON-able meta dict."""

    @abstractmethod
    def _observe(self, task: Task, performance: float) -> None:
        """Learn from one finished episode of ``task``."""

    def _metrics(self) -> dict[str, float]:
        """Algorithm-specific scalars (keys without the ``teacher/`` prefix)."""
        return {}

    @abstractmethod
    def _algo_state(self) -> dict[str, Any]:
        """Algorithm state as JSON-able data."""

    @abstractmethod
    def _load_algo_state(self, state: Mapping[str, Any]) -> None:
        """Inverse of :meth:`_algo_state`."""
