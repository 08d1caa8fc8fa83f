"""A run's chain with one policy for every subtask against earlier checkpoints frozen per subtask.

What `freeze_subtasks` would have given a run trained without it: the same chained episodes
(LIBERO's initial states of the target, then seeded arm noise, as `leacl evaluate`) run once
with the policy of ``--live`` (default: the run's final policy, else its newest checkpoint) for
every subtask, and once with subtask k acting with the policy of the checkpoint given by
``--freeze k=CHECKPOINT`` (k: a subtask's name or index; typically the first checkpoint after
k's stage ended) and ``--live`` for the rest. Prints the chained success and how far each
chain got, side by side.

    python3 benchmarks/frozen_chain.py runs/bench_bowl_v13/leacl-s0 --episodes 200 \\
        --freeze carry_bowl=/path/to/step_0000716800 --freeze lower_bowl=/path/to/step_0000860160
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
from result_line import report  # benchmarks/result_line.py
from run_dir import load_run_or_exit  # benchmarks/run_dir.py

from leacl.train.episode_pool import EpisodePool
from leacl.train.evaluate import load_run_policy
from leacl.train.stages import GoalEncoder


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path, help="a run directory")
    parser.add_argument("--live", type=Path, default=None,
                        help="checkpoint folder of the policy for unfrozen subtasks")
    parser.add_argument("--freeze", action="append", default=[], metavar="K=CHECKPOINT",
                        help="subtask K acts with that checkpoint's policy (repeatable)")
    parser.add_argument("--episodes", type=int, default=200)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", type=Path, default=None, help="append the result here (.md)")
    args = parser.parse_args()
    config, plan, stages = load_run_or_exit(args.run)
    names = [s.name for s in stages]
    if args.live is not None and not (args.live / "model.zip").is_file():
        sys.exit(f"error: --live {args.live}: holds no model.zip (give a checkpoint folder)")
    try:
        live = load_run_policy(args.run, args.live)
    except FileNotFoundError as exc:  # the run has no model, or lacks a frozen copy
        sys.exit(f"error: {exc}")
    frozen, picks = {}, []
    for item in args.freeze:
        key, _, folder = item.partition("=")
        k = names.index(key) if key in names else int(key) if key.isdigit() else -1
        if not 0 <= k < len(stages):
            sys.exit(f"error: --freeze {item!r}: no subtask {key!r}; subtasks: {', '.join(names)}")
        if not (Path(folder) / "model.zip").is_file():
            sys.exit(f"error: --freeze {item!r}: {folder} holds no model.zip (give a "
                     "checkpoint folder)")
        frozen[k] = load_run_policy(args.run, Path(folder)).policy_for(k)
        picks.append(f"{names[k]} from {Path(folder).name}")
    encoder = GoalEncoder(stages)
    mixed = live.with_frozen(frozen)
    parts = []
    pool = EpisodePool(args.workers)
    try:
        for label, policy in (("one policy", live), ("frozen", mixed)):
            episodes = pool.chained_episodes(policy, (plan, stages, encoder, config.arm_stops),
                                             args.episodes, args.seed)
            reached = np.zeros(len(stages), dtype=np.int64)
            for episode in episodes:
                reached[: episode.reached] += 1
            chain = ", ".join(f"{n} {r}" for n, r in zip(names, reached, strict=True))
            parts.append(f"{label}: {sum(e.success for e in episodes)}/{args.episodes} "
                         f"(reached: {chain})")
    finally:
        pool.close()
    live_name = args.live.name if args.live is not None else "final"
    report(f"- {args.run}, live {live_name}, frozen {', '.join(picks)}; {args.episodes} chained "
           f"episodes, seed {args.seed}: " + "; ".join(parts), args.out,
           "benchmarks/frozen_chain.py")


if __name__ == "__main__":
    main()
