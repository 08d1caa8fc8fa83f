"""The arm's posture when a chain hands each subtask over: joint angles and the hand's height.

Runs a run's chained episodes (as `leacl evaluate`: LIBERO's initial states, then seeded arm
noise; the greedy policy) and, at the first step of each subtask, records the arm's joint
angles and the hand's height (the gripper site's z, m). Per subtask: how many chains reached
it, the median of each joint over them, the hand's median height, and how many had each joint
within `scripted_starts.AT_LIMIT` of its range's end (which end: low or high). Shows the posture
a subtask inherits, e.g. an arm stretched straight (elbow ``robot0_joint4`` at its high end).

    python3 benchmarks/handover_postures.py benchmarks/results/bowl_proof_run18_run --episodes 20
"""

from __future__ import annotations

import argparse

import numpy as np
from result_line import report  # benchmarks/result_line.py
from run_dir import add_chain_arguments, chained_run  # benchmarks/run_dir.py
from scripted_starts import AT_LIMIT  # benchmarks/scripted_starts.py

from leacl.sim.robot import ARM_JOINTS
from leacl.train.chain import greedy_policy


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_chain_arguments(parser, 20, "the starts beyond LIBERO's file")
    args = parser.parse_args()
    stages, run_policy, evaluator = chained_run(args.run)
    greedy = greedy_policy(run_policy)
    scene = evaluator.env.scene
    model, data = scene.model, scene.data
    ids = [model.joint(name).id for name in ARM_JOINTS]
    qpos_adr, ranges = model.jnt_qposadr[ids], model.jnt_range[ids]
    postures: list[list[np.ndarray]] = [[] for _ in stages]  # per subtask: (q..., hand z)
    seen: set[int] = set()

    def policy(obs: np.ndarray) -> np.ndarray:
        k = int(run_policy.stage_of(obs))
        if k not in seen:
            seen.add(k)
            hand_z = data.site_xpos[scene.index.eef_site_id][2]
            postures[k].append(np.append(data.qpos[qpos_adr], hand_z))
        return greedy(obs)

    try:
        for _ in evaluator.episodes(policy, args.episodes, args.seed):
            seen.clear()
    finally:
        evaluator.close()
    parts = []
    for stage, rows in zip(stages, postures, strict=True):
        if not rows:
            continue
        table = np.array(rows)
        q, hand_z = table[:, :-1], table[:, -1]
        median = ", ".join(f"q{j + 1} {v:.2f}" for j, v in enumerate(np.median(q, axis=0)))
        limits = []
        for j, name in enumerate(ARM_JOINTS):
            low = int(np.sum(q[:, j] - ranges[j, 0] < AT_LIMIT))
            high = int(np.sum(ranges[j, 1] - q[:, j] < AT_LIMIT))
            limits += [f"{name} low {low}"] * bool(low) + [f"{name} high {high}"] * bool(high)
        parts.append(f"{stage.name} {len(rows)} (median {median}; hand z {np.median(hand_z):.2f}"
                     f" m; at a limit: {', '.join(limits) or 'none'})")
    report(f"- {args.run}, {args.episodes} chained episodes, seed {args.seed}, posture at each "
           "subtask's first step: " + "; ".join(parts), args.out,
           "benchmarks/handover_postures.py")


if __name__ == "__main__":
    main()
