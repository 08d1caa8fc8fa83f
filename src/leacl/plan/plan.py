"""Load, validate, instantiate and write curriculum plans.

A plan names a target LIBERO task and an ordered list of subtasks. Each subtask is a task
template (goal and init literals with `?slots`), a parameter space and a ladder of parameter
vectors from easy to the real target. Validation reports every problem with its place in the
file (`subtasks[1].ladder[3].f: ...`) and checks every ladder rung, instantiated, with the
task-language validator against the target scene, so a plan that loads can be trained.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, replace
from importlib.resources import files
from pathlib import Path
from typing import Any

import yaml
from pydantic import ValidationError

from leacl.fileio import atomic_write_text, read_yaml
from leacl.plan.schema import ParamSpec, PlanSpec, SubtaskSpec
from leacl.spec.catalogue import catalogue
from leacl.spec.diagnostics import Severity
from leacl.spec.instance import Instance
from leacl.spec.model import Formula, Problem, atoms, substitute, variables
from leacl.spec.reader import load, parse_formula
from leacl.spec.validate import validate
from leacl.teachers.space import Dim, TaskSpace

PLAN_VERSION = 1
_BUILTIN = files("leacl.plan") / "builtin"
_RECORDED = files("leacl.plan") / "recorded"


class PlanError(ValueError):
    """A plan that cannot be used; `problems` lists every finding as `where: what`."""

    def __init__(self, source: str, problems: list[str]):
        self.source = source
        self.problems = problems
        super().__init__(f"invalid plan {source}:\n" + "\n".join(f"  {p}" for p in problems))


@dataclass(frozen=True)
class Subtask:
    """A validated subtask: parsed formulas and its teacher-ready `TaskSpace`."""

    index: int
    spec: SubtaskSpec
    goal: Formula
    init: tuple[Formula, ...]
    space: TaskSpace | None  # None when the subtask has no parameters

    @property
    def name(self) -> str:
        return self.spec.name

    @property
    def target_params(self) -> dict[str, float]:
        """The last ladder rung: the subtask's real target."""
        return dict(self.spec.ladder[-1]) if self.spec.ladder else {}


@dataclass(frozen=True)
class Plan:
    spec: PlanSpec
    problem: Problem  # the target scene, with the target goal
    bddl_path: Path
    subtasks: tuple[Subtask, ...]
    source: str = ""

    @property
    def total_horizon(self) -> int:
        return sum(s.spec.horizon for s in self.subtasks)

    @property
    def grasp_rule(self) -> str:
        """What "x is grasped" means in this plan's subtasks (`LiberoEnv(grasp_rule=...)`)."""
        return self.spec.grasp

    @property
    def control(self) -> str:
        """What the policy's action commands in this plan's episodes (`LiberoEnv(control=...)`)."""
        return self.spec.control


CARRYING_PREDICATES = frozenset({"Lift", "Align", "Proximity"})
"""Predicates of an object held away from its support (a grasped drawer handle is not carried)."""

CARRYING_SETTINGS = {"grasp": "pinch", "control": "top-down"}
"""The grasp rule and control mode of a plan that carries objects (docs/plans.md, "Grasp rule
and control mode"): the team plans of tasks 2–5 use them, and the authors write them too."""

LASTING_HOLD = 10
"""Policy steps (0.5 s) in a row that, in a plan that carries objects, the goal showing a hold
lasts must hold: each `Lift` goal when the plan lifts, else each `Grasp` goal (docs/plans.md,
"Lasting success"). A pinch that holds only while the fingers close does not count."""


def formulas_carry(formulas: Iterable[Formula]) -> bool:
    """Whether any of ``formulas`` holds an object away from its support."""
    return any(atom.predicate in CARRYING_PREDICATES
               for formula in formulas for atom in atoms(formula))


def carries_objects(plan: Plan) -> bool:
    """Whether a subtask's goal or init literals hold an object away from its support."""
    return formulas_carry(f for sub in plan.subtasks for f in (sub.goal, *sub.init))


