"""Is numba worth it for the GMM teachers' refit? Compiled kernels against the numpy version.

The GMM teachers (ALP-GMM, Covar-GMM) refit mixtures with k = 2..10 every ``fit_rate`` (150)
episodes. The refit runs in numba kernels (``leacl.teachers._kernels``/``_em``); the batched
numpy version they replaced is kept as the tests' reference (``tests/teachers/gmm_reference.py``).
This script times, for the data shapes the teachers see (150 points; 5 and 7 dimensions, i.e.
4 or 6 task dimensions + ALP or return):

* one warm refit of each version (process CPU time, best of ``--repeat`` x 20 refits);
* numba's one-off costs in a fresh process: compiling with an empty cache, and loading a
  filled cache;
* what each costs over a training run of ``--episodes`` episodes (``--episodes / 150`` refits).

    PYTHONPATH=src python3 benchmarks/gmm_refit.py
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "teachers"))  # the numpy reference lives with the tests

FIT_RATE = 150
KS = tuple(range(2, 11))


def points(dim: int, seed: int) -> np.ndarray:
    """150 points in three clusters, as a teacher's window of (task, ALP) rows looks."""
    rng = np.random.default_rng(seed)
    centres = rng.random((3, dim))
    return np.clip(centres[rng.integers(3, size=FIT_RATE)] + 0.05 * rng.normal(
        size=(FIT_RATE, dim)), 0.0, 1.0)


def refit_ms(fit, dim: int, repeat: int) -> float:
    """Best-of-`repeat` mean process CPU ms per refit over 20 windows."""
    windows = [points(dim, s) for s in range(20)]
    fit(windows[0], KS, np.random.default_rng(0))  # warm (numba: load or compile)
    best = float("inf")
    for _ in range(repeat):
        start = time.process_time()
        for i, x in enumerate(windows):
            fit(x, KS, np.random.default_rng(i))
        best = min(best, (time.process_time() - start) / len(windows) * 1e3)
    return best


def first_refit_s(cache_dir: str, dim: int) -> float:
    """Wall seconds of the first numba refit in a fresh process with this cache directory."""
    code = ("import time, numpy as np\n"
            "from leacl.teachers import _gmm\n"
            f"x = np.random.default_rng(0).random(({FIT_RATE}, {dim}))\n"
            "t = time.perf_counter()\n"
            f"_gmm._fit_best_mixture(x, {KS!r}, np.random.default_rng(0))\n"
            "print(time.perf_counter() - t)\n")
    env = dict(os.environ, NUMBA_CACHE_DIR=cache_dir, PYTHONPATH=str(ROOT / "src"))
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         check=True)
    return float(out.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--episodes", type=int, default=20_000,
                        help="episodes of a training run (2M steps of ~100-step episodes)")
    args = parser.parse_args()

    import gmm_reference

    from leacl.teachers import _gmm

    refits = args.episodes / FIT_RATE
    print(f"python {sys.version.split()[0]}, numpy {np.__version__}, "
          f"{os.cpu_count()} cores, {FIT_RATE} points, k = 2..10\n")
    print("| data dim | numba refit ms | numpy refit ms | numba first refit, empty cache s "
          "| numba first refit, cached s | numba per run s | numpy per run s |")
    print("|---:|---:|---:|---:|---:|---:|---:|")
    for dim in (5, 7):
        fast = refit_ms(_gmm._fit_best_mixture, dim, args.repeat)
        plain = refit_ms(gmm_reference._fit_best_mixture, dim, args.repeat)
        with tempfile.TemporaryDirectory() as cache:
            cold = first_refit_s(cache, dim)
            warm = first_refit_s(cache, dim)
        print(f"| {dim} | {fast:.2f} | {plain:.2f} | {cold:.1f} | {warm:.2f} "
              f"| {warm + refits * fast / 1e3:.2f} | {refits * plain / 1e3:.2f} |")
    print(f"\nper run: {args.episodes:,} episodes = {refits:.0f} refits; 'numba per run' is the "
          "cached first refit plus the warm refits (a run after installation also pays the "
          "empty-cache compile once)")


if __name__ == "__main__":
    main()
