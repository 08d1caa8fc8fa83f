"""How secure are a run's grasps? Lift straight up from the grasp subtask's successful ends.

Takes a run's newest checkpoint, the start-state buffer of the subtask before ``--stage`` (the
end states in which the grasp subtask succeeded at its target, exactly what ``--stage`` trains
from), and from each of ``--episodes`` of them runs a scripted controller instead of the
policy: end effector straight up at full speed, fingers fully closed, for the stage's horizon.
Success is the stage's own goal at its target. If a scripted lift fails from a start, no policy
can be blamed: the grasp it starts from does not hold the object. Each start is also checked
against the stage's init literals under the `pinch` grasp rule (docs/task-language.md,
"Grasped"): how many of the liftable and of the other starts it accepts. Prints the result and,
with ``--out``, writes it with the command.

    python3 benchmarks/scripted_lift.py runs/bench_bowl_v3/leacl-s0 --stage lift_bowl
"""

from __future__ import annotations

import argparse

import numpy as np
from result_line import report  # benchmarks/result_line.py
from scripted_starts import add_arguments, scripted_starts  # benchmarks/scripted_starts.py

from leacl.sim.names import NameResolver
from leacl.sim.predicates import compile_formula
from leacl.spec.model import And


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_arguments(parser, "lift")
    args = parser.parse_args()
    starts = scripted_starts(args)
    plan, target, scene_env = starts.plan, starts.target, starts.scene_env
    scene = scene_env.scene
    pinched = compile_formula(And(target.init), scene.model, plan.problem, resolver=NameResolver(
        scene.model, plan.problem, grasp_rule="pinch"))
    rng = np.random.default_rng(0)
    action = np.zeros(scene_env.action_space.shape, dtype=np.float32)
    action[2], action[-1] = 1.0, 1.0  # up, fingers closed
    lifted = 0
    accepted = {True: 0, False: 0}  # pinch-accepted starts, by whether they lifted
    for i in range(args.episodes):
        starts.reset(i, rng)
        pinch = pinched(scene.data)
        success = False
        for _ in range(starts.stage.horizon):
            if scene_env.step(action)[4]["is_success"]:
                success = True
                break
        lifted += success
        accepted[success] += pinch
    starts.env.close()
    failed = args.episodes - lifted
    line = (f"- {args.run.name}, {args.stage}: a scripted straight-up lift reaches the goal from "
            f"{lifted}/{args.episodes} {starts.description} ({lifted / args.episodes:.0%}); the "
            f"pinch rule accepts {accepted[True]}/{lifted} of those and {accepted[False]}/{failed}"
            f" of the others; checkpoint {starts.checkpoint.name} ({starts.steps:,} env steps, "
            f"grasp rule {plan.grasp_rule})")
    report(line, args.out, "benchmarks/scripted_lift.py")


if __name__ == "__main__":
    main()
