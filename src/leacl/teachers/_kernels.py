"""numba kernels behind the GMM and RIAC teachers: k-means seeding, ALP nearest neighbours,
RIAC's running sums and subset ALPs (the GMM teachers' EM is in ``_em.py``).

They compute what the numpy code they replaced computed (same formulas, same order of random
draws, same tie-breaking: the first minimum wins), so a refit costs a few hundred microseconds
instead of milliseconds of numpy call overhead. Random numbers are drawn by the caller from the
teacher's generator and passed in, so the kernels are pure functions;
``tests/teachers/test_gmm.py`` checks them against a numpy reference. Loops over data points
are innermost and written so that LLVM can vectorise them.
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True)
def _pairwise_sq(x: np.ndarray, xt: np.ndarray) -> np.ndarray:
    """``max(|x_i|^2 + |x_j|^2 - 2 x_i.x_j, 0)`` for all pairs of rows (``xt`` is ``x.T``,
    contiguous); the dot products are one matrix product, as in the numpy reference."""
    n, d = x.shape
    sq = np.zeros(n)
    for a in range(d):
        for i in range(n):
            sq[i] += xt[a, i] * xt[a, i]
    out = np.dot(x, xt)
    for i in range(n):
        for j in range(n):
            out[i, j] = max(sq[i] + sq[j] - 2.0 * out[i, j], 0.0)
    return out


@numba.njit(cache=True)
def _sum8(values: np.ndarray, n: int) -> float:
    """``values[:n].sum()`` by eight interleaved partial sums, the scheme numpy's pairwise
    summation uses within a block (identical to numpy for n <= 128): eight independent add
    chains run ~4x faster than one sequential chain."""
    if n < 8:
        total = 0.0
        for i in range(n):
            total += values[i]
        return total
    r0, r1, r2, r3 = values[0], values[1], values[2], values[3]
    r4, r5, r6, r7 = values[4], values[5], values[6], values[7]
    i = 8
    end = n - n % 8
    while i < end:
        r0 += values[i]
        r1 += values[i + 1]
        r2 += values[i + 2]
        r3 += values[i + 3]
        r4 += values[i + 4]
        r5 += values[i + 5]
        r6 += values[i + 6]
        r7 += values[i + 7]
        i += 8
    total = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        total += values[i]
        i += 1
    return total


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
                row = pairwise[pick]
                for i in range(n):
                    candidate[i] = min(d2[i], row[i])
                potential = _sum8(candidate, n)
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
        dots = np.empty((k, n))
        onehot = np.empty((k, n))
        sums = np.empty((k, d))
        for _ in range(max_iter):
            # dist = |c|^2 - 2 c.x for each centre, the dot products as one matrix product (as
            # in the numpy reference); the first minimum wins.
            np.dot(centers, xt, dots)
            for c in range(k):
                csq = 0.0
                for a in range(d):
                    csq += centers[c, a] * centers[c, a]
                row = dots[c]
                for i in range(n):
                    value = csq - 2.0 * row[i]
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
            # Centre sums as (one-hot labels) @ x, as in the numpy reference: a scatter-add
            # chains every add of a cluster through memory and took 5x longer.
            onehot[:] = 0.0
            counts = np.zeros(k)
            for i in range(n):
                onehot[labels[i], i] = 1.0
                counts[labels[i]] += 1.0
            np.dot(onehot, x, sums)
            for c in range(k):
                if counts[c] > 0:
                    for a in range(d):
                        centers[c, a] = sums[c, a] / counts[c]
        labels_out[m] = labels
    return labels_out


@numba.njit(cache=True)
def window_alp(units: np.ndarray, perfs: np.ndarray, m: int, fit_rate: int,
               buffer: int) -> np.ndarray:
    """ALP of rows ``m - fit_rate .. m - 1`` against their nearest predecessor among the
    ``buffer`` rows before each (distance ``|u|^2 + |v|^2 - 2 u.v``, first minimum wins).

    Each row's dot products with its predecessors accumulate one dimension at a time over a
    transposed copy of the history, so every pass is a contiguous loop that vectorises; the
    sums still run dimension by dimension in order, so distances and ties are exactly those
    of a plain per-pair loop. (The passes work on slices indexed from 0: a loop over
    ``range(lo, hi)`` does not vectorise in numba, which must allow a negative ``lo``.)
    """
    d = units.shape[1]
    ut = np.ascontiguousarray(units[:m].T)
    sq = np.zeros(m)
    for a in range(d):
        for i in range(m):
            sq[i] += ut[a, i] * ut[a, i]
    dot_all = np.empty(m)
    alp = np.zeros(fit_rate)
    for j in range(fit_rate):
        row = m - fit_rate + j
        lo = max(0, row - buffer)
        width = row - lo
        if width <= 0:
            continue  # no predecessor: ALP 0
        dot = dot_all[:width]
        for t in range(width):
            dot[t] = 0.0
        for a in range(d):
            value = ut[a, row]
            column = ut[a, lo:row]
            for t in range(width):
                dot[t] += value * column[t]
        own = sq[row]
        earlier = sq[lo:row]
        for t in range(width):
            dot[t] = own + earlier[t] - 2.0 * dot[t]
        alp[j] = abs(perfs[row] - perfs[lo + _first_argmin(dot, width)])
    return alp


@numba.njit(cache=True)
def _first_argmin(values: np.ndarray, n: int) -> int:
    """Index of the first minimum of ``values[:n]`` (``n >= 1``), as a plain scan finds it.

    Four interleaved scans (independent compare chains, ~4x the throughput of one) keep each
    lane's first minimum; merging them by value, then by index, gives the plain scan's answer.
    """
    b0 = b1 = b2 = b3 = np.inf
    a0 = a1 = a2 = a3 = n
    e = 0
    while e + 4 <= n:
        if values[e] < b0:
            b0, a0 = values[e], e
        if values[e + 1] < b1:
            b1, a1 = values[e + 1], e + 1
        if values[e + 2] < b2:
            b2, a2 = values[e + 2], e + 2
        if values[e + 3] < b3:
            b3, a3 = values[e + 3], e + 3
        e += 4
    while e < n:
        if values[e] < b0 or (values[e] == b0 and e < a0):
            b0, a0 = values[e], e
        e += 1
    best, arg = b0, a0
    for value, index in ((b1, a1), (b2, a2), (b3, a3)):
        if value < best or (value == best and index < arg):
            best, arg = value, index
    return 0 if arg == n else arg  # all +inf or NaN: the plain scan keeps the first index


@numba.njit(cache=True)
def clipped_affine(chol: np.ndarray, mean: np.ndarray, z: np.ndarray) -> np.ndarray:
    """``clip(chol @ z + mean, 0, 1)`` for a lower-triangular ``chol``: a mixture draw."""
    d = z.shape[0]
    out = np.empty(d)
    for a in range(d):
        s = 0.0
        for b in range(a + 1):
            s += chol[a, b] * z[b]
        out[a] = min(max(s + mean[a], 0.0), 1.0)
    return out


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
    return int(np.searchsorted(sorted_values, value, side="right"))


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
