"""Gaussian mixtures for the GMM teachers: batched EM with AIC model selection, and sampling.

The GMM teachers refit mixtures with k = 2..10 components every ``fit_rate`` episodes;
TeachMyAgent creates one ``sklearn.mixture.GaussianMixture`` per k, about 50 ms of CPU per
refit, i.e. over 300 us per episode at ``fit_rate=150``. Here all candidates run *together*:
their components are stacked into one batch, one matrix product against precomputed features
gives every log-density, each model's responsibilities are normalised with segmented
reductions, and models leave the batch as they converge (about 3 ms per refit, see
``benchmarks/results/teachers.md``). The algorithm is sklearn's full-covariance EM: k-means
initialisation, ``reg_covar`` added to each covariance, convergence when the mean
log-likelihood per sample changes by less than ``tol``. Given the same starting labels it
reproduces sklearn's fits (``tests/teachers/test_gmm.py``). All randomness comes from the
teacher's generator, so fits are deterministic.
"""

from __future__ import annotations

import math
from abc import abstractmethod
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from threadpoolctl import ThreadpoolController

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


def _kmeans_labels(x: np.ndarray, sizes: np.ndarray, rng: np.random.Generator,
                   max_iter: int) -> np.ndarray:
    """Greedy k-means++ seeding and Lloyd iterations for every ``k`` at once; (models, n).

    sklearn's GaussianMixture (what TeachMyAgent calls) initialises EM from k-means labels, and
    the initialisation decides which local optimum EM reaches: with plain random seeds, AIC
    picked 9 components for three clean clusters. So this follows sklearn's KMeans: each new
    seed is the best of ``2 + log(k)`` candidates drawn in proportion to the squared distance
    to the seeds so far, then Lloyd steps run until the labels stop changing or ``max_iter``
    steps (sklearn: 300; EM refines the result anyway, and the seeding is what matters). All
    candidate ``k`` share one padded (models, k_max, ...) array; squared distances between
    data points are computed once, so seeding needs no per-step distance computations.
    """
    n = len(x)
    n_models, k_max = len(sizes), int(sizes.max())
    trials = 2 + int(math.log(k_max))
    sq = (x ** 2).sum(axis=1)
    pairwise = np.maximum(sq[:, None] + sq[None, :] - 2.0 * x @ x.T, 0.0)
    seeds = np.zeros((n_models, k_max), dtype=int)
    seeds[:, 0] = rng.integers(n, size=n_models)
    d2 = pairwise[seeds[:, 0]]
    rows = np.arange(n_models)
    for j in range(1, k_max):
        cumulative = np.cumsum(d2, axis=1)
        targets = rng.random((n_models, trials)) * cumulative[:, -1:]
        picks = np.minimum((cumulative[:, None, :] < targets[:, :, None]).sum(axis=2), n - 1)
        candidate_d2 = np.minimum(d2[:, None, :], pairwise[picks])
        best = candidate_d2.sum(axis=2).argmin(axis=1)
        seeds[:, j] = picks[rows, best]
        d2 = candidate_d2[rows, best]
    centers = x[seeds]
    padding = np.arange(k_max)[None, :] >= sizes[:, None]
    centers[padding] = 1e100  # padded slots of smaller models: too far away to win a point
    labels = np.full((n_models, n), -1)
    for _ in range(max_iter):
        dist = (centers ** 2).sum(axis=-1)[:, :, None] - 2.0 * centers @ x.T
        new_labels = dist.argmin(axis=1)
        if np.array_equal(new_labels, labels):
            break
        labels = new_labels
        onehot = (labels[:, None, :] == np.arange(k_max)[None, :, None]).astype(float)
        counts = onehot.sum(axis=2)
        moved = (onehot @ x) / np.maximum(counts, 1.0)[:, :, None]
        centers = np.where((counts > 0)[:, :, None], moved, centers)
    return labels


