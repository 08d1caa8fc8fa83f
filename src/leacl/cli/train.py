"""`leacl train`, `leacl evaluate`, `leacl run`: curriculum training and chained evaluation.

Training settings come from `TrainConfig`: the common ones have flags, every one is reachable
with `--set KEY=VALUE`; defaults are read from `TrainConfig`, never repeated here.
"""

from __future__ import annotations

import json
from datetime import datetime
from pathlib import Path
from typing import Any, NoReturn

import typer
from rich.console import Console
from rich.table import Table

from leacl.cli.errors import fail, interrupted, user_errors
from leacl.train.config import METHODS, TrainConfig, parse_settings

console = Console()

_SET_HELP = ("Any training setting as KEY=VALUE, repeatable (e.g. --set replay_fraction=0.2 "
             "--set net_arch=[256,256]); the settings and their defaults: docs/training.md.")


def _flag_help(text: str, name: str) -> str:
    return f"{text} (default: {getattr(TrainConfig, name)})"


def _overrides(settings: list[str], **flags: Any) -> dict[str, Any]:
    """`--set` items, then the flags that were given (flags win)."""
    overrides = parse_settings(settings)
    overrides.update({k: v for k, v in flags.items() if v is not None})
    return overrides


def train(
    plan: str = typer.Argument(None, help="Plan file (YAML) or a task key with a built-in plan, "
                               "e.g. libero_90/KITCHEN_SCENE1_open_the_bottom_drawer_of_the_"
                               "cabinet.bddl."),
    steps: int = typer.Option(None, "--steps", help=_flag_help("Total env steps over all "
                                                               "subtasks.", "steps")),
    seed: int = typer.Option(None, "--seed", help=_flag_help("Random seed.", "seed")),
    out: Path = typer.Option(None, "--out", help="Run directory (default "
                             "runs/<plan>-<method>-s<seed>)."),
    teacher: str = typer.Option(None, "--teacher", help=_flag_help(
        "Curriculum teacher (`leacl teachers list`).", "teacher")),
    envs: int = typer.Option(None, "--envs", help=_flag_help(
        "Envs stepped in lockstep (each PPO update sees n_steps of each).", "envs")),
    envs_per_worker: int = typer.Option(None, "--envs-per-worker", help="Envs per worker "
                                        "process (default: spread over the CPU cores)."),
    method: str = typer.Option(None, "--method", help=_flag_help(
        f"One of {', '.join(METHODS)}: leacl the curriculum, no-acl the subtasks at their "
        "targets, sparse the target alone, league the subtasks at their targets with dense "
        "rewards (docs/training.md).", "method")),
    settings: list[str] = typer.Option([], "--set", help=_SET_HELP),
    resume: Path = typer.Option(None, "--resume", help="Continue the run in this directory "
                                "from its newest complete checkpoint (settings are taken from "
                                "it; --steps N extends it to N env steps)."),
) -> None:
    """Train one goal-conditioned PPO policy through a plan's subtasks (sparse rewards).

    --method trains the paper's baselines instead; league adds dense rewards."""
    from leacl.train.trainer import resume as resume_training
    from leacl.train.trainer import train as run_training

    run_dir = resume
    with user_errors():
        try:
            if resume is not None:
                result = resume_training(resume, steps=steps, console=console)
            else:
                if plan is None:
                    fail("give a PLAN, or --resume DIR", code=2)
                overrides = _overrides(settings, steps=steps, seed=seed, teacher=teacher,
                                       envs=envs, envs_per_worker=envs_per_worker,
                                       method=method)
                name = (f"{Path(plan).stem}-{overrides.get('method', TrainConfig.method)}"
                        f"-s{overrides.get('seed', TrainConfig.seed)}")
                config = TrainConfig.from_overrides(plan=plan,
                                                    out=str(out or Path("runs") / name),
                                                    **overrides)
                run_dir = Path(config.out)
                result = run_training(config, console=console)
        except KeyboardInterrupt:
            _interrupted_training(run_dir)
    _print_stages(result.stages, f"trained {result.steps:,} steps in {result.wall_s:.0f} s "
                  f"-> {result.run_dir}")


def _interrupted_training(run_dir: Path | None, then: str = "") -> NoReturn:
    """Say what an interrupted training kept: the newest checkpoint and the command that
    resumes from it (and ``then``, the command after it)."""
    from leacl.train.checkpoint import latest_checkpoint, read_progress

    ckpt = latest_checkpoint(run_dir) if run_dir is not None and run_dir.is_dir() else None
    final = run_dir / "final" / "model.zip" if run_dir is not None else None
    if final is not None and final.is_file() and (
            ckpt is None or final.stat().st_mtime >= ckpt.stat().st_mtime):
        interrupted(f"after training: {run_dir}/final holds the trained policy"
                    + (f"; go on with {then}" if then else ""))
    if ckpt is None:
        interrupted("before the first checkpoint: nothing to resume from"
                    + (f"; {run_dir} holds settings only, move it aside to train afresh"
                       if run_dir is not None and run_dir.is_dir() else ""))
    steps = int(read_progress(ckpt)["steps"])
    interrupted(f"the newest checkpoint of {run_dir} is at {steps:,} env steps; go on with "
                f"`leacl train --resume {run_dir}`" + (f", then {then}" if then else ""))


