"""numba EM for the GMM teachers: full-covariance mixtures for every candidate k, one refit.

A refit runs EM for k = 2..10 on ~150 points; Covar-GMM needs ~30 EM steps per model. Per
step and component the work is a Cholesky factorisation and precision of a d x d covariance
(d = task dims + 1 or 2) and two passes over the data. Two choices make that cheap:

* **The data passes are matrix products.** With ``F`` the feature rows of every point (the
  products ``x_a x_b`` for ``a <= b``, the coordinates ``x_a``, and a 1), the log-densities
  of all components are ``W F`` (``W`` holding ``-P_aa / 2``, ``-P_ab``, ``P mu`` and the
  normalising constant of each precision ``P``) and the M-step's weighted sums, the
  responsibility totals ``n_k`` among them, are ``R F^T`` for the responsibilities ``R``: two
  BLAS calls per EM step, where per-component loops reached about a third of the core's
  multiply-add rate.
* **The per-component algebra is compiled for the data dimension.** Every kernel takes
  ``dims``, a tuple of length d (:func:`dims_token`), so d is a compile-time constant for
  numba (one specialisation per d, cached on disk) and the triangular loops unroll; at run
  time they cost about 40 % of the generic version.

The formulas are those of sklearn's ``GaussianMixture(covariance_type="full")``: ``reg_covar``
on the diagonal, weights ``n_k / n``, and a model stops at the first E-step whose mean
log-likelihood per sample moved by less than ``tol``. Fits agree with sklearn's from the same
starting labels and with the numpy reference in ``tests/teachers/gmm_reference.py`` to
rounding (``tests/teachers/test_gmm.py``).
"""

from __future__ import annotations

import math

import numba
import numpy as np

_FAST = {"reassoc", "contract", "nsz"}  # no nnan/ninf: infinities are meaningful here
_LOG_2PI = math.log(2.0 * math.pi)
_EPS10 = 10.0 * np.finfo(float).eps
_LN2_HI = 6.93147180369123816490e-01  # 32 trailing zero bits: k * _LN2_HI is exact
_LN2_LO = 1.90821492927058770002e-10
_INV_LN2 = 1.44269504088896338700e+00
_SHIFTER = 6755399441055744.0  # 1.5 * 2^52: adding it rounds to an integer
_SHIFTER_BITS = int(np.array([_SHIFTER]).view(np.int64)[0])


def dims_token(d: int) -> tuple[int, ...]:
    """A tuple of length ``d``: passed as a kernel's ``dims`` argument it makes the data
    dimension a compile-time constant (numba specialises on the tuple's type, one cached
    compilation per ``d``), so small per-dimension loops unroll."""
    return (0,) * int(d)


@numba.njit(cache=True, fastmath={"contract"})  # no reassociation: it would undo the rounding
def _exp_floored(src: np.ndarray, shift: np.ndarray, out: np.ndarray, bits: np.ndarray,
                 totals: np.ndarray) -> None:
    """``out[c, i] = exp(max(src[c, i] - shift[i], -600))`` and ``totals[i] = sum_c out[c, i]``
    (``src`` is overwritten): the E-step's relative densities and their sums, in four passes.

    libm's ``exp`` is a scalar call (~18 ns here); this vectorises (~1 ns): ``k = round(x /
    ln 2)`` by the 1.5 * 2^52 shifter, Cody-Waite reduction to ``|r| <= ln(2) / 2``, a
    degree-13 Taylor polynomial (within 1 ulp of libm on [-600, 0], tested), and the scale
    ``2^k`` assembled from exponent bits in ``bits``, an int64 view of ``out``. The floor at
    -600 keeps every result a normal number. Contracting to fused multiply-adds keeps all of
    that: the shifter sum still rounds to the nearest integer and ``k * ln2_hi`` is exact.
    """
    k_rows, n = src.shape
    for c in range(k_rows):
        for i in range(n):
            x = max(src[c, i] - shift[i], -600.0)
            shifted = x * _INV_LN2 + _SHIFTER
            k = shifted - _SHIFTER
            out[c, i] = shifted  # its low mantissa bits hold k
            r = (x - k * _LN2_HI) - k * _LN2_LO
            p = 1.0 / 6227020800.0
            p = p * r + 1.0 / 479001600.0
            p = p * r + 1.0 / 39916800.0
            p = p * r + 1.0 / 3628800.0
            p = p * r + 1.0 / 362880.0
            p = p * r + 1.0 / 40320.0
            p = p * r + 1.0 / 5040.0
            p = p * r + 1.0 / 720.0
            p = p * r + 1.0 / 120.0
            p = p * r + 1.0 / 24.0
            p = p * r + 1.0 / 6.0
            p = p * r + 0.5
            p = p * r + 1.0
            src[c, i] = p * r + 1.0
    for c in range(k_rows):
        for i in range(n):
            bits[c, i] = (bits[c, i] - _SHIFTER_BITS + 1023) << 52
    for i in range(n):
        totals[i] = 0.0
    for c in range(k_rows):
        for i in range(n):
            value = src[c, i] * out[c, i]
            out[c, i] = value
            totals[i] += value


