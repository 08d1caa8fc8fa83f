"""`leacl train`, `leacl evaluate`, `leacl run`: curriculum training and chained evaluation."""

from __future__ import annotations

import json
from collections.abc import Iterator
from contextlib import contextmanager
from datetime import datetime
from pathlib import Path

import typer
from rich.console import Console
from rich.table import Table

from leacl.train.config import METHODS, TrainConfig

console = Console()
errors = Console(stderr=True, soft_wrap=True)


def train(
    plan: str = typer.Argument(None, help="Plan file (YAML) or a task key with a built-in plan, "
                               "e.g. libero_90/KITCHEN_SCENE1_open_the_bottom_drawer_of_the_cabinet.bddl."),
    steps: int = typer.Option(500_000, "--steps", help="Total env steps over all subtasks."),
    seed: int = typer.Option(0, "--seed"),
    out: Path = typer.Option(None, "--out", help="Run directory (default runs/<plan>-<method>-s<seed>)."),
    teacher: str = typer.Option("ladder-adr", "--teacher", help="Curriculum teacher "
                                "(`leacl teachers list`)."),
    envs: int = typer.Option(TrainConfig.envs, "--envs", help="Envs stepped in lockstep "
                             "(each PPO update sees 512 steps of each)."),
    envs_per_worker: int = typer.Option(None, "--envs-per-worker", help="Envs per worker "
                                        "process (default: spread over the CPU cores)."),
    method: str = typer.Option("leacl", "--method", help=f"One of {', '.join(METHODS)}."),
    resume: Path = typer.Option(None, "--resume", help="Continue the run in this directory "
                                "from its last checkpoint (other options are taken from it)."),
) -> None:
    """Train one goal-conditioned PPO policy through a plan's subtasks (sparse rewards only)."""
    from leacl.train.trainer import train as run_training

    if resume is not None:
        with _user_errors():
            result = run_training(TrainConfig.load(resume / "config.yaml"), resume=True,
                                  console=console)
    else:
        if plan is None:
            raise typer.BadParameter("give a PLAN, or --resume DIR", param_hint="PLAN")
        if method not in METHODS:
            raise typer.BadParameter(f"must be one of {METHODS}", param_hint="--method")
        out = out or Path("runs") / f"{Path(plan).stem}-{method}-s{seed}"
        with _user_errors():
            config = TrainConfig(plan=plan, out=str(out), method=method, teacher=teacher,
                                 steps=steps, seed=seed, envs=envs,
                                 envs_per_worker=envs_per_worker)
            result = run_training(config, console=console)
    _print_stages(result.stages, f"trained {result.steps:,} steps in {result.wall_s:.0f} s "
                  f"-> {result.run_dir}")


def evaluate(
    run_dir: Path = typer.Argument(..., help="A run directory written by `leacl train`."),
    episodes: int = typer.Option(100, "--episodes", "-n"),
    seed: int = typer.Option(0, "--seed", help="Seeds episode starts beyond LIBERO's init file."),
    as_json: bool = typer.Option(False, "--json"),
    video: int = typer.Option(0, "--video", help="Record MP4s of the first N episodes "
                              "(run_dir/videos/)."),
) -> None:
    """Run the target task with subtask chaining; report success (95% CI) and reach rates."""
    from leacl.train.evaluate import evaluate_run

    result = evaluate_run(run_dir, episodes, seed=seed, video=video)
    if as_json:
        typer.echo(json.dumps(result.as_dict(), indent=2))
        return
    _print_eval(result)


