"""Each subtask of a run at its target: success with the policy's mean action against success
with actions sampled from it, as PPO acts while training.

A subtask the teacher sees succeed in training (sampled actions) can still fail the completion
check and the chained evaluation, which act with the mean; this shows how far apart the two are.
Subtask k starts as in training (from the checkpoint's start-state buffers); episode i of both
modes is reset with seed ``--seed`` + i, so both see the same starts;
the sampled actions are seeded too.

    python3 benchmarks/sampled_success.py benchmarks/results/grid/cells/drawer/leacl-s0/run
"""

from __future__ import annotations

import argparse
from pathlib import Path

import torch
from result_line import report  # benchmarks/result_line.py
from run_dir import checkpointed_run_or_exit  # benchmarks/run_dir.py

from leacl.train.ppo import fast_distributions


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path, help="a run directory with checkpoints")
    parser.add_argument("--episodes", type=int, default=20, help="episodes per subtask and mode")
    parser.add_argument("--seed", type=int, default=777)
    parser.add_argument("--out", type=Path, default=None, help="append the result here (.md)")
    args = parser.parse_args()
    if args.episodes < 1:
        parser.error(f"--episodes must be >= 1, got {args.episodes}")
    run = checkpointed_run_or_exit(args.run)
    env = run.env_args.build()
    rates: list[str] = []
    with fast_distributions():
        for k, stage in enumerate(run.stages):
            wins = {}
            for deterministic in (True, False):
                run.restore()  # the same starts for both modes
                torch.manual_seed(args.seed)  # the sampled actions, reproducibly
                wins[deterministic] = 0
                for i in range(args.episodes):
                    env.queue_episode(run.curriculum.episode_for(k, None))
                    obs, _ = env.reset(seed=args.seed + i)
                    while True:
                        action = run.policy.predict(obs, deterministic=deterministic)[0]
                        obs, _, terminated, truncated, info = env.step(action)
                        if terminated or truncated:
                            wins[deterministic] += bool(info.get("is_success"))
                            break
            rates.append(f"{stage.name} {wins[True] / args.episodes:.2f} mean / "
                         f"{wins[False] / args.episodes:.2f} sampled")
    line = (f"- {args.run}, checkpoint {run.checkpoint.name} ({run.progress['steps']:,} env "
            f"steps), {args.episodes} episodes per subtask and mode: " + ", ".join(rates))
    report(line, args.out, "benchmarks/sampled_success.py")


if __name__ == "__main__":
    main()
