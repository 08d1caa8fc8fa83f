"""The task-language data model: a LIBERO BDDL problem with LIBERO+ goal formulas.

Frozen dataclasses so a `Problem` can be hashed, compared and shared between processes. Source
positions (`span`) are kept for diagnostics but excluded from equality, which is what makes
`parse(print(p)) == p` meaningful.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass, field, replace

from leacl.spec.diagnostics import NO_SPAN, Span


def _span() -> Span:
    return field(default=NO_SPAN, compare=False, repr=False)


# --- arguments -----------------------------------------------------------------------------


@dataclass(frozen=True)
class Name:
    """A reference to an object, fixture, region or site by its BDDL name."""

    text: str
    span: Span = _span()


@dataclass(frozen=True)
class Number:
    """A numeric literal, e.g. the 0.5 of `(Open wooden_cabinet_1_bottom_region 0.5)`."""

    value: float
    span: Span = _span()


@dataclass(frozen=True)
class Variable:
    """A parameter slot, `?d`, filled by the curriculum (`name` is without the `?`)."""

    name: str
    span: Span = _span()


Arg = Name | Number | Variable


# --- formulas -----------------------------------------------------------------------------


@dataclass(frozen=True)
class Atom:
    """A predicate applied to arguments; `predicate` is canonical if the vocabulary knows it."""

    predicate: str
    args: tuple[Arg, ...] = ()
    span: Span = _span()


@dataclass(frozen=True)
class And:
    children: tuple[Formula, ...]
    span: Span = _span()


@dataclass(frozen=True)
class Or:
    children: tuple[Formula, ...]
    span: Span = _span()


@dataclass(frozen=True)
class Not:
    child: Formula
    span: Span = _span()


Formula = Atom | And | Or | Not


def atoms(formula: Formula) -> Iterator[Atom]:
    """Every atom of a formula, depth first, left to right."""
    stack: list[Formula] = [formula]
    while stack:
        node = stack.pop()
        if isinstance(node, Atom):
            yield node
        elif isinstance(node, Not):
            stack.append(node.child)
        else:
            stack.extend(reversed(node.children))


def variables(formula: Formula) -> list[str]:
    """Names of the `?slots` in a formula, in order of first appearance."""
    seen: dict[str, None] = {}
    for atom in atoms(formula):
        for arg in atom.args:
            if isinstance(arg, Variable):
                seen.setdefault(arg.name, None)
    return list(seen)


def substitute(formula: Formula, values: dict[str, float]) -> Formula:
    """The formula with each `?slot` named in `values` replaced by that number."""
    if isinstance(formula, Atom):
        args = tuple(
            Number(float(values[a.name]), a.span) if isinstance(a, Variable) and a.name in values
            else a
            for a in formula.args
        )
        return replace(formula, args=args)
    if isinstance(formula, Not):
        return replace(formula, child=substitute(formula.child, values))
    return replace(formula, children=tuple(substitute(c, values) for c in formula.children))


def conjuncts(formula: Formula) -> list[Formula]:
    """The top-level conjunction as a flat list (`(And a (And b c))` -> [a, b, c])."""
    if isinstance(formula, And):
        return [leaf for child in formula.children for leaf in conjuncts(child)]
    return [formula]


# --- problem sections ---------------------------------------------------------------------


@dataclass(frozen=True)
class Region:
    """A `:regions` entry. LIBERO names it `<target>_<name>` once built (`full_name`)."""

    name: str
    target: str
    ranges: tuple[tuple[float, float, float, float], ...] = ()
    yaw_rotation: tuple[tuple[float, float], ...] = ()
    rgba: tuple[float, float, float, float] | None = None
    span: Span = _span()

    @property
    def full_name(self) -> str:
        return f"{self.target}_{self.name}"


@dataclass(frozen=True)
class Declaration:
    """An object or fixture: `plate_1 - plate` declares name `plate_1` of category `plate`."""

    name: str
    category: str
    span: Span = _span()


@dataclass(frozen=True)
class Problem:
    """A LIBERO BDDL problem.

    `problem_class` is the `(problem NAME)` value, which selects LIBERO's Python problem class
    (kitchen tabletop, living room, floor ...). `init` holds literals (atoms or negated atoms);
    `goal` is one formula (LIBERO wraps it in `And`), or None when the file has no goal.
    """

    problem_class: str
    language: str = ""
    domain: str = "robosuite"
    regions: tuple[Region, ...] = ()
    fixtures: tuple[Declaration, ...] = ()
    objects: tuple[Declaration, ...] = ()
    obj_of_interest: tuple[Name, ...] = ()
    init: tuple[Formula, ...] = ()
    goal: Formula | None = None
    span: Span = _span()

    @property
    def object_names(self) -> list[str]:
        return [d.name for d in self.objects]

    @property
    def fixture_names(self) -> list[str]:
        return [d.name for d in self.fixtures]

    @property
    def region_names(self) -> list[str]:
        return [r.full_name for r in self.regions]

    def category_of(self, name: str) -> str | None:
        for decl in (*self.fixtures, *self.objects):
            if decl.name == name:
                return decl.category
        return None

    def with_goal(self, goal: Formula | None, language: str | None = None) -> Problem:
        """The same scene with another goal (how subtask specs are made from a target)."""
        return replace(self, goal=goal, language=self.language if language is None else language)

    def with_init(self, init: tuple[Formula, ...]) -> Problem:
        return replace(self, init=tuple(init))


def is_finite_number(text: str) -> bool:
    """True if `text` is a finite decimal number as BDDL writes them (`0.5`, `-1e-3`, `2`)."""
    try:
        return math.isfinite(float(text))
    except ValueError:
        return False
