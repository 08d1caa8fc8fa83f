"""The numpy implementation the numba GMM kernels replaced, kept as a test reference.

Batched over all candidate k (one matrix product per E- and M-step), as ``_gmm.py`` was at
commit ``153fc89``; the tests check that the kernels compute the same fits.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

_LOG_2PI = math.log(2.0 * math.pi)


def _kmeans_labels(x: np.ndarray, sizes: np.ndarray, rng: np.random.Generator,
                   max_iter: int) -> np.ndarray:
    """Greedy k-means++ seeding and Lloyd steps for all k at once (numpy, batched)."""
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
    return np.concatenate([[0], np.cumsum(sizes)[:-1]])


def _fit_best_mixture(x: np.ndarray, ks: Sequence[int], rng: np.random.Generator, *,
                      max_iter: int = 100, tol: float = 1e-3, reg_covar: float = 1e-6,
                      kmeans_iter: int = 10, kmeans=None) -> tuple[np.ndarray, ...]:
    """The batched numpy EM; returns the best (weights, means, covariances) and every mean_ll."""
    kmeans = kmeans or _kmeans_labels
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

    labels = kmeans(xc, sizes, rng, kmeans_iter)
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
    return (np.exp(final_log_w[part]), final_means[part] + center, final_covs[part].copy(),
            mean_ll)



def window_alp(units: np.ndarray, perfs: np.ndarray, m: int, fit_rate: int,
               buffer: int) -> np.ndarray:
    """ALP-GMM's nearest-neighbour ALP by one matrix product over the window (numpy)."""
    units, perfs = units[:m], perfs[:m]
    new = np.arange(m - fit_rate, m)
    sq = (units ** 2).sum(axis=1)
    dist = sq[new, None] + sq[None, :] - 2.0 * units[new] @ units.T
    earlier = np.arange(m)[None, :]
    valid = (earlier < new[:, None]) & (earlier >= new[:, None] - buffer)
    dist[~valid] = np.inf
    nearest = np.argmin(dist, axis=1)
    alp = np.abs(perfs[new] - perfs[nearest])
    alp[~valid.any(axis=1)] = 0.0
    return alp
