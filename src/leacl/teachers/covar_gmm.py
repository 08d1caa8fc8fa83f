"""Covar-GMM (Moulin-Frier et al. 2014; TeachMyAgent ``covar_gmm.py``), in the unit cube.

Every ``fit_rate`` episodes a Gaussian mixture is fitted to the last ``fit_rate``
(task, relative time, performance) points, relative time being the episode's position in that
batch scaled to [0, 1) as in TeachMyAgent. A component's learning progress is the covariance
between time and performance inside it: positive where the student is getting better. Tasks
come from components in proportion to ``max(0, cov)`` (``|cov|`` with ``absolute_lp``, which
also chases forgetting); ``random_task_ratio`` of the draws, and all draws before the first fit,
are uniform.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from leacl.teachers._gmm import Mixture, MixtureTeacher, check_gmm_hyperparameters
from leacl.teachers.base import Task
from leacl.teachers.space import TaskSpace


class CovarGMMTeacher(MixtureTeacher):
    """Samples GMM components whose performance rises with time.

    :param fit_rate: episodes between refits, also the fitted window. Default 150 (leacl's
        choice, = TMA Bench; TMA Class 250).
    :param random_task_ratio: share of uniform draws. Default 0.1 (TMA Bench; Class 0.2).
    :param potential_ks: candidate component counts. Default 2..10 (TMA Class; Bench 2..14).
    :param absolute_lp: use ``|cov(time, performance)|`` instead of its positive part. Default
        False (TMA Class; the original method uses signed progress).
    """

    name = "covar-gmm"
    description = "GMM over (task, time, performance) (Moulin-Frier et al. 2014): sample " \
                  "where performance improves."

    def __init__(self, space: TaskSpace, *, fit_rate: int = 150, random_task_ratio: float = 0.1,
                 potential_ks: Sequence[int] = tuple(range(2, 11)), absolute_lp: bool = False,
                 **kwargs: Any) -> None:
        super().__init__(space, **kwargs)
        ks = check_gmm_hyperparameters(self.name, fit_rate, random_task_ratio, potential_ks)
        self.config = {"fit_rate": int(fit_rate), "random_task_ratio": random_task_ratio,
                       "potential_ks": ks, "absolute_lp": bool(absolute_lp)}
        self._init_mixtures()
        d = space.ndim
        # Rows (task, time, performance) of the current batch; time is fixed by row position.
        self._batch = np.zeros((int(fit_rate), d + 2))
        self._batch[:, d] = np.arange(int(fit_rate)) / int(fit_rate)
        self._n_rows = 0

    def _observe(self, task: Task, performance: float) -> None:
        row = self._batch[self._n_rows]
        row[:-2] = task.unit
        row[-1] = performance
        self._n_rows += 1
        if self._n_rows == self.config["fit_rate"]:
            self._fit(self._batch.copy())
            self._n_rows = 0

    def _scores(self, mixture: Mixture) -> np.ndarray:
        covariance = mixture.covariances[:, -2, -1]
        return np.abs(covariance) if self.config["absolute_lp"] else np.maximum(covariance, 0.0)

    def _metrics(self) -> dict[str, float]:
        return self._mixture_metrics("covar_gmm")

    def _algo_state(self) -> dict[str, Any]:
        return {"batch": self._batch[:self._n_rows].tolist(), **self._mixture_state()}

    def _load_algo_state(self, state: Mapping[str, Any]) -> None:
        self._n_rows = len(state["batch"])
        if self._n_rows:
            self._batch[:self._n_rows] = np.asarray(state["batch"], dtype=float)
        self._load_mixture_state(state)
