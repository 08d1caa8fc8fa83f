"""The `leacl` command line: a thin typer layer over library functions.

Each command group lives in its own module and is attached here; modules import their heavy
dependencies (MuJoCo, torch) inside the command functions so `leacl --help` stays instant.
"""

from __future__ import annotations

import typer

from leacl.cli import doctor, experiment, plan, spec, tasks, teachers
from leacl.cli import sim as sim_cli
from leacl.cli import train as train_cli

app = typer.Typer(
    name="leacl",
    help="LLM-enhanced automatic curriculum learning for LIBERO manipulation tasks.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)


@app.callback()
def _root() -> None:
    """LLM-enhanced automatic curriculum learning for LIBERO manipulation tasks."""


app.command("tasks")(tasks.tasks)
app.add_typer(spec.app, name="spec")
app.add_typer(teachers.app, name="teachers")
app.add_typer(sim_cli.app, name="sim")
app.command("doctor")(doctor.doctor)
app.command("plan")(plan.plan)
app.command("train")(train_cli.train)
app.command("evaluate")(train_cli.evaluate)
app.command("run")(train_cli.run)
app.add_typer(experiment.app, name="experiment")


def main() -> None:
    app()