@numba.njit(cache=True)
def _features(dims: tuple[int, ...], xc: np.ndarray) -> np.ndarray:
    """Feature rows (n_features, n): ``x_a x_b`` for ``a <= b`` in row-major order, then
    ``x_a``, then ones."""
    d = len(dims)
    n = xc.shape[0]
    n_pairs = d * (d + 1) // 2
    features = np.empty((n_pairs + d + 1, n))
    p = 0
    for a in range(d):
        for b in range(a, d):
            for i in range(n):
                features[p, i] = xc[i, a] * xc[i, b]
            p += 1
    for a in range(d):
        for i in range(n):
            features[n_pairs + a, i] = xc[i, a]
    for i in range(n):
        features[n_pairs + d, i] = 1.0
    return features


@numba.njit(cache=True, fastmath=_FAST)
def _density_weights(dims: tuple[int, ...], log_w: np.ndarray, means: np.ndarray,
                     covs: np.ndarray, weights: np.ndarray, chol: np.ndarray, inv: np.ndarray,
                     precision: np.ndarray) -> bool:
    """Row ``c`` of ``weights`` such that ``weights[c] . f(x)`` is ``log(w_c N(x | mu_c, S_c))``
    for the feature vector ``f(x)`` of :func:`_features`; False if some ``S_c`` is not
    positive definite.

    ``P = S^-1 = L^-T L^-1`` from the Cholesky factor ``L``; ``log det S`` from ``L``'s
    diagonal. ``chol``, ``inv`` (holding ``L^-1`` transposed, so inner loops run along rows) and
    ``precision`` are d x d scratch.
    """
    d = len(dims)
    for c in range(log_w.shape[0]):
        det = 1.0
        for a in range(d):
            for b in range(a + 1):
                s = covs[c, a, b]
                for q in range(b):
                    s -= chol[a, q] * chol[b, q]
                if a == b:
                    if not s > 0.0:
                        return False
                    root = math.sqrt(s)
                    chol[a, a] = root
                    inv[a, a] = 1.0 / root
                    det *= root
                else:
                    chol[a, b] = s * inv[b, b]
        for b in range(d):  # inv[b, a] = (L^-1)[a, b]
            for a in range(b + 1, d):
                s = 0.0
                for q in range(b, a):
                    s -= chol[a, q] * inv[b, q]
                inv[b, a] = s * inv[a, a]
        for a in range(d):  # P[a, b] = sum over q >= max(a, b) of L^-1[q, a] L^-1[q, b]
            for b in range(a, d):
                s = 0.0
                for q in range(b, d):
                    s += inv[a, q] * inv[b, q]
                precision[a, b] = s
                precision[b, a] = s
        row = weights[c]
        p = 0
        for a in range(d):
            for b in range(a, d):
                row[p] = -0.5 * precision[a, a] if a == b else -precision[a, b]
                p += 1
        mu_p_mu = 0.0
        for a in range(d):
            p_mu = 0.0
            for b in range(d):
                p_mu += precision[a, b] * means[c, b]
            row[p + a] = p_mu
            mu_p_mu += p_mu * means[c, a]
        # one log for the determinant: the diagonal is >= sqrt(reg_covar), no underflow
        row[p + d] = log_w[c] - math.log(det) - 0.5 * (d * _LOG_2PI + mu_p_mu)
    return True


@numba.njit(cache=True, fastmath=_FAST)
def _peaks(log_p: np.ndarray, peak: np.ndarray) -> None:
    """``peak[i]`` = the maximum over components of point ``i``: the shift that makes every
    point's largest relative density exactly 1."""
    k, n = log_p.shape
    for i in range(n):
        peak[i] = log_p[0, i]
    for c in range(1, k):
        for i in range(n):
            peak[i] = max(peak[i], log_p[c, i])


@numba.njit(cache=True, fastmath=_FAST)
def _normalise(resp: np.ndarray, peak: np.ndarray, totals: np.ndarray) -> float:
    """Turn ``resp`` (densities relative to ``peak``, summing to ``totals``) into
    responsibilities; returns the mean log-likelihood per sample.

    ``sum_i log(total_i)`` is taken as logs of products of up to ``chunk`` totals: each total
    lies in [1, k] (the peak component contributes exactly 1), so such a product stays finite,
    and one log replaces ``chunk`` scalar libm calls.
    """
    k, n = resp.shape
    ll = 0.0
    for i in range(n):
        ll += peak[i]
    chunk = max(1, int(690.0 / math.log(k + 1.0)))
    for start in range(0, n, chunk):
        part = totals[start:min(start + chunk, n)]  # indexed from 0: the loop vectorises
        product = 1.0
        for i in range(part.shape[0]):
            product *= part[i]
        ll += math.log(product)
    for i in range(n):
        totals[i] = 1.0 / totals[i]
    for c in range(k):
        for i in range(n):
            resp[c, i] *= totals[i]
    return ll / n


