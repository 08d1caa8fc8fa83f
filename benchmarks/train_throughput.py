"""Training throughput: how much of the simulator's stepping rate curriculum PPO uses.

For each env count N, in one process tree and one run:

  (a) one in-process env stepping random actions on the plan's scene,
  (b) N envs in the trainer's worker layout stepping random actions (the physics rate),
  (c) real training (`leacl train` on the drawer plan) for at least --steps env steps after
      the first rollout,

and for (c) where the wall time went: env stepping (the workers' measured busy time, per
worker), waiting on workers beyond that (messages, imbalance), the policy's forward pass,
rollout bookkeeping (SB3's loop, the curriculum, wrappers), held-out checks and the PPO update.
Prints one table with c/b and writes it, with the exact command, to benchmarks/results/.

    PYTHONPATH=src python3 benchmarks/train_throughput.py --envs 1,2,4,8 --steps 30000
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from leacl.plan import load_plan, resolve_plan
from leacl.train import callbacks as callbacks_module
from leacl.train import trainer as trainer_module
from leacl.train.config import TrainConfig
from leacl.train.vec import CurriculumVecEnv

DRAWER = "libero_90/KITCHEN_SCENE1_open_the_bottom_drawer_of_the_cabinet.bddl"
RESULTS = Path(__file__).resolve().parent / "results"


@dataclass
class Split:
    """Wall seconds of a training run's measured window, by component."""

    steps: int = 0
    wall: float = 0.0
    parts: dict[str, float] = field(default_factory=dict)


