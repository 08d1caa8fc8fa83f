"""Which arm posture does a run's chain hand a subtask? Joint limits and the grasp's side.

From the starts of ``--stage`` (the end states kept for the subtask before it, or with
``--constructed`` its init literals built by the samplers), reports how many starts have an arm
joint within `scripted_starts.AT_LIMIT` rad of its range's end (the elbow at its limit is a
straight arm, which can neither reach further nor bend down), and where the end effector is
relative to the object the stage's goal names: its offset from the object's centre along the
horizontal line from the robot's base to the object (positive = the object's far side).

    python3 benchmarks/arm_posture.py runs/bench_bowl_v9/leacl-s0 --stage lift_bowl
"""

from __future__ import annotations

import argparse
import sys

import numpy as np
from result_line import report  # benchmarks/result_line.py
from scripted_starts import (  # benchmarks/scripted_starts.py
    add_arguments,
    joints_at_limit,
    scripted_starts,
)

from leacl.sim.samplers.sampler import InitSampler
from leacl.spec.model import Name, atoms


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_arguments(parser, "later")
    args = parser.parse_args()
    starts = scripted_starts(args)
    named = [a.args[0] for a in atoms(starts.target.goal) if a.args]
    if not named:
        sys.exit(f"error: {args.stage}'s goal names no object")
    obj = Name(str(getattr(named[0], "text", named[0])))
    scene = starts.scene_env.scene
    model, data = scene.model, scene.data
    box = InitSampler(scene).resolver.place(obj).box
    base = data.xpos[model.body("robot0_base").id]
    rng = np.random.default_rng(0)
    limited: dict[str, int] = {}
    any_limit, offsets = 0, []
    for i in range(args.episodes):
        starts.reset(i, rng)
        at = joints_at_limit(model, data)
        any_limit += bool(at)
        for name in at:
            limited[name] = limited.get(name, 0) + 1
        centre = box.position(data)[:2]
        outward = centre - base[:2]
        outward /= max(float(np.linalg.norm(outward)), 1e-9)
        offsets.append(float((data.site_xpos[scene.index.eef_site_id][:2] - centre) @ outward))
    starts.env.close()
    joints = ", ".join(f"{name} {count}" for name, count in sorted(limited.items())) or "none"
    line = (f"- {args.run}, {args.stage} from {starts.description}, {args.episodes} starts: an "
            f"arm joint at its limit in {any_limit}/{args.episodes} ({joints}); end effector "
            f"beyond {obj.text}'s centre, away from the robot: median {np.median(offsets):+.3f} m "
            f"(range {min(offsets):+.3f} to {max(offsets):+.3f}); checkpoint "
            f"{starts.checkpoint.name} ({starts.steps:,} env steps)")
    report(line, args.out, "benchmarks/arm_posture.py")


if __name__ == "__main__":
    main()
