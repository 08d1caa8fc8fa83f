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
def _pairwise_sq(x: np.ndarray, xt: np.ndarray) -> np.ndarray:
    """``max(|x_i|^2 + |x_j|^2 - 2 x_i.x_j, 0)`` for all pairs of rows (``xt`` is ``x.T``,
    contiguous, so the inner loops run over points and vectorise)."""
    n, d = x.shape
    sq = np.zeros(n)
    for a in range(d):
        for i in range(n):
            sq[i] += xt[a, i] * xt[a, i]
    out = np.empty((n, n))
    dot = np.empty(n)
    for i in range(n):
        dot[:] = 0.0
        for a in range(d):
            xia = x[i, a]
            row = xt[a]
            for j in range(n):
                dot[j] += xia * row[j]
        for j in range(n):
            out[i, j] = max(sq[i] + sq[j] - 2.0 * dot[j], 0.0)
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
    xt = np.ascontiguousarray(x.T)
    pairwise = _pairwise_sq(x, xt)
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
        best = np.empty(n)
        dist = np.empty(n)
        for _ in range(max_iter):
            # dist = |c|^2 - 2 c.x for each centre, points innermost; the first minimum wins.
            for c in range(k):
                csq = 0.0
                for a in range(d):
                    csq += centers[c, a] * centers[c, a]
                dist[:] = 0.0
                for a in range(d):
                    ca = centers[c, a]
                    row = xt[a]
                    for i in range(n):
                        dist[i] += ca * row[i]
                for i in range(n):
                    value = csq - 2.0 * dist[i]
                    if c == 0 or value < best[i]:
                        best[i] = value
                        new[i] = c
            changed = False
            for i in range(n):
                if new[i] != labels[i]:
                    changed = True
                    break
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
def _m_step(features: np.ndarray, pairs: np.ndarray, resp: np.ndarray, reg_covar: float,
            log_w: np.ndarray, means: np.ndarray, covs: np.ndarray) -> None:
    """Weights, means and ``E[x x^T] - mu mu^T + reg`` from responsibilities.

    ``features`` holds, per point, the products ``x_a x_b`` of ``pairs`` then the coordinates;
    four feature rows are summed per pass over the points (fewer loads of ``resp``).
    """
    n_feat, n = features.shape
    n_pairs = pairs.shape[0]
    d = n_feat - n_pairs
    k = resp.shape[0]
    sums = np.empty(n_feat)
    for c in range(k):
        r = resp[c]
        nk = 0.0
        for i in range(n):
            nk += r[i]
        nk += _EPS10
        p = 0
        while p + 4 <= n_feat:
            f0, f1, f2, f3 = features[p], features[p + 1], features[p + 2], features[p + 3]
            s0 = s1 = s2 = s3 = 0.0
            for i in range(n):
                s0 += r[i] * f0[i]
                s1 += r[i] * f1[i]
                s2 += r[i] * f2[i]
                s3 += r[i] * f3[i]
            sums[p], sums[p + 1], sums[p + 2], sums[p + 3] = s0, s1, s2, s3
            p += 4
        while p < n_feat:
            f0 = features[p]
            s0 = 0.0
            for i in range(n):
                s0 += r[i] * f0[i]
            sums[p] = s0
            p += 1
        for a in range(d):
            means[c, a] = sums[n_pairs + a] / nk
        for q in range(n_pairs):
            a, b = pairs[q, 0], pairs[q, 1]
            value = sums[q] / nk - means[c, a] * means[c, b]
            if a == b:
                value += reg_covar
            covs[c, a, b] = value
            covs[c, b, a] = value
        log_w[c] = math.log(nk / n)


