"""Self-Paced Deep RL (SPDL; Klink et al., NeurIPS 2020 and JMLR 2021, the performance-
constrained form): a Gaussian over the task space that moves from the easy start towards the
target as fast as the learner's value estimates allow.

Every ``update_every`` reports the teacher solves, over the Gaussian's mean and (diagonal)
standard deviations, with the tasks ``c_i`` drawn from the current distribution ``q`` and the
learner's value estimates ``v_i`` of their start states::

    minimise  KL(p || mu)                      mu: a narrow Gaussian at the target
    such that (1/N) sum_i p(c_i)/q(c_i) v_i >= delta       (expected value, importance-weighted)
              KL(p || q) <= epsilon                         (trust region)

If no candidate in the trust region keeps the expected value above ``delta`` (the learner is
not good enough yet), it maximises the importance-weighted expected value inside the trust
region instead. Draws are clipped to the unit cube; the unclipped draw is kept in the task's
meta for the importance weights. docs/teachers.md, "SPDL", lists the defaults and the source.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
from scipy.optimize import minimize

from leacl.teachers.base import Task, Teacher
from leacl.teachers.space import TaskSpace

_MIN_STD = 1e-3


def _kl(mean_p: np.ndarray, std_p: np.ndarray, mean_q: np.ndarray, std_q: np.ndarray) -> float:
    """KL(p || q) of two diagonal Gaussians."""
    return float(np.sum(np.log(std_q / std_p)
                        + (std_p ** 2 + (mean_p - mean_q) ** 2) / (2.0 * std_q ** 2) - 0.5))


def _log_density(x: np.ndarray, mean: np.ndarray, std: np.ndarray) -> np.ndarray:
    """Log density of the rows of ``x`` under a diagonal Gaussian."""
    z = (x - mean) / std
    return -np.sum(np.log(std) + 0.5 * math.log(2.0 * math.pi) + 0.5 * z ** 2, axis=1)


class SPDLTeacher(Teacher):
    """Self-paced context distribution; needs value estimates of the tasks' start states.

    :param update_every: reports between distribution updates (the batch of ``c_i, v_i``).
    :param delta: the expected value the learner must keep (0.5: succeeds half the time).
    :param epsilon: trust region, the largest KL between consecutive distributions.
    :param init_std: standard deviation of the initial Gaussian around the easy point.
    :param target_std: standard deviation of the target Gaussian around the target point.
    :param target_kl: :attr:`target_reached` once KL(p || target) is at most this.
    """

    name = "spdl"
    description = ("Self-Paced Deep RL: a Gaussian moved towards the target while the learner's "
                   "value estimates stay above delta (Klink et al. 2020/2021).")
    requires = ("initial", "value")

    def __init__(self, space: TaskSpace, *, update_every: int = 100, delta: float = 0.5,
                 epsilon: float = 0.25, init_std: float = 0.05, target_std: float = 0.05,
                 target_kl: float = 1.0, **kwargs: Any) -> None:
        if update_every < 2:
            raise ValueError(f"spdl: update_every must be >= 2, got {update_every}")
        for key, value in (("epsilon", epsilon), ("init_std", init_std),
                           ("target_std", target_std), ("target_kl", target_kl)):
            if not value > 0.0:
                raise ValueError(f"spdl: {key} must be > 0, got {value}")
        super().__init__(space, **kwargs)
        self.config = {"update_every": update_every, "delta": delta, "epsilon": epsilon,
                       "init_std": init_std, "target_std": target_std, "target_kl": target_kl}
        assert space.initial_unit is not None  # checked by the requirements
        d = space.ndim
        self.target_mean = (space.ladder_unit[-1].copy() if space.ladder_unit is not None
                            else np.ones(d))
        self.target_std = np.full(d, target_std)
        self.mean = space.initial_unit.astype(float).copy()
        self.std = np.full(d, init_std)
        self._contexts: list[list[float]] = []
        self._values: list[float] = []
        self._log_q: list[float] = []
        self._updates = 0
        self._fallbacks = 0

    @property
    def target_reached(self) -> bool:
        """Whether the distribution has (nearly) become the target's."""
        kl = _kl(self.mean, self.std, self.target_mean, self.target_std)
        return kl <= self.config["target_kl"]

    def _propose(self) -> tuple[np.ndarray, dict[str, Any]]:
        raw = self.mean + self.std * self._rng.standard_normal(self.space.ndim)
        log_q = float(_log_density(raw[None, :], self.mean, self.std)[0])
        return np.clip(raw, 0.0, 1.0), {"raw": raw.tolist(), "log_q": log_q}

    def _observe(self, task: Task, performance: float) -> None:
        self._contexts.append(list(task.meta["raw"]))
        self._values.append(self.last_value)
        self._log_q.append(float(task.meta["log_q"]))
        if len(self._values) >= self.config["update_every"]:
            self._update_distribution()
            self._contexts, self._values, self._log_q = [], [], []

    def _update_distribution(self) -> None:
        c = np.asarray(self._contexts)
        v = np.asarray(self._values)
        log_q = np.asarray(self._log_q)
        d = self.space.ndim
        old_mean, old_std = self.mean.copy(), self.std.copy()
        delta, epsilon = self.config["delta"], self.config["epsilon"]

        def unpack(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            return x[:d], np.maximum(np.exp(x[d:]), _MIN_STD)

        def expected_value(x: np.ndarray) -> float:
            mean, std = unpack(x)
            log_w = _log_density(c, mean, std) - log_q
            weights = np.exp(log_w - log_w.max())
            return float(np.sum(weights * v) / np.sum(weights))

        def trust(x: np.ndarray) -> float:
            mean, std = unpack(x)
            return epsilon - _kl(mean, std, old_mean, old_std)

        def to_target(x: np.ndarray) -> float:
            mean, std = unpack(x)
            return _kl(mean, std, self.target_mean, self.target_std)

        x0 = np.concatenate([old_mean, np.log(old_std)])
        bounds = [(-0.5, 1.5)] * d + [(math.log(_MIN_STD), math.log(2.0))] * d
        trust_c = {"type": "ineq", "fun": trust}
        result = None
        if expected_value(x0) >= delta:
            value_c = {"type": "ineq", "fun": lambda x: expected_value(x) - delta}
            result = minimize(to_target, x0, method="SLSQP", bounds=bounds,
                              constraints=[trust_c, value_c], options={"maxiter": 100})
            if not (result.success and trust(result.x) >= -1e-6
                    and expected_value(result.x) >= delta - 1e-6):
                result = None
        if result is None:
            self._fallbacks += 1
            result = minimize(lambda x: -expected_value(x), x0, method="SLSQP", bounds=bounds,
                              constraints=[trust_c], options={"maxiter": 100})
            if not (result.success and trust(result.x) >= -1e-6):
                return  # keep the current distribution
        self.mean, self.std = (np.asarray(a, dtype=float).copy() for a in unpack(result.x))
        self._updates += 1

    def _metrics(self) -> dict[str, float]:
        out = {"spdl/updates": float(self._updates), "spdl/fallbacks": float(self._fallbacks),
               "spdl/kl_to_target": _kl(self.mean, self.std, self.target_mean,
                                        self.target_std)}
        out.update({f"spdl/mean_{i}": float(m) for i, m in enumerate(self.mean)})
        return out

    def _algo_state(self) -> dict[str, Any]:
        return {"mean": self.mean.tolist(), "std": self.std.tolist(),
                "contexts": self._contexts, "values": self._values, "log_q": self._log_q,
                "updates": self._updates, "fallbacks": self._fallbacks}

    def _load_algo_state(self, state: Mapping[str, Any]) -> None:
        self.mean = np.asarray(state["mean"], dtype=float)
        self.std = np.asarray(state["std"], dtype=float)
        self._contexts = [list(c) for c in state["contexts"]]
        self._values = list(state["values"])
        self._log_q = list(state["log_q"])
        self._updates = int(state["updates"])
        self._fallbacks = int(state["fallbacks"])