def _starts_of(sizes: np.ndarray) -> np.ndarray:
    """Offsets of consecutive segments of the given sizes."""
    return np.concatenate([[0], np.cumsum(sizes)[:-1]])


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
    ``max_iter`` steps. Work is batched: one matrix product against precomputed features
    ``[x x^T, x, 1]`` gives every component's log-density, models leave the batch as they
    converge, and responsibilities reuse the exponentials of the E-step. Fits start from
    scratch every time, as in TeachMyAgent: warm-starting from the previous fit was tried and
    made Covar-GMM cling to regions whose progress had stopped.

    :raises ValueError: when some ``k`` exceeds the number of points.
    """
    n, dim = x.shape
    sizes = np.array(ks, dtype=int)
    if sizes.max() > n:
        raise ValueError(f"cannot fit k={sizes.max()} components to {n} points")
    center = x.mean(axis=0)  # centred data keep E[xx^T] - mu mu^T accurate for large returns
    xc = x - center
    features = np.hstack([(xc[:, :, None] * xc[:, None, :]).reshape(n, dim * dim), xc,
                          np.ones((n, 1))])
    starts = _starts_of(sizes)
    seg = np.repeat(np.arange(len(sizes)), sizes)
    eye = reg_covar * np.eye(dim)

    def m_step(resp: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        sums = resp @ features
        nk = sums[:, -1] + 10.0 * np.finfo(float).eps
        mu = sums[:, dim * dim:dim * dim + dim] / nk[:, None]
        cov = sums[:, :dim * dim].reshape(-1, dim, dim) / nk[:, None, None]
        return np.log(nk / n), mu, cov - mu[:, :, None] * mu[:, None, :] + eye

    labels = _kmeans_labels(xc, sizes, rng, kmeans_iter)
    resp = np.zeros((len(seg), n))
    resp[(starts[:, None] + labels).ravel(), np.tile(np.arange(n), len(sizes))] = 1.0
    log_w, means, covs = m_step(resp)
    # Converged models leave the working arrays; their parameters are kept in these.
    final_log_w, final_means, final_covs = log_w.copy(), means.copy(), covs.copy()

    mean_ll = np.full(len(sizes), -np.inf)
    active = np.arange(len(sizes))  # models still iterating
    comps = np.arange(len(seg))  # their components, indices into the full arrays
    a_seg, a_starts = seg, starts
    for iteration in range(max_iter + 1):
        chol = np.linalg.cholesky(covs)
        precision = np.linalg.inv(covs)
        p_mu = np.einsum("cde,ce->cd", precision, means)
        const = (log_w - np.log(np.diagonal(chol, axis1=1, axis2=2)).sum(axis=1)
                 - 0.5 * (dim * _LOG_2PI + np.einsum("cd,cd->c", p_mu, means)))
        log_p = np.hstack([-0.5 * precision.reshape(-1, dim * dim), p_mu,
                           const[:, None]]) @ features.T
        # Normalise within each model, shifting each point by its overall maximum. Exponents
        # are floored at -600: exp() of numbers that underflow is ~15x slower, and terms below
        # e^-600 cannot matter next to the e^0 of a model's best component. A model whose
        # best component is that far below the overall best is renormalised by its own peak.
        shift = log_p.max(axis=0)
        dens = np.exp(np.maximum(log_p - shift, -600.0))
        total = np.add.reduceat(dens, a_starts, axis=0)
        if total.min() < 1e-250:
            shift = np.maximum.reduceat(log_p, a_starts, axis=0)[a_seg]
            dens = np.exp(np.maximum(log_p - shift, -600.0))
            total = np.add.reduceat(dens, a_starts, axis=0)
            ll = (shift[a_starts] + np.log(total)).sum(axis=1) / n
        else:
            ll = (shift + np.log(total)).sum(axis=1) / n
        done = (np.abs(ll - mean_ll[active]) < tol) | (iteration == max_iter)
        mean_ll[active] = ll
        if done.any():
            leaving = done[a_seg]
            final_log_w[comps[leaving]] = log_w[leaving]
            final_means[comps[leaving]] = means[leaving]
            final_covs[comps[leaving]] = covs[leaving]
            if done.all():
                break
            staying = ~leaving
            comps, dens, total, active = comps[staying], dens[staying], total[~done], active[~done]
            a_seg = np.repeat(np.arange(len(active)), sizes[active])
            a_starts = _starts_of(sizes[active])
        log_w, means, covs = m_step(dens / total[a_seg])

    n_params = (sizes - 1) + sizes * dim + sizes * dim * (dim + 1) // 2
    aic = -2.0 * n * mean_ll + 2.0 * n_params
    best = int(np.argmin(aic))
    part = slice(starts[best], starts[best] + sizes[best])
    return Mixture(np.exp(final_log_w[part]), final_means[part] + center,
                   final_covs[part].copy())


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
