"""Can the object be put down from where a run's chain hands it over? A scripted place.

Takes a run's newest checkpoint and the start-state buffer of the subtask before ``--stage``
(the end states in which the carry succeeded at its target: what the place subtask starts from)
and, from each of ``--episodes`` of them, runs a scripted controller instead of the policy for
the stage's horizon (or ``--horizon`` steps): the end effector moves the object's xy onto the
support's (proportional, full speed beyond 5 cm), and once within ``--align`` m it descends at
half speed with the fingers closed. With ``--release H`` the fingers open once the object's
bottom is within H m of the support's top (and stay open); without it the object is held until
the goal holds. Success is the stage's own goal at its target (an `On` literal names the object
and the support; without one, a `Proximity` literal does: a lower). Also reports the object's
tilt at the start (the cosine between its z axis and the world's) and the gripper's (its
approach axis from straight down): a hold in which the object hangs tilted is one the policy
must correct; and how many starts have an arm joint at its limit (`scripted_starts.AT_LIMIT`):
a stretched arm cannot move the object where it must go. Actions follow the plan's control
mode.

    python3 benchmarks/scripted_place.py runs/bench_bowl_v4/leacl-s0 --stage place_bowl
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

FULL_SPEED = 0.05
"""Position error (m) at which the scripted controller commands a full-scale action."""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_arguments(parser, "place")
    parser.add_argument("--align", type=float, default=0.02,
                        help="xy error (m) below which the object is lowered")
    parser.add_argument("--release", type=float, default=None,
                        help="open the fingers once the object's bottom is this close (m) "
                             "above the support's top (default: never open)")
    parser.add_argument("--wait", type=int, default=0,
                        help="steps to hold still, fingers closed, before moving")
    parser.add_argument("--horizon", type=int, default=None,
                        help="steps per episode (default: the stage's horizon)")
    args = parser.parse_args()
    starts = scripted_starts(args)
    goal_atoms = list(atoms(starts.target.goal))
    target = ([a for a in goal_atoms if a.predicate == "On"]
              or [a for a in goal_atoms if a.predicate == "Proximity"])
    if not target:
        sys.exit(f"error: {args.stage}'s goal has no On or Proximity literal to place by")
    obj, support = (Name(str(getattr(arg, "text", arg))) for arg in target[0].args[:2])
    horizon = args.horizon or starts.stage.horizon
    scene_env = starts.scene_env
    scene = scene_env.scene
    resolver = InitSampler(scene).resolver
    obj_box, support_box = resolver.place(obj).box, resolver.place(support).box
    obj_body = resolver.entity_body(obj)
    rng = np.random.default_rng(0)
    placed, tilts, swing, wrist, limited = 0, [], [], [], []
    for i in range(args.episodes):
        starts.reset(i, rng)
        data = scene.data
        tilts.append(float(data.xmat[obj_body].reshape(3, 3)[2, 2]))
        swing.append(float(np.linalg.norm(data.cvel[obj_body][:3])))
        approach = data.site_xmat[scene.index.eef_site_id].reshape(3, 3)[:, 2]
        wrist.append(float(np.degrees(np.arccos(np.clip(-approach[2], -1.0, 1.0)))))
        limited.append(joints_at_limit(scene.model, data))
        released = False
        for step in range(horizon):
            error = support_box.position(data)[:2] - obj_box.position(data)[:2]
            gap = float(obj_box.aabb(data)[0][2] - support_box.aabb(data)[1][2])
            action = np.zeros(scene_env.action_space.shape, dtype=np.float32)
            if step < args.wait:
                error = np.full(2, np.inf)  # hold still: no xy motion, no descent
            else:
                action[:2] = np.clip(error / FULL_SPEED, -1.0, 1.0)
            if np.linalg.norm(error) < args.align:
                action[2] = -0.5
            released = released or (args.release is not None and gap < args.release
                                    and np.linalg.norm(error) < args.align)
            action[-1] = -1.0 if released else 1.0
            if scene_env.step(action)[4]["is_success"]:
                placed += 1
                break
    starts.env.close()
    waited = f"wait {args.wait} steps, " if args.wait else ""
    mode = (f"released {args.release} m above the support" if args.release is not None
            else "held until the goal holds")
    tilt = np.array(tilts)
    at_limit = sorted({name for names in limited for name in names})
    line = (f"- {args.run.name}, {args.stage}: a scripted place ({waited}align within "
            f"{args.align} m, lower, {mode}; {horizon} steps) reaches the goal from "
            f"{placed}/{args.episodes} "
            f"{starts.description} ({placed / args.episodes:.0%}); object tilt cos at the start: "
            f"median {np.median(tilt):.2f}, {np.mean(tilt < 0.9):.0%} below 0.9 (median "
            f"{np.degrees(np.arccos(np.median(tilt))):.0f}°); gripper tilt from pointing down: "
            f"median {np.median(wrist):.0f}°; angular speed at the start: median "
            f"{np.median(swing):.2f} rad/s; an arm joint at its limit in "
            f"{sum(map(bool, limited))}/{args.episodes} starts ({', '.join(at_limit) or 'none'}); "
            f"checkpoint {starts.checkpoint.name} "
            f"({starts.steps:,} env steps, grasp rule {starts.plan.grasp_rule}, control "
            f"{starts.plan.control})")
    report(line, args.out, "benchmarks/scripted_place.py")


if __name__ == "__main__":
    main()
