"""Where and how a run's chained episodes fail: the subtask each failure ended on, and its state.

Runs `leacl evaluate`'s chained episodes (LIBERO's initial states of the target, then seeded arm
noise; the greedy policy, frozen subtask policies included) and, for every episode that ends
without success (a chain ends only at success or at the plan's total horizon), reports the
subtask it was on, how many of the horizon's steps that subtask had used, whether the object
that subtask moves (the first object its goal names, the hand aside) was still held at the end
(each finger pad on it, under the plan's grasp rule), whether an arm joint was at its range's
end (`scripted_starts.AT_LIMIT`; which joints), and which atoms of its goal were unmet. For
every subtask also the joints at their limits when the chain handed it over (its first step),
counted separately over the chains that passed it and those that failed on it: does a posture
at the handover predict the failure?
Per subtask: ``failures (held at the end / not held; arm at a joint limit; median steps in the
subtask; the most common unmet atoms; the range of its policy's action standard deviations)``
— the last, how much noise the sampled policy it was trained as adds to the greedy action.
Shows whether the chain loses its episodes by drops, by a subtask that stalls with the object
in hand, or by slow earlier subtasks using up the horizon.

    python3 benchmarks/chain_failures.py benchmarks/results/bowl_proof_run16c_run --episodes 200
"""

from __future__ import annotations

import argparse
from collections import Counter

import numpy as np
from result_line import report  # benchmarks/result_line.py
from run_dir import add_chain_arguments, chained_run, held_tests  # benchmarks/run_dir.py
from scripted_starts import joints_at_limit  # benchmarks/scripted_starts.py

from leacl.train.chain import greedy_policy


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_chain_arguments(parser, 200, "the starts beyond LIBERO's file")
    args = parser.parse_args()
    stages, run_policy, evaluator = chained_run(args.run)
    greedy = greedy_policy(run_policy)
    scene = evaluator.env.scene
    moved, held = held_tests(stages, scene)
    failures: list[Counter[str]] = [Counter() for _ in stages]
    holding = [0] * len(stages)
    limited: list[Counter[str]] = [Counter() for _ in stages]
    handed: dict[int, list[str]] = {}  # this episode's subtasks: joints at a limit at handover
    at_handover = {outcome: [Counter[str]() for _ in stages] for outcome in ("passed", "failed")}

    def policy(obs: np.ndarray) -> np.ndarray:
        handed.setdefault(int(run_policy.stage_of(obs)),
                          joints_at_limit(scene.model, scene.data))
        return greedy(obs)

    used: list[list[int]] = [[] for _ in stages]
    successes = 0
    try:
        for episode in evaluator.episodes(policy, args.episodes, args.seed):
            data = scene.data
            k = len(stages) if episode.success else min(episode.reached, len(stages) - 1)
            for j, joints in handed.items():
                tally = at_handover["passed" if j < k else "failed"][j]
                tally.update(["chains", *(["any", *joints] if joints else [])])
            handed.clear()
            if episode.success:
                successes += 1
                continue
            test = held[k]
            holding[k] += test is not None and test(data)
            if at_limit := joints_at_limit(scene.model, data):
                limited[k].update(["any", *at_limit])
            used[k].append(episode.steps - (episode.switch_steps[-1] if episode.switch_steps
                                            else 0))
            failures[k].update(text for text, ok in evaluator.goals[k].atoms_status(data)
                               if not ok)
    finally:
        evaluator.close()
    parts = []
    for k, stage in enumerate(stages):
        count = len(used[k])
        handed_over = {outcome: tally[k] for outcome, tally in at_handover.items()
                       if tally[k]["chains"]}
        if not (count or handed_over):  # no chain reached this subtask
            continue
        handover = "joints at a limit when handed over: " + "; ".join(
            f"{outcome} {n['any']}/{n['chains']}{joint_names(n)}"
            for outcome, n in handed_over.items())
        if not count:
            parts.append(f"{stage.name} 0 ({handover})")
            continue
        unmet = ", ".join(f"{text} {n}" for text, n in failures[k].most_common(2))
        std = run_policy.policy_for(k).log_std.detach().exp().numpy()
        parts.append(f"{stage.name} {count} ({moved[k]} held at the end {holding[k]} / not "
                     f"{count - holding[k]}; arm at a joint limit {limited[k]['any']}"
                     f"{joint_names(limited[k])}; "
                     f"median {int(np.median(used[k]))} steps in it; "
                     f"unmet {unmet}; action std {std.min():.2f}-{std.max():.2f}; {handover})")
    report(f"- {args.run}, {args.episodes} chained episodes, seed {args.seed}, horizon "
           f"{evaluator.horizon}: {successes} succeeded; failures by subtask: "
           + ("; ".join(parts) or "none"), args.out, "benchmarks/chain_failures.py")


def joint_names(counts: Counter[str]) -> str:
    """`` (joint n, ...)`` for the joints counted, or nothing."""
    named = [f"{name} {n}" for name, n in counts.most_common() if name not in ("any", "chains")]
    return f" ({', '.join(named)})" if named else ""


if __name__ == "__main__":
    main()
