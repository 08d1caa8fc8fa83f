"""Costs behind the training-loop design (docs/training.md): physics per env step under a
trained policy vs random actions, worker memory per scene, and the pickled policy's size.

One in-process `LiberoEnv` on the task-1 scene runs the same number of episodes from LIBERO's
init states with uniform random actions and with the committed proof policy (stochastic, as
in training); only `env.step` is timed. Memory is the resident set of worker processes that
host 1 and 4 training envs. Prints a table and writes it with the command to
benchmarks/results/train_costs.md.

    PYTHONPATH=src python3 benchmarks/train_costs.py --episodes 30
"""

from __future__ import annotations

import argparse
import pickle
import platform
import sys
import time
from pathlib import Path

import numpy as np

from leacl.train.chain import ChainedEvaluator
from leacl.train.checkpoint import load_run
from leacl.train.episode_env import EnvArgs
from leacl.train.ppo import load_ppo
from leacl.train.stages import GoalEncoder, stages_for
from leacl.train.trainer import make_vec_env

RESULTS = Path(__file__).resolve().parent / "results"
RUN = RESULTS / "drawer_proof_run"


def step_ms(evaluator: ChainedEvaluator, act, episodes: int, horizon: int) -> float:
    """Mean wall ms of `env.step` over `episodes` episodes driven by `act(obs)`."""
    env, spent, steps = evaluator.env, 0.0, 0
    for e in range(episodes):
        obs, _ = env.reset(seed=e, options={
            "sim_state": evaluator.init_states[e % len(evaluator.init_states)],
            "goal_encoding": evaluator.codes[0]})
        for _ in range(horizon):
            action = act(obs)
            start = time.perf_counter()
            obs, _, terminated, truncated, _ = env.step(action)
            spent += time.perf_counter() - start
            steps += 1
            if terminated or truncated:
                break
    return spent / steps * 1e3


def worker_rss_gb(bddl: str, n_envs: int, per_worker: int) -> float:
    """Mean resident memory (GB) of the worker processes of a training vector env."""
    venv = make_vec_env(EnvArgs(bddl, 150, 4), n_envs, per_worker)
    try:
        sizes = []
        for pid in venv.pids:
            with open(f"/proc/{pid}/status", encoding="ascii") as status:
                kb = next(int(line.split()[1]) for line in status if line.startswith("VmRSS"))
            sizes.append(kb / 2 ** 20)
        return float(np.mean(sizes))
    finally:
        venv.close()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=30)
    args = parser.parse_args()
    config, plan = load_run(RUN)
    stages = stages_for(plan, "leacl")
    model = load_ppo(RUN / "final" / "model.zip", None, "cpu")
    evaluator = ChainedEvaluator(plan, stages, GoalEncoder(stages),
                                 stops=config.arm_stops)
    rng = np.random.default_rng(0)
    horizon = max(s.horizon for s in stages)
    try:
        random_ms = step_ms(evaluator, lambda obs: rng.uniform(-1, 1, 7).astype(np.float32),
                            args.episodes, horizon)
        policy_ms = step_ms(evaluator, lambda obs: model.predict(obs, deterministic=False)[0],
                            args.episodes, horizon)
    finally:
        evaluator.close()
    one = worker_rss_gb(str(plan.bddl_path), 2, 1)
    four = worker_rss_gb(str(plan.bddl_path), 8, 4)
    blob = len(pickle.dumps(model.policy))
    start = time.perf_counter()
    for _ in range(20):
        pickle.dumps(model.policy)
    pickle_ms = (time.perf_counter() - start) / 20 * 1e3
    rows = [
        ("env step, random actions (ms)", f"{random_ms:.2f}"),
        ("env step, proof policy, stochastic (ms)", f"{policy_ms:.2f}"),
        ("policy / random", f"{policy_ms / random_ms:.2f}x"),
        ("worker resident memory, 1 env (GB)", f"{one:.2f}"),
        ("worker resident memory, 4 envs (GB)", f"{four:.2f}"),
        ("per extra scene (GB)", f"{(four - one) / 3:.2f}"),
        ("pickled policy (MB)", f"{blob / 2 ** 20:.2f}"),
        ("pickling it (ms)", f"{pickle_ms:.1f}"),
    ]
    table = "| quantity | value |\n|---|---|\n" + "\n".join(f"| {k} | {v} |" for k, v in rows)
    command = " ".join(["PYTHONPATH=src python3", "benchmarks/train_costs.py", *sys.argv[1:]])
    text = (f"# Costs behind the training loop\n\nCommand: `{command}`\n\n"
            f"Machine: {platform.machine()}, Python {platform.python_version()}; scene of "
            f"`{plan.spec.target.bddl}`; {args.episodes} episodes per action source from "
            "LIBERO's init states; policy: `drawer_proof_run/final/model.zip`.\n\n"
            f"{table}\n")
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / "train_costs.md").write_text(text, encoding="utf-8")
    print(text)


if __name__ == "__main__":
    main()
