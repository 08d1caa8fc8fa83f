"""Does letting go of a held object near a place put it on its support? Held-object starts
built by the samplers, then the fingers opened with the arm still.

From each of ``--episodes`` of LIBERO's initial states the samplers build
``(Proximity OBJECT PLACE r)`` for every ``--radius`` r (the object in a closed pinch, its
origin within r of the place); the gripper then opens for ``--steps`` policy steps and
``--goal`` is tested. Motivates task 2's aim site `plate_1_center_region` (docs/plans.md).

    PYTHONPATH=src python3 benchmarks/release_over.py bowl white_bowl_1 plate_1_center_region \\
        --goal "(On white_bowl_1 plate_1)" --radius 0.03 0.05 0.1 --episodes 10
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from result_line import report  # benchmarks/result_line.py

from leacl.sim import state
from leacl.sim.samplers import ConstructionError, realize, sampler_for
from leacl.sim.scene import Scene, load_init_states
from leacl.spec.diagnostics import SpecError
from leacl.spec.reader import parse_formula


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("scene", help="a task key or the name of a benchmark task (bowl, ...)")
    parser.add_argument("object")
    parser.add_argument("place", help="where the held object is built near")
    parser.add_argument("--goal", required=True, help="the literal tested after letting go")
    parser.add_argument("--radius", type=float, nargs="+", default=[0.03, 0.05, 0.1])
    parser.add_argument("--episodes", type=int, default=10)
    parser.add_argument("--steps", type=int, default=30)
    parser.add_argument("--out", type=Path, help="append the result lines here (.md)")
    args = parser.parse_args()
    goal, diagnostics = parse_formula(args.goal)
    if goal is None:
        raise SystemExit(f"error: --goal: {'; '.join(d.format() for d in diagnostics)}")
    scene = Scene.build(args.scene)
    try:
        inits = load_init_states(args.scene)
        sampler = sampler_for(scene)
        literals = [f"(Proximity {args.object} {args.place} {r:g})" for r in args.radius]
        try:  # names the scene does not have end here, located, not as unbuilt starts
            test = sampler.compile(args.goal)
            for literal in literals:
                sampler.compile(literal)
        except SpecError as exc:
            raise SystemExit(f"error: {exc}") from None
        open_fingers = np.zeros(7)
        open_fingers[6] = -1.0
        for literal in literals:
            formula, _ = parse_formula(literal)
            assert formula is not None  # compiled above
            built = met = 0
            for i in range(args.episodes):
                state.soft_reset(scene, inits[i % len(inits)])
                state.settle(scene)
                try:
                    realize(scene, [formula], np.random.default_rng(i))
                except ConstructionError:
                    continue
                built += 1
                for _ in range(args.steps):
                    scene.step(open_fingers)
                met += bool(test(scene.data))
            report(f"- {args.scene}, {literal}, let go for {args.steps} steps: built {built} of "
                   f"{args.episodes}, {args.goal} after {met} of {built}", args.out,
                   "benchmarks/release_over.py")
    finally:
        scene.close()


if __name__ == "__main__":
    main()
