"""Gaussian mixtures for the GMM teachers: batched EM with AIC model selection, and sampling.

The GMM teachers refit mixtures with k = 2..10 components every ``fit_rate`` episodes
(TeachMyAgent creates one ``sklearn.mixture.GaussianMixture`` per k). Fitting the candidates
one by one through sklearn costs tens of milliseconds per refit, which alone would exceed
leacl's ~15 us per episode budget. Here all candidates run *together*: their components are
stacked into one batch, the E-step normalises each model's responsibilities with segmented
reductions, and every step is a handful of batched numpy calls. The algorithm is the standard
full-covariance EM of sklearn (``reg_covar`` added to each covariance, convergence when the
mean log-likelihood per sample changes by less than ``tol``); it is initialised from ``k``
distinct data points drawn with the teacher's own generator, so fits are deterministic.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

_LOG_2PI = math.log(2.0 * math.pi)


@dataclass
class Mixture:
    """A fitted full-covariance Gaussian mixture (``k`` components in ``D`` dimensions)."""

    weights: np.ndarray  # (k,)
    means: np.ndarray  # (k, D)
    covariances: np.ndarray  # (k, D, D)

    @property
    def k(self) -> int:
        return len(self.weights)

    def to_plain(self) -> dict[str, Any]:
        return {"weights": self.weights.tolist(), "means": self.means.tolist(),
                "covariances": self.covariances.tolist()}

    @classmethod
    def from_plain(cls, data: Mapping[str, Any]) -> Mixture:
        return cls(np.asarray(data["weights"], dtype=float), np.asarray(data["means"], dtype=float),
                   np.asarray(data["covariances"], dtype=float))


def fit_best_mixture(x: np.ndarray, ks: Sequence[int], rng: np.random.Generator, *,
                     max_iter: int = 100, tol: float = 1e-3,
                     reg_covar: float = 1e-6) -> Mixture:
    """Fit one mixture per ``k`` in ``ks`` by EM (all at once) and return the lowest-AIC one.

    Candidates with more components than points are skipped.
    """
    n, dim = x.shape
    sizes = np.array([k for k in ks if k <= n], dtype=int)
    if len(sizes) == 0:
        raise ValueError(f"cannot fit any of k={list(ks)} components to {n} points")
    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]])
    seg = np.repeat(np.arange(len(sizes)), sizes)

    means = np.concatenate([x[rng.choice(n, size=k, replace=False)] for k in sizes])
    variance = x.var(axis=0) + reg_covar
    covs = np.broadcast_to(np.diag(variance), (len(means), dim, dim)).copy()
    log_w = -np.log(sizes.astype(float))[seg]
    eye = reg_covar * np.eye(dim)

    previous = np.full(len(sizes), -np.inf)
    for iteration in range(max_iter + 1):
        # E-step: log N(x | mu_c, Sigma_c) + log w_c, normalised within each model.
        chol = np.linalg.cholesky(covs)
        diff = x[None, :, :] - means[:, None, :]
        solved = np.linalg.solve(chol, diff.transpose(0, 2, 1))
        maha = np.einsum("cdn,cdn->cn", solved, solved)
        log_det = 2.0 * np.log(np.diagonal(chol, axis1=1, axis2=2)).sum(axis=1)
        log_p = log_w[:, None] - 0.5 * (maha + log_det[:, None] + dim * _LOG_2PI)
        peak = np.maximum.reduceat(log_p, starts, axis=0)
        log_norm = peak + np.log(np.add.reduceat(np.exp(log_p - peak[seg]), starts, axis=0))
        mean_ll = log_norm.mean(axis=1)
        if iteration == max_iter or np.all(np.abs(mean_ll - previous) < tol):
            break
        previous = mean_ll
        resp = np.exp(log_p - log_norm[seg])
        # M-step.
        nk = resp.sum(axis=1) + 10.0 * np.finfo(float).eps
        means = (resp @ x) / nk[:, None]
        diff = x[None, :, :] - means[:, None, :]
        covs = np.matmul((resp[:, :, None] * diff).transpose(0, 2, 1), diff) / nk[:, None, None]
        covs += eye
        log_w = np.log(nk / n)

    n_params = (sizes - 1) + sizes * dim + sizes * dim * (dim + 1) // 2
    aic = -2.0 * n * mean_ll + 2.0 * n_params
    best = int(np.argmin(aic))
    part = slice(starts[best], starts[best] + sizes[best])
    return Mixture(np.exp(log_w[part]), means[part].copy(), covs[part].copy())


class MixtureSampler:
    """Draws task points from chosen components of a mixture, restricted to the task dims.

    Component choice is proportional to ``scores`` (uniform when they are all zero, as in
    TeachMyAgent's ``proportional_choice``); the Cholesky factors of the task-dimension
    marginals are computed once per fit, so a draw is a few small numpy calls instead of
    ``multivariate_normal``'s per-call decomposition.
    """

    def __init__(self, mixture: Mixture, scores: np.ndarray, task_dims: int) -> None:
        self.mixture = mixture
        scores = np.maximum(np.asarray(scores, dtype=float), 0.0)
        if not scores.sum() > 0.0:
            scores = np.ones_like(scores)
        self._cumulative = np.cumsum(scores)
        self._means = mixture.means[:, :task_dims]
        marginals = mixture.covariances[:, :task_dims, :task_dims]
        self._chol = np.linalg.cholesky(marginals)
        self._task_dims = task_dims

    def sample(self, rng: np.random.Generator) -> tuple[np.ndarray, int]:
        """A point clipped to [0, 1]^d and the index of the component it came from."""
        component = int(np.searchsorted(self._cumulative, rng.random() * self._cumulative[-1],
                                        side="right"))
        component = min(component, len(self._cumulative) - 1)
        z = rng.standard_normal(self._task_dims)
        point = self._means[component] + self._chol[component] @ z
        return np.minimum(np.maximum(point, 0.0), 1.0), component
