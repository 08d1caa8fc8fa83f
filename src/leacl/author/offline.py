"""The offline author: a curriculum plan from the target's goal formula and scene, no model.

Symbolic operators turn each literal of the target goal into subtasks (docs/offline-author.md):

- ``(On x dest)`` / ``(In x dest)``: reach x, grasp it, lift it off its support, carry it low
  over dest, put it down; into a region inside an articulated fixture (a microwave, a drawer)
  the carry goes straight in. When another goal literal follows, release x and take the hand
  out of dest first.
- ``(Open t)`` / ``(Close t)`` / ``(TurnOn t)`` / ``(TurnOff t)``: reach t's handle or knob site
  (the fixture itself when it has none), then move the joint.

The literals are ordered so preconditions come first: opening before placing, switching on or
off before placing (the knob stays reachable), closing last. Each literal already achieved is
kept: later subtasks start with it (init) and the subtask that achieves a new literal conjoins
the earlier ones in its goal, so the last subtask's goal implies the whole target.

Slots and ladders are the team plans' (``plan/builtin/``): every goal tolerance or fraction
moves from easy to LIBERO's own value, every init-state parameter from a start close to success
to the one the previous subtask leaves; ranges are the ladders' spans, units and meanings come
from the vocabulary. The plan is validated like any other (``plan_from_dict``).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from leacl.author.scene_description import load_scene
from leacl.plan.plan import PLAN_VERSION, Plan, Subtask, with_carrying_settings
from leacl.spec.model import Atom, Formula, Name, Problem, conjuncts
from leacl.spec.printer import format_formula
from leacl.spec.validate import SceneNames
from leacl.spec.vocabulary import ARTICULATIONS, EFFECTOR_NAMES, lookup

__all__ = ["OfflineAuthorError", "author_offline"]

GRIPPER = EFFECTOR_NAMES[0]
_ORDER = {"Open": 0, "TurnOn": 1, "TurnOff": 1, "On": 2, "In": 2, "Close": 3}
"""Operator order within a conjunctive goal: preconditions first, closing last."""
_TABLES = ("table", "floor")
"""A support whose category ends with one of these is the workspace: Lift measures from its top
without a reference."""


SubtaskCheck = Callable[[Subtask, Plan], list[str]]
"""A simulator check of one subtask (``leacl.sim.plan_check.PlanChecker.check_subtask``):
findings, one line each; [] passes."""


class OfflineAuthorError(ValueError):
    """A goal the offline author cannot decompose (the message names the literal), or a plan
    whose subtasks fail the simulator check (``findings``)."""

    def __init__(self, message: str, findings: Sequence[str] = ()):
        super().__init__(message)
        self.findings = list(findings)


@dataclass
class _Subtask:
    """One plan entry under construction (``SubtaskSpec`` fields)."""

    name: str
    text: str
    goal: str
    init: list[str]
    horizon: int
    params: list[dict[str, Any]] = field(default_factory=list)
    ladder: list[dict[str, float]] = field(default_factory=list)
    fallbacks: list[_Subtask] = field(default_factory=list)
    """Easier-to-build versions (a wider start tolerance), tried in order when the simulator
    check finds this one's start unbuildable."""
    kept: tuple[str, ...] = ()
    """The init literals that keep what earlier subtasks achieved (the rest is the start)."""

    def without_start(self) -> _Subtask | None:
        """This subtask with no constructed start (it begins where the previous one ends; its
        init-state slots dropped), or None when it has none: the last resort of the check."""
        if tuple(self.init) == self.kept:
            return None
        params = [p for p in self.params if p["sets"] != "init"]
        names = {p["name"] for p in params}
        ladder: list[dict[str, float]] = []
        for rung in self.ladder:
            kept = {k: v for k, v in rung.items() if k in names}
            if kept and (not ladder or ladder[-1] != kept):
                ladder.append(kept)
        return _Subtask(self.name, self.text, self.goal, list(self.kept), self.horizon, params,
                        ladder, kept=self.kept)

    def slot(self, name: str, predicate: str, argument: str, sets: str, easy: str,
             values: Sequence[float]) -> None:
        """Add ``?name`` (it fills ``argument`` of ``predicate``), its range spanning
        ``values`` and the values as this slot's column of the ladder."""
        spec = lookup(predicate)
        number = next(p.number for p in spec.params if p.name == argument) if spec else None
        meaning = number.meaning if number is not None else argument
        unit = f" ({number.unit})" if number is not None and number.unit != "fraction" else ""
        where = "start" if sets == "init" else "goal"
        self.params.append({"name": name, "low": min(values), "high": max(values),
                            "easy": easy, "sets": sets,
                            "doc": f"{where}: {meaning}{unit}"})
        if not self.ladder:
            self.ladder = [{} for _ in values]
        if len(values) != len(self.ladder):
            raise AssertionError(f"slot {name}: {len(values)} rungs, the ladder has "
                                 f"{len(self.ladder)}")  # a bug of this module, not of input
        for rung, value in zip(self.ladder, values, strict=True):
            rung[name] = value

    def entry(self, first: bool) -> dict[str, Any]:
        return {"name": self.name, "text": self.text, "goal": self.goal, "init": self.init,
                "start": "reset" if first else "previous", "horizon": self.horizon,
                "params": self.params, "ladder": self.ladder}


