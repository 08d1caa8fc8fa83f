"""numba kernels behind the GMM teachers' refits: k-means seeding, EM, ALP nearest neighbours.

They compute what the batched numpy code they replaced computed (same formulas, same order of
random draws, same tie-breaking: the first minimum wins), one candidate model at a time, so a
refit costs a few hundred microseconds instead of milliseconds of numpy call overhead. Random
numbers are drawn by the caller from the teacher's generator and passed in, so the kernels are
pure functions. Floating-point sums may round differently from BLAS (last-bit differences);
``tests/teachers/test_gmm.py`` checks the fits against sklearn and a numpy reference.

Loops over data points are innermost and written so that LLVM can vectorise them; ``_FAST``
allows reassociating the sums for that (no ``nnan``/``ninf``: infinities are meaningful here).
"""

from __future__ import annotations

import math

import numba
import numpy as np

_FAST = {"reassoc", "contract", "nsz"}
_LOG_2PI = math.log(2.0 * math.pi)
_EPS10 = 10.0 * np.finfo(float).eps
_LN2_HI = 6.93147180369123816490e-01
_LN2_LO = 1.90821492927058770002e-10
_INV_LN2 = 1.44269504088896338700e+00
_SHIFTER = 6755399441055744.0  # 1.5 * 2^52: adding it rounds to an integer
_SHIFTER_BITS = int(np.array([_SHIFTER]).view(np.int64)[0])


@numba.njit(cache=True)
def _pairwise_sq(x: np.ndarray) -> np.ndarray:
    """``max(|x_i|^2 + |x_j|^2 - 2 x_i.x_j, 0)`` for all pairs of rows."""
    n, d = x.shape
    sq = np.zeros(n)
    for i in range(n):
        for a in range(d):
            sq[i] += x[i, a] * x[i, a]
    out = np.empty((n, n))
    for i in range(n):
        for j in range(n):
            dot = 0.0
            for a in range(d):
                dot += x[i, a] * x[j, a]
            out[i, j] = max(sq[i] + sq[j] - 2.0 * dot, 0.0)
    return out


@numba.njit(cache=True)
def kmeans_labels(x: np.ndarray, sizes: np.ndarray, first: np.ndarray, uniforms: np.ndarray,
                  max_iter: int) -> np.ndarray:
    """Greedy k-means++ seeding and Lloyd steps for each model; labels (models, n).

    ``first[m]`` is model ``m``'s first seed; ``uniforms[j - 1, m, t]`` is the uniform number
    behind candidate ``t`` for its seed ``j``. Each new seed is the candidate whose seeding
    leaves the smallest total squared distance; Lloyd steps stop when the labels repeat.
    """
    n, d = x.shape
    n_models = sizes.shape[0]
    trials = uniforms.shape[2]
    pairwise = _pairwise_sq(x)
    labels_out = np.empty((n_models, n), dtype=np.int64)
    cumulative = np.empty(n)
    candidate = np.empty(n)
    for m in range(n_models):
        k = sizes[m]
        seeds = np.empty(k, dtype=np.int64)
        seeds[0] = first[m]
        d2 = pairwise[first[m]].copy()
        best_d2 = np.empty(n)
        for j in range(1, k):
            total = 0.0
            for i in range(n):
                total += d2[i]
                cumulative[i] = total
            best_potential = np.inf
            best_pick = 0
            for t in range(trials):
                target = uniforms[j - 1, m, t] * total
                pick = min(np.searchsorted(cumulative, target, side="left"), n - 1)
                potential = 0.0
                row = pairwise[pick]
                for i in range(n):
                    candidate[i] = min(d2[i], row[i])
                    potential += candidate[i]
                if potential < best_potential:
                    best_potential = potential
                    best_pick = pick
                    best_d2[:] = candidate
            seeds[j] = best_pick
            d2[:] = best_d2
        centers = np.empty((k, d))
        for c in range(k):
            centers[c] = x[seeds[c]]
        labels = np.full(n, -1, dtype=np.int64)
        new = np.empty(n, dtype=np.int64)
        csq = np.empty(k)
        for _ in range(max_iter):
            for c in range(k):
                s = 0.0
                for a in range(d):
                    s += centers[c, a] * centers[c, a]
                csq[c] = s
            changed = False
            for i in range(n):
                best, arg = np.inf, 0
                for c in range(k):
                    dot = 0.0
                    for a in range(d):
                        dot += centers[c, a] * x[i, a]
                    dist = csq[c] - 2.0 * dot
                    if dist < best:
                        best, arg = dist, c
                new[i] = arg
                changed |= arg != labels[i]
            if not changed:
                break
            labels[:] = new
            sums = np.zeros((k, d))
            counts = np.zeros(k)
            for i in range(n):
                counts[labels[i]] += 1.0
                for a in range(d):
                    sums[labels[i], a] += x[i, a]
            for c in range(k):
                if counts[c] > 0:
                    for a in range(d):
                        centers[c, a] = sums[c, a] / counts[c]
        labels_out[m] = labels
    return labels_out