def evaluate(
    run_dir: Path = typer.Argument(..., help="A run directory written by `leacl train`."),
    episodes: int = typer.Option(100, "--episodes", "-n"),
    seed: int = typer.Option(0, "--seed", help="Seeds episode starts beyond LIBERO's init file."),
    as_json: bool = typer.Option(False, "--json"),
    video: int = typer.Option(0, "--video", help="Record MP4s of the first N episodes "
                              "(<out>/videos/)."),
    out: Path = typer.Option(None, "--out", help="Where eval_seed<S>_n<N>.json and videos/ go "
                             "(default: the run directory)."),
    force: bool = typer.Option(False, "--force", help="Replace an existing result there."),
    recover_after: int = typer.Option(None, "--recover-after", help="Steps a subtask's start "
                                      "condition must stay lost before the chain goes back to an "
                                      "earlier subtask, e.g. 10; 0 never goes back (default: the "
                                      "run's chain_recover_after)."),
) -> None:
    """Run the target task with subtask chaining; report success (95% CI) and reach rates."""
    from leacl.train.evaluate import evaluate_run

    with user_errors():
        result = evaluate_run(run_dir, episodes, seed=seed, video=video, out=out, force=force,
                              recover_after=recover_after)
    if as_json:
        typer.echo(json.dumps(result.as_dict(), indent=2))
        return
    _print_eval(result)


def run(
    goal: str = typer.Argument(..., help='A goal such as "open the bottom drawer of the cabinet".'),
    steps: int = typer.Option(None, "--steps", help=_flag_help("Total env steps.", "steps")),
    seed: int = typer.Option(None, "--seed", help=_flag_help("Random seed.", "seed")),
    envs: int = typer.Option(None, "--envs", help=_flag_help("Envs stepped in lockstep.",
                                                             "envs")),
    episodes: int = typer.Option(50, "--episodes", help="Chained evaluation episodes."),
    out: Path = typer.Option(None, "--out", help="Run directory (default "
                             "runs/<task>-<date>-<time>)."),
    author: str = typer.Option("auto", "--author", help="Where the plan comes from: team (a "
                               "built-in plan), llm (needs LEACL_LLM_BASE_URL/LEACL_LLM_MODEL), "
                               "offline (no model), or auto: team when a built-in plan exists, "
                               "else llm when an endpoint is configured, else offline."),
    settings: list[str] = typer.Option([], "--set", help=_SET_HELP),
) -> None:
    """Find the scene, take its plan (team-written, LLM or offline author), train, evaluate."""
    from leacl.pipeline import find_scene, run_goal

    def announce(scene: str, plan_path: Path, used: str) -> None:
        console.print(f"scene: [bold]{scene}[/bold]\nplan: {plan_path} (author: {used})")

    with user_errors():
        overrides = _overrides(settings, steps=steps, seed=seed, envs=envs)
        found = find_scene(goal)
        if found.note():
            console.print(f"[yellow]note:[/yellow] {found.note()}", highlight=False,
                          soft_wrap=True)
        if out is None:
            out = Path("runs") / f"{Path(found.key).stem}-{datetime.now():%Y%m%d-%H%M%S}"
        try:
            report = run_goal(goal, out=out, episodes=episodes, author=author,
                              overrides=overrides, console=console, on_plan=announce,
                              scene=found.key)
        except KeyboardInterrupt:
            _interrupted_training(out, then=f"`leacl evaluate {out}`")
    _print_stages(report.training.stages, f"trained {report.training.steps:,} steps in "
                  f"{report.training.wall_s:.0f} s")
    _print_eval(report.evaluation)
    console.print(f"wrote {out}/ (policy: final/model.zip, evaluation: "
                  f"eval_seed{report.evaluation.seed}_n{episodes}.json, TensorBoard: "
                  "tensorboard/)")


def _print_stages(stages: list[dict], title: str) -> None:
    from leacl.train.curriculum import stage_ending

    table = Table(title=title)
    for col in ("subtask", "env steps", "episodes", "train success (every rung)",
                "starts built", "held-out (target)", "ended by"):
        table.add_column(col)
    for s in stages:
        rate = f"{s['successes'] / s['episodes']:.2f}" if s["episodes"] else "-"
        built = (f"{s['constructed'] / s['episodes']:.2f}"
                 if s["episodes"] and "constructed" in s else "-")
        held = f"{s['eval_success']:.2f}" if s["eval_success"] is not None else "-"
        table.add_row(s["name"], f"{s['steps']:,}", str(s["episodes"]), rate, built, held,
                      stage_ending(s))
    console.print(table)
    console.print("train success counts every training episode, easy rungs and replays "
                  "included; starts built: the share of episodes whose init literals had to be "
                  "constructed (the rest started as the base state was); held-out is the "
                  "subtask at its target; the chained result below is what counts.",
                  style="dim")


def _print_eval(result: Any) -> None:
    lo, hi = result.ci95
    console.print(f"chained success: [bold]{result.success_rate:.1%}[/bold] "
                  f"({result.successes}/{result.episodes}, 95% CI {lo:.1%}-{hi:.1%}), "
                  f"mean steps {result.mean_steps:.0f}, recoveries per episode "
                  f"{result.mean_recoveries:.2f} (after {result.recover_after} steps lost)")
    for name, rate in zip(result.stage_names, result.stage_reach_rate, strict=True):
        console.print(f"  reached {name}: {rate:.1%}")
