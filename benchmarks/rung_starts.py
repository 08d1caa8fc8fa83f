"""Is each rung of a subtask's ladder easier than its target? Its starts, and a random walk.

For every rung of ``--stage``'s ladder, episodes start as in training: an end state of the
previous subtask drawn from the run's newest checkpoint, the rung's init literals built on it
where they do not already hold. Reported per rung: how many starts had to be built (a rung
whose start parameter should make it easier builds them; docs/plans.md, "Easy rungs"), how
many already meet the rung's goal, and how often random actions (every dimension drawn from
N(0, 1) and clipped, the gripper held closed) meet it within the subtask's horizon, the goal
holding the subtask's ``hold`` steps in a row: how often exploration alone finds it.

    python3 benchmarks/rung_starts.py runs/log_std_0 --stage carry_bowl --episodes 20
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from result_line import report  # benchmarks/result_line.py
from scripted_starts import scripted_starts  # benchmarks/scripted_starts.py

from leacl.plan import instantiate
from leacl.spec.instance import Instance


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path, help="a run directory with checkpoints")
    parser.add_argument("--stage", required=True, help="a subtask after the first")
    parser.add_argument("--episodes", type=int, default=20, help="episodes per rung")
    parser.add_argument("--seed", type=int, default=0, help="draws the starts and the walk")
    parser.add_argument("--out", type=Path, default=None, help="append the result here (.md)")
    args = parser.parse_args()
    args.constructed = False
    starts = scripted_starts(args)
    env, stage = starts.scene_env, starts.stage
    rng = np.random.default_rng(args.seed)
    parts = []
    for k, rung in enumerate(stage.subtask.spec.ladder or [{}]):
        instance = instantiate(stage.subtask, rung)
        code = starts.encoding(rung)
        built = at_start = walked = 0
        for i in range(args.episodes):
            state = starts.pool[int(rng.integers(len(starts.pool)))]
            _, info = env.reset(seed=args.seed + i, options={
                "sim_state": state, "goal_encoding": code,
                "instance": Instance(goal=instance.goal, init=instance.init, start="previous")})
            built += info.get("start_constructed", 0) > 0
            at_start += info["is_success"]
            walked += _random_walk(env, rng, stage.horizon, stage.hold)
        values = ", ".join(f"{name} {value:g}" for name, value in rung.items())
        parts.append(f"rung {k} ({values}): built {built}, goal at start {at_start}, "
                     f"random walk {walked}")
    line = (f"- {args.run}, checkpoint {starts.checkpoint.name} ({starts.steps:,} env steps), "
            f"{args.stage} from {starts.description}, {args.episodes} episodes per rung: "
            + "; ".join(parts))
    report(line, args.out, "benchmarks/rung_starts.py")


def _random_walk(env, rng: np.random.Generator, horizon: int, hold: int) -> bool:
    """Random actions, gripper closed, for ``horizon`` steps from the env's current start;
    whether the goal held ``hold`` steps in a row."""
    streak = 0
    for _ in range(horizon):
        action = np.clip(rng.normal(0.0, 1.0, env.action_space.shape), -1.0, 1.0)
        action[-1] = 1.0  # the gripper action closes at +1
        _, _, _, _, info = env.step(action.astype(np.float32))
        streak = streak + 1 if info["is_success"] else 0
        if streak >= hold:
            return True
    return False


if __name__ == "__main__":
    main()
