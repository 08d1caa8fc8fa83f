"""What held-object starts cost and how often they build: every movable object of a few scenes
(inside and outside the five benchmark tasks) x Grasp / Lift / Align / Proximity.

For each (scene, literal) the start is built from LIBERO's first ``--seeds`` initial states
(seed s: init state s, generator seed s); the table gives how many built and the median and
90th-percentile wall time of one construction (failed ones included: they run all attempts).
Align and Proximity aim at the scene's first fixture or object that is not the held one.

    PYTHONPATH=src python3 benchmarks/hold_starts.py --seeds 10
"""

from __future__ import annotations

import argparse
import platform
import time

import numpy as np

from leacl.sim import state
from leacl.sim.samplers import ConstructionError, realize, sampler_for
from leacl.sim.scene import BENCHMARK_SCENES, Scene, load_init_states
from leacl.spec.reader import parse_formula

SCENES = (
    BENCHMARK_SCENES["bowl"],
    BENCHMARK_SCENES["ketchup"],
    BENCHMARK_SCENES["moka"],
    BENCHMARK_SCENES["mug"],
    "libero_object/pick_up_the_orange_juice_and_place_it_in_the_basket.bddl",
    "libero_90/STUDY_SCENE3_pick_up_the_red_mug_and_place_it_to_the_right_of_the_caddy.bddl",
)


def literals(scene: Scene) -> list[str]:
    names = sampler_for(scene).names
    out = []
    for obj in names.objects:
        goal = next(n for n in [*names.objects, *names.fixtures]
                    if n != obj and not sampler_for(scene).resolver.is_workspace(n))
        out += [f"(Grasp {obj})", f"(Lift {obj} 0.05)", f"(Align {obj} {goal} 0.2)",
                f"(Proximity {obj} {goal} 0.2)"]
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10)
    args = parser.parse_args()
    print(f"python {platform.python_version()}, {platform.machine()}, {args.seeds} starts each\n")
    print("| scene | literal | built | median ms | p90 ms |")
    print("|---|---|---:|---:|---:|")
    for key in SCENES:
        scene = Scene.build(key)
        inits = load_init_states(key)
        for text in literals(scene):
            formula, _ = parse_formula(text)
            assert formula is not None
            built, times = 0, []
            for seed in range(args.seeds):
                state.soft_reset(scene, inits[seed % len(inits)])
                state.settle(scene)  # as LiberoEnv's initial states are
                start = time.perf_counter()
                try:
                    realize(scene, [formula], np.random.default_rng(seed))
                    built += 1
                except ConstructionError:
                    pass
                times.append((time.perf_counter() - start) * 1e3)
            short = key.split("/")[-1].removesuffix(".bddl")[:48]
            print(f"| {short} | `{text}` | {built}/{args.seeds} | {np.median(times):.0f} | "
                  f"{np.percentile(times, 90):.0f} |", flush=True)
        scene.close()


if __name__ == "__main__":
    main()
