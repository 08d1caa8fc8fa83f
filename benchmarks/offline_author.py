"""How many LIBERO tasks the offline author plans: LIBERO-90 and LIBERO-10 by default.

For each task the offline author decomposes the task's own goal (its language as the goal text);
a plan counts when it loads (the plan loader validates every rung). With ``--sim`` each plan
also goes through the simulator check `leacl plan` runs by default (every subtask built at both
ends of its ladder from LIBERO's first three initial states, goal not already met, 20 random
steps stable; wider starts swapped in where a start is blocked). Every failure is listed with
its reason. Markdown on stdout:

    PYTHONPATH=src python3 benchmarks/offline_author.py --sim > benchmarks/results/offline_author.md
"""

from __future__ import annotations

import argparse
import platform
import time
from collections import Counter

from leacl.author.offline import OfflineAuthorError, author_offline
from leacl.spec.catalogue import catalogue


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--suites", default="libero_90,libero_10")
    parser.add_argument("--sim", action="store_true", help="run the simulator check as well")
    parser.add_argument("--every", type=int, default=1,
                        help="only every k-th task of the suites, in catalogue order (a sample)")
    args = parser.parse_args()
    suites = args.suites.split(",")
    entries = [e for e in catalogue().entries if e.suite in suites][::args.every]
    print(f"# Offline author coverage: {', '.join(suites)}\n")
    print(f"Command: `PYTHONPATH=src python3 benchmarks/offline_author.py --suites {args.suites}"
          f"{' --sim' if args.sim else ''}{f' --every {args.every}' if args.every > 1 else ''}`"
          "\n")
    print(f"Machine: {platform.machine()}, Python {platform.python_version()}.\n")
    loads: Counter[str] = Counter()
    checked: Counter[str] = Counter()
    totals: Counter[str] = Counter()
    subtasks: Counter[str] = Counter()
    failures: list[tuple[str, str]] = []
    start = time.perf_counter()
    for entry in entries:
        totals[entry.suite] += 1
        try:
            plan = author_offline(entry.language, entry.key)
        except (OfflineAuthorError, ValueError) as err:
            failures.append((entry.key, f"does not load: {err}"))
            continue
        loads[entry.suite] += 1
        subtasks[entry.suite] += len(plan.subtasks)
        if args.sim:
            from leacl.sim.plan_check import PlanChecker

            with PlanChecker(entry.key) as checker:
                try:
                    author_offline(entry.language, entry.key, check=checker.check_subtask)
                    checked[entry.suite] += 1
                except OfflineAuthorError as err:
                    failures += [(entry.key, f"simulator check: {f}") for f in err.findings]
    wall = time.perf_counter() - start
    header = "| suite | tasks | plans that load | subtasks per plan |"
    rule = "|---|---:|---:|---:|"
    if args.sim:
        header += " pass the simulator check |"
        rule += "---:|"
    print(header)
    print(rule)
    for suite in suites:
        n = totals[suite]
        if not n:
            continue
        row = (f"| {suite} | {n} | {loads[suite]} | "
               f"{subtasks[suite] / max(loads[suite], 1):.1f} |")
        if args.sim:
            row += f" {checked[suite]} |"
        print(row)
    print(f"\n{len(entries)} tasks in {wall:.0f} s.\n")
    print(f"## Failures ({len(failures)})\n")
    for key, why in failures:
        print(f"- `{key}`: {why}")
    if not failures:
        print("none")


if __name__ == "__main__":
    main()
