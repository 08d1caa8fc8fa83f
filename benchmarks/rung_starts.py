"""Is each rung of a subtask's ladder easier than its target? Its starts, and a random walk.

For every rung of ``--stage``'s ladder, episodes start as in training: on a base state, the
rung's init literals built where they do not already hold. The base states are the previous
subtask's end states kept in a run's newest checkpoint (``SOURCE`` a run directory), or, before
any run (``SOURCE`` a plan file or task key, with ``--base LITERAL``), states the samplers build
for LITERAL (e.g. the previous subtask's goal) on LIBERO's initial states. Reported per rung:
how many starts had to be built (a rung whose start parameter should make it easier builds
them; docs/plans.md, "Easy rungs") and how many could not be on their base state, how many
already meet the rung's goal, and how often random actions (every dimension drawn from
N(0, 1) and clipped, the gripper held closed) meet it within the subtask's horizon, the goal
holding the subtask's ``hold`` steps in a row: how often exploration alone finds it.

    python3 benchmarks/rung_starts.py runs/log_std_0 --stage carry_bowl --episodes 20
    python3 benchmarks/rung_starts.py mug --stage carry_mug --base "(Grasp white_yellow_mug_1)"
    python3 benchmarks/rung_starts.py moka --stage carry_pot --base "(TurnOn flat_stove_1)" \
        --base "(Grasp moka_pot_1_handle_region)"
"""

from __future__ import annotations

import argparse
import sys
from argparse import Namespace
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from result_line import report  # benchmarks/result_line.py
from scripted_starts import scripted_starts  # benchmarks/scripted_starts.py

from leacl.plan import instantiate, load_plan, resolve_plan
from leacl.sim.robot import DEFAULT_STOPS
from leacl.sim.samplers.base import ConstructionError
from leacl.sim.scene import BENCHMARK_SCENES
from leacl.spec import SpecError, format_formula, parse_formula
from leacl.spec.instance import Instance
from leacl.train.episode_env import EnvArgs
from leacl.train.stages import GoalEncoder, Stage, stages_for


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("source", help="a run directory with checkpoints, or (with --base) a "
                                       "plan file, catalogue key or benchmark task (bowl, mug, "
                                       "...)")
    parser.add_argument("--stage", required=True, help="a subtask after the first")
    parser.add_argument("--base", action="append", default=None, metavar="LITERAL",
                        help="build the base states for this literal on LIBERO's initial "
                             "states instead of taking a run's end states; repeatable")
    parser.add_argument("--episodes", type=int, default=20, help="episodes per rung")
    parser.add_argument("--seed", type=int, default=0, help="draws the starts and the walk")
    parser.add_argument("--out", type=Path, default=None, help="append the result here (.md)")
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    if args.base is None:
        starts = scripted_starts(Namespace(run=Path(args.source), stage=args.stage,
                                           constructed=False))
        env, stage, encode = starts.scene_env, starts.stage, starts.encoding
        pool = list(starts.pool)
        source = (f"{args.source}, checkpoint {starts.checkpoint.name} ({starts.steps:,} env "
                  f"steps), {args.stage} from {starts.description}")
    else:
        env, stage, encode, pool = _built_bases(args)
        source = f"{args.source}, {args.stage} from states built for {' '.join(args.base)}"
    parts = []
    for k, rung in enumerate(stage.subtask.spec.ladder or [{}]):
        instance = instantiate(stage.subtask, rung)
        built = unbuilt = at_start = walked = 0
        for i in range(args.episodes):
            try:
                _, info = env.reset(seed=args.seed + i, options={
                    "sim_state": pool[int(rng.integers(len(pool)))],
                    "goal_encoding": encode(rung),
                    "instance": Instance(goal=instance.goal, init=instance.init,
                                         start="previous")})
            except ConstructionError:
                unbuilt += 1
                continue
            built += info.get("start_constructed", 0) > 0
            at_start += info["is_success"]
            walked += _random_walk(env, rng, stage.horizon, stage.hold)
        values = ", ".join(f"{name} {value:g}" for name, value in rung.items())
        cannot = f", cannot be built {unbuilt}" if unbuilt else ""
        parts.append(f"rung {k} ({values}): built {built}{cannot}, goal at start {at_start}, "
                     f"random walk {walked}")
    line = f"- {source}, {args.episodes} episodes per rung: " + "; ".join(parts)
    report(line, args.out, "benchmarks/rung_starts.py")


def _built_bases(args: argparse.Namespace
                 ) -> tuple[Any, Stage, Callable[[dict[str, float]], np.ndarray], list]:
    """An env for the plan, the stage, its goal encoder and ``args.episodes`` base states
    built for the ``args.base`` literals; exits with a message on bad input."""
    try:
        plan = load_plan(resolve_plan(BENCHMARK_SCENES.get(args.source, args.source)))
    except (FileNotFoundError, ValueError) as exc:
        sys.exit(f"error: {args.source}: {exc}")
    stages = stages_for(plan, "leacl")
    names = [s.name for s in stages]
    if args.stage not in names:
        sys.exit(f"error: --stage must name a subtask of the plan: {names}")
    literals = []
    for text in args.base:
        literal, diagnostics = parse_formula(text)
        if literal is None:
            sys.exit(f"error: --base {text!r}: {SpecError(diagnostics)}")
        literals.append(literal)
    base = tuple(literals)
    k = names.index(args.stage)
    encoder = GoalEncoder(stages)
    env = EnvArgs.for_plan(plan, stages[k].horizon, encoder.dim,
                           stops=DEFAULT_STOPS).libero_env()
    assert env.init_states is not None
    pool = []
    for i in range(args.episodes):
        try:
            env.reset(seed=args.seed + i, options={
                "sim_state": env.init_states[i % len(env.init_states)],
                "instance": Instance(goal=base[0], init=base)})
        except ConstructionError as exc:
            sys.exit(f"error: --base cannot be built on initial state {i}: {exc}")
        pool.append(env.get_start_state())
    print(f"built {len(pool)} base states for {', '.join(map(format_formula, base))}",
          file=sys.stderr)
    return env, stages[k], lambda params: encoder.encode(k, params), pool


def _random_walk(env: Any, rng: np.random.Generator, horizon: int, hold: int) -> bool:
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
