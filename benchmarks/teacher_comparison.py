"""Every registered teacher against synthetic students that learn only where they practise.

For each student (`slow`: narrow band, slow learning; `fast`: the same band, four times the
rate; `diagonal`: the slow student whose difficulty is the mean of both dimensions, the
ladder's direction) and seed, a teacher trains a `BandStudent` for ``--episodes`` sparse-reward
episodes (value teachers get the student's true success probability as the critic's
estimate). Reported per teacher: the student's final level (mean and range over seeds; 1 =
everything mastered), the share of tasks in the learning band and of hopeless ones over the
last two thirds, and the level over time (the PNG). Results and the exact command go to
benchmarks/results/teacher_comparison.{md,json,png}; existing results are kept unless --force.

    python3 benchmarks/teacher_comparison.py --episodes 3000 --seeds 0,1,2
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
import time
from pathlib import Path

import numpy as np

from leacl.teachers import available, make
from leacl.teachers.toy_students import BandStudent, first_dim, mean_dim, toy_space, train

RESULTS = Path(__file__).resolve().parent / "results"
STUDENTS = {"slow": {"rate": 0.0005, "band": 0.1, "difficulty": first_dim},
            "fast": {"rate": 0.002, "band": 0.1, "difficulty": first_dim},
            "diagonal": {"rate": 0.0005, "band": 0.1, "difficulty": mean_dim}}
CURVE_EVERY = 100


def run(teacher_name: str, student_name: str, seed: int, episodes: int) -> dict:
    """One teacher-student run (sparse returns): final level, band and hopeless shares over
    the last two thirds, level curve, CPU seconds."""
    t0 = time.process_time()
    stats = train(make(teacher_name, toy_space(), seed=seed),
                  BandStudent(100 + seed, **STUDENTS[student_name]), episodes - episodes // 3,
                  warmup=episodes // 3, sparse=True, curve_every=CURVE_EVERY)
    return {**stats, "cpu_s": time.process_time() - t0}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=3000)
    parser.add_argument("--seeds", default="0,1,2")
    parser.add_argument("--teachers", default=",".join(available()))
    parser.add_argument("--force", action="store_true", help="replace existing results")
    args = parser.parse_args()
    out = RESULTS / "teacher_comparison"
    if any(out.with_suffix(s).exists() for s in (".md", ".json", ".png")) and not args.force:
        sys.exit(f"error: {out}.md already exists; pass --force to replace it")
    import torch

    torch.set_num_threads(1)  # as in the trainer (GoalGAN and Setter-Solver fit small nets)
    seeds = [int(s) for s in args.seeds.split(",")]
    teachers = args.teachers.split(",")
    results: dict[str, dict[str, list[dict]]] = {}
    for name in teachers:
        results[name] = {s: [run(name, s, seed, args.episodes) for seed in seeds]
                         for s in STUDENTS}
        print(name, {s: round(float(np.mean([r["level"] for r in rs])), 3)
                     for s, rs in results[name].items()}, flush=True)
    command = " ".join(["python3", "benchmarks/teacher_comparison.py", *sys.argv[1:]])
    RESULTS.mkdir(parents=True, exist_ok=True)
    out.with_suffix(".json").write_text(json.dumps(
        {"command": command, "episodes": args.episodes, "seeds": seeds, "results": results}))
    out.with_suffix(".md").write_text(_table(results, command, args.episodes, seeds))
    _plot(results, out.with_suffix(".png"))
    print(out.with_suffix(".md").read_text())


def _table(results: dict, command: str, episodes: int, seeds: list[int]) -> str:
    lines = [f"# Teachers on synthetic students ({episodes} episodes, seeds {seeds})", "",
             f"Command: `{command}`", "",
             f"Machine: {platform.machine()}, Python {platform.python_version()}. Final level "
             "(1 = every task mastered): mean over seeds [min–max]; band / hopeless: share of "
             "the last two thirds of the tasks inside the student's learning band / with "
             "success probability 0. Uniform sampling (`random`) is the line to beat.", ""]
    header = "| teacher | " + " | ".join(
        f"{s}: level | {s}: band | {s}: hopeless" for s in STUDENTS) + " | CPU s / run |"
    lines += [header, "|---|" + "---:|" * (3 * len(STUDENTS) + 1)]
    for name, by_student in results.items():
        cells = []
        for student in STUDENTS:
            rs = by_student[student]
            levels = [r["level"] for r in rs]
            cells += [f"{np.mean(levels):.2f} [{min(levels):.2f}–{max(levels):.2f}]",
                      f"{np.mean([r['band'] for r in rs]):.0%}",
                      f"{np.mean([r['hopeless'] for r in rs]):.0%}"]
        cpu = np.mean([r["cpu_s"] for rs in by_student.values() for r in rs])
        lines.append(f"| {name} | " + " | ".join(cells) + f" | {cpu:.1f} |")
    lines += ["", "![level over episodes](teacher_comparison.png)", ""]
    return "\n".join(lines)


def _plot(results: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(STUDENTS), figsize=(5 * len(STUDENTS), 4), sharey=True)
    for ax, student in zip(axes, STUDENTS, strict=True):
        for name, by_student in results.items():
            curves = np.array([r["curve"] for r in by_student[student]])
            x = CURVE_EVERY * np.arange(1, curves.shape[1] + 1)
            ax.plot(x, curves.mean(axis=0), label=name,
                    linestyle="--" if name == "random" else "-")
        ax.set_title(f"{student} student")
        ax.set_xlabel("episodes")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("student level (mean over seeds)")
    axes[-1].legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()
