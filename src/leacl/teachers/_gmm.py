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
from abc import abstractmethod
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from leacl.teachers.base import Teacher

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
                     max_iter: int = 100, tol: float = 1e-3, reg_covar: float = 1e-6) -> Mixture:
    """Fit one mixture per ``k`` in ``ks`` by EM, all at once, and return the lowest-AIC one.

    Each candidate starts from ``k`` distinct data points drawn with ``rng`` and a diagonal
    covariance of the data's variance. Fits start from scratch every time, as in TeachMyAgent:
    warm-starting from the previous fit was tried and made Covar-GMM cling to regions whose
    progress had stopped.

    :raises ValueError: when some ``k`` exceeds the number of points.
    """
    n, dim = x.shape
    sizes = np.array(ks, dtype=int)
    if sizes.max() > n:
        raise ValueError(f"cannot fit k={sizes.max()} components to {n} points")
    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]])
    seg = np.repeat(np.arange(len(sizes)), sizes)
    # Every quadratic form below is a matrix product with the outer products x x^T, so each
    # EM step is a few BLAS calls on (components x points) arrays.
    outer = (x[:, :, None] * x[:, None, :]).reshape(n, dim * dim)

    means = np.concatenate([x[rng.choice(n, size=k, replace=False)] for k in sizes])
    variance = x.var(axis=0) + reg_covar
    covs = np.broadcast_to(np.diag(variance), (len(means), dim, dim)).copy()
    log_w = -np.log(sizes.astype(float))[seg]
    eye = reg_covar * np.eye(dim)

    previous = np.full(len(sizes), -np.inf)
    for iteration in range(max_iter + 1):
        # E-step: log N(x | mu_c, Sigma_c) + log w_c, normalised within each model.
        chol = np.linalg.cholesky(covs)
        log_det = 2.0 * np.log(np.diagonal(chol, axis1=1, axis2=2)).sum(axis=1)
        precision = np.linalg.inv(covs)
        p_mu = np.einsum("cde,ce->cd", precision, means)
        maha = (precision.reshape(-1, dim * dim) @ outer.T - 2.0 * (p_mu @ x.T)
                + np.einsum("cd,cd->c", p_mu, means)[:, None])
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
        second = (resp @ outer).reshape(-1, dim, dim) / nk[:, None, None]
        covs = second - means[:, :, None] * means[:, None, :] + eye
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


def check_gmm_hyperparameters(name: str, fit_rate: int, random_task_ratio: float,
                              potential_ks: Sequence[int]) -> tuple[int, ...]:
    """Shared validation for the GMM teachers; returns ``potential_ks`` as a tuple."""
    if int(fit_rate) != fit_rate or fit_rate < 2:
        raise ValueError(f"{name}: fit_rate must be an integer >= 2, got {fit_rate}")
    if not 0.0 <= random_task_ratio <= 1.0:
        raise ValueError(f"{name}: random_task_ratio must lie in [0, 1], got {random_task_ratio}")
    ks = tuple(int(k) for k in potential_ks)
    if not ks or min(ks) < 1 or max(ks) > fit_rate:
        raise ValueError(f"{name}: potential_ks must be non-empty integers in [1, fit_rate], "
                         f"got {list(potential_ks)}")
    return ks


class MixtureTeacher(Teacher):
    """Shared machinery of the GMM teachers: refits, sampling and state.

    Subclasses call :meth:`_fit` with their data matrix (task dimensions first) and define
    :meth:`_scores`, the per-component interest used to choose which Gaussian to sample.
    """

    def _init_mixtures(self) -> None:
        self.mixture: Mixture | None = None
        self._sampler: MixtureSampler | None = None

    def _fit(self, data: np.ndarray) -> None:
        self._set_mixture(fit_best_mixture(data, self.config["potential_ks"], self._rng))

    def _set_mixture(self, mixture: Mixture) -> None:
        self.mixture = mixture
        self._sampler = MixtureSampler(mixture, self._scores(mixture), self.space.ndim)

    @abstractmethod
    def _scores(self, mixture: Mixture) -> np.ndarray:
        """Interest of each component (non-negative); sampling is proportional to it."""

    def _propose(self) -> tuple[np.ndarray, dict[str, Any]]:
        if self._sampler is None or self._rng.random() < self.config["random_task_ratio"]:
            return self._rng.random(self.space.ndim), {}
        point, component = self._sampler.sample(self._rng)
        return point, {"component": component}

    def _mixture_metrics(self, prefix: str) -> dict[str, float]:
        mixture = self.mixture
        if mixture is None:
            return {f"{prefix}/components": 0.0}
        return {f"{prefix}/components": float(mixture.k),
                f"{prefix}/max_interest": float(np.max(self._scores(mixture)))}

    def _mixture_state(self) -> dict[str, Any]:
        return {"mixture": None if self.mixture is None else self.mixture.to_plain()}

    def _load_mixture_state(self, state: Mapping[str, Any]) -> None:
        self._init_mixtures()
        if state["mixture"] is not None:
            self._set_mixture(Mixture.from_plain(state["mixture"]))
