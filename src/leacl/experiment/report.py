"""`leacl experiment report DIR`: the paper's Table 1 from a grid's cell files alone.

Reads every cell's evaluation JSON (``run/eval_seed<S>_n<N>.json``), ``cell.json`` and
``history.json``; a partial grid reports the cells that exist. Writes ``report.md``, a
self-contained ``report.html`` (the plot inlined) and ``learning_curves.png`` into DIR.
Statistics (docs/experiments.md): per task and method the mean success over seeds with a 95%
Student-t interval and every seed's value; per method the interquartile mean over all
(task, seed) runs with a 95% stratified-bootstrap interval (resampling seeds within each task,
as rliable does).
"""

from __future__ import annotations

import base64
import html
import io
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from leacl.experiment.cell import eval_file, read_status
from leacl.experiment.grid import GridSpec
from leacl.fileio import atomic_write_bytes, atomic_write_text

PAPER = {  # Table 1 of the paper: success rate (%) mean ± its spread over 5 seeds
    "sparse": {"drawer": (0.0, 0.0), "bowl": (0.0, 0.0), "ketchup": (0.0, 0.0),
               "moka": (0.0, 0.0), "mug": (0.0, 0.0)},
    "no-acl": {"drawer": (0.0, 0.0), "bowl": (11.8, 15.4), "ketchup": (0.0, 0.0),
               "moka": (8.2, 15.5), "mug": (0.0, 0.0)},
    "league": {"drawer": (99.4, 1.0), "bowl": (71.0, 37.4), "ketchup": (29.8, 50.6),
               "moka": (21.1, 17.4), "mug": (0.0, 0.0)},
    "human": {"drawer": (99.8, 0.2), "bowl": (96.0, 2.5), "ketchup": (86.3, 7.2),
              "moka": (79.7, 11.1), "mug": (89.0, 7.5)},
    "leacl": {"drawer": (99.8, 0.1), "bowl": (90.7, 4.1), "ketchup": (89.4, 1.8),
              "moka": (60.6, 6.5), "mug": (75.9, 3.4)},
}
ROW_NAMES = {"sparse": "Sparse reward", "no-acl": "LEACL w/o ACL", "league": "LEAGUE",
             "human": "Human curriculum", "leacl": "LEACL"}
BOOTSTRAP = 2000


@dataclass
class Score:
    """One finished cell."""

    task: str
    method: str
    seed: int
    success: float
    episodes: int
    episodes_per_s: float | None
    history: list[dict[str, Any]]


def collect(spec: GridSpec, root: Path) -> tuple[list[Score], list[tuple[str, str]]]:
    """Finished cells' scores, and (cell, error) of the failed ones."""
    scores, failed = [], []
    for cell in spec.cells():
        path = eval_file(cell, spec, root)
        status = read_status(cell, root) or {}
        if path.is_file():
            data = json.loads(path.read_text(encoding="utf-8"))
            history_file = cell.folder(root) / "run" / "history.json"
            history = (json.loads(history_file.read_text(encoding="utf-8"))
                       if history_file.is_file() else [])
            eval_s = float(status.get("eval_s") or 0.0)
            scores.append(Score(cell.task, cell.method, cell.seed, float(data["success_rate"]),
                                int(data["episodes"]),
                                data["episodes"] / eval_s if eval_s > 0 else None, history))
        elif status.get("status") == "failed":
            failed.append((cell.label, str(status.get("error", ""))))
    return scores, failed


_T975 = (12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179,
         2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064,
         2.060, 2.056, 2.052, 2.048, 2.045, 2.042)
"""Student's t 97.5% quantiles for 1..30 degrees of freedom (1.96 beyond)."""


def mean_ci(values: list[float]) -> tuple[float, float, float]:
    """Mean and its 95% Student-t interval, clipped to [0, 1] (the mean itself for one
    value)."""
    x = np.asarray(values, dtype=float)
    mean = float(x.mean())
    if len(x) < 2:
        return mean, mean, mean
    t = _T975[len(x) - 2] if len(x) - 1 <= len(_T975) else 1.96
    half = float(t * x.std(ddof=1) / math.sqrt(len(x)))
    return mean, max(mean - half, 0.0), min(mean + half, 1.0)


