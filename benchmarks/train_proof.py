"""Proof benchmark: learn one of the five LEACL tasks from sparse rewards.

Trains the task's team-written plan with Ladder ADR (`leacl`), and with the same budget the
trainer-level baselines asked for (`sparse`: the target goal alone; `no-acl`: the plan's
subtasks at their target parameters, no teacher), then evaluates each with chained episodes
from LIBERO's initial states. Prints a table (per method, and per subtask: training success,
held-out success at the target, how the subtask ended), writes it with the exact command to
benchmarks/results/<task>_proof[_tag].md/.json, draws the learning curves, and copies the
leacl run's final policy and config so anyone can re-evaluate it with
`leacl evaluate benchmarks/results/<task>_proof[_tag]_run --episodes N --seed S`.

    python3 benchmarks/train_proof.py --task drawer --steps 500000 --episodes 200 --seed 0
    python3 benchmarks/train_proof.py --task bowl --steps 2000000 --methods leacl

(Until December 2026 this script was `benchmarks/train_drawer.py`, task 1 only; the commands
recorded in the drawer results name it so.)
"""

from __future__ import annotations

import argparse
import json
import platform
import shutil
import sys
import time
from pathlib import Path

from leacl.plan import load_plan, resolve_plan
from leacl.sim.scene import BENCHMARK_SCENES
from leacl.train.checkpoint import read_checkpoint
from leacl.train.config import TrainConfig, parse_settings
from leacl.train.curriculum import stage_ending
from leacl.train.evaluate import evaluate_run, find_model, record_file
from leacl.train.trainer import train

RESULTS = Path(__file__).resolve().parent / "results"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", default="drawer", choices=sorted(BENCHMARK_SCENES))
    parser.add_argument("--steps", type=int, default=500_000)
    parser.add_argument("--episodes", type=int, default=200)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--envs", type=int, default=TrainConfig.envs)
    parser.add_argument("--methods", default="leacl,sparse,no-acl")
    parser.add_argument("--runs", type=Path, default=None,
                        help="where the runs go (default: runs/bench_<task>)")
    parser.add_argument("--plan", default=None, help="plan file (default: the built-in plan)")
    parser.add_argument("--tag", default="", help="suffix for the result files, e.g. v2")
    parser.add_argument("--force", action="store_true",
                        help="replace existing runs in --runs, their evaluations and "
                             "existing result files")
    parser.add_argument("--set", dest="settings", action="append", default=[],
                        metavar="KEY=VALUE", help="a training setting (as `leacl train --set`), "
                        "e.g. --set replay_fraction=0.2; repeatable")
    parser.add_argument("--evaluate-only", action="store_true",
                        help="do not train: evaluate the runs already in --runs (finished, e.g. "
                             "after `leacl train --resume`, or stopped: their newest "
                             "checkpoint) and write the results")
    args = parser.parse_args()
    try:
        settings = parse_settings(args.settings)
    except ValueError as exc:
        sys.exit(f"error: {exc}")
    args.key = BENCHMARK_SCENES[args.task]
    args.plan = args.plan or args.key
    args.runs = args.runs or Path(f"runs/bench_{args.task}")
    stem = f"{args.task}_proof" + (f"_{args.tag}" if args.tag else "")
    taken = [p for p in (RESULTS / f"{stem}.md", RESULTS / f"{stem}.json") if p.exists()]
    if not args.evaluate_only:
        taken += [args.runs / f"{m}-s{args.seed}" for m in args.methods.split(",")
                  if (args.runs / f"{m}-s{args.seed}").exists()]
    if taken and not args.force:
        sys.exit(f"error: {taken[0]} already exists; pass --tag NAME (results) or --runs DIR, "
                 "or --force to replace it")
    rows = []
    for method in args.methods.split(","):
        run_dir = args.runs / f"{method}-s{args.seed}"
        if args.evaluate_only:
            steps, stages = _stopped_or_finished(run_dir)
            history = json.loads((run_dir / "history.json").read_text())
            wall = sum(h["wall_s"] for h, nxt in zip(history, [*history[1:], None], strict=True)
                       if nxt is None or nxt["wall_s"] < h["wall_s"])  # summed over resumes
        else:
            if run_dir.exists():  # only with --force (checked above)
                shutil.rmtree(run_dir)
            config = TrainConfig(**{**settings, "plan": args.plan, "out": str(run_dir),
                                    "method": method, "steps": args.steps, "seed": args.seed,
                                    "envs": args.envs})
            start = time.perf_counter()
            result = train(config, show_progress=sys.stderr.isatty())
            wall = time.perf_counter() - start
            steps, stages = result.steps, result.stages
        try:
            ev = evaluate_run(run_dir, args.episodes, seed=args.seed, force=args.force)
        except FileExistsError as exc:  # an earlier evaluation of this run, same seed and size
            sys.exit(f"error: {exc}")
        rows.append({"method": method, "success": ev.success_rate, "ci95": ev.ci95,
                     "reach": dict(zip(ev.stage_names, ev.stage_reach_rate, strict=True)),
                     "env_steps": steps, "wall_s": wall, "seed": args.seed,
                     "stages": stages, "run_dir": str(run_dir)})
        print(_row(rows[-1]), flush=True)
    command = " ".join(["python3", "benchmarks/train_proof.py", *sys.argv[1:]])
    _write(rows, command, args)


