"""`leacl plan "GOAL"`: author a curriculum plan file for a LIBERO task.

A thin layer over the authors: `leacl.author.llm_author.author_plan` (an LLM; the client from
flags and `LEACL_LLM_*` variables; the plan, its transcript and the call log are written side by
side: `plan.yaml`, `plan.transcript.md`, `plan.llm_calls.jsonl`) and
`leacl.author.offline.author_offline` (no model; the default when no endpoint is configured).
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import typer
from rich.console import Console
from rich.table import Table

from leacl.cli.errors import fail

_NO_ENDPOINT = (
    "no LLM endpoint configured. Set LEACL_LLM_BASE_URL (e.g. https://api.openai.com/v1 or "
    "http://localhost:11434/v1) and LEACL_LLM_MODEL (e.g. gpt-4o-mini), or pass --llm-base-url "
    "and --model; OPENAI_API_KEY if the server needs a key. To rebuild a plan from a recorded "
    "cache without a server, pass --model and --cache-mode replay (LEACL_LLM_CACHE points at "
    "the cache). See docs/llm.md."
)


_MANUAL_MODEL = "manual"
"""The model name paste mode records when --model does not say which model answered."""


def plan(
    goal: str = typer.Argument(..., help='The target task, e.g. "put the white bowl on the '
                               'plate".'),
    scene: str = typer.Option(None, "--scene", help="Catalogue key (suite/file.bddl) or BDDL "
                              "path of the scene; default: the catalogue's match for GOAL."),
    out: Path = typer.Option(Path("plan.yaml"), "--out", "-o", help="Plan file to write; the "
                             "transcript and call log go next to it."),
    llm_base_url: str = typer.Option(None, "--llm-base-url", help="OpenAI-compatible API root "
                                     "(default: $LEACL_LLM_BASE_URL)."),
    model: str = typer.Option(None, "--model", help="Model name (default: $LEACL_LLM_MODEL)."),
    cache_mode: str = typer.Option(None, "--cache-mode", help="use | refresh | replay "
                                   "(default: $LEACL_LLM_CACHE_MODE, else use)."),
    rounds: int = typer.Option(3, "--rounds", min=0, help="Reflection rounds per answer."),
    prompts: str = typer.Option("v2", "--prompts", help="Prompt set: v2 (initial-state "
                                "parameters) or v1 (to replay answers recorded with it)."),
    author: str = typer.Option("auto", "--author", help="llm (an OpenAI-compatible endpoint), "
                               "offline (symbolic operators on the scene's goal, no model), or "
                               "auto: llm when an endpoint is configured, else offline."),
    sim_check: bool = typer.Option(True, "--sim-check/--no-sim-check", help="Build subtasks "
                                   "in the simulator: the offline author's at both ends of each "
                                   "ladder (a failure is an error), an LLM's at the target (a "
                                   "failure goes back to the model)."),
    manual: bool = typer.Option(False, "--manual", help="Paste mode: print each request and "
                                "read the model's reply from stdin (end it with a line END); "
                                "for chat UIs without an API."),
    exchange: Path = typer.Option(None, "--exchange", help="Paste mode through a folder: write "
                                  "req-NNN.md there and wait for resp-NNN.txt.", file_okay=False),
    force: bool = typer.Option(False, "--force", help="Replace an existing plan file."),
) -> None:
    """Decompose GOAL into subtasks, specs and difficulty ladders; write a plan."""
    from leacl.author.llm import LLMClient, LLMConfig, LLMConfigError, LLMError
    from leacl.author.llm_author import AuthoringError, author_plan
    from leacl.pipeline import PipelineError, find_scene
    from leacl.plan import save_plan

    if out.exists() and not force:
        fail(f"{out} already exists; pass --out to write elsewhere, or --force to replace it",
             code=2)
    if scene is None:
        try:
            found = find_scene(goal)
            scene = found.key
            if found.note():
                typer.echo(f"note: {found.note()}", err=True)
        except PipelineError as err:
            fail(f"{err} (--scene)", code=2)
    if author not in ("auto", "llm", "offline"):
        fail(f"--author must be auto, llm or offline, got {author!r}", code=2)
    pasted = manual or exchange is not None
    if pasted and author == "offline":
        fail("--manual/--exchange give a model's answers; they do not go with --author offline",
             code=2)
    try:
        config = LLMConfig.from_env(base_url=llm_base_url, model=model or (
            _MANUAL_MODEL if pasted else None), cache_mode=cache_mode)
        usable = bool(config.model) and (config.cache_mode == "replay" or config.is_configured)
        if author == "offline" or (author == "auto" and not usable and not pasted):
            _write_offline(goal, scene, out, sim_check)
            return
        if not usable and not pasted:
            raise LLMConfigError(_NO_ENDPOINT)
        client = LLMClient(config, call_log=out.with_suffix(".llm_calls.jsonl"),
                           responder=_responder(manual, exchange))
    except LLMConfigError as err:
        fail(str(err), code=2)
    transcript = out.with_suffix(".transcript.md")
    with client, _spec_checker(scene, sim_check) as check:
        try:
            result = author_plan(goal, scene, client, rounds=rounds, transcript_path=transcript,
                                 sim_check=check, prompts=prompts)
        except (AuthoringError, LLMError, ValueError) as err:
            fail(f"{err} (transcript: {transcript})")
    save_plan(result, out)
    _print_plan(result, goal)
    typer.echo(f"plan: {out}\ntranscript: {transcript}")


def _responder(manual: bool, exchange: Path | None) -> Any:
    """The paste-mode responder the flags ask for, None for a served model."""
    from leacl.author.llm.manual import ExchangeResponder, StdinResponder

    if exchange is not None:
        return ExchangeResponder(exchange, announce=lambda text: typer.echo(text, err=True))
    return StdinResponder() if manual else None


@contextmanager
def _spec_checker(scene: str, enabled: bool) -> Iterator[Any]:
    """The LLM author's simulator hook: a spec at its target values must build and stay
    stable on LIBERO's initial states (None when disabled); one that carries an object is
    checked under `CARRYING_SETTINGS`, which the author then writes into the plan."""
    if not enabled:
        yield None
        return
    from leacl.author.scene_description import load_scene
    from leacl.plan.plan import CARRYING_SETTINGS, formulas_carry
    from leacl.sim.plan_check import PlanChecker
    from leacl.spec.instance import Instance

    scene_init = len(load_scene(scene)[1].init)

    def check(problem: Any) -> list[str]:
        instance = Instance(goal=problem.goal, init=problem.init[scene_init:])
        carried = formulas_carry((instance.goal, *instance.init))
        return checker.check_instance(
            instance, goal_may_hold=True,
            grasp_rule=CARRYING_SETTINGS["grasp"] if carried else "contact",
            control=CARRYING_SETTINGS["control"] if carried else "pose")

    with PlanChecker(scene) as checker:
        yield check


def _write_offline(goal: str, scene: str, out: Path, sim_check: bool) -> None:
    from leacl.pipeline import PipelineError, offline_plan
    from leacl.plan import save_plan

    typer.echo("author: offline (no LLM endpoint is used)"
               + ("; checking every subtask in the simulator" if sim_check else ""), err=True)
    try:
        result = offline_plan(goal, scene, sim_check=sim_check)
    except PipelineError as err:
        fail(str(err))
    save_plan(result, out)
    _print_plan(result, goal)
    typer.echo(f"plan: {out}")


def _print_plan(result: Any, goal: str) -> None:
    table = Table(title=f"{len(result.subtasks)} subtasks for {goal!r} ({result.spec.target.bddl}"
                  f", author: {result.spec.author})")
    for column in ("#", "name", "goal", "params", "rungs"):
        table.add_column(column, overflow="fold")
    for sub in result.subtasks:
        table.add_row(str(sub.index + 1), sub.name, sub.spec.goal,
                      ", ".join(p.name for p in sub.spec.params) or "-", str(len(sub.spec.ladder)))
    Console().print(table)