def author_offline(goal: str, scene_bddl: str | Path, *,
                   check: SubtaskCheck | None = None) -> Plan:
    """A plan for ``goal`` (the language recorded in the plan) in the scene ``scene_bddl``
    (catalogue key or BDDL path) from the scene's goal formula; ``author: offline``.

    With ``check``, every subtask is checked in the simulator; one with findings is replaced by
    its easier-to-build versions in turn, and findings that remain are an error.

    :raises OfflineAuthorError: the goal has a literal no operator decomposes, or subtasks
        still fail ``check`` (``err.findings``).
    :raises FileNotFoundError: no such task or BDDL file.
    """
    bddl_ref, problem = load_scene(scene_bddl)
    if problem.goal is None:
        raise OfflineAuthorError(f"{bddl_ref} has no :goal to decompose; write the plan by hand "
                                 "or use an LLM (--manual, or an endpoint: docs/llm.md)")
    literals = _goal_literals(problem.goal, bddl_ref)
    names = SceneNames.of(problem)
    decomposer = _Decomposer(problem, names)
    subtasks: list[_Subtask] = []
    already = {format_formula(lit) for lit in problem.init}
    todo = [a for a in literals if format_formula(a) not in already]
    decomposer.achieved += [format_formula(a) for a in literals if format_formula(a) in already]
    for i, atom in enumerate(todo):  # a literal the scene starts with is kept, not taught
        subtasks += decomposer.decompose(atom, followed=i + 1 < len(todo))
    _unique_names(subtasks)
    plan = _plan(goal, bddl_ref, subtasks)
    if check is None:
        return plan
    findings: list[str] = []
    for i, draft in enumerate(list(subtasks)):
        found = check(plan.subtasks[i], plan)
        last_resort = draft.without_start()
        for fallback in [*draft.fallbacks, *([last_resort] if last_resort else [])]:
            if not found:
                break
            fallback.name = draft.name
            subtasks[i] = fallback
            plan = _plan(goal, bddl_ref, subtasks)
            found = check(plan.subtasks[i], plan)
        findings += found
    if findings:
        raise OfflineAuthorError(
            f"{bddl_ref}: {len(findings)} simulator finding(s) against the offline plan; "
            "edit the plan by hand (--no-sim-check writes it anyway) or use an LLM",
            findings)
    return plan


def _plan(goal: str, bddl_ref: str, subtasks: Sequence[_Subtask]) -> Plan:
    data = {"version": PLAN_VERSION, "author": "offline",
            "target": {"bddl": bddl_ref, "language": goal},
            "subtasks": [s.entry(first=i == 0) for i, s in enumerate(subtasks)]}
    return with_carrying_settings(data, "<offline plan>")


def _goal_literals(goal: Formula, where: str) -> list[Atom]:
    literals = []
    for part in conjuncts(goal):
        if not isinstance(part, Atom) or part.predicate not in _ORDER:
            raise OfflineAuthorError(
                f"{where}: the goal literal {format_formula(part)} has no offline operator "
                f"(it decomposes {', '.join(_ORDER)} and their conjunctions); use "
                "`leacl plan --manual` or an LLM endpoint (docs/llm.md)")
        literals.append(part)
    return sorted(literals, key=lambda a: _ORDER[a.predicate])  # stable: BDDL order otherwise


def _unique_names(subtasks: list[_Subtask]) -> None:
    seen: dict[str, int] = {}
    for sub in subtasks:
        count = seen.get(sub.name, 0)
        seen[sub.name] = count + 1
        if count:
            sub.name = f"{sub.name}_{count + 1}"


