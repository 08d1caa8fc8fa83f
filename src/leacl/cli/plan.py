"""`leacl plan "GOAL"`: have an LLM author a curriculum plan file for a LIBERO task.

A thin layer over `leacl.author.llm_author.author_plan`: it resolves the scene, builds the LLM
client from flags and `LEACL_LLM_*` variables, and writes the plan, its transcript and the call
log side by side (`plan.yaml`, `plan.transcript.md`, `plan.llm_calls.jsonl`).
"""

from __future__ import annotations

from pathlib import Path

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
    force: bool = typer.Option(False, "--force", help="Replace an existing plan file."),
) -> None:
    """Decompose GOAL with an LLM into subtasks, specs and difficulty ladders; write a plan."""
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
    try:
        config = LLMConfig.from_env(base_url=llm_base_url, model=model, cache_mode=cache_mode)
        if not config.model or (config.cache_mode != "replay" and not config.is_configured):
            raise LLMConfigError(_NO_ENDPOINT)
        client = LLMClient(config, call_log=out.with_suffix(".llm_calls.jsonl"))
    except LLMConfigError as err:
        fail(str(err), code=2)
    transcript = out.with_suffix(".transcript.md")
    with client:
        try:
            result = author_plan(goal, scene, client, rounds=rounds, transcript_path=transcript)
        except (AuthoringError, LLMError) as err:
            fail(f"{err} (transcript: {transcript})")
    save_plan(result, out)
    table = Table(title=f"{len(result.subtasks)} subtasks for {goal!r} ({result.spec.target.bddl})")
    for column in ("#", "name", "goal", "params", "rungs"):
        table.add_column(column, overflow="fold")
    for sub in result.subtasks:
        table.add_row(str(sub.index + 1), sub.name, sub.spec.goal,
                      ", ".join(p.name for p in sub.spec.params) or "-", str(len(sub.spec.ladder)))
    Console().print(table)
    typer.echo(f"plan: {out}\ntranscript: {transcript}")