def random_rate(plan_ref: str, n_envs: int, envs_per_worker: int, steps: int) -> float:
    """Env steps/s of the plan's scene under random actions: one in-process `LiberoEnv`
    (n_envs=1) or the trainer's worker layout; episodes of the plan's longest subtask horizon
    from LIBERO's init states (the physics rate, as `leacl sim bench` measures it)."""
    from leacl.sim.actions import action_size
    from leacl.sim.env import LiberoEnv
    from leacl.sim.vec_env import make_libero_vec_env

    plan = load_plan(resolve_plan(plan_ref))
    horizon = max(s.spec.horizon for s in plan.subtasks)
    rng = np.random.default_rng(0)
    lockstep = max(steps // n_envs, 1)
    actions = rng.uniform(-1, 1, (lockstep + 10, n_envs, action_size(plan.control)))
    actions = actions.astype(np.float32)
    settings = {"grasp_rule": plan.grasp_rule, "control": plan.control}
    if n_envs == 1:
        env = LiberoEnv(str(plan.bddl_path), horizon=horizon, **settings)
        env.reset(seed=0)
        try:
            for a in actions[:10]:
                _, _, terminated, truncated, _ = env.step(a[0])
            start = time.perf_counter()
            for a in actions[10:]:
                _, _, terminated, truncated, _ = env.step(a[0])
                if terminated or truncated:
                    env.reset()
            return lockstep / (time.perf_counter() - start)
        finally:
            env.close()
    venv = make_libero_vec_env(n_envs, envs_per_worker, bddl=str(plan.bddl_path),
                               horizon=horizon, **settings)
    try:
        venv.reset()
        for a in actions[:10]:
            venv.step(a)
        start = time.perf_counter()
        for a in actions[10:]:
            venv.step(a)
        return lockstep * n_envs / (time.perf_counter() - start)
    finally:
        venv.close()


class _Timer:
    """Accumulates the wall time of wrapped callables by name."""

    def __init__(self) -> None:
        self.totals: dict[str, float] = {}
        self.on = False

    def wrap(self, name: str, fn: Any) -> Any:
        def timed(*args: Any, **kwargs: Any) -> Any:
            if not self.on:
                return fn(*args, **kwargs)
            start = time.perf_counter()
            try:
                return fn(*args, **kwargs)
            finally:
                self.totals[name] = self.totals.get(name, 0.0) + time.perf_counter() - start

        return timed


def training_split(plan_ref: str, n_envs: int, envs_per_worker: int, steps: int,
                   seed: int) -> Split:
    """Train for the first rollout plus >= `steps` env steps; time the window after the first
    rollout by component (the patches below only measure, they change no computation)."""
    from stable_baselines3 import PPO

    from leacl.train.chain import ChainedEvaluator

    timer = _Timer()
    split = Split()
    patches: list[tuple[Any, str, Any]] = []

    def patch(owner: Any, name: str, label: str) -> None:
        original = getattr(owner, name)
        patches.append((owner, name, original))
        setattr(owner, name, timer.wrap(label, original))

    venvs: list[Any] = []
    original_make = trainer_module.make_vec_env

    def make_and_keep(*args: Any, **kwargs: Any) -> Any:
        venv = original_make(*args, **kwargs)
        venvs.append(venv)
        return venv

    patches.append((trainer_module, "make_vec_env", original_make))
    trainer_module.make_vec_env = make_and_keep
    patch(PPO, "train", "ppo update")
    patch(callbacks_module, "stage_success", "held-out checks")
    patch(ChainedEvaluator, "success_rate", "held-out checks")
    marks: dict[str, Any] = {}
    original_learn = PPO.collect_rollouts

    def collect(self: PPO, *args: Any, **kwargs: Any) -> bool:
        if "t0" not in marks and self.num_timesteps > 0:  # first rollout and update done
            marks.update(t0=time.perf_counter(), s0=self.num_timesteps,
                         busy0=_busy(venvs), policy=self.policy)
            forward = self.policy.forward
            self.policy.forward = timer.wrap("policy forward", forward)
            step_wait = venvs[0].step_wait
            venvs[0].step_wait = timer.wrap("env step (wall)", step_wait)
            timer.on = True
        return original_learn(self, *args, **kwargs)

    patches.append((PPO, "collect_rollouts", original_learn))
    PPO.collect_rollouts = collect
    out = Path(tempfile.mkdtemp(prefix="leacl-throughput-"))
    try:
        rollout = TrainConfig.n_steps * n_envs
        total = rollout * (1 + -(-steps // rollout))
        config = TrainConfig(plan=plan_ref, out=str(out), steps=total, seed=seed, envs=n_envs,
                             envs_per_worker=envs_per_worker, checkpoint_every=10 ** 9)
        original_finish = trainer_module._finish

        def finish(*args: Any, **kwargs: Any) -> None:
            split.wall = time.perf_counter() - marks["t0"]
            marks["busy1"] = marks.get("busy_last", marks["busy0"])
            timer.on = False
            original_finish(*args, **kwargs)

        patches.append((trainer_module, "_finish", original_finish))
        trainer_module._finish = finish
        original_close = CurriculumVecEnv.close

        def close(self: CurriculumVecEnv) -> None:
            marks["busy_last"] = _busy(venvs)
            original_close(self)

        patches.append((CurriculumVecEnv, "close", original_close))
        CurriculumVecEnv.close = close
        result = trainer_module.train(config, show_progress=False)
        split.steps = result.steps - marks["s0"]
    finally:
        for owner, name, original in reversed(patches):
            setattr(owner, name, original)
        shutil.rmtree(out, ignore_errors=True)
    t = timer.totals
    n_workers = max(-(-n_envs // envs_per_worker), 1) if n_envs > 1 else 1
    busy = (marks["busy1"] - marks["busy0"]).sum() / n_workers if n_envs > 1 else None
    env_wall = t.get("env step (wall)", 0.0)
    checks, update, forward = (t.get(k, 0.0) for k in ("held-out checks", "ppo update",
                                                       "policy forward"))
    if busy is None:  # in-process env: its step is the physics, no messages
        busy, ipc = env_wall, 0.0
    else:
        ipc = max(env_wall - busy, 0.0)
    split.parts = {
        "env stepping": busy,
        "waiting on workers": ipc,
        "policy forward": forward,
        "rollout bookkeeping": split.wall - update - checks - forward - env_wall,
        "held-out checks": checks,
        "ppo update": update,
    }
    return split


def _busy(venvs: list[Any]) -> np.ndarray:
    venv = venvs[0]
    return venv.busy_seconds() if hasattr(venv, "busy_seconds") else np.zeros(1)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--envs", default="1,2,4,8", help="comma-separated env counts")
    parser.add_argument("--envs-per-worker", default="auto",
                        help="envs per worker process: an integer or auto (ceil(N / cores))")
    parser.add_argument("--steps", type=int, default=30_000,
                        help="training env steps measured after the first rollout")
    parser.add_argument("--random-steps", type=int, default=8_000)
    parser.add_argument("--plan", default=DRAWER)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--tag", default="", help="suffix for the result file")
    parser.add_argument("--render", type=Path, default=None,
                        help="rewrite the table of a results .json (no measuring)")
    args = parser.parse_args()
    if args.render is not None:
        saved = json.loads(args.render.read_text(encoding="utf-8"))
        _write(saved["rows"], saved["command"], args, saved["cores"])
        return
    cores = os.cpu_count() or 1
    rows = []
    single = random_rate(args.plan, 1, 1, args.random_steps)
    print(f"(a) one in-process env, random actions: {single:,.0f} steps/s", flush=True)
    for n in (int(x) for x in args.envs.split(",")):
        k = -(-n // cores) if args.envs_per_worker == "auto" else int(args.envs_per_worker)
        b = random_rate(args.plan, n, k, args.random_steps)
        split = training_split(args.plan, n, k, args.steps, args.seed)
        c = split.steps / split.wall
        rows.append({"envs": n, "envs_per_worker": k, "a": single, "b": b, "c": c,
                     "steps": split.steps, "wall_s": split.wall, "parts": split.parts})
        print(_row(rows[-1]), flush=True)
    command = " ".join(["PYTHONPATH=src python3", "benchmarks/train_throughput.py", *sys.argv[1:]])
    _write(rows, command, args, cores)


_PARTS = ("env stepping", "waiting on workers", "policy forward", "rollout bookkeeping",
          "held-out checks", "ppo update")


def _row(r: dict[str, Any]) -> str:
    wall = r["wall_s"]
    parts = " | ".join(f"{r['parts'][p] / wall:.0%}" for p in _PARTS)
    ceiling = r["c"] * wall / r["parts"]["env stepping"]  # (d): workers stepping, never waiting
    return (f"| {r['envs']} | {r['envs_per_worker']} | {r['a']:,.0f} | {r['b']:,.0f} | "
            f"{r['c']:,.0f} | **{r['c'] / r['b']:.0%}** | {ceiling:,.0f} | "
            f"{r['c'] / ceiling:.0%} | {parts} |")


def _write(rows: list[dict[str, Any]], command: str, args: argparse.Namespace,
           cores: int) -> None:
    RESULTS.mkdir(parents=True, exist_ok=True)
    stem = "train_throughput" + (f"_{args.tag}" if args.tag else "")
    header = ("| envs | envs/worker | (a) 1 env random | (b) vec env random | (c) training | "
              "c/b | (d) training physics | c/d | " + " | ".join(_PARTS) + " |\n|"
              + "---|" * (8 + len(_PARTS)))
    text = (f"# Training throughput (env steps/s)\n\nCommand: `{command}`\n\n"
            f"Machine: {platform.machine()}, {cores} cores, Python {platform.python_version()}; "
            f"plan `{args.plan}`; (c) measured over >= {args.steps:,} env steps after the first "
            "rollout. (d): the rate the training workers would step at if they never waited "
            "(env steps over their measured busy time per worker: the policy's actions, the "
            "curriculum's resets). Columns after c/d: share of (c)'s wall time. *env stepping* "
            "is the workers' measured busy time (step + auto-reset) per worker; *waiting on "
            "workers* the rest of the time the trainer waited for a step (messages, uneven "
            "workers).\n\n"
            f"{header}\n" + "\n".join(_row(r) for r in rows) + "\n")
    (RESULTS / f"{stem}.md").write_text(text, encoding="utf-8")
    (RESULTS / f"{stem}.json").write_text(json.dumps(
        {"command": command, "cores": cores, "rows": rows}, indent=2), encoding="utf-8")
    print(f"wrote {RESULTS / (stem + '.md')} and .json")


if __name__ == "__main__":
    main()
