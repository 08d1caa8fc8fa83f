"""Microseconds per sample+update for every registered teacher, amortised over many updates.

GMM teachers refit every ``fit_rate`` episodes and RIAC splits regions as they fill; their
amortised cost includes that work. Feedback comes from a band student (success likely below a
slowly rising level, unlikely above), so the model-based teachers do their real work.

    python3 benchmarks/teachers_bench.py --updates 100000
"""

from __future__ import annotations

import argparse
import platform
import time

import numpy as np

from leacl.teachers import Dim, TaskSpace, available, make


def bench_space() -> TaskSpace:
    """Four mixed dimensions and a five-rung ladder, a typical LEACL subtask space."""
    dims = [Dim("gap", 0.0, 0.3, easy="low"), Dim("height", -1.0, 1.0, easy="high"),
            Dim("count", 1, 4, easy="low", kind="int"),
            Dim("object", kind="categorical", choices=("cube", "bowl", "mug"), easy="low")]
    ladder = [[0.075 * k, 1.0 - 0.5 * k, 1 + (3 * k) // 4, ("cube", "bowl", "mug")[k // 2]]
              for k in range(5)]
    return TaskSpace(dims, ladder=ladder)


def bench(name: str, updates: int, seed: int) -> float:
    """Amortised microseconds per sample+update pair (feedback generation excluded)."""
    teacher = make(name, bench_space(), seed=seed)
    rng = np.random.default_rng(seed)
    noise = rng.random(updates)
    level, spent = 0.05, 0.0
    for i in range(updates):
        start = time.perf_counter()
        task = teacher.sample()
        spent += time.perf_counter() - start
        difficulty = float(task.unit.mean())
        success = noise[i] < min(max((level + 0.1 - difficulty) / 0.1, 0.0), 1.0)
        if level < difficulty <= level + 0.1:
            level = min(level + 1e-4, 1.0)
        start = time.perf_counter()
        teacher.update(task.id, float(success), success)
        spent += time.perf_counter() - start
    return spent / updates * 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--updates", type=int, default=100_000)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    print(f"python {platform.python_version()}, numpy {np.__version__}, "
          f"{platform.processor() or platform.machine()}, {args.updates} updates, "
          f"seed {args.seed}\n")
    print("| teacher | us per sample+update (amortised) |")
    print("|---|---:|")
    for name in available():
        print(f"| {name} | {bench(name, args.updates, args.seed):.1f} |", flush=True)


if __name__ == "__main__":
    main()
