"""`leacl sim …`: simulator tools (benchmark)."""

from __future__ import annotations

import json

import typer

from leacl.cli.errors import user_errors

app = typer.Typer(help="Fast LIBERO simulator tools.", no_args_is_help=True)


@app.command("bench")
def bench(
    scene: list[str] | None = typer.Option(  # noqa: UP007 (typer needs Optional here)
        None, "--scene", help="Benchmark key (drawer, bowl, ketchup, moka, mug) or BDDL path; "
        "repeat for several. Default: all five."),
    steps: int = typer.Option(300, "--steps", help="Env steps per timing round."),
    rounds: int = typer.Option(5, "--rounds", help="Alternating rounds; the best is reported."),
    vec_scene: str = typer.Option("drawer", "--vec-scene",
                                  help="Scene for the 1- vs 2-worker vector env ('' skips)."),
    as_json: bool = typer.Option(False, "--json", help="Print JSON instead of a table."),
) -> None:
    """Our env vs stock LIBERO ControlEnv vs raw physics, side by side, plus resets."""
    from leacl.sim.bench import BenchConfig, format_markdown, run_bench
    from leacl.sim.scene import BENCHMARK_SCENES

    with user_errors():
        cfg = BenchConfig(scenes=tuple(scene) if scene else tuple(BENCHMARK_SCENES),
                          steps=steps, rounds=rounds, vec_scene=vec_scene or None)
        result = run_bench(cfg, progress=lambda msg: typer.echo(f"[bench] {msg}", err=True))
    typer.echo(json.dumps(result.to_dict(), indent=2) if as_json else format_markdown(result))
