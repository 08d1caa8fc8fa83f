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
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
from result_line import report  # benchmarks/result_line.py

from leacl.plan import instantiate, load_plan
from leacl.sim.names import NameResolver
from leacl.sim.predicates import compile_formula
from leacl.spec import format_formula
from leacl.spec.instance import Instance
from leacl.spec.model import And
from leacl.train.checkpoint import latest_checkpoint, read_checkpoint
from leacl.train.curriculum import Curriculum
from leacl.train.episode_env import EnvArgs
from leacl.train.stages import stages_for


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path, help="a run directory with checkpoints")
    parser.add_argument("--stage", required=True, help="the lift subtask's name")
    parser.add_argument("--episodes", type=int, default=30)
    parser.add_argument("--constructed", action="store_true",
                        help="start instead from the stage's init literals built by the "
                             "samplers on LIBERO's initial states (a constructed hold)")
    parser.add_argument("--out", type=Path, default=None, help="append the result here (.md)")
    args = parser.parse_args()
    plan = load_plan(args.run / "plan.yaml")
    stages = stages_for(plan, "leacl")
    names = [s.name for s in stages]
    if args.stage not in names[1:]:
        sys.exit(f"error: --stage must name a subtask after the first; the plan has {names}")
    k = names.index(args.stage)
    ckpt = latest_checkpoint(args.run, [])
    if ckpt is None:
        sys.exit(f"error: {args.run} has no complete checkpoint")
    curriculum = Curriculum(stages, teacher="ladder-adr", teacher_hp={}, seed=0,
                            replay_fraction=0.0, start_buffer=10**6)
    state, buffers, progress = read_checkpoint(ckpt)
    curriculum.load_state_dict(state, buffers)
    pool = curriculum.buffers[k - 1]
    if not pool:
        sys.exit(f"error: no end states of {names[k - 1]} in {ckpt}")
    stage = stages[k]
    env = EnvArgs.for_plan(plan, stage.horizon, curriculum.encoder.dim).build()
    scene_env = env.env.unwrapped
    target = instantiate(stage.subtask)
    goal_only = Instance(goal=target.goal, start="previous")
    scene = scene_env.scene
    pinched = compile_formula(And(target.init), scene.model, plan.problem, resolver=NameResolver(
        scene.model, plan.problem, grasp_rule="pinch"))
    rng = np.random.default_rng(0)
    action = np.zeros(scene_env.action_space.shape, dtype=np.float32)
    action[2], action[-1] = 1.0, 1.0  # up, fingers closed
    lifted = 0
    accepted = {True: 0, False: 0}  # pinch-accepted starts, by whether they lifted
    for i in range(args.episodes):
        if args.constructed:
            scene_env.reset(seed=i, options={"instance": replace(target, start="reset")})
        else:
            start = pool[int(rng.integers(len(pool)))]
            scene_env.reset(seed=i, options={"sim_state": start, "instance": goal_only})
        pinch = pinched(scene.data)
        success = False
        for _ in range(stage.horizon):
            if scene_env.step(action)[4]["is_success"]:
                success = True
                break
        lifted += success
        accepted[success] += pinch
    env.close()
    starts = (f"holds constructed by the samplers ({', '.join(map(format_formula, target.init))})"
              if args.constructed else f"{names[k - 1]} end states")
    failed = args.episodes - lifted
    line = (f"- {args.run.name}, {args.stage}: a scripted straight-up lift reaches the goal from "
            f"{lifted}/{args.episodes} {starts} ({lifted / args.episodes:.0%}); the pinch rule "
            f"accepts {accepted[True]}/{lifted} of those and {accepted[False]}/{failed} of the "
            f"others; checkpoint {ckpt.name} ({progress['steps']:,} env steps, grasp rule "
            f"{plan.grasp_rule})")
    report(line, args.out, "benchmarks/scripted_lift.py")


if __name__ == "__main__":
    main()
