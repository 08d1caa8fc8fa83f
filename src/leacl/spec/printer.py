"""Canonical BDDL text for a `Problem` or a formula.

Layout follows LIBERO's own files so a printed problem reads like the originals and LIBERO's
parser builds the same scene from it; `parse(format_problem(p)) == p` for every problem.
Numbers are written in the shortest form that reads back to the same float.
"""

from __future__ import annotations

from leacl.spec.model import (
    And,
    Arg,
    Atom,
    Declaration,
    Formula,
    Name,
    Not,
    Number,
    Or,
    Problem,
    Region,
    Variable,
)

_INLINE_WIDTH = 88
_INDENT = "  "


def format_number(value: float) -> str:
    """`2.0` -> `2`, `0.33999999999999997` stays exact: repr round-trips every float."""
    if value.is_integer() and abs(value) < 1e15:
        return str(int(value))
    return repr(value)


def format_arg(arg: Arg) -> str:
    if isinstance(arg, Number):
        return format_number(arg.value)
    if isinstance(arg, Variable):
        return f"?{arg.name}"
    assert isinstance(arg, Name)
    return arg.text


def format_formula(formula: Formula, indent: int = 0) -> str:
    """One line when it fits, otherwise one child per line, indented."""
    flat = _flat(formula)
    if len(flat) + len(_INDENT) * indent <= _INLINE_WIDTH or isinstance(formula, Atom):
        return flat
    pad = _INDENT * (indent + 1)
    if isinstance(formula, Not):
        return f"(Not\n{pad}{format_formula(formula.child, indent + 1)})"
    word = "And" if isinstance(formula, And) else "Or"
    body = "\n".join(pad + format_formula(c, indent + 1) for c in formula.children)
    return f"({word}\n{body})"


def _flat(formula: Formula) -> str:
    if isinstance(formula, Atom):
        return "(" + " ".join([formula.predicate, *map(format_arg, formula.args)]) + ")"
    if isinstance(formula, Not):
        return f"(Not {_flat(formula.child)})"
    word = "And" if isinstance(formula, And) else "Or"
    assert isinstance(formula, (And, Or))
    return "(" + " ".join([word, *map(_flat, formula.children)]) + ")"


def _region(region: Region) -> list[str]:
    lines = [f"({region.name}", f"{_INDENT}(:target {region.target})"]
    for head, rows in ((":ranges", region.ranges), (":yaw_rotation", region.yaw_rotation)):
        if rows:
            lines.append(f"{_INDENT}({head} (")
            lines += [f"{_INDENT * 2}(" + " ".join(map(format_number, r)) + ")" for r in rows]
            lines.append(f"{_INDENT}))")
    if region.rgba is not None:
        lines.append(f"{_INDENT}(:rgba (" + " ".join(map(format_number, region.rgba)) + "))")
    lines.append(")")
    return lines


def _declarations(decls: tuple[Declaration, ...]) -> list[str]:
    """`moka_pot_1 moka_pot_2 - moka_pot`: LIBERO keys declarations by category, so names of
    one category must share a line (a second line would replace the first)."""
    lines: list[tuple[list[str], str]] = []
    for d in decls:
        if lines and lines[-1][1] == d.category:
            lines[-1][0].append(d.name)
        else:
            lines.append(([d.name], d.category))
    return [f"{' '.join(names)} - {category}" for names, category in lines]


def _section(head: str, body: list[str]) -> list[str]:
    if not body:
        return [f"{_INDENT}({head})"]
    return [f"{_INDENT}({head}", *(_INDENT * 2 + line for line in body), f"{_INDENT})"]


def format_problem(problem: Problem) -> str:
    """The canonical BDDL text of `problem`, ending in a newline."""
    lines = [f"(define (problem {problem.problem_class})", f"{_INDENT}(:domain {problem.domain})"]
    lines.append(f"{_INDENT}(:language {problem.language})")
    region_lines = [line for r in problem.regions for line in _region(r)]
    lines += _section(":regions", region_lines)
    lines += _section(":fixtures", _declarations(problem.fixtures))
    lines += _section(":objects", _declarations(problem.objects))
    lines += _section(":obj_of_interest", [n.text for n in problem.obj_of_interest])
    lines += _section(":init", [format_formula(f, 2) for f in problem.init])
    if problem.goal is not None:
        goal = format_formula(problem.goal, 2).replace("\n", "\n" + _INDENT * 2)
        lines += _section(":goal", [goal])
    lines.append(")")
    return "\n".join(lines) + "\n"
