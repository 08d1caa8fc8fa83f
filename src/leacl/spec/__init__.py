"""The task language: LIBERO's BDDL problems with the parameterized LIBERO+ goal predicates.

Pure Python (no simulator import). Read a problem or a formula, check it against the fixed
predicate vocabulary and a scene's names, print it canonically:

>>> from leacl.spec import parse_formula, format_formula
>>> formula, diagnostics = parse_formula("(Open wooden_cabinet_1_bottom_region 0.5)")
>>> format_formula(formula)
'(Open wooden_cabinet_1_bottom_region 0.5)'

Stages: `sexpr` (located S-expressions) → `reader` (the `Problem` model of `model`) →
`validate` (every `Diagnostic` with a hint) → `printer`; `vocabulary` is the one predicate
table; `catalogue` finds LIBERO tasks by their language; `instance` is a subtask made concrete.
The language itself: docs/task-language.md.
"""

from __future__ import annotations

from leacl.spec.diagnostics import Diagnostic, Severity, Span, SpecError, errors
from leacl.spec.instance import Instance
from leacl.spec.model import And, Atom, Formula, Name, Not, Number, Or, Problem, Variable
from leacl.spec.printer import format_formula, format_problem
from leacl.spec.reader import ParseResult, load, load_problem, parse, parse_formula
from leacl.spec.validate import SceneNames, validate
from leacl.spec.vocabulary import Predicate, lookup, predicate_names

__all__ = [
    "And", "Atom", "Diagnostic", "Formula", "Instance", "Name", "Not", "Number", "Or",
    "ParseResult", "Predicate", "Problem", "SceneNames", "Severity", "Span", "SpecError",
    "Variable", "errors", "format_formula", "format_problem", "load", "load_problem", "lookup",
    "parse", "parse_formula", "predicate_names", "validate",
]