def _first_of(versions: list[_Subtask]) -> _Subtask:
    """The first version, the others its fallbacks (in order)."""
    versions[0].fallbacks = versions[1:]
    return versions[0]


def _words(name: str) -> str:
    """``white_bowl_1`` -> ``white bowl``: how a subtask's text names a thing (instance
    numbers dropped)."""
    return " ".join(part for part in name.split("_") if not part.isdigit())


class _Decomposer:
    """The operators, over one scene; remembers the literals achieved so far."""

    def __init__(self, problem: Problem, names: SceneNames):
        self.problem = problem
        self.names = names
        self.achieved: list[str] = []

    def decompose(self, atom: Atom, *, followed: bool) -> list[_Subtask]:
        args = [a.text for a in atom.args if isinstance(a, Name)]
        if atom.predicate in ("On", "In"):
            subtasks = self._place(atom.predicate, args[0], args[1], followed)
        else:
            subtasks = self._articulate(atom.predicate, args[0])
        for sub in subtasks:
            for version in (sub, *sub.fallbacks):
                version.kept = tuple(self.achieved)
        self.achieved.append(format_formula(atom))
        return subtasks

    # --- helpers ------------------------------------------------------------------------

    def _kept(self, *literals: str) -> list[str]:
        """Init literals: the given ones, then every literal achieved so far."""
        return [*literals, *self.achieved]

    def _goal(self, *literals: str) -> str:
        """A goal that keeps what earlier subtasks achieved, and adds ``literals``."""
        parts = [*self.achieved, *literals]
        return parts[0] if len(parts) == 1 else f"(And {' '.join(parts)})"

    def _grip_place(self, obj: str) -> str:
        """Where the fingers go on ``obj``: its grasp or handle site when it has one."""
        sites = self.names.grip_sites_of(obj)
        return sites[0] if sites else obj

    def _inside_fixture(self, relation: str, dest: str) -> bool:
        """Whether ``(relation x dest)`` puts x inside a fixture with a door or drawers (a
        microwave's heating region, a drawer): held objects go in from the side, not lowered
        from above. LIBERO writes surfaces of such fixtures (``microwave_1_top_side``) and a
        stove's cooking area with On."""
        owner = self.names.articulation_of(dest) if dest in self.names.regions else None
        if relation != "In" or owner is None:
            return False
        articulation = ARTICULATIONS[self.names.fixtures[owner]]
        return articulation.mode == "open_close"

    def _support(self, obj: str) -> str | None:
        """What ``obj`` stands on at the start (a fixture or object), None for the table."""
        for literal in self.problem.init:
            if isinstance(literal, Atom) and literal.predicate in ("On", "In"):
                args = [a.text for a in literal.args if isinstance(a, Name)]
                if len(args) == 2 and args[0] == obj:
                    owner = self.names.regions.get(args[1], args[1])
                    category = (self.names.fixtures.get(owner) or self.names.objects.get(owner)
                                or owner)
                    return None if category.endswith(_TABLES) else owner
        return None

    def _handle(self, target: str) -> str:
        """The site to reach before moving ``target``'s joint: the handle of that drawer or
        door, the knob; the fixture itself when it has no named site."""
        owner = self.names.articulation_of(target) or target
        sites = self.names.grip_sites_of(owner)
        if target in self.names.regions:
            part = target[len(owner) + 1:].removesuffix("_region")
            same_part = [s for s in sites if s[len(owner) + 1:].startswith(f"{part}_")]
            if same_part:
                return same_part[0]
        return sites[0] if len(sites) == 1 else owner

    # --- operators ----------------------------------------------------------------------

    def _reach(self, place: str, what: str) -> _Subtask:
        key = _words(place).removesuffix(" region").replace(" ", "_")
        sub = _Subtask(f"reach_{key}", f"move the gripper to {what}",
                       f"(Reach {GRIPPER} {place} ?d)", self._kept(f"(Reach {GRIPPER} {place} ?r)"),
                       horizon=80)
        sub.slot("d", "Reach", "d", "goal", "high", [0.1, 0.05, 0.02, 0.0, 0.0])
        sub.slot("r", "Reach", "d", "init", "low", [0.2, 0.3, 0.5, 0.7, 1.0])
        return sub

    def _place(self, relation: str, obj: str, dest: str, followed: bool) -> list[_Subtask]:
        grip, thing, there = self._grip_place(obj), f"the {_words(obj)}", f"the {_words(dest)}"
        key = _words(obj).replace(" ", "_")
        reach = self._reach(grip, thing)
        reach.name = f"reach_{key}"
        grasp = _first_of([self._grasp(key, grip, thing, near) for near in (0.05, 0.08, 0.12)])
        support = self._support(obj)
        lift = _Subtask(f"lift_{key}", f"lift {thing} off its support",
                        f"(Lift {obj}{f' {support}' if support else ''} ?h)",
                        self._kept(f"(Grasp {grip})"), horizon=50)
        lift.slot("h", "Lift", "h", "goal", "low", [0.0, 0.02, 0.05])
        final = f"({relation} {obj} {dest})"
        if self._inside_fixture(relation, dest):
            carry = _first_of([
                self._held_near(f"carry_{key}", f"carry {thing} into {there}", final, obj, dest,
                                ladder, horizon=120)
                for ladder in ([0.4, 0.5, 0.7, 1.0], [0.5, 0.6, 0.8, 1.0], [0.6, 0.7, 0.85, 1.0])])
            steps = [reach, grasp, lift, carry]
        else:
            carry = _Subtask(f"carry_{key}", f"carry {thing} low over {there}",
                             f"(And (Align {obj} {dest} ?d) (Proximity {obj} {dest} ?z))",
                             self._kept(f"(Align {obj} {dest} ?r)"), horizon=100)
            carry.slot("d", "Align", "d", "goal", "high", [0.1, 0.05, 0.03, 0.03])
            carry.slot("z", "Proximity", "d", "goal", "high", [0.3, 0.2, 0.15, 0.15])
            carry.slot("r", "Align", "d", "init", "low", [0.3, 0.35, 0.45, 1.0])
            put = f"put {thing} {relation.lower()} {there}"
            place = _first_of([  # the last for a pot, whose origin is 7 cm above its base
                self._held_near(f"place_{key}", put, final, obj, dest, ladder, horizon=80)
                for ladder in ([0.05, 0.08, 0.11, 0.15], [0.08, 0.1, 0.12, 0.15],
                               [0.12, 0.15, 0.2, 0.25])])
            steps = [reach, grasp, lift, carry, place]
        if followed:  # let go and take the hand out before the next literal's subtasks
            left = f"(PlaceIn {obj} {dest})" if dest in self.names.regions else final
            steps.append(_Subtask(f"release_{key}",
                                  f"let go of {thing} and take the hand out of {there}",
                                  self._goal(left, f"(GripperOut {dest})"),
                                  self._kept(final), horizon=60))
        return steps

    def _grasp(self, key: str, grip: str, thing: str, near: float) -> _Subtask:
        """Grasp, the hand starting within ``near`` m of the grip place."""
        sub = _Subtask(f"grasp_{key}", f"close the fingers on {thing}", f"(Grasp {grip} ?a)",
                       self._kept(f"(Reach {GRIPPER} {grip} {near:g})"), horizon=60)
        sub.slot("a", "Grasp", "a", "goal", "low", [0.6, 0.8, 0.95, 1.0])
        return sub

    def _held_near(self, name: str, text: str, final: str, obj: str, dest: str,
                   ladder: list[float], *, horizon: int) -> _Subtask:
        """A subtask achieving ``final`` that starts with obj held within ``?r`` of dest."""
        sub = _Subtask(name, text, self._goal(final),
                       self._kept(f"(Proximity {obj} {dest} ?r)"), horizon=horizon)
        sub.slot("r", "Proximity", "d", "init", "low", ladder)
        return sub

    def _articulate(self, predicate: str, target: str) -> list[_Subtask]:
        handle = self._handle(target)
        part = f"the {_words(target).removesuffix(' region')}"
        reach = self._reach(handle, f"the {_words(handle).removesuffix(' region')}")
        verb = {"Open": "open", "Close": "close", "TurnOn": "turn on", "TurnOff": "turn off"}
        move = _Subtask(f"{verb[predicate].replace(' ', '_')}_{_words(target).replace(' ', '_')}",
                        f"{verb[predicate]} {part}", self._goal(f"({predicate} {target} ?f)"),
                        self._kept(), horizon=150 if predicate in ("Open", "Close") else 100)
        move.slot("f", predicate, "f", "goal", "low", [0.1, 0.3, 0.5, 0.7, 1.0])
        return [reach, move]
