"""How a learned subtask fails: the policy from its chained starts, each failure's end state.

Takes a run's newest checkpoint, runs the deterministic policy on subtask ``--stage`` at its
target from the end states kept for the subtask before it (what it trains and chains from;
drawn uniformly), or with ``--constructed`` from its init literals built on LIBERO's initial
states, and classifies every episode that ends without success: whether an object the goal
names was held at the start and lost on the way (each finger pad on it, under the plan's grasp
rule; the step it was first lost), and which atoms of the goal fail at the end; also the median
height and horizontal distance of the goal's first object from its second at the starts, how
many starts have the first object's origin inside the second's bounding box (where
`Proximity` holds at any tolerance), and the step at which the policy first commands the
fingers open (median over the episodes that do). Shows whether a subtask drops the object,
lets go of it too early, holds it where the goal is not met, or runs out of time. With
``--still`` the arm stands still with the fingers closed instead of the policy moving it: does
the start itself keep its hold?

    python3 benchmarks/stage_failures.py runs/bench_bowl_v6/leacl-s0 --stage carry_bowl
"""

from __future__ import annotations

import argparse
from collections import Counter

import numpy as np
from result_line import report  # benchmarks/result_line.py
from scripted_starts import add_arguments, scripted_starts  # benchmarks/scripted_starts.py

from leacl.sim.geometry import inside
from leacl.sim.predicates import compile_formula, grasped_test
from leacl.sim.samplers.sampler import InitSampler
from leacl.spec.model import Name, atoms
from leacl.spec.vocabulary import EFFECTOR_NAMES
from leacl.train.evaluate import load_run_policy


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_arguments(parser, "learned")
    parser.add_argument("--seed", type=int, default=0, help="draws the starts")
    parser.add_argument("--still", action="store_true",
                        help="keep the arm still, fingers closed, instead of running the policy")
    args = parser.parse_args()
    starts = scripted_starts(args)
    policy = load_run_policy(args.run, starts.checkpoint)  # frozen subtask policies included
    scene_env = starts.scene_env
    still = np.zeros(scene_env.action_space.shape, dtype=np.float32)
    still[-1] = 1.0  # the gripper action closes at +1
    sampler = InitSampler(scene_env.scene)
    goal = compile_formula(starts.target.goal, scene_env.scene.model, sampler.problem,
                           resolver=sampler.resolver)
    named = {str(getattr(arg, "text", arg)) for atom in atoms(starts.target.goal)
             for arg in atom.args}
    objects = sorted(named & set(scene_env.scene.index.objects))
    held = {obj: grasped_test(sampler.resolver, sampler.resolver.place(Name(obj)))
            for obj in objects}
    first = [a for a in next(atoms(starts.target.goal)).args
             if isinstance(a, Name) and a.text not in EFFECTOR_NAMES][:2]  # the hand: no box
    pair = [sampler.resolver.place(name).box for name in first]
    rng = np.random.default_rng(args.seed)
    heights: list[float] = []
    offsets: list[float] = []
    in_box = 0
    opened_at: list[int] = []
    outcomes: Counter[str] = Counter()
    lost_at: list[int] = []
    for i in range(args.episodes):
        obs = starts.reset(i, rng)
        data = scene_env.scene.data
        if len(pair) == 2:
            gap = pair[0].position(data) - pair[1].position(data)
            heights.append(float(gap[2]))
            offsets.append(float(np.linalg.norm(gap[:2])))
            in_box += inside(*pair[1].aabb(data), pair[0].position(data))
        holding = {obj for obj, test in held.items() if test(data)}
        lost: list[str] = []
        success, opened = False, False
        for step in range(1, starts.stage.horizon + 1):
            action = still if args.still else policy.predict(obs, deterministic=True)[0]
            if action[-1] < 0 and not opened:  # the gripper action opens below 0
                opened = True
                opened_at.append(step)
            obs, _, _, _, info = scene_env.step(action)
            if info["is_success"]:
                success = True
                break
            newly = [obj for obj in sorted(holding - set(lost)) if not held[obj](data)]
            if newly and not lost:
                lost_at.append(step)
            lost += newly
        if success:
            outcomes["success"] += 1
            continue
        unmet = " ".join(text for text, ok in goal.atoms_status(data) if not ok) or "-"
        what = f"lost {', '.join(lost)}" if lost else "kept the hold" if holding else "not held"
        outcomes[f"{what}; unmet {unmet}"] += 1
    parts = ", ".join(f"{label}: {n}" for label, n in outcomes.most_common())
    drops = (f"; first lost at step {int(np.median(lost_at))} (median; "
             f"{min(lost_at)}-{max(lost_at)})" if lost_at else "")
    if heights:
        drops += (f"; start height above {first[1].text}: median {np.median(heights):.3f} m, "
                  f"horizontal distance: median {np.median(offsets):.3f} m, inside its "
                  f"bounding box: {in_box}/{args.episodes}")
    if opened_at:
        drops += (f"; fingers first opened at step {int(np.median(opened_at))} (median; "
                  f"{len(opened_at)}/{args.episodes} episodes)")
    actor = "arm still, fingers closed" if args.still else "the policy"
    line = (f"- {args.run}, checkpoint {starts.checkpoint.name} ({starts.steps:,} env steps), "
            f"{args.stage} from {starts.description}, {actor}, {args.episodes} episodes: "
            f"{parts}{drops}")
    report(line, args.out, "benchmarks/stage_failures.py")


if __name__ == "__main__":
    main()
