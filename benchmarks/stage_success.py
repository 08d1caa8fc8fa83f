"""Each subtask of a run alone at its target, with the policy of the run's newest checkpoint.

Subtask k starts as in training (from the checkpoint's start-state buffer of subtask k-1 when
it starts `previous`) and runs the deterministic policy for ``--episodes`` held-out episodes
(the trainer's own completion check, `train.callbacks.stage_success`, episode i reset with
seed ``--seed`` + i). Shows whether subtasks declared mastered earlier still hold at the end.
``--starts oldest|newest`` keeps only the oldest or newest ``--part`` end states of every
buffer: whether a subtask still handles the starts the earlier subtask produces now.

    python3 benchmarks/stage_success.py runs/bench_bowl_v2/leacl-s0 --episodes 40
"""

from __future__ import annotations

import argparse
from pathlib import Path

from result_line import report  # benchmarks/result_line.py
from run_dir import checkpointed_run_or_exit  # benchmarks/run_dir.py

from leacl.train.callbacks import stage_success
from leacl.train.episode_pool import EpisodePool


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path, help="a run directory with checkpoints")
    parser.add_argument("--episodes", type=int, default=40)
    parser.add_argument("--seed", type=int, default=777)
    parser.add_argument("--starts", choices=("all", "oldest", "newest"), default="all",
                        help="which end states of each start buffer to start from")
    parser.add_argument("--part", type=int, default=100,
                        help="how many end states --starts oldest|newest keeps per buffer")
    parser.add_argument("--out", type=Path, default=None, help="append the result here (.md)")
    args = parser.parse_args()
    if args.part < 1:
        parser.error(f"--part must be >= 1, got {args.part}")
    run = checkpointed_run_or_exit(args.run)
    buffers = run.buffers
    if args.starts != "all":
        buffers = {key: (starts[:args.part] if args.starts == "oldest" else starts[-args.part:])
                   for key, starts in buffers.items()}
    pool = EpisodePool(2)
    try:
        rates = []
        for k in range(len(run.stages)):  # each from the checkpoint's buffers, not the checks' ends
            run.restore(buffers)
            rates.append(stage_success(run.policy, pool, run.env_args, run.curriculum, k,
                                       args.episodes, args.seed))
    finally:
        pool.close()
    starts = "" if args.starts == "all" else f", from the {args.starts} {args.part} starts"
    line = (f"- {args.run}, checkpoint {run.checkpoint.name} ({run.progress['steps']:,} env "
            f"steps), {args.episodes} episodes each{starts}: "
            + ", ".join(f"{s.name} {r:.3f}" for s, r in zip(run.stages, rates, strict=True)))
    report(line, args.out, "benchmarks/stage_success.py")


if __name__ == "__main__":
    main()
