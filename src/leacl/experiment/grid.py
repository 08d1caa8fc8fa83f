"""An experiment grid: tasks x methods x seeds, its settings and where each cell lives.

A grid directory holds ``grid.yaml`` (the settings, written once) and one folder per cell,
``cells/<task>/<method>-s<seed>/``: an ordinary run directory (``run/``, as ``leacl train``
writes it), the cell's evaluation JSON in it, and ``cell.json`` (status, error, times).
docs/experiments.md.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import yaml

from leacl.fileio import atomic_write_text

METHODS = ("leacl", "human", "no-acl", "sparse", "league")
"""The paper's rows (Table 1): LEACL, the human curriculum, LEACL w/o ACL, sparse reward,
LEAGUE."""
DEFAULTS: dict[str, Any] = {"tasks": ("drawer",), "methods": METHODS, "seeds": (0, 1, 2, 3, 4),
                            "steps": 500_000, "episodes": 1000}
"""What `GridSpec.from_flags` uses for a flag not given (the CLI's defaults)."""


class GridError(ValueError):
    """Bad grid settings, or a directory that holds another grid."""


@dataclass(frozen=True)
class Cell:
    task: str
    method: str
    seed: int

    @property
    def label(self) -> str:
        return f"{self.task}/{self.method}-s{self.seed}"

    def folder(self, root: Path) -> Path:
        return root / "cells" / self.task / f"{self.method}-s{self.seed}"


@dataclass(frozen=True)
class GridSpec:
    """What a grid runs. ``tasks`` are benchmark task keys (``drawer``, ``bowl``, ...);
    ``steps`` maps each task to its env-step budget; ``settings`` are ``TrainConfig`` overrides
    for every cell (``--set`` syntax values)."""

    tasks: tuple[str, ...]
    methods: tuple[str, ...]
    seeds: tuple[int, ...]
    steps: dict[str, int]
    episodes: int = 1000
    settings: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        from leacl.sim.scene import BENCHMARK_SCENES

        problems = []
        unknown = [t for t in self.tasks if t not in BENCHMARK_SCENES]
        if unknown or not self.tasks:
            problems.append(f"tasks {unknown or '(none)'}: choose from "
                            f"{', '.join(BENCHMARK_SCENES)}")
        bad = [m for m in self.methods if m not in METHODS]
        if bad or not self.methods:
            problems.append(f"methods {bad or '(none)'}: choose from {', '.join(METHODS)}")
        if not self.seeds or any(s < 0 for s in self.seeds) or len(set(self.seeds)) < len(
                self.seeds):
            problems.append(f"seeds {list(self.seeds)}: give distinct seeds >= 0")
        if self.episodes < 1:
            problems.append(f"episodes {self.episodes}: must be >= 1")
        missing = [t for t in self.tasks if self.steps.get(t, 0) < 1]
        if missing:
            problems.append(f"steps: no budget >= 1 for {missing}; give one, e.g. --steps "
                            f"{missing[0]}=1000000 (a grid file: steps: {{{missing[0]}: N}})")
        if problems:
            raise GridError("; ".join(problems))

    @classmethod
    def from_flags(cls, tasks: str | None = None, methods: str | None = None,
                   seeds: str | None = None, steps: str | None = None,
                   episodes: int | None = None, settings: dict[str, Any] | None = None, *,
                   base: GridSpec | None = None) -> GridSpec:
        """From the CLI's comma lists; ``steps`` is one number for every task or
        ``task=N,...`` per task. A flag left None keeps ``base``'s value (a grid file's),
        without a base the default (`DEFAULTS`); ``task=N`` budgets and ``settings`` are
        merged into the base's."""
        if base is None:
            fallback: dict[str, Any] = {**DEFAULTS, "steps": {}, "settings": {}}
            steps = str(DEFAULTS["steps"]) if steps is None else steps
        else:
            fallback = {"tasks": base.tasks, "methods": base.methods, "seeds": base.seeds,
                        "steps": base.steps, "episodes": base.episodes,
                        "settings": base.settings}
        task_list = fallback["tasks"] if tasks is None else _names(tasks)
        budgets = dict(fallback["steps"])
        if steps is not None:
            given = _steps(steps, task_list)
            budgets = {**budgets, **given} if "=" in steps else given
        return cls(task_list, fallback["methods"] if methods is None else _names(methods),
                   fallback["seeds"] if seeds is None else _seeds(seeds), budgets,
                   fallback["episodes"] if episodes is None else episodes,
                   {**fallback["settings"], **(settings or {})})

    @classmethod
    def from_yaml(cls, path: Path) -> GridSpec:
        try:
            data = yaml.safe_load(Path(path).read_text(encoding="utf-8"))
        except (OSError, yaml.YAMLError) as err:
            raise GridError(f"{path}: cannot read it ({err})") from None
        if not isinstance(data, dict):
            raise GridError(f"{path}: expected a mapping with tasks, methods, seeds, steps")
        known = {"tasks", "methods", "seeds", "steps", "episodes", "settings"}
        extra = sorted(set(data) - known)
        if extra:
            raise GridError(f"{path}: unknown keys {extra}; the keys are {sorted(known)}")
        tasks = tuple(data.get("tasks") or ())
        steps = data.get("steps", DEFAULTS["steps"])
        return cls(tasks, tuple(data.get("methods") or ()), tuple(data.get("seeds") or ()),
                   dict(steps) if isinstance(steps, dict) else {t: int(steps) for t in tasks},
                   int(data.get("episodes", 1000)), dict(data.get("settings") or {}))

    def cells(self) -> list[Cell]:
        """The order cells run in: task-major, then seed, then method, so a grid stopped
        part-way has every method at its first seeds (a complete, if narrower, table)."""
        return [Cell(t, m, s) for t in self.tasks for s in self.seeds for m in self.methods]

    def as_dict(self) -> dict[str, Any]:
        data = asdict(self)
        for key in ("tasks", "methods", "seeds"):
            data[key] = list(data[key])
        return data

    def save(self, root: Path) -> Path:
        return atomic_write_text(root / "grid.yaml",
                                 yaml.safe_dump(self.as_dict(), sort_keys=False))

    @classmethod
    def load(cls, root: Path) -> GridSpec:
        return cls.from_yaml(root / "grid.yaml")


def open_grid(root: Path, spec: GridSpec, *, resume: bool) -> GridSpec:
    """Open the grid in ``root`` to run ``spec``'s cells; returns the grid ``root`` now holds.

    A new directory holds ``spec``. For one that already holds a grid, ``spec`` may pick some of
    its cells (a subset of its tasks, methods and seeds at its budgets, episodes and settings);
    the saved grid is left as it is. Anything else (new cells, other budgets or settings) is
    refused unless ``resume``; then the saved grid grows to the union of both grids' tasks,
    methods and seeds, with ``spec``'s budgets, episodes and settings (finished cells stay
    finished)."""
    saved_file = root / "grid.yaml"
    if saved_file.is_file():
        saved = GridSpec.load(root)
        if _within(spec, saved):
            return saved
        if not resume:
            raise GridError(
                f"{root} holds a grid with other cells or settings ({_difference(saved, spec)});"
                " pass --resume to add these cells to it with these settings, or choose "
                "another --out")
        spec = _union(saved, spec)
    elif root.exists() and any(root.iterdir()):
        raise GridError(f"{root} is not empty and holds no grid.yaml; choose another --out")
    root.mkdir(parents=True, exist_ok=True)
    spec.save(root)
    return spec


def _within(part: GridSpec, whole: GridSpec) -> bool:
    """Whether ``part``'s cells are cells of ``whole``, run with the same settings."""
    return (set(part.tasks) <= set(whole.tasks) and set(part.methods) <= set(whole.methods)
            and set(part.seeds) <= set(whole.seeds) and part.episodes == whole.episodes
            and part.settings == whole.settings
            and all(part.steps[t] == whole.steps.get(t) for t in part.tasks))


def _union(saved: GridSpec, new: GridSpec) -> GridSpec:
    """``saved``'s axes extended by ``new``'s (saved order first), with ``new``'s settings."""
    def merged(a: tuple[Any, ...], b: tuple[Any, ...]) -> tuple[Any, ...]:
        return a + tuple(x for x in b if x not in a)
    return GridSpec(merged(saved.tasks, new.tasks), merged(saved.methods, new.methods),
                    merged(saved.seeds, new.seeds), {**saved.steps, **new.steps},
                    new.episodes, new.settings)


def _difference(a: GridSpec, b: GridSpec) -> str:
    da, db = a.as_dict(), b.as_dict()
    return ", ".join(f"{k}: {da[k]} -> {db[k]}" for k in da if da[k] != db[k])


def _names(text: str) -> tuple[str, ...]:
    return tuple(name.strip() for name in text.split(",") if name.strip())


def _seeds(text: str) -> tuple[int, ...]:
    try:
        return tuple(int(s) for s in text.split(",") if s.strip())
    except ValueError:
        raise GridError(f"seeds {text!r}: give integers, e.g. 0,1,2") from None


def _steps(text: str, tasks: tuple[str, ...]) -> dict[str, int]:
    try:
        if "=" not in text:
            return {t: int(text) for t in tasks}
        pairs = dict(item.split("=", 1) for item in text.split(",") if item.strip())
        return {t.strip(): int(n) for t, n in pairs.items()}
    except ValueError:
        raise GridError(f"steps {text!r}: give a number (every task) or task=N,... "
                        "(e.g. drawer=500000,bowl=2000000)") from None