def iqm(values: np.ndarray) -> float:
    """Interquartile mean: the mean after cutting the lowest and highest 25% of the values
    (as scipy's ``trim_mean(values, 0.25)``)."""
    x = np.sort(np.asarray(values, dtype=float))
    cut = int(0.25 * len(x))
    return float(x[cut:len(x) - cut].mean())


def iqm_ci(per_task: dict[str, list[float]], seed: int = 0) -> tuple[float, float, float]:
    """IQM over all runs and its 95% stratified-bootstrap percentile interval."""
    rng = np.random.default_rng(seed)
    groups = [np.asarray(v, dtype=float) for v in per_task.values() if v]
    point = iqm(np.concatenate(groups))
    draws = [iqm(np.concatenate([g[rng.integers(len(g), size=len(g))] for g in groups]))
             for _ in range(BOOTSTRAP)]
    lo, hi = np.percentile(draws, [2.5, 97.5])
    return point, float(lo), float(hi)


def write_report(root: Path) -> list[Path]:
    """Write report.md, report.html and learning_curves.png for the grid in ``root``."""
    spec = GridSpec.load(root)
    scores, failed = collect(spec, root)
    png = _curves(spec, scores)
    markdown = _markdown(spec, scores, failed, has_plot=png is not None)
    written = [atomic_write_text(root / "report.md", markdown)]
    if png is not None:
        written.append(atomic_write_bytes(root / "learning_curves.png", png))
    written.append(atomic_write_text(root / "report.html", _html(markdown, png)))
    return written


def _cells_of(scores: list[Score], task: str, method: str) -> list[Score]:
    return sorted((s for s in scores if s.task == task and s.method == method),
                  key=lambda s: s.seed)


def _markdown(spec: GridSpec, scores: list[Score], failed: list[tuple[str, str]],
              has_plot: bool) -> str:
    lines = ["# Experiment report", "",
             f"Grid: tasks {', '.join(spec.tasks)}; methods {', '.join(spec.methods)}; seeds "
             f"{', '.join(map(str, spec.seeds))}; {spec.episodes} chained episodes per seed; "
             "env steps " + ", ".join(f"{t} {spec.steps[t]:,}" for t in spec.tasks) + ".",
             f"Finished cells: {len(scores)} of {len(spec.cells())}"
             + (f"; failed: {len(failed)}" if failed else "") + ".", "",
             "## Success rate (%): mean [95% CI] over seeds, paper's mean ± spread beside it",
             "", "| method | " + " | ".join(spec.tasks) + " |",
             "|---|" + "---|" * len(spec.tasks)]
    for method in spec.methods:
        row = [ROW_NAMES.get(method, method)]
        for task in spec.tasks:
            cells = _cells_of(scores, task, method)
            ours = "—"
            if cells:
                mean, lo, hi = mean_ci([c.success for c in cells])
                ours = f"{100 * mean:.1f} [{100 * lo:.1f}, {100 * hi:.1f}] (n={len(cells)})"
            paper = PAPER.get(method, {}).get(task)
            row.append(ours + (f"; paper {paper[0]:.1f} ± {paper[1]:.1f}" if paper else ""))
        lines.append("| " + " | ".join(row) + " |")
    lines += ["", "## Per seed (%)", "", "| task | method | " + " | ".join(
        f"seed {s}" for s in spec.seeds) + " | episodes per seed | episodes/s |",
              "|---|---|" + "---:|" * (len(spec.seeds) + 2)]
    for task in spec.tasks:
        for method in spec.methods:
            by_seed = {c.seed: c for c in _cells_of(scores, task, method)}
            if not by_seed:
                continue
            rates = [f"{100 * by_seed[s].success:.1f}" if s in by_seed else "—"
                     for s in spec.seeds]
            speeds = [c.episodes_per_s for c in by_seed.values() if c.episodes_per_s]
            lines.append(f"| {task} | {method} | " + " | ".join(rates) + f" | {spec.episodes} | "
                         + (f"{np.mean(speeds):.1f}" if speeds else "—") + " |")
    lines += ["", "## Aggregate: interquartile mean over tasks and seeds (%)", "",
              "| method | IQM [95% stratified-bootstrap CI] | runs |", "|---|---|---:|"]
    for method in spec.methods:
        per_task = {t: [c.success for c in _cells_of(scores, t, method)] for t in spec.tasks}
        n = sum(len(v) for v in per_task.values())
        if n:
            point, lo, hi = iqm_ci(per_task)
            lines.append(f"| {ROW_NAMES.get(method, method)} | {100 * point:.1f} "
                         f"[{100 * lo:.1f}, {100 * hi:.1f}] | {n} |")
    if has_plot:
        lines += ["", "## Learning curves", "", "![learning curves](learning_curves.png)", "",
                  "Curriculum progress: (subtasks finished + training success of the current "
                  "one) / subtasks, mean over seeds (band: min to max)."]
    if failed:
        lines += ["", "## Failed cells", ""] + [f"- `{c}`: {e}" for c, e in failed]
    return "\n".join(lines) + "\n"