@numba.njit(cache=True, fastmath=_FAST)
def _log_densities(features: np.ndarray, pairs: np.ndarray, log_w: np.ndarray,
                   means: np.ndarray, covs: np.ndarray, log_p: np.ndarray,
                   peak: np.ndarray) -> bool:
    """``log_p[c, i] = log(w_c N(x_i | c)) - peak[i]``, ``peak[i]`` the maximum over ``c``;
    False if a covariance is not positive definite.

    As the numpy version did: ``-x^T P x / 2 + (P mu).x + const`` with the precision
    ``P = L^-T L^-1`` from the Cholesky factor ``L``, as one weighted sum of feature rows
    (four rows per pass over the points); ``log det`` from ``L``'s diagonal.
    """
    n_feat, n = features.shape
    n_pairs = pairs.shape[0]
    d = n_feat - n_pairs
    k = log_w.shape[0]
    chol = np.zeros((d, d))
    inv = np.zeros((d, d))
    precision = np.empty((d, d))
    weights = np.empty(n_feat)
    for c in range(k):
        # Cholesky factor of this component's covariance, with reciprocals of its diagonal
        # (multiplications instead of divisions on the dependency chain).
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
        for b in range(d):  # inv = L^-1, lower triangular, column by column
            for a in range(b + 1, d):
                s = 0.0
                for q in range(b, a):
                    s -= chol[a, q] * inv[q, b]
                inv[a, b] = s * inv[a, a]
        for a in range(d):  # P = L^-T L^-1
            for b in range(a, d):
                s = 0.0
                for q in range(b, d):
                    s += inv[q, a] * inv[q, b]
                precision[a, b] = s
                precision[b, a] = s
        half_log_det = math.log(det)  # one log: the diagonal is >= sqrt(reg_covar)
        mu_p_mu = 0.0
        for a in range(d):
            p_mu = 0.0
            for b in range(d):
                p_mu += precision[a, b] * means[c, b]
            weights[n_pairs + a] = p_mu
            mu_p_mu += p_mu * means[c, a]
        for q in range(n_pairs):
            a, b = pairs[q, 0], pairs[q, 1]
            weights[q] = -0.5 * precision[a, a] if a == b else -precision[a, b]
        const = log_w[c] - half_log_det - 0.5 * (d * _LOG_2PI + mu_p_mu)
        row = log_p[c]
        for i in range(n):
            row[i] = const
        p = 0
        while p + 4 <= n_feat:
            w0, w1, w2, w3 = weights[p], weights[p + 1], weights[p + 2], weights[p + 3]
            f0, f1, f2, f3 = features[p], features[p + 1], features[p + 2], features[p + 3]
            for i in range(n):
                row[i] += (w0 * f0[i] + w1 * f1[i]) + (w2 * f2[i] + w3 * f3[i])
            p += 4
        while p < n_feat:
            w0 = weights[p]
            f0 = features[p]
            for i in range(n):
                row[i] += w0 * f0[i]
            p += 1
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
def _e_step(features: np.ndarray, pairs: np.ndarray, log_w: np.ndarray, means: np.ndarray,
            covs: np.ndarray, resp: np.ndarray, bits: np.ndarray, log_p: np.ndarray,
            peak: np.ndarray) -> tuple[float, bool]:
    """Responsibilities into ``resp`` and the mean log-likelihood; False if a covariance is not
    positive definite.

    Not ``fastmath`` itself: numba compiles the callees of a fastmath function with its flags,
    and reassociation would turn :func:`_exp_floored`'s rounding trick into garbage.
    """
    if not _log_densities(features, pairs, log_w, means, covs, log_p, peak):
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
    n_pairs = d * (d + 1) // 2
    pairs = np.empty((n_pairs, 2), dtype=np.int64)
    features = np.empty((n_pairs + d, n))  # x_a x_b for each pair, then x_a
    p = 0
    for a in range(d):
        for b in range(a, d):
            pairs[p, 0], pairs[p, 1] = a, b
            for i in range(n):
                features[p, i] = xc[i, a] * xc[i, b]
            p += 1
    for a in range(d):
        for i in range(n):
            features[n_pairs + a, i] = xc[i, a]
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
        _m_step(features, pairs, resp, reg_covar, log_w, means, covs)
        previous = -np.inf
        for iteration in range(max_iter + 1):
            ll, ok = _e_step(features, pairs, log_w, means, covs, resp, bits, log_p, peak)
            if not ok:
                return out_log_w, out_means, out_covs, mean_ll, False
            if abs(ll - previous) < tol or iteration == max_iter:
                break
            previous = ll
            _m_step(features, pairs, resp, reg_covar, log_w, means, covs)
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