def with_carrying_settings(data: dict[str, Any], source: str) -> Plan:
    """The plan of ``data`` (an author's plan dict); when it carries objects, each of
    `CARRYING_SETTINGS` that ``data`` leaves unset is filled in, and `LASTING_HOLD` (at most
    half the horizon) goes to each subtask that sets no ``hold`` and whose goal lifts an object
    or, in a plan whose goals lift nothing, grasps one."""
    plan = plan_from_dict(data, source=source)
    if not carries_objects(plan):
        return plan
    unset: dict[str, Any] = {key: value for key, value in CARRYING_SETTINGS.items()
                             if key not in data}
    goal_predicates = [{a.predicate for a in atoms(sub.goal)} for sub in plan.subtasks]
    proof = "Lift" if any("Lift" in preds for preds in goal_predicates) else "Grasp"
    subtasks = list(plan.subtasks)
    for i, (sub, raw) in enumerate(zip(plan.subtasks, data["subtasks"], strict=True)):
        if "hold" not in raw and proof in goal_predicates[i]:
            hold = max(1, min(LASTING_HOLD, sub.spec.horizon // 2))
            subtasks[i] = replace(sub, spec=sub.spec.model_copy(update={"hold": hold}))
    if tuple(subtasks) != plan.subtasks:
        unset["subtasks"] = [sub.spec for sub in subtasks]
    if not unset:
        return plan
    return replace(plan, spec=plan.spec.model_copy(update=unset), subtasks=tuple(subtasks))


def instantiate(subtask: Subtask, params: Mapping[str, float] | None = None) -> Instance:
    """The concrete instance for `params` (default: the target rung)."""
    values = dict(subtask.target_params if params is None else params)
    missing = [p.name for p in subtask.spec.params if p.name not in values]
    if missing:
        raise KeyError(f"subtask {subtask.name!r} needs values for {missing}")
    values = {k: float(v) for k, v in values.items()}
    return Instance(
        goal=substitute(subtask.goal, values),
        init=tuple(substitute(lit, values) for lit in subtask.init),
        start=subtask.spec.start,
        label=subtask.name,
        params=tuple(sorted(values.items())),
    )


# --- loading --------------------------------------------------------------------------------


def load_plan(path: str | Path) -> Plan:
    path = Path(path)
    try:
        data = read_yaml(path)
    except OSError as err:
        raise PlanError(str(path), [f"cannot read it: {err.strerror or err}"]) from None
    except ValueError as err:
        raise PlanError(str(path), [f"cannot read YAML: {str(err).removeprefix(f'{path}: ')}"]
                        ) from None
    return plan_from_dict(data, source=str(path), base=path.parent)


def plan_from_dict(data: Any, source: str = "<plan>", base: Path | None = None) -> Plan:
    if not isinstance(data, dict):
        raise PlanError(source, ["the file must hold a mapping with version, target, subtasks"])
    if data.get("version") != PLAN_VERSION:
        raise PlanError(source, [f"version: expected {PLAN_VERSION}, got {data.get('version')!r}"])
    try:
        spec = PlanSpec.model_validate(data)
    except ValidationError as err:
        raise PlanError(source, [_pydantic_problem(e) for e in err.errors()]) from err
    problems: list[str] = []
    bddl_path = _resolve_bddl(spec.target.bddl, base)
    if bddl_path is None:
        raise PlanError(source, [f"target.bddl: no LIBERO task or file {spec.target.bddl!r}"])
    read = load(bddl_path)
    if not read.ok:
        raise PlanError(source, [f"target.bddl: {d.format()}" for d in read.diagnostics])
    scene = read.unwrap()
    if spec.target.goal is not None:
        goal = _formula(spec.target.goal, "target.goal", problems)
        if goal is not None:
            scene = scene.with_goal(goal)
    subtasks = tuple(
        s for s in (_subtask(i, sub, scene, problems) for i, sub in enumerate(spec.subtasks))
        if s is not None
    )
    names = [s.name for s in spec.subtasks]
    for dup in sorted({n for n in names if names.count(n) > 1}):
        problems.append(f"subtasks: name {dup!r} is used twice")
    if spec.subtasks[0].start == "previous":
        problems.append("subtasks[0].start: the first subtask has no previous subtask; use reset")
    if problems:
        raise PlanError(source, problems)
    return Plan(spec, scene, bddl_path, subtasks, source)


def _resolve_bddl(ref: str, base: Path | None) -> Path | None:
    entry = catalogue().resolve(ref)
    if entry is not None:
        return entry.path
    for candidate in (Path(ref), (base or Path.cwd()) / ref):
        if candidate.is_file():
            return candidate
    return None


def _formula(text: str, where: str, problems: list[str]) -> Formula | None:
    formula, diags = parse_formula(text)
    problems += [f"{where}: {d.message} (hint: {d.hint})" for d in diags]
    return formula


def _subtask(index: int, sub: SubtaskSpec, scene: Problem, problems: list[str]
             ) -> Subtask | None:
    where = f"subtasks[{index}]"
    before = len(problems)
    goal = _formula(sub.goal, f"{where}.goal", problems)
    init = [_formula(text, f"{where}.init[{i}]", problems) for i, text in enumerate(sub.init)]
    if goal is None or any(f is None for f in init):
        return None
    init_f = tuple(f for f in init if f is not None)
    _check_slots(where, sub, goal, init_f, problems)
    if sub.hold > sub.horizon:
        problems.append(f"{where}.hold: the goal must hold {sub.hold} steps in a row, more "
                        f"than the subtask's horizon of {sub.horizon} steps; lower hold or "
                        "raise horizon")
    space = _space(where, sub, problems)
    if len(problems) > before:
        return None
    subtask = Subtask(index, sub, goal, init_f, space)
    rungs = sub.ladder or [{}]
    for r, rung in enumerate(rungs):
        instance = instantiate(subtask, rung)
        candidate = scene.with_goal(instance.goal).with_init(scene.init + instance.init)
        for diag in validate(candidate):
            if diag.severity is Severity.ERROR:
                problems.append(f"{where}.ladder[{r}] {dict(rung)}: {diag.message} "
                                f"(hint: {diag.hint})")
    return subtask if len(problems) == before else None


def _check_slots(where: str, sub: SubtaskSpec, goal: Formula, init: tuple[Formula, ...],
                 problems: list[str]) -> None:
    in_goal = set(variables(goal))
    in_init = {v for lit in init for v in variables(lit)}
    declared = {p.name: p for p in sub.params}
    for slot in sorted((in_goal | in_init) - set(declared)):
        problems.append(f"{where}: slot ?{slot} is used but not declared in params "
                        f"(declared: {sorted(declared) or 'none'})")
    for j, param in enumerate(sub.params):
        used = in_goal if param.sets == "goal" else in_init
        if param.name not in used:
            problems.append(f"{where}.params[{j}]: {param.name!r} sets {param.sets} but ?"
                            f"{param.name} does not appear in the {param.sets}")


def _space(where: str, sub: SubtaskSpec, problems: list[str]) -> TaskSpace | None:
    if not sub.params:
        if sub.ladder and any(sub.ladder):
            problems.append(f"{where}.ladder: the subtask has no params, so it takes no ladder")
        return None
    names = [p.name for p in sub.params]
    for j, p in enumerate(sub.params):
        if not p.low < p.high:
            problems.append(f"{where}.params[{j}]: low {p.low:g} must be below high {p.high:g}")
    if len(sub.ladder) < 2:
        problems.append(f"{where}.ladder: needs at least 2 vectors (easy ... target), "
                        f"got {len(sub.ladder)}")
    for r, rung in enumerate(sub.ladder):
        if set(rung) != set(names):
            problems.append(f"{where}.ladder[{r}]: keys {sorted(rung)} must be exactly the "
                            f"params {sorted(names)}")
            continue
        for p in sub.params:
            if not p.low <= rung[p.name] <= p.high:
                problems.append(f"{where}.ladder[{r}].{p.name}: {rung[p.name]:g} is outside "
                                f"[{p.low:g}, {p.high:g}]")
    if problems and problems[-1].startswith(where):
        return None
    _check_order(where, sub.params, sub.ladder, problems)
    try:
        return TaskSpace([_dim(p) for p in sub.params], ladder=[dict(r) for r in sub.ladder])
    except ValueError as err:
        problems.append(f"{where}: {err}")
        return None


def _check_order(where: str, params: list[ParamSpec], ladder: list[dict[str, float]],
                 problems: list[str]) -> None:
    """Each rung is no easier than the one before in every parameter (easy -> target)."""
    for r in range(1, len(ladder)):
        for p in params:
            prev, cur = ladder[r - 1][p.name], ladder[r][p.name]
            easier = cur > prev if p.easy == "high" else cur < prev
            if easier:
                problems.append(f"{where}.ladder[{r}].{p.name}: {cur:g} is easier than the "
                                f"previous rung's {prev:g}; order rungs from easy to target "
                                f"({p.name} is easy when {p.easy})")


def _dim(p: ParamSpec) -> Dim:
    return Dim(p.name, low=p.low, high=p.high, easy=p.easy)


def _pydantic_problem(error: Mapping[str, Any]) -> str:
    where = "".join(f"[{part}]" if isinstance(part, int) else f".{part}" for part in error["loc"])
    return f"{where.lstrip('.')}: {error['msg']}"


# --- writing --------------------------------------------------------------------------------


def dump_plan(plan: Plan | PlanSpec) -> str:
    """The plan as YAML text, keys in schema order (stable, so plans diff cleanly); every key
    is written except `grasp`, `control` and a subtask's `hold`, `budget` and `gripper` at their
    defaults (`contact`, `pose`, 1, 1, `free`)."""
    spec = plan.spec if isinstance(plan, Plan) else plan
    data = spec.model_dump(mode="json", exclude_defaults=False)
    for key, default in (("grasp", "contact"), ("control", "pose")):
        if data[key] == default:
            del data[key]
    for sub in data["subtasks"]:
        for field, unset in (("hold", 1), ("budget", 1), ("gripper", "free")):
            if sub[field] == unset:
                del sub[field]
    return yaml.safe_dump(data, sort_keys=False, allow_unicode=True, width=100)


def save_plan(plan: Plan | PlanSpec, path: str | Path) -> Path:
    return atomic_write_text(path, dump_plan(plan))


def resolve_plan(ref: str) -> Path:
    """A plan file path, or the built-in plan for a catalogue key (`suite/file.bddl`)."""
    path = Path(ref)
    if path.is_file():
        return path
    builtin = builtin_plan_for(ref)
    if builtin is None:
        raise FileNotFoundError(f"no plan file {ref!r} and no built-in plan for that task")
    return builtin


def builtin_plan_for(key: str) -> Path | None:
    """The team-written plan for a catalogue key (`suite/file.bddl`), if one ships."""
    return _shipped_plan(_BUILTIN, key)


def recorded_plan_for(key: str) -> Path | None:
    """The recorded LLM plan (a language model's zero-shot answers, `benchmarks/llm/`) for a
    catalogue key, if one ships: the inputs of the paper's LEACL row."""
    return _shipped_plan(_RECORDED, key)


def _shipped_plan(folder: Any, key: str) -> Path | None:
    for entry in folder.iterdir():
        if entry.name.endswith(".yaml"):
            data = yaml.safe_load(entry.read_text(encoding="utf-8"))
            if isinstance(data, dict) and data.get("target", {}).get("bddl") == key:
                return Path(str(entry))
    return None

