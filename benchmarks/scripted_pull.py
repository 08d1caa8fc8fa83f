"""Can small steps open the drawer? Pull along its axis from the grasp subtask's successful ends.

Takes a run's newest checkpoint and the start-state buffer of the subtask before ``--stage``
(the end states in which the grasp succeeded: what the opening subtask trains from), and from
each of ``--episodes`` of them runs a scripted controller instead of the policy: the end
effector moved along the opened part's joint axis, the way it opens, at ``--speed`` of the
controller's full step, fingers fully closed, for the stage's horizon. Success is the stage's
own goal at its target; also reported is the mean furthest joint progress (the share of the
way from LIBERO's rest edge to its active edge, what LEAGUE's opening potential pays for;
docs/training.md, "LEAGUE's dense rewards"). If a scripted pull fails, the subtask's goal
cannot be reached by pulling from there. Prints the result and, with ``--out``, writes it with
the command.

    python3 benchmarks/scripted_pull.py benchmarks/results/grid/cells/drawer/leacl-s0/run \
        --stage pull_bottom_drawer_open
"""

from __future__ import annotations

import argparse
import sys

import numpy as np
from result_line import report  # benchmarks/result_line.py
from scripted_starts import add_arguments, scripted_starts  # benchmarks/scripted_starts.py

from leacl.sim.names import NameResolver
from leacl.spec.model import Atom, Name


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_arguments(parser, "opening")
    parser.add_argument("--speed", type=float, default=1.0,
                        help="share of the controller's full step, in (0, 1]")
    args = parser.parse_args()
    if not 0.0 < args.speed <= 1.0:
        parser.error(f"--speed must be in (0, 1], got {args.speed}")
    starts = scripted_starts(args)
    scene = starts.scene_env.scene
    goal = starts.target.goal
    if not (isinstance(goal, Atom) and goal.predicate.lower() == "open"):
        sys.exit(f"error: {args.stage}'s goal is not one Open atom")
    x = goal.args[0]
    assert isinstance(x, Name)
    rule = NameResolver(scene.model, starts.plan.problem).joints(x)
    joint = int(rule.joint_ids[0])
    opening = -1.0 if rule.decreasing else 1.0  # the way along the joint's axis that opens it
    action = np.zeros(starts.scene_env.action_space.shape, dtype=np.float32)
    action[-1] = 1.0  # fingers closed
    rng = np.random.default_rng(0)
    opened, furthest = 0, []
    for i in range(args.episodes):
        starts.reset(i, rng)
        best, success = 0.0, False
        for _ in range(starts.stage.horizon):
            action[:3] = args.speed * opening * scene.data.xaxis[joint]
            info = starts.scene_env.step(action)[4]
            best = max(best, rule.progress(scene.data))
            if info["is_success"]:
                success = True
                break
        opened += success
        furthest.append(best)
    starts.env.close()
    line = (f"- {args.run.parent.name}, {args.stage}: a scripted pull along the joint axis at "
            f"{args.speed:g} of full speed reaches the goal from {opened}/{args.episodes} "
            f"{starts.description} ({opened / args.episodes:.0%}); furthest joint progress "
            f"{np.mean(furthest):.2f} on average (min {min(furthest):.2f}); checkpoint "
            f"{starts.checkpoint.name} ({starts.steps:,} env steps)")
    report(line, args.out, "benchmarks/scripted_pull.py")


if __name__ == "__main__":
    main()