def _stopped_or_finished(run_dir: Path) -> tuple[int, list[dict]]:
    """Env steps and stage records of a run: from ``final/`` when it finished, else from its
    newest checkpoint (a run stopped early; its unfinished stages have no ending)."""
    try:
        folder = find_model(run_dir).parent
    except FileNotFoundError as exc:
        sys.exit(f"error: {exc}")
    summary = folder / "summary.json"
    if summary.is_file():
        data = json.loads(summary.read_text())
        return data["steps"], data["stages"]
    curriculum, _, progress = read_checkpoint(folder)
    return int(progress["steps"]), curriculum["records"]


def _row(r: dict) -> str:
    lo, hi = r["ci95"]
    stages = ", ".join(f"{s['name']}: {stage_ending(s)} at {s['steps']:,}" for s in r["stages"])
    return (f"| {r['method']} | {r['success']:.1%} ({lo:.1%}–{hi:.1%}) | "
            f"{', '.join(f'{k} {v:.0%}' for k, v in r['reach'].items())} | {r['env_steps']:,} | "
            f"{r['wall_s'] / 60:.1f} | {r['seed']} | {stages} |")


def _subtask_table(r: dict) -> str:
    """Per subtask of one run: where training ended it and how well it did."""
    lines = [f"Subtasks of the `{r['method']}` run:", "",
             "| subtask | env steps | episodes | train success (every rung) | starts built | "
             "held-out success (target) | ended by |", "|---|---:|---:|---:|---:|---:|---|"]
    for s in r["stages"]:
        held = "-" if s.get("eval_success") is None else f"{s['eval_success']:.0%}"
        rate = s["successes"] / s["episodes"] if s["episodes"] else 0.0
        built = (f"{s['constructed'] / s['episodes']:.0%}"
                 if s["episodes"] and "constructed" in s else "-")
        lines.append(f"| {s['name']} | {s['steps']:,} | {s['episodes']:,} | {rate:.0%} | "
                     f"{built} | {held} | {stage_ending(s)} |")
    lines += ["", "Starts built: the share of the subtask's episodes whose init literals had to be "
              "constructed; the rest started as the base state (the previous subtask's end "
              "state, or LIBERO's initial state) already was. A ladder whose start parameter "
              "should make early rungs easier builds starts on them."]
    return "\n".join(lines)


def _write(rows: list[dict], command: str, args: argparse.Namespace) -> None:
    RESULTS.mkdir(parents=True, exist_ok=True)
    stem = f"{args.task}_proof" + (f"_{args.tag}" if args.tag else "")
    header = ("| method | chained success (95% CI) | subtasks reached | env steps | wall (min) | "
              "seed | stage endings (env steps in stage) |\n|---|---|---|---|---|---|---|")
    table = "\n".join([header, *(_row(r) for r in rows)])
    subtasks = "\n\n".join(_subtask_table(r) for r in rows)
    language = load_plan(resolve_plan(args.plan)).spec.target.language
    text = (f"# Proof: {args.task}, {language} (`{args.key}`)\n\n"
            f"Command: `{command}`\n\n"
            f"Machine: {platform.machine()}, {platform.python_version()}, "
            f"{args.envs} envs; {args.episodes} chained evaluation episodes per method "
            "(LIBERO's 50 init states, then seeded arm-noise starts).\n\n"
            f"Plan: `{args.plan}`.\n\n"
            f"{table}\n\n{subtasks}\n\n![learning curves]({stem}_learning_curves.png)\n")
    (RESULTS / f"{stem}.md").write_text(text, encoding="utf-8")
    (RESULTS / f"{stem}.json").write_text(json.dumps(rows, indent=2), encoding="utf-8")
    _plot(rows, RESULTS / f"{stem}_learning_curves.png", language)
    leacl_row = next((r for r in rows if r["method"] == "leacl"), None)
    if leacl_row is not None:
        _copy_run(Path(leacl_row["run_dir"]), RESULTS / f"{stem}_run")
    print(text)


def _plot(rows: list[dict], path: Path, language: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 4.5))
    for r in rows:
        history = json.loads((Path(r["run_dir"]) / "history.json").read_text())
        names = sorted({k for h in history for k in h if k.startswith("success/")})
        for name in names:
            pts = [(h["steps"], h[name]) for h in history if name in h]
            ax.plot(*zip(*pts, strict=True), label=f"{r['method']}: {name.split('/', 1)[1]}")
    ax.set_xlabel("env steps")
    ax.set_ylabel("training success (last 100 episodes)")
    ax.set_ylim(-0.02, 1.02)
    ax.legend(fontsize=8)
    ax.set_title(f"{language}: sparse-reward training")
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def _copy_run(src: Path, dst: Path) -> None:
    """The parts of a run needed to re-evaluate it: config, plan, history and, in ``final/``,
    the policy `evaluate_run` took (the final one, or a stopped run's newest checkpoint's) with
    its record and frozen subtask policies."""
    folder = find_model(src).parent
    if dst.exists():
        shutil.rmtree(dst)
    (dst / "final").mkdir(parents=True)
    for name in ("config.yaml", "plan.yaml", "history.json"):
        shutil.copy2(src / name, dst / name)
    record = record_file(folder)
    for path in [folder / "model.zip", *([record] if record is not None else []),
                 *sorted(folder.glob("subtask_*.pt"))]:  # frozen subtask policies
        shutil.copy2(path, dst / "final" / path.name)


if __name__ == "__main__":
    main()
