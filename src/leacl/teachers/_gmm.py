"""Gaussian mixtures for the GMM teachers: EM for many k with AIC model selection, and sampling.

The GMM teachers refit mixtures with k = 2..10 components every ``fit_rate`` episodes;
TeachMyAgent creates one ``sklearn.mixture.GaussianMixture`` per k, about 50 ms of CPU per
refit, i.e. over 300 us per episode at ``fit_rate=150``. Here the k-means initialisation
(``_kernels.py``) and the EM of every candidate (``_em.py``) run in numba, 0.4-0.9 ms per refit
(``benchmarks/results/teachers.md``). The algorithm is sklearn's full-covariance EM: k-means
initialisation, ``reg_covar`` added to each covariance, convergence when the mean
log-likelihood per sample changes by less than ``tol``. Given the same starting labels it
reproduces sklearn's fits (``tests/teachers/test_gmm.py``). All randomness comes from the
teacher's generator, so fits are deterministic.
"""

from __future__ import annotations

import math
from abc import abstractmethod
from bisect import bisect_right
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from threadpoolctl import ThreadpoolController

from leacl.teachers import _em, _kernels
from leacl.teachers.base import Teacher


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


def _kmeans_labels(x: np.ndarray, sizes: np.ndarray, rng: np.random.Generator,
                   max_iter: int) -> np.ndarray:
    """Greedy k-means++ seeding and Lloyd iterations for every ``k``; labels (models, n).

    sklearn's GaussianMixture (what TeachMyAgent calls) initialises EM from k-means labels, and
    the initialisation decides which local optimum EM reaches: with plain random seeds, AIC
    picked 9 components for three clean clusters. So this follows sklearn's KMeans: each new
    seed is the best of ``2 + log(k_max)`` candidates drawn in proportion to the squared
    distance to the seeds so far, then Lloyd steps run until the labels stop changing or
    ``max_iter`` steps (sklearn: 300; EM refines the result anyway, and the seeding is what
    matters). The random numbers are drawn here, in the order the batched numpy version drew
    them (first seeds of all models, then one (models, trials) block per further seed), and
    the numba kernel :func:`leacl.teachers._kernels.kmeans_labels` does the rest.
    """
    n = len(x)
    sizes = np.asarray(sizes, dtype=np.int64)
    n_models, k_max = len(sizes), int(sizes.max())
    trials = 2 + int(math.log(k_max))
    first = rng.integers(n, size=n_models).astype(np.int64)
    uniforms = rng.random((k_max - 1, n_models, trials))
    return _kernels.kmeans_labels(np.ascontiguousarray(x, dtype=float), sizes, first, uniforms,
                                  int(max_iter))


_BLAS: ThreadpoolController | None = None


def blas_single_thread() -> Any:
    """Context manager holding BLAS to one thread, for the teachers' periodic refits.

    The matrices are tiny (components x a few hundred points); a multithreaded BLAS spends more
    on waking and spinning threads than on arithmetic, and competes with the trainer for cores:
    on a busy 2-core machine a 250-point refit took 45 ms with OpenBLAS's default threads and
    10 ms with one. The controller (threadpoolctl, a scikit-learn dependency) is created once;
    entering the limit costs ~10 us.
    """
    global _BLAS
    if _BLAS is None:
        _BLAS = ThreadpoolController()
    return _BLAS.limit(limits=1, user_api="blas")


def fit_best_mixture(x: np.ndarray, ks: Sequence[int], rng: np.random.Generator,
                     **options: Any) -> Mixture:
    """:func:`_fit_best_mixture` under :func:`blas_single_thread`."""
    with blas_single_thread():
        return _fit_best_mixture(x, ks, rng, **options)


