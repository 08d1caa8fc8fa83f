"""Microseconds per sample+update for every registered teacher, amortised over many updates.

GMM teachers refit every ``fit_rate`` episodes and RIAC splits regions as they fill; their
amortised cost includes that work. Feedback comes from a band student (success likely below a
slowly rising level, unlikely above), so the model-based teachers do their real work. Times are
process CPU time (other jobs on a shared machine do not count), best of ``--repeat`` runs. A
second table times one GMM refit against what TeachMyAgent does (one sklearn
``GaussianMixture`` per k), and a third shows cheaper GMM settings. Each teacher first runs a
short untimed warm-up: the GMM and RIAC teachers' numba kernels load from numba's on-disk cache
on first use (about 0.5 s once per process, more when the cache has to be built), which is not
a per-update cost.

    PYTHONPATH=src python3 benchmarks/teachers_bench.py --updates 100000 --repeat 3
"""

from __future__ import annotations

import argparse
import platform
import time
from typing import Any

import numpy as np

from leacl.teachers import Dim, TaskSpace, _gmm, available, make


def bench_space() -> TaskSpace:
    """Four mixed dimensions and a five-rung ladder, a typical LEACL subtask space."""
    dims = [Dim("gap", 0.0, 0.3, easy="low"), Dim("height", -1.0, 1.0, easy="high"),
            Dim("count", 1, 4, easy="low", kind="int"),
            Dim("object", kind="categorical", choices=("cube", "bowl", "mug"), easy="low")]
    ladder = [[0.075 * k, 1.0 - 0.5 * k, 1 + (3 * k) // 4, ("cube", "bowl", "mug")[k // 2]]
              for k in range(5)]
    return TaskSpace(dims, ladder=ladder)


class BandFeedback:
    """Success is likely below a slowly rising competence level and unlikely above it."""

    def __init__(self, seed: int, updates: int) -> None:
        self.noise = np.random.default_rng(seed).random(updates)
        self.level = 0.05

    def __call__(self, unit: np.ndarray, i: int) -> bool:
        difficulty = float(unit.mean())
        success = bool(self.noise[i] < min(max((self.level + 0.1 - difficulty) / 0.1, 0.0), 1.0))
        if self.level < difficulty <= self.level + 0.1:
            self.level = min(self.level + 1e-4, 1.0)
        return success


def bench(name: str, updates: int, seed: int, **hyperparameters: Any) -> float:
    """Amortised CPU microseconds per sample+update pair.

    CPU time of the process, not wall time, so other jobs on a shared machine do not count;
    the cost of computing the feedback is measured separately and subtracted.
    """
    teacher = make(name, bench_space(), seed=seed, **hyperparameters)
    feedback = BandFeedback(seed, updates)
    units = []
    start = time.process_time()
    for i in range(updates):
        task = teacher.sample()
        units.append(task.unit)
        success = feedback(task.unit, i)
        teacher.update(task.id, float(success), success,
                       value=0.5 if teacher.needs_value else None)
    total = time.process_time() - start
    replay = BandFeedback(seed, updates)
    start = time.process_time()
    for i, unit in enumerate(units):
        replay(unit, i)
    return (total - (time.process_time() - start)) / updates * 1e6


def best_of(repeat: int, name: str, updates: int, seed: int, **hyperparameters: Any) -> float:
    return min(bench(name, updates, seed, **hyperparameters) for _ in range(repeat))


def refit_window(seed: int) -> np.ndarray:
    """A 150-point (task, ALP) window as ALP-GMM fits it, taken from a real run."""
    windows: list[np.ndarray] = []
    original = _gmm.fit_best_mixture

    def grab(x: np.ndarray, *args: Any, **kwargs: Any) -> _gmm.Mixture:
        windows.append(x.copy())
        return original(x, *args, **kwargs)

    _gmm.fit_best_mixture = grab
    try:
        bench("alp-gmm", 1500, seed)
    finally:
        _gmm.fit_best_mixture = original
    return windows[-1]


def refit_times(seed: int, repeat: int) -> tuple[float, float]:
    """Milliseconds for one refit over k = 2..10: leacl's EM kernels, then sklearn per k."""
    from sklearn.mixture import GaussianMixture
    from threadpoolctl import threadpool_limits

    x = refit_window(seed)
    rng = np.random.default_rng(seed)
    ours = min(_timed(lambda: _gmm.fit_best_mixture(x, range(2, 11), rng)) for _ in range(5))
    with threadpool_limits(1):  # one thread, as the teacher runs inside a trainer process
        theirs = min(_timed(lambda: [GaussianMixture(k, covariance_type="full", random_state=0)
                                     .fit(x).aic(x) for k in range(2, 11)])
                     for _ in range(repeat))
    return ours * 1e3, theirs * 1e3


def _timed(fn: Any) -> float:
    start = time.process_time()
    fn()
    return time.process_time() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--updates", type=int, default=100_000)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--teachers", default=",".join(available()),
                        help="comma-separated teacher names (default: all registered)")
    parser.add_argument("--no-refit-tables", action="store_true",
                        help="skip the GMM refit and cheaper-settings tables")
    args = parser.parse_args()
    import torch

    torch.set_num_threads(1)  # as in the trainer (GoalGAN and Setter-Solver fit small nets)
    teachers = args.teachers.split(",")
    print(f"python {platform.python_version()}, numpy {np.__version__}, "
          f"{platform.processor() or platform.machine()}, {args.updates} updates, "
          f"best of {args.repeat}, seed {args.seed}\n")
    for name in teachers:  # untimed warm-up: loads the compiled kernels
        bench(name, 1000, args.seed + 1)
    print("| teacher | CPU us per sample+update (amortised) |")
    print("|---|---:|")
    for name in teachers:
        print(f"| {name} | {best_of(args.repeat, name, args.updates, args.seed):.1f} |",
              flush=True)
    if args.no_refit_tables:
        return

    ours, theirs = refit_times(args.seed, args.repeat)
    print("\n| one refit, k = 2..10, 150 points | CPU ms |")
    print("|---|---:|")
    print(f"| leacl EM (numba kernels) | {ours:.1f} |")
    print(f"| sklearn GaussianMixture per k (TeachMyAgent) | {theirs:.1f} |")

    print("\n| GMM teacher, cheaper settings | CPU us per sample+update (amortised) |")
    print("|---|---:|")
    for name in ("alp-gmm", "covar-gmm"):
        for label, hp in (("fit_rate=250", {"fit_rate": 250}),
                          ("potential_ks=2..6", {"potential_ks": range(2, 7)})):
            cost = best_of(args.repeat, name, args.updates, args.seed, **hp)
            print(f"| {name}, {label} | {cost:.1f} |", flush=True)


if __name__ == "__main__":
    main()
