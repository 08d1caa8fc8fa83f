"""How often a Reach start builds: `(Reach robot0_gripper PLACE d)` from LIBERO's initial states.

For each tolerance d, the literal is built on the scene's first ``--states`` initial states
(state s with generator seed s) by the samplers; prints how many built and the time for all.
``--radius`` and ``--tilt`` replace the Reach sampler's target radius (fractions of d) and
approach tilt (docs of `src/leacl/sim/samplers/reach.py`) for this process, to compare them
with the shipped values on the same starts.

    python3 benchmarks/reach_starts.py --radius 0.5 0.9 --tilt 0.3 0.7   # the drawer handle
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from result_line import report  # benchmarks/result_line.py

import leacl.sim.samplers.reach as reach
from leacl.sim.env import LiberoEnv
from leacl.sim.samplers import ConstructionError
from leacl.spec import parse_formula
from leacl.spec.instance import Instance

DRAWER = "libero_90/KITCHEN_SCENE1_open_the_bottom_drawer_of_the_cabinet.bddl"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--bddl", default=DRAWER)
    parser.add_argument("--place", default="wooden_cabinet_1_bottom_handle")
    parser.add_argument("--tolerances", type=float, nargs="+", default=[0.02, 0.025, 0.03, 0.05])
    parser.add_argument("--states", type=int, default=50)
    parser.add_argument("--radius", type=float, nargs=2, default=None, metavar=("LOW", "HIGH"))
    parser.add_argument("--tilt", type=float, nargs=2, default=None, metavar=("LOW", "HIGH"))
    parser.add_argument("--out", type=Path, default=None, help="append the result here (.md)")
    args = parser.parse_args()
    if args.radius is not None:
        reach._REACH_RADIUS = tuple(args.radius)
    if args.tilt is not None:
        reach._IK_TILT = tuple(args.tilt)
    env = LiberoEnv(args.bddl, horizon=10)
    parts = []
    for d in args.tolerances:
        literal, _ = parse_formula(f"(Reach robot0_gripper {args.place} {d})")
        instance = Instance(goal=literal, init=(literal,))
        built, start = 0, time.perf_counter()
        for s in range(args.states):
            try:
                env.reset(seed=s, options={"instance": instance})
                built += 1
            except ConstructionError:
                pass
        parts.append(f"d = {d:g}: {built}/{args.states} ({time.perf_counter() - start:.1f} s)")
    env.close()
    line = (f"- {args.bddl}, Reach {args.place}, radius {reach._REACH_RADIUS}, tilt "
            f"{reach._IK_TILT}: " + ", ".join(parts))
    report(line, args.out, "benchmarks/reach_starts.py")


if __name__ == "__main__":
    main()
