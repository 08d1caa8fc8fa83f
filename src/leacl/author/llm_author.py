"""LLM curriculum authoring (paper §IV-A/B): goal + scene -> a validated plan file.

Three prompted stages, each answer checked by code before it is used:

1. task planner (`prompts/task_planner.v1.md`): the goal -> ordered single-action subtasks;
2. spec writer (`prompts/spec_writer.v1.md`), once per subtask: init literals and a goal
   formula over the scene's names, `?slots` for numeric arguments, a target value per slot;
   checked by the task-language validator against the target scene and, when given, a simulator
   hook `sim_check(problem) -> list[str]`;
3. meta-task generator (`prompts/metatask.v1.md`), once per subtask with slots: parameter
   bounds, easy ends and a ladder of D vectors from easy to the target; checked by the plan
   loader (`plan_from_dict`), which instantiates every rung and validates it.

Failures go back to the model verbatim (`Reflector`), up to `rounds` times per answer. The
result is the same plan file the team writes by hand (`version: 1`, here `author: llm`); no code
written by a model is ever executed.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from leacl.author.llm import LLMClient
from leacl.author.prompts import Prompt, load_prompt
from leacl.author.reflection import AuthoringError, Reflector, Transcript
from leacl.author.scene_description import describe_scene, load_scene
from leacl.author.schemas import (
    METATASK_SCHEMA,
    METATASK_SCHEMA_NAME,
    PLANNER_SCHEMA,
    PLANNER_SCHEMA_NAME,
    SPEC_SCHEMA,
    SPEC_SCHEMA_NAME,
)
from leacl.plan.plan import (
    PLAN_VERSION,
    Plan,
    PlanError,
    plan_from_dict,
    with_carrying_settings,
)
from leacl.plan.schema import CONTROL_FREQ
from leacl.spec.diagnostics import Diagnostic, Severity
from leacl.spec.model import Atom, Formula, Problem, Variable, atoms, substitute, variables
from leacl.spec.printer import format_formula, format_number
from leacl.spec.reader import parse_formula
from leacl.spec.validate import bind_arguments, validate
from leacl.spec.vocabulary import PREDICATES, Param, lookup
from leacl.spec.vocabulary_doc import vocabulary_markdown

__all__ = ["AuthoringError", "SimCheck", "Transcript", "author_plan"]

SimCheck = Callable[[Problem], list[str]]
"""Simulator check of a subtask at its target values: findings, one line each; [] passes."""

MAX_SUBTASKS = 12
PROMPT_SETS: dict[str, dict[str, int]] = {
    "v1": {"task_planner": 1, "spec_writer": 1, "metatask": 1, "reflection": 1},
    "v2": {"task_planner": 1, "spec_writer": 2, "metatask": 2, "reflection": 1},
}
"""The prompt file version each stage uses (`prompts/<name>.v<N>.md`) per prompt set; v2 adds
initial-state parameters. Recorded v1 answers replay with ``prompts="v1"``; docs/prompts.md."""
PROMPTS = "v2"
"""The prompt set used unless another is asked for."""
_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_\-]*$")  # as `SubtaskSpec.name`


@dataclass(frozen=True)
class Slot:
    """One use of a `?slot`: the predicate argument it fills, in the goal or an init literal."""

    name: str
    predicate: str
    param: Param
    sets: str  # "goal" or "init"

    def describe(self, target: float) -> str:
        """One line for the meta-task prompt.

        The vocabulary's easy direction is the one that makes the literal easier to satisfy.
        For a goal that makes the subtask easier; for a start literal it makes the start
        condition weaker, so the episode starts farther from success: the usual easy end of an
        init slot is the opposite one, and the line says so.
        """
        spec = self.param.number
        assert spec is not None  # only numeric parameters take slots
        if self.sets == "goal":
            easy = f'easy = "{spec.easier.value}"'
        else:
            strict = "low" if spec.easier.value == "high" else "high"
            easy = (f'usually easy = "{strict}" (the strictest start literal begins episodes '
                    f'closest to success)')
        return (f"- `?{self.name}`: argument `{self.param.name}` of `{self.predicate}` in the "
                f"{self.sets}: {spec.meaning} ({spec.unit}, allowed {spec.low:g}..{spec.high:g}); "
                f'{easy}; sets = "{self.sets}"; target value {format_number(target)}')


@dataclass(frozen=True)
class SubtaskDraft:
    """An accepted spec-writer answer, parsed; becomes one `subtasks[i]` of the plan."""

    name: str
    text: str
    goal: Formula
    init: tuple[Formula, ...]
    targets: dict[str, float]
    start: str
    horizon: int
    slots: tuple[Slot, ...]

    def as_plan_entry(self, params: list[dict[str, Any]] | None = None,
                      ladder: list[dict[str, float]] | None = None) -> dict[str, Any]:
        return {"name": self.name, "text": self.text, "goal": format_formula(self.goal),
                "init": [format_formula(lit) for lit in self.init], "start": self.start,
                "horizon": self.horizon, "params": params or [], "ladder": ladder or []}

    def spec_text(self) -> str:
        init = "\n".join(f"  {format_formula(lit)}" for lit in self.init) or "  (none)"
        return f"goal: {format_formula(self.goal)}\ninit:\n{init}"


def author_plan(goal: str, scene_bddl: str | Path, client: LLMClient, *, rounds: int = 3,
                sim_check: SimCheck | None = None, transcript_path: str | Path | None = None,
                ladder_size: tuple[int, int] = (5, 10),
                transcript: Transcript | None = None, prompts: str = PROMPTS) -> Plan:
    """Author a curriculum plan for `goal` in the scene `scene_bddl` with the model behind `client`.

    :param goal: the target task in natural language.
    :param scene_bddl: catalogue key (`suite/file.bddl`) or path of the target BDDL file.
    :param rounds: reflection rounds allowed per answer after the first ask.
    :param sim_check: optional simulator check of each spec at its target values.
    :param transcript_path: where to write the Markdown transcript (also written on failure).
    :param ladder_size: least and most vectors per ladder (the paper's D).
    :param transcript: a `Transcript` to fill, for callers that read rounds (benchmarks).
    :param prompts: the prompt set (`PROMPT_SETS`), "v2" unless replaying v1 answers.
    :returns: the validated plan; `dump_plan`/`save_plan` write it.
    :raises AuthoringError: an answer still failed its checks after `rounds` rounds.
    """
    lo, hi = ladder_size
    if not 2 <= lo <= hi:
        raise ValueError(f"ladder_size must satisfy 2 <= low <= high, got {ladder_size}")
    bddl_ref, scene = load_scene(scene_bddl)
    if prompts not in PROMPT_SETS:
        raise ValueError(f"prompts must be one of {', '.join(PROMPT_SETS)}, got {prompts!r}")
    loaded = {name: load_prompt(name, version) for name, version in PROMPT_SETS[prompts].items()}
    record = transcript if transcript is not None else Transcript(title="")
    record.title = f'Authoring transcript: "{goal}"'
    record.header.update({
        "scene": bddl_ref, "model": client.config.model or "", "reflection rounds": str(rounds),
        "prompts": ", ".join(p.ref for p in loaded.values()),
        "ladder size": f"{lo}..{hi}",
    })
    reflector = Reflector(client, record, rounds=rounds, prompt=loaded["reflection"])
    author = _Author(goal, bddl_ref, scene, loaded, reflector, sim_check, ladder_size)
    try:
        return author.run()
    finally:
        if transcript_path is not None:
            record.write(transcript_path)


class _Author:
    """One authoring run: the three stages in order, sharing the scene and the transcript."""

    def __init__(self, goal: str, bddl_ref: str, scene: Problem, prompts: dict[str, Prompt],
                 reflector: Reflector, sim_check: SimCheck | None,
                 ladder_size: tuple[int, int]) -> None:
        self.goal = goal
        self.bddl_ref = bddl_ref
        self.scene = scene
        self.prompts = prompts
        self.reflector = reflector
        self.sim_check = sim_check
        self.ladder_size = ladder_size
        self.context = {"vocabulary": vocabulary_markdown(), "scene": describe_scene(scene)}

    def run(self) -> Plan:
        subtasks = self._decompose()
        drafts: list[SubtaskDraft] = []
        for index, (name, text) in enumerate(subtasks):
            drafts.append(self._write_spec(index, name, text, subtasks, drafts))
        entries: list[dict[str, Any]] = []
        for index, draft in enumerate(drafts):
            entries.append(self._meta_task(index, draft, entries) if draft.slots
                           else draft.as_plan_entry())
        try:
            return with_carrying_settings(self._plan_dict(entries), "<llm plan>")
        except PlanError as err:  # each stage was checked; a failure here is a bug of ours
            raise AuthoringError("plan", "the assembled plan", err.problems, 0,
                                 reason="the assembled plan does not validate") from err

    # --- stage 1: task planner ------------------------------------------------------------

    def _decompose(self) -> list[tuple[str, str]]:
        messages = self.prompts["task_planner"].render(
            **self.context, goal=self.goal, max_subtasks=MAX_SUBTASKS)
        data = self.reflector.ask(messages, PLANNER_SCHEMA, PLANNER_SCHEMA_NAME, _check_planner,
                                  stage="planner", subject="decomposition",
                                  what="task decomposition")
        return [(s["name"], s["text"]) for s in data["subtasks"]]

    # --- stage 2: spec writer -------------------------------------------------------------

    def _write_spec(self, index: int, name: str, text: str, subtasks: list[tuple[str, str]],
                    drafts: list[SubtaskDraft]) -> SubtaskDraft:
        listing = "\n".join(f"{i + 1}. `{n}`: {t}" for i, (n, t) in enumerate(subtasks))
        previous = "\n".join(f"{i + 1}. `{d.name}`\n{d.spec_text()}"
                             for i, d in enumerate(drafts)) or "(none yet)"
        prompt = self.prompts["spec_writer"]
        extra = ({"constructible": _constructible()} if "constructible" in prompt.placeholders
                 else {})
        messages = prompt.render(
            **self.context, **extra, control_hz=CONTROL_FREQ, goal=self.goal, subtask_list=listing,
            previous_specs=previous, index=index + 1, name=name, text=text)
        subject = f"subtask {index + 1} '{name}'"

        accepted: list[SubtaskDraft] = []  # the draft `check` accepted (checked only once)

        def check(data: dict[str, Any]) -> list[str]:
            draft, problems = self._read_spec(index, name, text, data)
            accepted.extend([draft] if draft is not None else [])
            return problems

        self.reflector.ask(messages, SPEC_SCHEMA, SPEC_SCHEMA_NAME, check, stage="spec",
                           subject=subject, what=f"specification of {subject}")
        return accepted[-1]

    def _read_spec(self, index: int, name: str, text: str,
                   data: dict[str, Any]) -> tuple[SubtaskDraft | None, list[str]]:
        """The parsed spec, or every finding against it: parse errors first (nothing else can be
        checked without formulas), then validator and target findings, then the simulator's
        (only for a spec that passes everything else, since a simulator check is costly)."""
        start = (['start: the first subtask has no previous subtask; use "reset"']
                 if index == 0 and data["start"] == "previous" else [])
        goal, problems = _parse("goal", data["goal"])
        init: list[Formula] = []
        for i, literal in enumerate(data["init"]):
            parsed, found = _parse(f"init[{i}]", literal)
            problems += found
            if parsed is not None:
                init.append(parsed)
        if goal is None or problems:
            return None, problems + start
        candidate = self.scene.with_goal(goal).with_init(self.scene.init + tuple(init))
        problems += _located(candidate, self.scene.with_goal(goal), allow_variables=True)
        targets = {k: float(v) for k, v in data["targets"].items()}
        used = {v for formula in (goal, *init) for v in variables(formula)}
        problems += [f"targets: no value for ?{n}; give the real subtask's value of every slot"
                     for n in sorted(used - set(targets))]
        problems += [f"targets: {n!r} is not a slot of the goal or init (slots: "
                     f"{sorted(used) or 'none'}); remove it" for n in sorted(set(targets) - used)]
        if problems:
            return None, problems + start
        target = candidate.with_goal(substitute(goal, targets)).with_init(
            tuple(substitute(lit, targets) for lit in candidate.init))
        problems += [f"at the target values {targets}: {message}" for message in
                     _located(target, target.with_init(self.scene.init), allow_variables=False)]
        problems += start
        if not problems and self.sim_check is not None:
            problems += self.sim_check(target)
        if problems:
            return None, problems
        return SubtaskDraft(name, text, goal, tuple(init), targets, data["start"],
                            int(data["horizon"]), tuple(_slots(goal, init))), []

    # --- stage 3: meta-task generator -----------------------------------------------------

    def _meta_task(self, index: int, draft: SubtaskDraft,
                   entries: list[dict[str, Any]]) -> dict[str, Any]:
        lo, hi = self.ladder_size
        messages = self.prompts["metatask"].render(
            goal=self.goal, name=draft.name, text=draft.text, spec=draft.spec_text(),
            slots="\n".join(s.describe(draft.targets[s.name]) for s in draft.slots),
            min_vectors=lo, max_vectors=hi)
        subject = f"subtask {index + 1} '{draft.name}'"

        def check(data: dict[str, Any]) -> list[str]:
            problems = _check_ladder(data["ladder"], draft.targets, self.ladder_size)
            entry = draft.as_plan_entry(data["params"], data["ladder"])
            try:
                plan_from_dict(self._plan_dict([*entries, entry]), source="<llm plan>")
            except PlanError as err:
                problems += err.problems
            return problems

        data = self.reflector.ask(messages, METATASK_SCHEMA, METATASK_SCHEMA_NAME, check,
                                  stage="metatask", subject=subject,
                                  what=f"meta-task (parameter space and ladder) of {subject}")
        return draft.as_plan_entry(data["params"], data["ladder"])

    def _plan_dict(self, entries: list[dict[str, Any]]) -> dict[str, Any]:
        return {"version": PLAN_VERSION, "author": "llm",
                "target": {"bddl": self.bddl_ref, "language": self.goal},
                "subtasks": entries}


def _constructible() -> str:
    """The predicates the simulator can make true at a start, from the vocabulary (so a prompt
    stays true as samplers are added)."""
    return ", ".join(f"`{p.signature()}`" for p in PREDICATES if p.init_realizable)


def _check_planner(data: dict[str, Any]) -> list[str]:
    problems = []
    names = [s["name"] for s in data["subtasks"]]
    for i, name in enumerate(names):
        if not _NAME.match(name):
            problems.append(f"subtasks[{i}].name: {name!r} is not an identifier; use letters, "
                            "digits and '_' only, starting with a letter (e.g. reach_handle)")
    for dup in sorted({n for n in names if names.count(n) > 1}):
        problems.append(f"subtasks: name {dup!r} is used twice; names must be unique")
    return problems


def _check_ladder(ladder: list[dict[str, float]], targets: Mapping[str, float],
                  size: tuple[int, int]) -> list[str]:
    """What `plan_from_dict` does not check: D, distinct steps, and the target as last rung."""
    problems = []
    lo, hi = size
    if not lo <= len(ladder) <= hi:
        problems.append(f"ladder: has {len(ladder)} vectors; give between {lo} and {hi}")
    for r in range(1, len(ladder)):
        if ladder[r] == ladder[r - 1]:
            problems.append(f"ladder[{r}]: repeats the previous vector {ladder[r]}; "
                            "consecutive vectors must differ")
    if ladder:
        last = ladder[-1]
        for name, value in targets.items():
            if name in last and not math.isclose(last[name], value, abs_tol=1e-9):
                problems.append(f"ladder[{len(ladder) - 1}].{name}: the last vector must be the "
                                f"target, {name} = {format_number(value)}, got "
                                f"{format_number(float(last[name]))}")
    return problems


def _parse(where: str, text: str) -> tuple[Formula | None, list[str]]:
    formula, diagnostics = parse_formula(text, file=where)
    return formula, [d.format() for d in diagnostics if d.severity is Severity.ERROR]


def _located(problem: Problem, goal_only: Problem, *, allow_variables: bool) -> list[str]:
    """Validator errors of `problem`, each labelled `goal:` or `init:` by where it comes from.

    Formulas parsed from separate strings all start at line 1, so the location alone cannot say
    which one a finding is about; a finding that the goal alone (with the scene's own init)
    also produces is the goal's, any other comes from the subtask's init literals.
    """
    from_goal = set(_errors(goal_only, allow_variables))
    return [d.located("goal" if d in from_goal else "init").format()
            for d in _errors(problem, allow_variables)]


def _errors(problem: Problem, allow_variables: bool) -> list[Diagnostic]:
    return [d for d in validate(problem, allow_variables=allow_variables)
            if d.severity is Severity.ERROR]


def _slots(goal: Formula, init: list[Formula]) -> list[Slot]:
    """Each `?slot` with the vocabulary parameter it fills at its first use, goal first."""
    found: dict[str, Slot] = {}
    for sets, formulas in (("goal", [goal]), ("init", init)):
        for atom in (a for formula in formulas for a in atoms(formula)):
            for slot in _atom_slots(atom, sets):
                found.setdefault(slot.name, slot)
    return list(found.values())


def _atom_slots(atom: Atom, sets: str) -> list[Slot]:
    predicate = lookup(atom.predicate)
    binding = bind_arguments(predicate, atom.args) if predicate is not None else None
    if predicate is None or binding is None:
        return []  # reported by the validator
    return [Slot(arg.name, predicate.name, param, sets)
            for param, arg in binding if isinstance(arg, Variable)]