@numba.njit(cache=True)  # no fastmath: reassociation would undo the Cody-Waite split
def _exp_floored(src: np.ndarray, out: np.ndarray, bits: np.ndarray) -> None:
    """``out = exp(max(src, -600))`` for ``src <= 0``; ``src`` is overwritten.

    libm's ``exp`` is a scalar call (~18 ns here); this vectorises (~2 ns): ``k = round(x /
    ln 2)`` by the 1.5 * 2^52 shifter, Cody-Waite reduction to ``|r| <= ln(2) / 2``, a
    degree-13 Taylor polynomial (within 1 ulp of libm on [-600, 0], tested), and the scale
    ``2^k`` assembled from exponent bits in ``bits``, an int64 view of ``out``. The floor at
    -600 keeps every result a normal number.
    """
    k_rows, n = src.shape
    for c in range(k_rows):
        for i in range(n):
            x = max(src[c, i], -600.0)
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
    for c in range(k_rows):
        for i in range(n):
            out[c, i] = src[c, i] * out[c, i]


@numba.njit(cache=True, fastmath=_FAST)
def _m_step(xt: np.ndarray, products: np.ndarray, pairs: np.ndarray, resp: np.ndarray,
            reg_covar: float, log_w: np.ndarray, means: np.ndarray, covs: np.ndarray) -> None:
    d, n = xt.shape
    k = resp.shape[0]
    n_pairs = pairs.shape[0]
    for c in range(k):
        r = resp[c]
        nk = 0.0
        for i in range(n):
            nk += r[i]
        nk += _EPS10
        for a in range(d):
            s = 0.0
            row = xt[a]
            for i in range(n):
                s += r[i] * row[i]
            means[c, a] = s / nk
        for p in range(n_pairs):
            s = 0.0
            row = products[p]
            for i in range(n):
                s += r[i] * row[i]
            a, b = pairs[p, 0], pairs[p, 1]
            value = s / nk - means[c, a] * means[c, b]
            if a == b:
                value += reg_covar
            covs[c, a, b] = value
            covs[c, b, a] = value
        log_w[c] = math.log(nk / n)


