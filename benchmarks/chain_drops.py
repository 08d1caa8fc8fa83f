"""Where chained episodes drop what they carry: the arm's posture at each drop.

Runs a run's chained episodes (as `leacl evaluate`: LIBERO's initial states, then seeded arm
noise; the greedy policy) and records every **drop**: a step at which the hand stops holding
the object the current subtask moves (`run_dir.held_tests`) after holding it the step before
in the same subtask (for a placing subtask this counts its releases too). Per subtask: the
drops, how many came within `scripted_starts.AT_LIMIT` (and within 0.05 rad) of the wrist's
(``robot0_joint7``) or elbow's (``robot0_joint4``) stop in the 10 steps before, how many came
within `OPENED_BEFORE` steps of an action that commands the gripper open (its last number < 0:
the policy let go; in a subtask run with the gripper closed the command sent is "closed"), the
median hand height at the drop, and the median steps into the subtask. Tells whether a joint at
a stop at the end of a failed chain came before the drop (a cause) or after it (the arm
wandering without the object), and whether a drop was a slip or the policy's own opening.
Subtasks run with the gripper closed where the run's plan says ``gripper: closed`` and, with
``--close NAMES``, in those too (the evaluator's own setting, here on a policy that may have
been trained without it).

    python3 benchmarks/chain_drops.py benchmarks/results/bowl_proof_run19_run --episodes 40
"""

from __future__ import annotations

import argparse
from collections import deque

import numpy as np
from result_line import report  # benchmarks/result_line.py
from run_dir import add_chain_arguments, chained_run, held_tests  # benchmarks/run_dir.py
from scripted_starts import AT_LIMIT  # benchmarks/scripted_starts.py

from leacl.train.chain import greedy_policy

WATCHED = ("robot0_joint7", "robot0_joint4")
"""The joints whose distance to their stops is recorded before each drop: wrist, elbow."""
BEFORE = 10
"""Policy steps before a drop over which the joints' closest approach to a stop is taken."""
NEAR = 0.05
"""A looser "near its stop" (rad) than `AT_LIMIT`, reported beside it."""
OPENED_BEFORE = 5
"""Policy steps before a drop in which an opening command makes it the policy's own."""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_chain_arguments(parser, 40, "the starts beyond LIBERO's file")
    parser.add_argument("--close", default="", metavar="NAMES",
                        help="comma-separated subtasks run with the gripper commanded closed")
    args = parser.parse_args()
    stages, run_policy, evaluator = chained_run(args.run)
    names = [stage.name for stage in stages]
    asked = {name for name in args.close.split(",") if name}
    if asked - set(names):
        parser.error(f"--close: no subtask {sorted(asked - set(names))}; the run has {names}")
    evaluator.grips = [stage.gripper_closed or stage.name in asked for stage in stages]
    closed = {stage.name for stage, grip in zip(stages, evaluator.grips, strict=True) if grip}
    greedy = greedy_policy(run_policy)
    scene = evaluator.env.scene
    model, data = scene.model, scene.data
    moved, held = held_tests(stages, scene)
    ids = [model.joint(name).id for name in WATCHED]
    adr, ranges = model.jnt_qposadr[ids], model.jnt_range[ids]
    margins: deque[np.ndarray] = deque(maxlen=BEFORE)  # per step: each watched joint's margin
    commands: deque[float] = deque(maxlen=OPENED_BEFORE)  # per step: the gripper command sent
    drops: list[list[tuple[np.ndarray, float, int, bool]]] = [[] for _ in stages]
    last: dict[str, int | bool] = {}  # the previous step's subtask, hold and steps in it

    def policy(obs: np.ndarray) -> np.ndarray:
        k = int(run_policy.stage_of(obs))
        q = data.qpos[adr]
        margins.append(np.minimum(q - ranges[:, 0], ranges[:, 1] - q))
        steps_in = int(last["steps_in"]) + 1 if last.get("stage") == k else 0
        test = held[k]
        holding = test is not None and bool(test(data))
        if last.get("stage") == k and last["holding"] and not holding:
            drops[k].append((np.min(margins, axis=0),
                             float(data.site_xpos[scene.index.eef_site_id][2]), steps_in,
                             min(commands, default=1.0) < 0.0))
        last.update(stage=k, holding=holding, steps_in=steps_in)
        action = greedy(obs)
        commands.append(1.0 if evaluator.env.gripper_closed else float(action[-1]))
        return action

    successes = 0
    try:
        for episode in evaluator.episodes(policy, args.episodes, args.seed):
            successes += episode.success
            last.clear()
            margins.clear()
            commands.clear()
    finally:
        evaluator.close()
    parts = []
    for k, stage in enumerate(stages):
        if not drops[k]:
            continue
        closest = np.array([m for m, _, _, _ in drops[k]])
        near = ", ".join(
            f"{name} within {AT_LIMIT} {int(np.sum(closest[:, j] < AT_LIMIT))} / within {NEAR} "
            f"{int(np.sum(closest[:, j] < NEAR))}" for j, name in enumerate(WATCHED))
        opened = sum(o for _, _, _, o in drops[k])
        parts.append(f"{stage.name} {len(drops[k])} of {moved[k]} ({near} in the {BEFORE} steps "
                     f"before; {opened} within {OPENED_BEFORE} steps of an opening command; "
                     f"hand z median {np.median([z for _, z, _, _ in drops[k]]):.2f} m; "
                     f"median {int(np.median([s for _, _, s, _ in drops[k]]))} steps into it)")
    closing = f", gripper closed in {', '.join(sorted(closed))}" if closed else ""
    report(f"- {args.run}, {args.episodes} chained episodes, seed {args.seed}{closing}, "
           f"{successes} succeeded; drops by subtask: {'; '.join(parts) or 'none'}", args.out,
           "benchmarks/chain_drops.py")


if __name__ == "__main__":
    main()