def run(
    goal: str = typer.Argument(..., help='A goal such as "open the bottom drawer of the cabinet".'),
    steps: int = typer.Option(500_000, "--steps"),
    seed: int = typer.Option(0, "--seed"),
    envs: int = typer.Option(TrainConfig.envs, "--envs", help="Envs stepped in lockstep."),
    episodes: int = typer.Option(50, "--episodes", help="Chained evaluation episodes."),
    out: Path = typer.Option(None, "--out"),
    author: str = typer.Option("auto", "--author", help="Where the plan comes from: llm (needs "
                               "LEACL_LLM_BASE_URL/LEACL_LLM_MODEL), team (a built-in plan), or "
                               "auto: llm when an endpoint is configured, else team."),
) -> None:
    """Find the scene, take its plan (LLM author or team-written), train, evaluate."""
    from leacl.spec.catalogue import catalogue
    from leacl.train.evaluate import evaluate_run
    from leacl.train.trainer import train as run_training

    match = catalogue().lookup(goal)
    if match is None:
        raise typer.BadParameter(f"no LIBERO task matches {goal!r}; try `leacl tasks --search`",
                                 param_hint="GOAL")
    entry = match.entry
    console.print(f"scene: [bold]{entry.key}[/bold] ({entry.language})")
    out = out or Path("runs") / f"{entry.name}-{datetime.now():%Y%m%d-%H%M%S}"
    if author not in ("auto", "team", "llm"):
        raise typer.BadParameter("must be auto, team or llm", param_hint="--author")
    plan_ref, used = _plan_for(goal, entry.key, out, author)
    console.print(f"plan: {plan_ref} (author: {used})")
    with _user_errors():
        config = TrainConfig(plan=str(plan_ref), out=str(out), steps=steps, seed=seed, envs=envs)
        result = run_training(config, console=console)
    _print_stages(result.stages, f"trained {result.steps:,} steps in {result.wall_s:.0f} s")
    evaluation = evaluate_run(out, episodes, seed=seed)
    _print_eval(evaluation)
    console.print(f"wrote {out}/ (policy: final/model.zip, evaluation: "
                  f"eval_seed{seed}_n{episodes}.json, TensorBoard: tensorboard/)")


@contextmanager
def _user_errors() -> Iterator[None]:
    """Settings this machine cannot run, or a dead env worker: one line and exit code 1 (the
    run directory keeps its last checkpoint for --resume)."""
    from leacl.sim.vec_env import WorkerError

    try:
        yield
    except (ValueError, FileExistsError, FileNotFoundError, WorkerError) as exc:
        errors.print(f"[red]error:[/red] {exc}", highlight=False)
        raise typer.Exit(1) from None


def _plan_for(goal: str, key: str, out: Path, author: str) -> tuple[Path, str]:
    from leacl.author.llm import LLMConfig
    from leacl.plan import builtin_plan_for

    configured = LLMConfig.from_env().is_configured
    builtin = builtin_plan_for(key)
    if author == "team" or (author == "auto" and not configured):
        if builtin is None:
            raise typer.BadParameter(
                f"no team-written plan for {key}; configure an LLM endpoint (LEACL_LLM_BASE_URL, "
                "LEACL_LLM_MODEL; see docs/llm.md) or write a plan and use `leacl train PLAN`",
                param_hint="GOAL")
        return builtin, "team"
    if not configured:
        raise typer.BadParameter("--author llm needs LEACL_LLM_BASE_URL and LEACL_LLM_MODEL "
                                 "(see docs/llm.md)", param_hint="--author")
    from leacl.author.llm import LLMClient
    from leacl.author.llm_author import author_plan
    from leacl.plan import save_plan

    out.mkdir(parents=True, exist_ok=True)
    with LLMClient(LLMConfig.from_env(), call_log=out / "llm_calls.jsonl") as client:
        plan = author_plan(goal, key, client, transcript_path=out / "plan.transcript.md")
    return save_plan(plan, out / "authored_plan.yaml"), "llm"


def _print_stages(stages: list[dict], title: str) -> None:
    table = Table(title=title)
    for col in ("subtask", "env steps", "episodes", "train success", "held-out", "ended by"):
        table.add_column(col)
    for s in stages:
        rate = f"{s['successes'] / s['episodes']:.2f}" if s["episodes"] else "-"
        held = f"{s['eval_success']:.2f}" if s["eval_success"] is not None else "-"
        table.add_row(s["name"], f"{s['steps']:,}", str(s["episodes"]), rate, held,
                      s["reason"] or "-")
    console.print(table)


def _print_eval(result) -> None:
    lo, hi = result.ci95
    console.print(f"chained success: [bold]{result.success_rate:.1%}[/bold] "
                  f"({result.successes}/{result.episodes}, 95% CI {lo:.1%}-{hi:.1%}), "
                  f"mean steps {result.mean_steps:.0f}")
    for name, rate in zip(result.stage_names, result.stage_reach_rate):
        console.print(f"  reached {name}: {rate:.1%}")