@numba.njit(cache=True, fastmath=_FAST)
def _log_densities(xt: np.ndarray, log_w: np.ndarray, means: np.ndarray, covs: np.ndarray,
                   log_p: np.ndarray, peak: np.ndarray) -> bool:
    """``log_p[c, i] = log(w_c N(x_i | c)) - peak[i]``, ``peak[i]`` the maximum over ``c``;
    False if a covariance is not positive definite."""
    d, n = xt.shape
    k = log_w.shape[0]
    chol = np.zeros((d, d))
    y = np.empty((d, n))
    tmp = np.empty(n)
    for c in range(k):
        # Cholesky factor of this component's covariance.
        for a in range(d):
            for b in range(a + 1):
                s = covs[c, a, b]
                for q in range(b):
                    s -= chol[a, q] * chol[b, q]
                if a == b:
                    if not s > 0.0:
                        return False
                    chol[a, a] = math.sqrt(s)
                else:
                    chol[a, b] = s / chol[b, b]
        half_log_det = 0.0
        for a in range(d):
            half_log_det += math.log(chol[a, a])
        const = log_w[c] - half_log_det - 0.5 * d * _LOG_2PI
        row = log_p[c]
        for i in range(n):
            row[i] = 0.0
        for a in range(d):  # forward substitution, all points at once
            mu = means[c, a]
            xa = xt[a]
            for i in range(n):
                tmp[i] = xa[i] - mu
            for b in range(a):
                lab = chol[a, b]
                yb = y[b]
                for i in range(n):
                    tmp[i] -= lab * yb[i]
            inv = 1.0 / chol[a, a]
            ya = y[a]
            for i in range(n):
                ya[i] = tmp[i] * inv
                row[i] += ya[i] * ya[i]
        for i in range(n):
            row[i] = const - 0.5 * row[i]
    peak[:] = -np.inf
    for c in range(k):
        row = log_p[c]
        for i in range(n):
            peak[i] = max(peak[i], row[i])
    for c in range(k):
        for i in range(n):
            log_p[c, i] -= peak[i]
    return True


@numba.njit(cache=True, fastmath=_FAST)
def _normalise(resp: np.ndarray, peak: np.ndarray) -> float:
    """Turn ``resp`` (densities relative to ``peak``) into responsibilities; returns the mean
    log-likelihood per sample."""
    k, n = resp.shape
    total = np.zeros(n)
    for c in range(k):
        for i in range(n):
            total[i] += resp[c, i]
    ll = 0.0
    for i in range(n):
        ll += peak[i] + math.log(total[i])
        total[i] = 1.0 / total[i]
    for c in range(k):
        for i in range(n):
            resp[c, i] *= total[i]
    return ll / n


@numba.njit(cache=True)
def _e_step(xt: np.ndarray, log_w: np.ndarray, means: np.ndarray, covs: np.ndarray,
            resp: np.ndarray, bits: np.ndarray, log_p: np.ndarray,
            peak: np.ndarray) -> tuple[float, bool]:
    """Responsibilities into ``resp`` and the mean log-likelihood; False if a covariance is not
    positive definite.

    Not ``fastmath`` itself: numba compiles the callees of a fastmath function with its flags,
    and reassociation would turn :func:`_exp_floored`'s rounding trick into garbage.
    """
    if not _log_densities(xt, log_w, means, covs, log_p, peak):
        return 0.0, False
    _exp_floored(log_p, resp, bits)
    return _normalise(resp, peak), True


@numba.njit(cache=True)
def em_fit(xc: np.ndarray, sizes: np.ndarray, labels: np.ndarray, max_iter: int, tol: float,
           reg_covar: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, bool]:
    """EM from hard initial labels for each model; components stacked model after model.

    Returns log-weights, means, covariances, each model's final mean log-likelihood per
    sample, and False if some covariance lost positive definiteness. A model stops at the first
    E-step whose log-likelihood moved by less than ``tol`` (its parameters are those of that
    E-step), or after ``max_iter`` M-steps.
    """
    n, d = xc.shape
    xt = np.ascontiguousarray(xc.T)
    n_pairs = d * (d + 1) // 2
    pairs = np.empty((n_pairs, 2), dtype=np.int64)
    products = np.empty((n_pairs, n))
    p = 0
    for a in range(d):
        for b in range(a, d):
            pairs[p, 0], pairs[p, 1] = a, b
            for i in range(n):
                products[p, i] = xc[i, a] * xc[i, b]
            p += 1
    total_k = 0
    k_max = 0
    for m in range(sizes.shape[0]):
        total_k += sizes[m]
        k_max = max(k_max, sizes[m])
    out_log_w = np.empty(total_k)
    out_means = np.empty((total_k, d))
    out_covs = np.empty((total_k, d, d))
    mean_ll = np.empty(sizes.shape[0])
    work = np.empty((k_max, n))
    peak = np.empty(n)
    resp_all = np.empty((k_max, n))
    bits_all = resp_all.view(np.int64)
    start = 0
    for m in range(sizes.shape[0]):
        k = sizes[m]
        resp, bits, log_p = resp_all[:k], bits_all[:k], work[:k]
        resp[:] = 0.0
        for i in range(n):
            resp[labels[m, i], i] = 1.0
        log_w = out_log_w[start:start + k]
        means = out_means[start:start + k]
        covs = out_covs[start:start + k]
        _m_step(xt, products, pairs, resp, reg_covar, log_w, means, covs)
        previous = -np.inf
        for iteration in range(max_iter + 1):
            ll, ok = _e_step(xt, log_w, means, covs, resp, bits, log_p, peak)
            if not ok:
                return out_log_w, out_means, out_covs, mean_ll, False
            if abs(ll - previous) < tol or iteration == max_iter:
                break
            previous = ll
            _m_step(xt, products, pairs, resp, reg_covar, log_w, means, covs)
        mean_ll[m] = ll
        start += k
    return out_log_w, out_means, out_covs, mean_ll, True


