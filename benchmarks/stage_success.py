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
import sys
from pathlib import Path

from result_line import report  # benchmarks/result_line.py

from leacl.plan import load_plan
from leacl.train.callbacks import stage_success
from leacl.train.checkpoint import latest_checkpoint, read_checkpoint
from leacl.train.config import TrainConfig
from leacl.train.curriculum import Curriculum
from leacl.train.episode_env import EnvArgs
from leacl.train.episode_pool import EpisodePool
from leacl.train.evaluate import load_run_policy
from leacl.train.stages import stages_for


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
    ckpt = latest_checkpoint(args.run, [])
    if ckpt is None:
        sys.exit(f"error: {args.run} has no complete checkpoint")
    config = TrainConfig.load(args.run / "config.yaml")
    plan = load_plan(args.run / "plan.yaml")
    stages = stages_for(plan, config.method)
    curriculum = Curriculum(stages, teacher=config.teacher, teacher_hp=config.teacher_hp,
                            seed=0, replay_fraction=0.0, start_buffer=config.start_buffer)
    state, buffers, progress = read_checkpoint(ckpt)
    if args.starts != "all":
        buffers = {key: (starts[:args.part] if args.starts == "oldest" else starts[-args.part:])
                   for key, starts in buffers.items()}
    policy = load_run_policy(args.run, ckpt)  # frozen subtask policies included
    env_args = EnvArgs.for_plan(plan, max(s.horizon for s in stages), curriculum.encoder.dim,
                                stops=config.arm_stops)
    pool = EpisodePool(2)
    try:
        rates = []
        for k in range(len(stages)):  # each from the checkpoint's buffers, not the checks' ends
            curriculum.load_state_dict(state, buffers)
            rates.append(stage_success(policy, pool, env_args, curriculum, k, args.episodes,
                                       args.seed))
    finally:
        pool.close()
    starts = "" if args.starts == "all" else f", from the {args.starts} {args.part} starts"
    line = (f"- {args.run}, checkpoint {ckpt.name} ({progress['steps']:,} env steps), "
            f"{args.episodes} episodes each{starts}: "
            + ", ".join(f"{s.name} {r:.3f}" for s, r in zip(stages, rates, strict=True)))
    report(line, args.out, "benchmarks/stage_success.py")


if __name__ == "__main__":
    main()
