"""Does a learned subtask care whether its start is moving? Kept end states as left, and still.

A chained episode switches to subtask k+1 the step subtask k's goal holds, with the arm (and a
held object) still moving. The end states kept for k+1's starts hold those velocities too. This
runs the deterministic policy on ``--stage`` at its target from the same kept end states of the
subtask before it twice: as they were left (velocities kept, as in a chain) and with every
velocity zeroed (the state standing still), and counts successes of each.

    python3 benchmarks/start_velocity.py runs/bench_moka_v2/leacl-s0 --stage reach_pot
"""

from __future__ import annotations

import argparse

import numpy as np
from result_line import report  # benchmarks/result_line.py
from scripted_starts import add_arguments, scripted_starts  # benchmarks/scripted_starts.py

from leacl.train.evaluate import load_run_policy


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_arguments(parser, "learned")
    parser.add_argument("--seed", type=int, default=0, help="draws the starts")
    args = parser.parse_args()
    if args.constructed:
        parser.error("--constructed starts are built standing still; this compares kept ones")
    starts = scripted_starts(args)
    policy = load_run_policy(args.run, starts.checkpoint)  # frozen subtask policies included
    scene_env = starts.scene_env
    index = scene_env.scene.index
    velocities = slice(1 + index.nq, index.state_size)  # flat state: [time, qpos, qvel, fingers]
    rng = np.random.default_rng(args.seed)
    wins = {"kept": 0, "still": 0}
    speeds: list[float] = []
    for i in range(args.episodes):
        kept = np.asarray(starts.pool[int(rng.integers(len(starts.pool)))], dtype=np.float64)
        still = kept.copy()
        still[velocities] = 0.0
        speeds.append(float(np.linalg.norm(kept[1 + index.nq:][index.arm_dof_adr])))
        for label, start in (("kept", kept), ("still", still)):
            obs = starts.reset_from(i, start)
            for _ in range(starts.stage.horizon):
                obs, _, _, _, info = scene_env.step(policy.predict(obs, deterministic=True)[0])
                if info["is_success"]:
                    wins[label] += 1
                    break
    line = (f"- {args.run}, checkpoint {starts.checkpoint.name} ({starts.steps:,} env steps), "
            f"{args.stage} from {starts.description}, {args.episodes} episodes: "
            f"velocities kept {wins['kept']}/{args.episodes}, zeroed {wins['still']}/"
            f"{args.episodes}; arm joint speed at the start: median {np.median(speeds):.2f} "
            f"rad/s (max {max(speeds):.2f})")
    report(line, args.out, "benchmarks/start_velocity.py")


if __name__ == "__main__":
    main()
