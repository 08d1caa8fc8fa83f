"""`leacl experiment run` and `leacl experiment report`: the paper's evaluation grid."""

from __future__ import annotations

import threading
import time
from pathlib import Path

import typer
from rich.console import Console
from rich.progress import BarColumn, Progress, TaskID, TextColumn, TimeRemainingColumn

from leacl.cli.errors import fail, interrupted, user_errors
from leacl.experiment.cell import CellResult
from leacl.experiment.grid import DEFAULTS, Cell, GridSpec, open_grid
from leacl.experiment.runner import EXECUTORS, eta_s, pending, run_grid, running_cell

app = typer.Typer(help="Experiment grids (tasks x methods x seeds) and their report.",
                  no_args_is_help=True)
console = Console()


def _default(key: str) -> str:
    """A grid flag's default as the flag is written (comma lists)."""
    value = DEFAULTS[key]
    return ",".join(map(str, value)) if isinstance(value, tuple) else str(value)


@app.command("run")
def run(
    out: Path = typer.Option(..., "--out", help="Grid directory (grid.yaml, cells/, report)."),
    tasks: str = typer.Option(None, "--tasks", help="Comma list of benchmark tasks: drawer, "
                              f"bowl, ketchup, moka, mug (default: {_default('tasks')})."),
    methods: str = typer.Option(None, "--methods", help="Comma list: leacl, human, no-acl, "
                                f"sparse, league (default: {_default('methods')})."),
    seeds: str = typer.Option(None, "--seeds", help="Comma list of seeds (default: "
                              f"{_default('seeds')})."),
    steps: str = typer.Option(None, "--steps", help="Env steps per cell: one number, or "
                              f"task=N,... per task (default: {_default('steps')})."),
    episodes: int = typer.Option(None, "--episodes", min=1, help="Chained evaluation "
                                 f"episodes per cell (default: {_default('episodes')})."),
    grid: Path = typer.Option(None, "--grid", help="A grid YAML file (tasks, methods, seeds, "
                              "steps, episodes, settings; default: --out's grid.yaml when it "
                              "has one); the flags given beside it replace its values, --set "
                              "and task=N budgets are merged into them.",
                              exists=True, dir_okay=False),
    settings: list[str] = typer.Option([], "--set", help="A training setting for every cell, "
                                       "KEY=VALUE (docs/training.md)."),
    executor: str = typer.Option("local", "--executor", help="local (child processes) or ray."),
    jobs: int = typer.Option(1, "--jobs", min=1, help="Cells at a time (local executor)."),
    address: str = typer.Option(None, "--address", help="Ray cluster address (default: start "
                                "a local Ray instance)."),
    resume: bool = typer.Option(False, "--resume", help="Continue a grid in --out with new "
                                "cells or changed settings (finished cells stay finished); "
                                "some of its cells at its settings run without it."),
) -> None:
    """Train and evaluate every cell of a grid that is not finished yet (or of the tasks,
    methods and seeds chosen from the grid in --out); then write the whole grid's report."""
    from leacl.experiment.report import write_report
    from leacl.train.config import parse_settings

    with user_errors():
        base = grid if grid is not None else out / "grid.yaml"
        spec = GridSpec.from_flags(tasks, methods, seeds, steps, episodes,
                                   parse_settings(settings),
                                   base=GridSpec.from_yaml(base) if base.is_file() else None)
        if executor not in EXECUTORS:  # before anything is written into --out
            raise ValueError(f"--executor must be one of {', '.join(EXECUTORS)}, got "
                             f"{executor!r}")
        whole = open_grid(out, spec, resume=resume)
        todo = pending(spec, out)
        total, chosen = len(whole.cells()), len(spec.cells())
        finished = total - len(pending(whole, out))
        chosen_text = "" if chosen == total else f"; this run: {chosen} of them"
        console.print(f"grid {out}: {total} cells, {finished} finished{chosen_text}, "
                      f"{len(todo)} to run ({executor})")
        try:
            with _LiveCells(spec, out, todo) as live:
                results = run_grid(spec, out, executor=executor, jobs=jobs, address=address,
                                   progress=live.cell_ended)
        except KeyboardInterrupt:
            left = len(pending(spec, out))
            interrupted(f"{chosen - left} of {chosen} cells finished; the same command goes on "
                        "with the other cells, an interrupted one from its newest checkpoint "
                        f"(`leacl experiment report {out}` reports what exists)")
        written = write_report(out)
    failed = [r for r in results if r.status == "failed"]
    console.print(f"finished {len(results) - len(failed)} cells, {len(failed)} failed; wrote "
                  + ", ".join(str(p) for p in written))
    if failed:
        raise typer.Exit(1)


class _LiveCells:
    """The console while a grid runs: a line per finished cell (its status, the grid's ETA at
    the mean pace so far) and a progress bar per running cell: training or evaluating, its env
    steps from the run's history (updated with each checkpoint), with the bar's own ETA."""

    POLL_S = 2.0

    def __init__(self, spec: GridSpec, root: Path, cells: list[Cell]) -> None:
        self.spec, self.root, self.cells = spec, root, cells
        self.started = time.perf_counter()
        self.since = time.time()
        self.bars = Progress(TextColumn("{task.description}"), BarColumn(),
                             TextColumn("{task.completed:,.0f}/{task.total:,.0f} env steps"),
                             TextColumn("ETA"), TimeRemainingColumn(), console=console)
        self.shown: dict[Cell, TaskID] = {}
        self.lock = threading.Lock()  # `shown` is changed by the poller and by cell_ended
        self.stop = threading.Event()
        self.poller = threading.Thread(target=self._poll, daemon=True)

    def __enter__(self) -> _LiveCells:
        self.bars.start()
        self.poller.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop.set()
        self.poller.join()
        self.bars.stop()

    def cell_ended(self, result: CellResult, done: int, count: int) -> None:
        with self.lock:
            for cell in [c for c in self.shown if c.label == result.cell]:
                self.bars.remove_task(self.shown.pop(cell))
        left = eta_s(self.started, done, count)
        colour = {"done": "green", "failed": "red"}.get(result.status, "yellow")
        line = f"[{colour}]{result.status}[/{colour}] {result.cell} ({done}/{count}"
        line += f", grid ETA {left / 60:.0f} min)" if left is not None and done < count else ")"
        console.print(line + (f": {result.error}" if result.error else ""), highlight=False)

    def _poll(self) -> None:
        while not self.stop.wait(self.POLL_S):
            for cell in self.cells:
                state = running_cell(cell, self.root, self.since)
                with self.lock:
                    if state is None:
                        if cell in self.shown:
                            self.bars.remove_task(self.shown.pop(cell))
                        continue
                    if cell not in self.shown:
                        self.shown[cell] = self.bars.add_task(
                            cell.label, total=self.spec.steps[cell.task])
                    phase, steps = state
                    self.bars.update(self.shown[cell], completed=steps,
                                     description=f"{cell.label} {phase}")


@app.command("report")
def report(grid_dir: Path = typer.Argument(..., help="A directory `leacl experiment run` "
                                           "wrote.")) -> None:
    """Rebuild report.md, report.html and learning_curves.png from the cell files."""
    from leacl.experiment.report import write_report

    if not (grid_dir / "grid.yaml").is_file():
        fail(f"{grid_dir} holds no grid.yaml; give a directory `leacl experiment run --out` "
             "wrote", code=2)
    with user_errors():
        written = write_report(grid_dir)
    console.print("wrote " + ", ".join(str(p) for p in written))