@numba.njit(cache=True, fastmath=_FAST)
def _moments(dims: tuple[int, ...], sums: np.ndarray, n: int, reg_covar: float,
             log_w: np.ndarray, means: np.ndarray, covs: np.ndarray) -> None:
    """Weights, means and ``E[x x^T] - mu mu^T + reg`` from the responsibility-weighted
    feature sums (their last column, the sum of the ones feature, is ``n_k``)."""
    d = len(dims)
    n_pairs = d * (d + 1) // 2
    for c in range(sums.shape[0]):
        total = sums[c, n_pairs + d] + _EPS10
        for a in range(d):
            means[c, a] = sums[c, n_pairs + a] / total
        p = 0
        for a in range(d):
            for b in range(a, d):
                value = sums[c, p] / total - means[c, a] * means[c, b]
                if a == b:
                    value += reg_covar
                covs[c, a, b] = value
                covs[c, b, a] = value
                p += 1
        log_w[c] = math.log(total / n)


@numba.njit(cache=True)
def em_fit(dims: tuple[int, ...], xc: np.ndarray, sizes: np.ndarray, labels: np.ndarray,
           max_iter: int, tol: float, reg_covar: float
           ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, bool]:
    """EM from hard initial labels for each model; components stacked model after model.

    ``xc`` is centred data (n, d) with ``len(dims) == d``. Returns log-weights, means,
    covariances, each model's final mean log-likelihood per sample, and False if some
    covariance lost positive definiteness. A model stops at the first E-step whose
    log-likelihood moved by less than ``tol`` (its parameters are those of that E-step), or
    after ``max_iter`` M-steps.

    All models still running share each step's two matrix products: their components are
    rows of one packed block (model after model), and a model that stops leaves the block.
    One product over all rows costs 15-40 % less than one per model (small row counts waste
    BLAS's register tiles); each model's arithmetic is the same as fitting it alone. Not
    ``fastmath`` itself: numba compiles a function's callees with its flags, and reassociation
    would break :func:`_exp_floored`.
    """
    d = len(dims)
    n = xc.shape[0]
    n_models = sizes.shape[0]
    features = _features(dims, xc)
    features_t = np.ascontiguousarray(features.T)
    n_features = features.shape[0]
    first = np.empty(n_models, dtype=np.int64)  # each model's first component
    total_k = 0
    for m in range(n_models):
        first[m] = total_k
        total_k += sizes[m]
    out_log_w = np.empty(total_k)
    out_means = np.empty((total_k, d))
    out_covs = np.empty((total_k, d, d))
    mean_ll = np.empty(n_models)
    previous = np.full(n_models, -np.inf)
    chol, inv, precision = np.zeros((d, d)), np.zeros((d, d)), np.zeros((d, d))
    # Packed block: rows of the running models, in model order.
    weights = np.empty((total_k, n_features))
    log_p = np.empty((total_k, n))
    resp = np.zeros((total_k, n))
    bits = resp.view(np.int64)
    sums = np.empty((total_k, n_features))
    peak, totals = np.empty(n), np.empty(n)
    running = np.arange(n_models)
    n_running = n_models
    for m in range(n_models):
        for i in range(n):
            resp[first[m] + labels[m, i], i] = 1.0
    rows = total_k
    for iteration in range(max_iter + 1):
        np.dot(resp[:rows], features_t, sums[:rows])  # the M-step's sums, n_k among them
        row = 0
        for r in range(n_running):
            m = running[r]
            k = sizes[m]
            g = first[m]
            _moments(dims, sums[row:row + k], n, reg_covar, out_log_w[g:g + k],
                     out_means[g:g + k], out_covs[g:g + k])
            if not _density_weights(dims, out_log_w[g:g + k], out_means[g:g + k],
                                    out_covs[g:g + k], weights[row:row + k], chol, inv,
                                    precision):
                return out_log_w, out_means, out_covs, mean_ll, False
            row += k
        np.dot(weights[:rows], features, log_p[:rows])
        row = 0
        kept = 0
        kept_rows = 0
        for r in range(n_running):
            m = running[r]
            k = sizes[m]
            block = log_p[row:row + k]
            _peaks(block, peak)
            _exp_floored(block, peak, resp[row:row + k], bits[row:row + k], totals)
            ll = _normalise(resp[row:row + k], peak, totals)
            if abs(ll - previous[m]) < tol or iteration == max_iter:
                mean_ll[m] = ll  # done: its parameters are those of this E-step
            else:
                previous[m] = ll
                if kept_rows != row:  # close the gap left by models that stopped
                    resp[kept_rows:kept_rows + k] = resp[row:row + k]
                running[kept] = m
                kept += 1
                kept_rows += k
            row += k
        n_running = kept
        rows = kept_rows
        if n_running == 0:
            break
    return out_log_w, out_means, out_covs, mean_ll, True
