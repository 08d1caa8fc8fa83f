"""`leacl spec ...`: check, format and summarise task specs (BDDL with LIBERO+ predicates)."""

from __future__ import annotations

from pathlib import Path

import typer
from rich.console import Console
from rich.table import Table

from leacl.spec.comments import keep_comments
from leacl.spec.diagnostics import Diagnostic, Severity
from leacl.spec.printer import format_formula, format_problem
from leacl.spec.reader import load
from leacl.spec.validate import validate

app = typer.Typer(help="Check, format and summarise task specs (LIBERO BDDL + LIBERO+).",
                  no_args_is_help=True)


def _diagnostics(path: Path, scene: Path | None) -> list[Diagnostic]:
    result = load(path)
    if result.problem is None or any(d.severity is Severity.ERROR for d in result.diagnostics):
        return result.diagnostics
    scene_problem = None
    if scene is not None:
        scene_result = load(scene)
        if not scene_result.ok:
            return scene_result.diagnostics
        scene_problem = scene_result.problem
    return result.diagnostics + validate(result.problem, scene_problem, file=str(path))


@app.command("check")
def check(
    files: list[Path] = typer.Argument(..., help="BDDL files to check."),
    scene: Path = typer.Option(None, "--scene", help="The target task's BDDL file: names used "
                               "must exist in that scene."),
    warnings: bool = typer.Option(True, "--warnings/--no-warnings", help="Show warnings."),
) -> None:
    """Print `file:line:col: severity[code]: message` for every problem; exit 1 on errors."""
    failed = 0
    for path in files:
        found = _diagnostics(path, scene)
        for diag in found:
            if warnings or diag.severity is Severity.ERROR:
                typer.echo(diag.format())
        failed += any(d.severity is Severity.ERROR for d in found)
    typer.echo(f"{len(files)} file(s) checked, {failed} with errors", err=True)
    raise typer.Exit(1 if failed else 0)


@app.command("fmt")
def fmt(
    file: Path = typer.Argument(..., help="BDDL file to format."),
    write: bool = typer.Option(False, "--write", "-w", help="Rewrite the file in place."),
) -> None:
    """Print the canonical text of a spec (or rewrite it with --write); `;` comments are kept
    next to the code they annotate."""
    result = load(file)
    if not result.ok:
        for diag in result.diagnostics:
            typer.echo(diag.format(), err=True)
        raise typer.Exit(1)
    text = keep_comments(file.read_text(encoding="utf-8"), format_problem(result.unwrap()))
    if write:
        from leacl.fileio import atomic_write_text

        atomic_write_text(file, text)
    else:
        typer.echo(text, nl=False)


@app.command("show")
def show(file: Path = typer.Argument(..., help="BDDL file to summarise.")) -> None:
    """A readable summary: language, objects, fixtures, regions, initial state and goal."""
    result = load(file)
    if not result.ok:
        for diag in result.diagnostics:
            typer.echo(diag.format(), err=True)
        raise typer.Exit(1)
    p = result.unwrap()
    console = Console()
    console.print(f"[bold]{p.language}[/bold]  ({p.problem_class})")
    table = Table(show_header=True)
    table.add_column("kind")
    table.add_column("name")
    table.add_column("category / target")
    for d in p.fixtures:
        table.add_row("fixture", d.name, d.category)
    for d in p.objects:
        table.add_row("object", d.name, d.category)
    for r in p.regions:
        table.add_row("region", r.full_name, r.target)
    console.print(table)
    console.print("[bold]init[/bold]")
    for lit in p.init:
        console.print("  " + format_formula(lit, 1), markup=False)
    console.print("[bold]goal[/bold]")
    console.print("  " + (format_formula(p.goal, 1) if p.goal else "(none)"), markup=False)
    interest = ", ".join(n.text for n in p.obj_of_interest) or "(none)"
    console.print(f"[bold]objects of interest[/bold]: {interest}")


@app.command("vocabulary")
def vocabulary() -> None:
    """Print the predicate vocabulary (the table the validator and the LLM prompts use)."""
    from leacl.spec.vocabulary_doc import vocabulary_markdown

    typer.echo(vocabulary_markdown())
