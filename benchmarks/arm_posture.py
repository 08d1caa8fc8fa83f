"""Which arm posture does a run's chain hand a subtask? Joint limits and the grasp's side.

From the starts of ``--stage`` (the end states kept for the subtask before it, or with
``--constructed`` its init literals built by the samplers), reports how many starts have an arm
joint within `scripted_starts.AT_LIMIT` rad of its range's end (the elbow at its limit is a
straight arm, which can neither reach further nor bend down), and where the end effector is
relative to the object the stage's goal names: its offset from the object's centre along the
horizontal line from the robot's base to the object (positive = the object's far side).
With ``--policy``, the run's deterministic policy then plays the stage from each start, and the
line adds in how many episodes an arm joint reaches its limit, at which step (median), and the
policy's mean vertical action (+1 = up at full speed) over the steps before it (the whole
episode where no joint reaches a limit).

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
from leacl.train.evaluate import load_run_policy


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_arguments(parser, "later")
    parser.add_argument("--policy", action="store_true",
                        help="also play the stage with the run's policy and report when the "
                             "arm first reaches a joint limit")
    args = parser.parse_args()
    starts = scripted_starts(args)
    named = [a.args[0] for a in atoms(starts.target.goal)
             if a.args and isinstance(a.args[0], Name)]
    if not named:
        sys.exit(f"error: {args.stage}'s goal names no object")
    obj = named[0]
    scene = starts.scene_env.scene
    model, data = scene.model, scene.data
    box = InitSampler(scene).resolver.place(obj).box
    base = data.xpos[model.body("robot0_base").id]
    rng = np.random.default_rng(0)
    limited: dict[str, int] = {}
    any_limit, offsets = 0, []
    reached: list[int] = []
    vertical: list[float] = []
    policy = load_run_policy(args.run, starts.checkpoint) if args.policy else None
    for i in range(args.episodes):
        obs = starts.reset(i, rng)
        at = joints_at_limit(model, data)
        any_limit += bool(at)
        for name in at:
            limited[name] = limited.get(name, 0) + 1
        centre = box.position(data)[:2]
        outward = centre - base[:2]
        outward /= max(float(np.linalg.norm(outward)), 1e-9)
        offsets.append(float((data.site_xpos[scene.index.eef_site_id][:2] - centre) @ outward))
        if policy is None or at:
            continue
        for step in range(1, starts.stage.horizon + 1):
            action = policy.predict(obs, deterministic=True)[0]
            vertical.append(float(action[2]))
            obs = starts.scene_env.step(action)[0]
            if joints_at_limit(model, data):
                reached.append(step)
                break
    starts.env.close()
    joints = ", ".join(f"{name} {count}" for name, count in sorted(limited.items())) or "none"
    line = (f"- {args.run}, {args.stage} from {starts.description}, {args.episodes} starts: an "
            f"arm joint at its limit in {any_limit}/{args.episodes} ({joints}); end effector "
            f"beyond {obj.text}'s centre, away from the robot: median {np.median(offsets):+.3f} m "
            f"(range {min(offsets):+.3f} to {max(offsets):+.3f}); checkpoint "
            f"{starts.checkpoint.name} ({starts.steps:,} env steps)")
    if policy is not None:
        free = args.episodes - any_limit
        when = f", at step {np.median(reached):.0f} (median)" if reached else ""
        line += (f"; the policy from the {free} starts with no joint at a limit: a joint "
                 f"reaches its limit in {len(reached)}/{free}{when}; mean vertical action before "
                 f"that {np.mean(vertical):+.2f}")
    report(line, args.out, "benchmarks/arm_posture.py")


if __name__ == "__main__":
    main()
