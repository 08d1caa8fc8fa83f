"""`leacl teachers ...`: inspect the registered curriculum teachers."""

from __future__ import annotations

import typer
from rich.console import Console
from rich.table import Table

app = typer.Typer(help="Automatic curriculum teachers.", no_args_is_help=True)


@app.command("list")
def list_teachers() -> None:
    """Show every registered teacher with what it requires and what it does."""
    from leacl.teachers import available, teacher_class

    table = Table(title="leacl teachers", show_header=True)
    table.add_column("name")
    table.add_column("requires")
    table.add_column("description")
    for name, description in available().items():
        requires = ", ".join(r.replace("|", " or ") for r in teacher_class(name).requires)
        table.add_row(name, requires or "-", description)
    Console().print(table)
