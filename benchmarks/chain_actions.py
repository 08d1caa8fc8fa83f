"""Chained episodes of a run's policy with greedy and with sampled actions, on the same starts.

`leacl evaluate` runs the policy's mean action (greedy); training ran actions sampled from its
Gaussian. This runs the modes of ``--modes`` on the evaluation's starts (LIBERO's initial
states of the target, then seeded arm noise; episode i of every mode starts the same) and
reports, per mode, the chained success and how often each subtask was reached: whether the
greedy policy gets stuck where the sampled one tries again. Modes: ``greedy``, ``sampled``, and
``overrun``: greedy while the current subtask has run at most its own horizon (what it trained
for), sampled once it has run longer.

    python3 benchmarks/chain_actions.py benchmarks/results/bowl_proof_run8_run --episodes 50
"""

from __future__ import annotations

import argparse
import sys

import numpy as np
from result_line import report  # benchmarks/result_line.py
from run_dir import add_chain_arguments, chained_run  # benchmarks/run_dir.py
from stable_baselines3.common.utils import set_random_seed

from leacl.train.chain import greedy_policy
from leacl.train.ppo import fast_distributions


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_chain_arguments(parser, 50, "starts and sampled actions")
    parser.add_argument("--modes", default="greedy,sampled",
                        help="comma-separated: greedy, sampled, overrun")
    args = parser.parse_args()
    modes = args.modes.split(",")
    if unknown := sorted(set(modes) - {"greedy", "sampled", "overrun"}):
        sys.exit(f"error: --modes {args.modes}: unknown {', '.join(unknown)}; "
                 "choose from greedy, sampled, overrun")
    stages, run_policy, evaluator = chained_run(args.run)
    set_random_seed(args.seed)

    def sampled(obs: np.ndarray) -> np.ndarray:
        return run_policy.predict(obs, deterministic=False)[0]

    horizons = [s.horizon for s in stages]
    in_subtask = {"stage": -1, "steps": 0}  # the subtask acting now and its steps so far

    def overrun(obs: np.ndarray) -> np.ndarray:
        k = int(run_policy.stage_of(obs))
        if k != in_subtask["stage"]:
            in_subtask["stage"], in_subtask["steps"] = k, 0
        in_subtask["steps"] += 1
        return run_policy.predict(obs, deterministic=in_subtask["steps"] <= horizons[k])[0]

    policies = {"greedy": greedy_policy(run_policy), "sampled": sampled, "overrun": overrun}

    parts = []
    try:
        with fast_distributions():
            for mode in modes:
                policy = policies[mode]
                reached = np.zeros(len(stages), dtype=np.int64)
                successes = 0
                for episode in evaluator.episodes(policy, args.episodes, args.seed):
                    in_subtask["stage"] = -1  # the next episode starts on subtask 1 afresh
                    reached[: episode.reached] += 1
                    successes += episode.success
                chain = ", ".join(f"{s.name} {n}" for s, n in zip(stages, reached, strict=True))
                parts.append(f"{mode}: {successes}/{args.episodes} (reached: {chain})")
    finally:
        evaluator.close()
    report(f"- {args.run}, {args.episodes} chained episodes, seed {args.seed}: "
           + "; ".join(parts), args.out, "benchmarks/chain_actions.py")


if __name__ == "__main__":
    main()