def _fit_best_mixture(x: np.ndarray, ks: Sequence[int], rng: np.random.Generator, *,
                      max_iter: int = 100, tol: float = 1e-3, reg_covar: float = 1e-6,
                      kmeans_iter: int = 10) -> Mixture:
    """Fit one mixture per ``k`` in ``ks`` by EM, all at once, and return the lowest-AIC one.

    Mirrors sklearn's ``GaussianMixture(covariance_type="full")`` defaults: k-means
    initialisation (at most ``kmeans_iter`` Lloyd steps), ``reg_covar`` added to each covariance,
    stop when the mean log-likelihood per sample changes by less than ``tol`` or after
    ``max_iter`` steps. The EM loop is :func:`leacl.teachers._em.em_fit`, all models in one
    packed block, each stopping at its own convergence. Fits start from
    scratch every time, as in TeachMyAgent: warm-starting from the previous fit was tried and
    made Covar-GMM cling to regions whose progress had stopped.

    :raises ValueError: when some ``k`` exceeds the number of points.
    """
    n, dim = x.shape
    sizes = np.array(ks, dtype=np.int64)
    if sizes.max() > n:
        raise ValueError(f"cannot fit k={sizes.max()} components to {n} points")
    # Centred data keep E[xx^T] - mu mu^T accurate for large returns. (x.sum / n is x.mean
    # without its Python-level wrapper, which cost ~7 us of a ~1 ms refit.)
    center = x.sum(axis=0) / n
    xc = np.ascontiguousarray(x - center, dtype=float)
    labels = np.ascontiguousarray(_kmeans_labels(xc, sizes, rng, kmeans_iter), dtype=np.int64)
    log_w, means, covs, mean_ll, ok = _em.em_fit(_em.dims_token(dim), xc, sizes, labels,
                                                 int(max_iter), float(tol), float(reg_covar))
    if not ok:
        raise np.linalg.LinAlgError("a mixture covariance is not positive definite")
    # Lowest AIC, the first on ties; Python scalars, as numpy calls on 9-element arrays cost
    # more than the arithmetic.
    best_aic, part, start = math.inf, slice(0, 0), 0
    for k, ll in zip(sizes.tolist(), mean_ll.tolist(), strict=False):
        n_params = (k - 1) + k * dim + k * dim * (dim + 1) // 2
        aic = -2.0 * n * ll + 2.0 * n_params
        if aic < best_aic or part.stop == 0:
            best_aic, part = aic, slice(start, start + k)
        start += k
    return Mixture(np.exp(log_w[part]), means[part] + center, covs[part].copy())


class MixtureSampler:
    """Draws task points from chosen components of a mixture, restricted to the task dims.

    Component choice is proportional to ``scores`` (uniform when they are all zero, as in
    TeachMyAgent's ``proportional_choice``); the Cholesky factors of the task-dimension
    marginals are computed once per fit, so a draw is a normal vector and one compiled
    ``clip(L z + mu, 0, 1)`` (:func:`_kernels.clipped_affine`, a third of the four numpy calls
    it replaced) instead of ``multivariate_normal``'s per-call decomposition.
    """

    def __init__(self, mixture: Mixture, scores: np.ndarray, task_dims: int) -> None:
        scores = np.maximum(np.asarray(scores, dtype=float), 0.0)
        if not scores.sum() > 0.0:
            scores = np.ones_like(scores)
        cumulative = np.cumsum(scores)
        # Python lists: bisect on a list and indexing a list of rows cost a fraction of
        # np.searchsorted and 2-D indexing, and give the same component and the same numbers.
        self._cumulative = cumulative.tolist()
        self._total = float(cumulative[-1])
        self._last = len(cumulative) - 1
        self._means = list(mixture.means[:, :task_dims].copy())
        marginals = mixture.covariances[:, :task_dims, :task_dims]
        self._chol = list(np.linalg.cholesky(marginals))
        self._task_dims = task_dims

    def sample(self, rng: np.random.Generator) -> tuple[np.ndarray, int]:
        """A point clipped to [0, 1]^d and the index of the component it came from."""
        component = min(bisect_right(self._cumulative, rng.random() * self._total), self._last)
        z = rng.standard_normal(self._task_dims)
        return _kernels.clipped_affine(self._chol[component], self._means[component], z), component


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
