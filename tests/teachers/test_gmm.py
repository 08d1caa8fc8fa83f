"""The batched EM behind the GMM teachers agrees with sklearn and stays finite."""

from __future__ import annotations

import numpy as np
import pytest
from sklearn.mixture import GaussianMixture

from leacl.teachers import _em, _gmm, _kernels

from . import gmm_reference


def clusters(seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    centres = ([0.2, 0.2, 0.2], [0.8, 0.5, 0.1], [0.4, 0.9, 0.7])
    return np.concatenate([rng.normal(c, 0.03, (50, 3)) for c in centres])


def sklearn_from_labels(x: np.ndarray, labels: np.ndarray, k: int) -> GaussianMixture:
    """sklearn's EM started from the same hard labels our EM starts from."""
    weights = np.bincount(labels, minlength=k) / len(labels)
    means = np.array([x[labels == i].mean(axis=0) for i in range(k)])
    covs = np.array([np.cov(x[labels == i].T, bias=True) + 1e-6 * np.eye(x.shape[1])
                     for i in range(k)])
    return GaussianMixture(k, covariance_type="full", weights_init=weights, means_init=means,
                           precisions_init=np.linalg.inv(covs)).fit(x)


@pytest.mark.parametrize("k", [2, 3, 5, 8])
def test_em_matches_sklearn_from_the_same_start(k: int, monkeypatch) -> None:
    x = clusters()
    sizes = np.arange(2, 9)
    labels = _gmm._kmeans_labels(x - x.mean(axis=0), sizes, np.random.default_rng(1), 10)
    fixed = labels[list(sizes).index(k)]
    monkeypatch.setattr(_gmm, "_kmeans_labels", lambda *args: fixed[None, :])
    ours = _gmm.fit_best_mixture(x, [k], np.random.default_rng(0))
    reference = sklearn_from_labels(x, fixed, k)
    order, ref_order = np.argsort(ours.means[:, 0]), np.argsort(reference.means_[:, 0])
    np.testing.assert_allclose(ours.means[order], reference.means_[ref_order], atol=2e-3)
    np.testing.assert_allclose(ours.weights[order], reference.weights_[ref_order], atol=2e-3)


def test_batched_candidates_equal_separate_fits(monkeypatch) -> None:
    """Fitting k = 2..6 together gives each k the result it gets alone."""
    x = clusters(1)
    sizes = np.arange(2, 7)
    labels = _gmm._kmeans_labels(x - x.mean(axis=0), sizes, np.random.default_rng(2), 10)
    by_k = {int(k): labels[i] for i, k in enumerate(sizes)}
    monkeypatch.setattr(_gmm, "_kmeans_labels",
                        lambda x, ks, rng, it: np.array([by_k[int(k)] for k in ks]))
    alone = {k: _gmm.fit_best_mixture(x, [k], np.random.default_rng(0)) for k in by_k}
    best = _gmm.fit_best_mixture(x, list(by_k), np.random.default_rng(0))
    np.testing.assert_allclose(best.means, alone[best.k].means)
    np.testing.assert_allclose(best.covariances, alone[best.k].covariances)


def test_three_clean_clusters_are_found() -> None:
    x = clusters()
    mixture = _gmm.fit_best_mixture(x, [3], np.random.default_rng(0))
    found = np.sort(mixture.means[:, 0])
    np.testing.assert_allclose(found, [0.2, 0.4, 0.8], atol=0.02)


def test_far_apart_data_stay_finite() -> None:
    """Components thousands of standard deviations apart underflow exp(); results stay finite."""
    rng = np.random.default_rng(0)
    x = np.concatenate([rng.normal(0.0, 1e-3, (60, 2)), rng.normal(1e3, 1e-3, (60, 2))])
    mixture = _gmm.fit_best_mixture(x, range(2, 6), rng)
    assert np.all(np.isfinite(mixture.means)) and np.all(np.isfinite(mixture.covariances))
    assert mixture.weights.sum() == pytest.approx(1.0)


def test_sampler_is_proportional_to_scores() -> None:
    mixture = _gmm.Mixture(np.array([0.5, 0.5]), np.array([[0.2, 0.0], [0.8, 0.0]]),
                           np.array([np.eye(2) * 1e-4] * 2))
    rng = np.random.default_rng(0)
    sampler = _gmm.MixtureSampler(mixture, np.array([3.0, 1.0]), task_dims=1)
    picks = [sampler.sample(rng)[1] for _ in range(4000)]
    assert np.mean(np.array(picks) == 0) == pytest.approx(0.75, abs=0.03)
    flat = _gmm.MixtureSampler(mixture, np.array([0.0, -1.0]), task_dims=1)
    picks = [flat.sample(rng)[1] for _ in range(4000)]
    assert np.mean(np.array(picks) == 0) == pytest.approx(0.5, abs=0.03)
    point, _ = flat.sample(rng)
    assert point.shape == (1,)


def test_too_many_components_is_an_error() -> None:
    with pytest.raises(ValueError, match="cannot fit k=20"):
        _gmm.fit_best_mixture(np.zeros((10, 2)), [2, 20], np.random.default_rng(0))


# ---------------------------------------------------------------- numba kernels vs numpy reference

def _alp_window_data(seed: int = 0) -> np.ndarray:
    """(task, ALP) points like ALP-GMM's: four unit dims and an ALP column of mostly 0 and 1."""
    rng = np.random.default_rng(seed)
    x = np.column_stack([rng.random((150, 4)), (rng.random(150) < 0.3).astype(float)])
    return x


@pytest.mark.parametrize("make_x", [clusters, lambda: clusters(1), _alp_window_data])
def test_kmeans_kernel_matches_the_numpy_reference(make_x) -> None:
    x = make_x()
    xc = x - x.mean(axis=0)
    sizes = np.arange(2, 11)
    ours = _gmm._kmeans_labels(xc, sizes, np.random.default_rng(5), 10)
    rng = np.random.default_rng(5)
    theirs = gmm_reference._kmeans_labels(xc, sizes, rng, 10)
    np.testing.assert_array_equal(ours, theirs)


@pytest.mark.parametrize("make_x", [clusters, lambda: clusters(1), _alp_window_data])
def test_em_kernel_matches_the_numpy_reference(make_x, monkeypatch) -> None:
    """Same starting labels: the same fit for every k, to rounding."""
    x = make_x()
    sizes = np.arange(2, 11)
    labels = _gmm._kmeans_labels(x - x.mean(axis=0), sizes, np.random.default_rng(3), 10)
    for i, k in enumerate(sizes):
        monkeypatch.setattr(_gmm, "_kmeans_labels", lambda *args, i=i: labels[i:i + 1])
        ours = _gmm.fit_best_mixture(x, [int(k)], None)
        weights, means, covs, mean_ll = gmm_reference._fit_best_mixture(
            x, [int(k)], None, kmeans=lambda *args, i=i: labels[i:i + 1])
        np.testing.assert_allclose(ours.weights, weights, rtol=0, atol=1e-9)
        np.testing.assert_allclose(ours.means, means, rtol=0, atol=1e-9)
        np.testing.assert_allclose(ours.covariances, covs, rtol=0, atol=1e-9)


@pytest.mark.parametrize("make_x", [clusters, _alp_window_data])
def test_whole_refit_matches_the_numpy_reference(make_x) -> None:
    x = make_x()
    rng_ours, rng_theirs = np.random.default_rng(11), np.random.default_rng(11)
    ours = _gmm.fit_best_mixture(x, range(2, 11), rng_ours)
    weights, means, covs, _ = gmm_reference._fit_best_mixture(x, range(2, 11), rng_theirs)
    assert ours.k == len(weights)
    np.testing.assert_allclose(ours.means, means, rtol=0, atol=1e-9)
    np.testing.assert_allclose(ours.covariances, covs, rtol=0, atol=1e-9)
    assert rng_ours.bit_generator.state == rng_theirs.bit_generator.state


def test_vectorised_exp_is_within_one_ulp_of_libm() -> None:
    # A fit first: numba compiles a kernel's callees with the caller's fastmath flags, which
    # once turned the exp's rounding trick into garbage depending on which kernel ran first.
    _gmm.fit_best_mixture(clusters(), [2, 3], np.random.default_rng(0))
    rng = np.random.default_rng(0)
    v = -np.concatenate([rng.random(20000) * 700, rng.random(20000), [0.0, 600.0, 5e-324,
                                                                      np.log(2) / 2]])
    v = v.reshape(2, -1)
    out = np.empty_like(v)
    totals = np.empty(v.shape[1])
    _em._exp_floored(v.copy(), np.zeros(v.shape[1]), out, out.view(np.int64), totals)
    expected = np.exp(np.maximum(v, -600.0))
    assert np.max(np.abs(out - expected) / np.spacing(expected)) <= 1.0
    np.testing.assert_allclose(totals, out.sum(axis=0), rtol=1e-15)


def test_alp_kernel_matches_the_numpy_reference() -> None:
    rng = np.random.default_rng(0)
    units, perfs = rng.random((650, 4)), (rng.random(650) < 0.5).astype(float)
    for m in (150, 400, 650):
        np.testing.assert_array_equal(_kernels.window_alp(units, perfs, m, 150, 500),
                                      gmm_reference.window_alp(units, perfs, m, 150, 500))
