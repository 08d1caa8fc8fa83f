"""Automatic Domain Randomization (OpenAI, Akkaya et al. 2019), in the unit cube.

The training distribution is a box ``prod_i U(lo_i, hi_i)`` that starts as the single easy point
and grows one boundary at a time where the student copes. With probability ``boundary_prob`` a
draw pins one random dimension to one of its current bounds; that episode's performance goes to
the queue of that boundary. When a queue holds ``queue_len`` results their mean decides: at or
above ``high_threshold`` the bound moves outwards by ``step_size``, at or below
``low_threshold`` inwards, and the queue is cleared either way (Akkaya et al., Algorithm 1;
IsaacGymEnvs ``adr_vec_task.py`` does the same).

Differences from TeachMyAgent's ``adr.py``, each fixing a pitfall (docs/teachers.md, "Pitfalls
avoided"):

* boundary episodes are recognised by the task's id and meta, not by ``task[i] == bound``;
* a result that comes back after its boundary has moved is stale and is dropped (counted in
  the ``adr/stale`` metric) rather than credited to the new bound;
* a bound never moves past the initial point, so the box never shrinks below the initial range
  (as in IsaacGymEnvs; TMA can collapse back to a point elsewhere);
* it refuses to start without an initial point instead of picking a random one.

A side whose initial coordinate already sits on the global limit (e.g. ``easy="low"`` puts the
low side at 0) can move neither way and is never evaluated, so every boundary episode informs a
bound that can actually change.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from leacl.teachers.base import Task, Teacher
from leacl.teachers.space import TaskSpace

_SIDES = ("low", "high")


def check_adr_hyperparameters(name: str, step_size: float, boundary_prob: float, queue_len: int,
                              low_threshold: float, high_threshold: float,
                              max_step: float) -> None:
    """Shared validation of the ADR-family hyperparameters (raises ValueError)."""
    if not 0.0 < step_size <= max_step:
        raise ValueError(f"{name}: step_size must lie in (0, {max_step}], got {step_size}")
    if not 0.0 <= boundary_prob <= 1.0:
        raise ValueError(f"{name}: boundary_prob must lie in [0, 1], got {boundary_prob}")
    if int(queue_len) != queue_len or queue_len < 1:
        raise ValueError(f"{name}: queue_len must be a positive integer, got {queue_len}")
    if not 0.0 <= low_threshold < high_threshold <= 1.0:
        raise ValueError(f"{name}: thresholds must satisfy 0 <= low_threshold < high_threshold "
                         f"<= 1 (performance is normalised), got {low_threshold}, "
                         f"{high_threshold}")


class ADRTeacher(Teacher):
    """OpenAI-style ADR: per-dimension ranges grown from the easy point.

    Performance must lie in [0, 1] so the thresholds mean something: use ``signal="success"``
    (the default) or ``signal="return"`` with ``return_range``.

    :param step_size: how far a bound moves, in unit coordinates. Default 0.05 (leacl's
        choice; TMA CLI/Bench use 0.1 in raw units, IsaacGymEnvs e.g. 0.01 per parameter).
    :param boundary_prob: probability that a draw evaluates a boundary. Default 0.5 (TMA Class;
        TMA Bench 0.7, IsaacGymEnvs 0.4 of workers).
    :param queue_len: results per decision. Default 20: TMA Class uses 10, IsaacGymEnvs 256; 20
        keeps a decision's success-rate standard error near 0.1 at p = 0.5.
    :param low_threshold: mean performance at or below which a bound retreats. Default 0.2
        (leacl choice, well below ``high_threshold`` so bounds do not oscillate).
    :param high_threshold: mean performance at or above which a bound advances. Default 0.7, the
        success rate at which LIBERO+'s stage scheduler moves to the next stage
        (``StopTrainingOnSuccessRateThreshold(0.7)`` in its training code).
    """

    name = "adr"
    description = "OpenAI Automatic Domain Randomization: per-dimension ranges grown from the " \
                  "easy point."
    requires = ("initial", "success|return_range")
    default_signal = "success"

    def __init__(self, space: TaskSpace, *, step_size: float = 0.05, boundary_prob: float = 0.5,
                 queue_len: int = 20, low_threshold: float = 0.2, high_threshold: float = 0.7,
                 **kwargs: Any) -> None:
        super().__init__(space, **kwargs)
        check_adr_hyperparameters(self.name, step_size, boundary_prob, queue_len, low_threshold,
                                  high_threshold, max_step=1.0)
        self.config = {"step_size": step_size, "boundary_prob": boundary_prob,
                       "queue_len": int(queue_len), "low_threshold": low_threshold,
                       "high_threshold": high_threshold}
        assert space.initial_unit is not None  # checked by the base class
        self._initial = np.array(space.initial_unit, dtype=float)
        self._lo = self._initial.copy()
        self._hi = self._initial.copy()
        d = space.ndim
        # Boundary b = 2 * dim + side; a side on the global limit at the start can never move.
        self._active = [2 * i + s for i in range(d) for s in (0, 1)
                        if (self._initial[i] > 0.0 if s == 0 else self._initial[i] < 1.0)]
        self._index = {n: i for i, n in enumerate(space.names)}
        self._queues: list[list[float]] = [[] for _ in range(2 * d)]
        self._epochs = [0] * (2 * d)
        self._stale = 0

    @property
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Current box ``(lo, hi)`` in unit coordinates (copies)."""
        return self._lo.copy(), self._hi.copy()

    def _propose(self) -> tuple[np.ndarray, dict[str, Any]]:
        unit = self._lo + self._rng.random(self.space.ndim) * (self._hi - self._lo)
        if self._active and self._rng.random() < self.config["boundary_prob"]:
            b = self._active[int(self._rng.integers(len(self._active)))]
            dim, side = divmod(b, 2)
            unit[dim] = self._hi[dim] if side else self._lo[dim]
            return unit, {"dim": self.space.names[dim], "side": _SIDES[side],
                          "epoch": self._epochs[b]}
        return unit, {}

    def _observe(self, task: Task, performance: float) -> None:
        meta = task.meta
        if "side" not in meta:
            return
        dim = self._index[meta["dim"]]
        side = _SIDES.index(meta["side"])
        b = 2 * dim + side
        if meta["epoch"] != self._epochs[b]:
            self._stale += 1
            return
        queue = self._queues[b]
        queue.append(performance)
        if len(queue) < self.config["queue_len"]:
            return
        mean = sum(queue) / len(queue)
        queue.clear()
        if mean >= self.config["high_threshold"]:
            self._move(dim, side, outward=True)
        elif mean <= self.config["low_threshold"]:
            self._move(dim, side, outward=False)

    def _move(self, dim: int, side: int, *, outward: bool) -> None:
        step = self.config["step_size"]
        if side == 0:
            old = self._lo[dim]
            new = max(old - step, 0.0) if outward else min(old + step, self._initial[dim])
            self._lo[dim] = new
        else:
            old = self._hi[dim]
            new = min(old + step, 1.0) if outward else max(old - step, self._initial[dim])
            self._hi[dim] = new
        if new != old:
            self._epochs[2 * dim + side] += 1

    def _metrics(self) -> dict[str, float]:
        out: dict[str, float] = {"adr/stale": float(self._stale),
                                 "adr/mean_width": float(np.mean(self._hi - self._lo))}
        for i, name in enumerate(self.space.names):
            out[f"adr/{name}_low"] = float(self._lo[i])
            out[f"adr/{name}_high"] = float(self._hi[i])
        return out

    def _algo_state(self) -> dict[str, Any]:
        return {"lo": self._lo.tolist(), "hi": self._hi.tolist(),
                "queues": [list(q) for q in self._queues], "epochs": list(self._epochs),
                "stale": self._stale}

    def _load_algo_state(self, state: Mapping[str, Any]) -> None:
        self._lo = np.asarray(state["lo"], dtype=float)
        self._hi = np.asarray(state["hi"], dtype=float)
        self._queues = [list(map(float, q)) for q in state["queues"]]
        self._epochs = [int(e) for e in state["epochs"]]
        self._stale = int(state["stale"])