def _progress(history: list[dict[str, Any]]) -> tuple[np.ndarray, np.ndarray]:
    """(env steps, curriculum progress in [0, 1]) of one run's history."""
    names = [k for k in (history[-1] if history else {}) if k.startswith("success/")]
    n = max(len(names), 1)
    steps, progress = [], []
    for h in history:
        stage = int(h.get("curriculum/stage", 0))
        current = h.get(names[stage], 0.0) if stage < len(names) else 0.0
        steps.append(h["steps"])
        progress.append(min((stage + float(current)) / n, 1.0))
    return np.asarray(steps, dtype=float), np.asarray(progress, dtype=float)


def _curves(spec: GridSpec, scores: list[Score]) -> bytes | None:
    with_history = [s for s in scores if s.history]
    if not with_history:
        return None
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tasks = [t for t in spec.tasks if any(s.task == t for s in with_history)]
    fig, axes = plt.subplots(1, len(tasks), figsize=(4.5 * len(tasks), 3.6), squeeze=False)
    for ax, task in zip(axes[0], tasks, strict=True):
        for method in spec.methods:
            runs = [_progress(c.history) for c in _cells_of(with_history, task, method)]
            if not runs:
                continue
            grid = np.linspace(0, max(r[0][-1] for r in runs), 100)
            curves = np.array([np.interp(grid, steps, prog) for steps, prog in runs])
            ax.plot(grid, curves.mean(axis=0), label=ROW_NAMES.get(method, method))
            ax.fill_between(grid, curves.min(axis=0), curves.max(axis=0), alpha=0.2)
        ax.set_title(task)
        ax.set_xlabel("env steps")
        ax.set_ylim(-0.02, 1.02)
    axes[0][0].set_ylabel("curriculum progress")
    axes[0][-1].legend(fontsize=8)
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=110)
    plt.close(fig)
    return buffer.getvalue()


def _html(markdown: str, png: bytes | None) -> str:
    """The report as one HTML page: tables rendered, the plot inlined as a data URI."""
    body: list[str] = []
    rows: list[list[str]] = []

    def flush() -> None:
        if rows:
            head, *rest = rows
            body.append("<table><tr>" + "".join(f"<th>{c}</th>" for c in head) + "</tr>"
                        + "".join("<tr>" + "".join(f"<td>{c}</td>" for c in r) + "</tr>"
                                  for r in rest) + "</table>")
            rows.clear()

    for line in markdown.splitlines():
        if line.startswith("|"):
            cells = [html.escape(c.strip()) for c in line.strip("|").split("|")]
            if not all(set(c) <= set("-:") for c in cells):
                rows.append(cells)
            continue
        flush()
        if line.startswith("#"):
            level = len(line) - len(line.lstrip("#"))
            body.append(f"<h{level}>{html.escape(line.lstrip('# '))}</h{level}>")
        elif line.startswith("!["):
            if png is not None:
                data = base64.b64encode(png).decode("ascii")
                body.append(f'<img alt="learning curves" src="data:image/png;base64,{data}">')
        elif line.strip():
            body.append(f"<p>{html.escape(line)}</p>")
    flush()
    style = ("body{font-family:sans-serif;max-width:1100px;margin:2em auto}"
             "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;"
             "padding:4px 8px;text-align:left}img{max-width:100%}")
    return (f"<!doctype html><html><head><meta charset='utf-8'><title>Experiment report</title>"
            f"<style>{style}</style></head><body>{''.join(body)}</body></html>\n")