@numba.njit(cache=True)
def window_alp(units: np.ndarray, perfs: np.ndarray, m: int, fit_rate: int,
               buffer: int) -> np.ndarray:
    """ALP of rows ``m - fit_rate .. m - 1`` against their nearest predecessor among the
    ``buffer`` rows before each (distance ``|u|^2 + |v|^2 - 2 u.v``, first minimum wins)."""
    d = units.shape[1]
    sq = np.zeros(m)
    for i in range(m):
        for a in range(d):
            sq[i] += units[i, a] * units[i, a]
    alp = np.zeros(fit_rate)
    for j in range(fit_rate):
        row = m - fit_rate + j
        best, arg = np.inf, -1
        for e in range(max(0, row - buffer), row):
            dot = 0.0
            for a in range(d):
                dot += units[row, a] * units[e, a]
            dist = sq[row] + sq[e] - 2.0 * dot
            if dist < best:
                best, arg = dist, e
        if arg >= 0:
            alp[j] = abs(perfs[row] - perfs[arg])
    return alp


@numba.njit(cache=True)
def running_sum(values: np.ndarray, out: np.ndarray, start: int) -> float:
    """``out[i] = out[i - 1] + values[i]`` from ``i = start`` on (``np.cumsum``'s sequential
    order, so the sums are bitwise those of a full ``cumsum``); returns the last one."""
    n = values.shape[0]
    acc = out[start - 1] if start > 0 else 0.0
    for i in range(start, n):
        acc = acc + values[i] if i > 0 else values[0]
        out[i] = acc
    return out[n - 1]


@numba.njit(cache=True)
def search_right(sorted_values: np.ndarray, value: float) -> int:
    """``np.searchsorted(sorted_values, value, side="right")``."""
    return np.searchsorted(sorted_values, value, side="right")


@numba.njit(cache=True)
def subset_alps(members: np.ndarray, perfs: np.ndarray, window: int) -> np.ndarray:
    """RIAC's ALP of each subset ``members[s]`` (a boolean mask over results in arrival
    order): ``|mean(older half) - mean(newer half)|`` of its last ``window`` members, 0 for
    subsets of at most 2 results. The older half's sum is the recent sum minus the newer one,
    as in the matrix-product version this replaced."""
    n_sets, n = members.shape
    out = np.zeros(n_sets)
    for s in range(n_sets):
        count = 0
        for i in range(n):
            count += members[s, i]
        if count <= 2:
            continue
        width = min(count, window)
        half = width // 2
        newer_sum, recent_sum = 0.0, 0.0
        rank = count  # members counted from the newest: rank 1 is the newest
        for i in range(n):
            if members[s, i]:
                if rank <= width:
                    recent_sum += perfs[i]
                    if rank <= half:
                        newer_sum += perfs[i]
                rank -= 1
        out[s] = abs((recent_sum - newer_sum) / (width - half) - newer_sum / half)
    return out
