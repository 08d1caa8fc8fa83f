"""ALP-GMM (Portelas et al., CoRL 2019; TeachMyAgent ``alp_gmm.py``), in the unit cube.

Absolute learning progress of an episode is ``|p - p_nn|``, ``p_nn`` being the performance of
the nearest earlier task among the last ``alp_buffer`` episodes. Every ``fit_rate`` episodes a
Gaussian mixture is fitted to the last ``fit_rate`` (task, ALP) points, for each k in
``potential_ks``, and the lowest-AIC mixture is kept. Tasks are then drawn by picking a
component in proportion to its mean ALP and sampling its task marginal; a share
``random_task_ratio`` of draws (and every draw before the first fit) is uniform, so new
progress elsewhere can still be discovered.

Differences from TeachMyAgent: the nearest neighbour is searched in unit coordinates, not raw
ones (docs/teachers.md, "Pitfalls avoided"); ALP values are computed in one pass at refit
time (a numba loop) rather than one kd-tree query per episode (same values: each episode is
compared with the episodes reported before it, within the window); and the candidate mixtures
are fitted by one compiled EM (``_gmm.py``) instead of one sklearn model per k.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from leacl.teachers import _kernels
from leacl.teachers._gmm import Mixture, MixtureTeacher, check_gmm_hyperparameters
from leacl.teachers.base import Task
from leacl.teachers.space import TaskSpace


class ALPGMMTeacher(MixtureTeacher):
    """Samples where absolute learning progress is high, modelled by a GMM.

    :param fit_rate: episodes between refits (and bootstrap length). Default 150 (TMA CLI and
        Bench; TMA Class 250).
    :param random_task_ratio: share of uniform draws. Default 0.1 (between TMA Bench 0.05 and
        TMA Class 0.2).
    :param potential_ks: candidate component counts. Default 2..10 (TMA Class; CLI 2..9).
    :param alp_buffer: how many past episodes the nearest-neighbour search looks back. Default
        500 (TMA ``BufferedDataset``).
    """

    name = "alp-gmm"
    description = "Absolute learning progress + GMM (Portelas et al. 2019): sample where " \
                  "performance changes."

    def __init__(self, space: TaskSpace, *, fit_rate: int = 150, random_task_ratio: float = 0.1,
                 potential_ks: Sequence[int] = tuple(range(2, 11)), alp_buffer: int = 500,
                 **kwargs: Any) -> None:
        super().__init__(space, **kwargs)
        ks = check_gmm_hyperparameters(self.name, fit_rate, random_task_ratio, potential_ks)
        if int(alp_buffer) != alp_buffer or alp_buffer < 1:
            raise ValueError(f"{self.name}: alp_buffer must be a positive integer, "
                             f"got {alp_buffer}")
        self.config = {"fit_rate": int(fit_rate), "random_task_ratio": random_task_ratio,
                       "potential_ks": ks, "alp_buffer": int(alp_buffer)}
        self._init_mixtures()
        # History rows: at most alp_buffer older episodes, then the current fit_rate batch.
        self._units = np.zeros((int(alp_buffer) + int(fit_rate), space.ndim))
        self._perfs = np.zeros(int(alp_buffer) + int(fit_rate))
        self._n_rows = 0
        self._n_seen = 0
        self._mean_alp = 0.0

    def _observe(self, task: Task, performance: float) -> None:
        self._units[self._n_rows] = task.unit
        self._perfs[self._n_rows] = performance
        self._n_rows += 1
        self._n_seen += 1
        if self._n_seen % self.config["fit_rate"] == 0:
            alp = self._window_alp()
            self._fit(np.column_stack([self._units[self._n_rows - len(alp):self._n_rows], alp]))
            self._mean_alp = float(alp.mean())
            keep = min(self._n_rows, self.config["alp_buffer"])
            self._units[:keep] = self._units[self._n_rows - keep:self._n_rows].copy()
            self._perfs[:keep] = self._perfs[self._n_rows - keep:self._n_rows].copy()
            self._n_rows = keep

    def _window_alp(self) -> np.ndarray:
        """ALP of the last ``fit_rate`` episodes against their predecessors in the window.

        A numba loop over the preallocated history (:func:`_kernels.window_alp`): the nearest
        earlier row by squared distance, first minimum on ties; the very first episode, with no
        predecessor, gets ALP 0.
        """
        return _kernels.window_alp(self._units, self._perfs, self._n_rows,
                                   self.config["fit_rate"], self.config["alp_buffer"])

    def _scores(self, mixture: Mixture) -> np.ndarray:
        return mixture.means[:, -1]  # mean ALP of each component (TMA)

    def _metrics(self) -> dict[str, float]:
        out = self._mixture_metrics("alp_gmm")
        out["alp_gmm/mean_alp"] = self._mean_alp
        return out

    def _algo_state(self) -> dict[str, Any]:
        m = self._n_rows
        return {"units": self._units[:m].tolist(), "perfs": self._perfs[:m].tolist(),
                "n_seen": self._n_seen, "mean_alp": self._mean_alp, **self._mixture_state()}

    def _load_algo_state(self, state: Mapping[str, Any]) -> None:
        m = len(state["perfs"])
        self._units[:] = 0.0
        self._perfs[:] = 0.0
        if m:
            self._units[:m] = np.asarray(state["units"], dtype=float)
            self._perfs[:m] = np.asarray(state["perfs"], dtype=float)
        self._n_rows = m
        self._n_seen = int(state["n_seen"])
        self._mean_alp = float(state["mean_alp"])
        self._load_mixture_state(state)
