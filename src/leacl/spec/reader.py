"""Turn BDDL text into a `Problem`, reporting every structural mistake with its location.

The reader is total: whatever the input (truncated, binary, hostile), it returns a
`ParseResult` with the problem it could build (or None) and located diagnostics. Vocabulary and
name checks are the validator's job (`leacl.spec.validate`); this module only checks shape.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

from leacl.spec.diagnostics import Diagnostic, Span, SpecError, errors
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
from leacl.spec.sexpr import SAtom, SList, SNode, read
from leacl.spec.suggest import closest
from leacl.spec.vocabulary import lookup

NUMBER_RE = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")

SECTIONS = (
    ":domain",
    ":language",
    ":regions",
    ":fixtures",
    ":objects",
    ":obj_of_interest",
    ":init",
    ":goal",
)
REGION_ATTRIBUTES = (":target", ":ranges", ":yaw_rotation", ":rgba")


@dataclass
class ParseResult:
    problem: Problem | None
    diagnostics: list[Diagnostic] = field(default_factory=list)
    file: str = ""

    @property
    def ok(self) -> bool:
        return self.problem is not None and not errors(self.diagnostics)

    def unwrap(self) -> Problem:
        """The problem, or `SpecError` with the diagnostics if reading failed."""
        if not self.ok:
            raise SpecError(self.diagnostics)
        assert self.problem is not None
        return self.problem


def parse(text: str, file: str = "") -> ParseResult:
    """Read one BDDL problem from text."""
    forms, diagnostics = read(text)
    builder = _Builder(diagnostics)
    problem = builder.problem(forms) if not errors(diagnostics) else None
    located = [d.located(file) for d in builder.diagnostics]
    return ParseResult(problem, located, file)


def parse_bytes(data: bytes, file: str = "") -> ParseResult:
    """Decode as UTF-8 (reporting the first bad byte's line:col) and read. A UTF-8 byte-order
    mark is an error of its own: LIBERO's parser reads it as part of the first token."""
    if data.startswith(b"\xef\xbb\xbf"):
        diag = Diagnostic("byte-order-mark", "the file starts with a UTF-8 byte-order mark "
                          "(BOM), which LIBERO's BDDL parser cannot read", Span(1, 1, 1, 2),
                          "save the file as UTF-8 without BOM", file=file)
        return ParseResult(None, [diag], file)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as err:
        head = data[: err.start]
        line = head.count(b"\n") + 1
        col = err.start - (head.rfind(b"\n") + 1) + 1
        diag = Diagnostic(
            "not-utf8",
            f"byte 0x{data[err.start]:02x} at offset {err.start} is not valid UTF-8",
            Span(line, col, line, col + 1),
            "save the file as UTF-8; BDDL uses plain ASCII names",
            file=file,
        )
        return ParseResult(None, [diag], file)
    return parse(text, file)


def load(path: str | Path) -> ParseResult:
    """Read a BDDL file; an unreadable file is a diagnostic, not an exception."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as err:
        diag = Diagnostic("unreadable", f"cannot read file: {err.strerror}", Span(),
                          "check the path", file=str(path))
        return ParseResult(None, [diag], str(path))
    return parse_bytes(data, str(path))


def load_problem(path: str | Path) -> Problem:
    """A valid-shaped problem from `path`, or `SpecError`."""
    return load(path).unwrap()


def parse_formula(text: str, file: str = "") -> tuple[Formula | None, list[Diagnostic]]:
    """Read one standalone formula, e.g. a plan's `(Open wooden_cabinet_1_bottom_region ?f)`."""
    forms, diagnostics = read(text)
    builder = _Builder(diagnostics)
    formula: Formula | None = None
    if not errors(diagnostics):
        if len(forms) != 1:
            builder.error(
                "expected-formula",
                f"expected exactly one formula, found {len(forms)} top-level expressions",
                forms[1].span if len(forms) > 1 else Span(1, 1, 1, 1),
                "wrap several conditions in (And ...)",
            )
        else:
            formula = builder.formula(forms[0])
    located = [d.located(file) for d in builder.diagnostics]
    return (formula if not errors(located) else None), located


class _Builder:
    """Builds model objects from S-expressions, appending diagnostics instead of raising."""

    def __init__(self, diagnostics: list[Diagnostic]):
        self.diagnostics = list(diagnostics)

    def error(self, code: str, message: str, span: Span, hint: str = "") -> None:
        self.diagnostics.append(Diagnostic(code, message, span, hint))

    # --- top level --------------------------------------------------------------------

    def problem(self, forms: list[SNode]) -> Problem | None:
        if not forms:
            self.error("empty-input", "the input holds no BDDL expression", Span(1, 1, 1, 1),
                       "a problem starts with (define (problem NAME) ...)")
            return None
        top = forms[0]
        if not isinstance(top, SList) or (top.head or "").lower() != "define":
            self.error("not-a-problem", "expected (define (problem NAME) ...) at the top",
                       top.span, "start the file with (define (problem NAME) ...)")
            return None
        for extra in forms[1:]:
            self.error("trailing-input", "unexpected expression after the problem's closing ')'",
                       extra.span, "delete it, or move it inside (define ...)")
        problem_class = ""
        seen: dict[str, Span] = {}
        fields: dict[str, object] = {}
        for section in top.items[1:]:
            if not isinstance(section, SList) or section.head is None:
                self.error("unknown-section", "expected a section such as (:goal ...)",
                           section.span, f"known sections: {', '.join(SECTIONS)}")
                continue
            head = section.head.lower()
            if head == "problem":
                problem_class = self._problem_name(section)
                continue
            if head not in SECTIONS:
                guess = closest(head, SECTIONS)
                self.error("unknown-section", f"unknown section '{section.head}'", section.span,
                           f"did you mean '{guess}'?" if guess
                           else f"known sections: {', '.join(SECTIONS)}")
                continue
            if head in seen:
                self.error("duplicate-section",
                           f"section {head} appears twice (first at {seen[head]})",
                           section.span, "merge the two into one section")
                continue
            seen[head] = section.span
            fields[head] = self._section(head, section)
        if not problem_class:
            self.error("missing-problem-name", "no (problem NAME) in (define ...)", top.span,
                       "add (problem LIBERO_Kitchen_Tabletop_Manipulation) or another class")
        return Problem(
            problem_class=problem_class,
            domain=fields.get(":domain", "robosuite"),  # type: ignore[arg-type]
            language=fields.get(":language", ""),  # type: ignore[arg-type]
            regions=fields.get(":regions", ()),  # type: ignore[arg-type]
            fixtures=fields.get(":fixtures", ()),  # type: ignore[arg-type]
            objects=fields.get(":objects", ()),  # type: ignore[arg-type]
            obj_of_interest=fields.get(":obj_of_interest", ()),  # type: ignore[arg-type]
            init=fields.get(":init", ()),  # type: ignore[arg-type]
            goal=fields.get(":goal"),  # type: ignore[arg-type]
            span=top.span,
        )

    def _problem_name(self, section: SList) -> str:
        if len(section.items) != 2 or not isinstance(section.items[1], SAtom):
            self.error("bad-problem-name", "(problem NAME) takes exactly one name", section.span,
                       "write (problem LIBERO_Kitchen_Tabletop_Manipulation)")
            return ""
        return section.items[1].text

    def _section(self, head: str, section: SList) -> object:
        body = section.items[1:]
        if head == ":domain":
            if len(body) != 1 or not isinstance(body[0], SAtom):
                self.error("bad-domain", "(:domain NAME) takes exactly one name", section.span,
                           "write (:domain robosuite)")
                return "robosuite"
            return body[0].text
        if head == ":language":
            words = []
            for item in body:
                if isinstance(item, SAtom):
                    words.append(item.text)
                else:
                    self.error("bad-language", "the language string cannot contain parentheses",
                               item.span, "write the instruction as plain words")
            return " ".join(words)
        if head == ":regions":
            return tuple(r for r in (self._region(item) for item in body) if r is not None)
        if head in (":fixtures", ":objects"):
            return self._declarations(head, body)
        if head == ":obj_of_interest":
            return tuple(self._names(head, body))
        if head == ":init":
            literals = (self.formula(item) for item in body)
            return tuple(f for f in literals if f is not None)
        # :goal
        if len(body) != 1:
            self.error("bad-goal", f"(:goal ...) takes exactly one formula, found {len(body)}",
                       section.span, "wrap the conditions in (And ...)")
            return None
        return self.formula(body[0])

    # --- declarations -----------------------------------------------------------------

    def _names(self, head: str, body: tuple[SNode, ...]) -> list[Name]:
        names = []
        for item in body:
            if isinstance(item, SAtom):
                names.append(Name(item.text, item.span))
            else:
                self.error("bad-name", f"{head} lists plain names, found an expression",
                           item.span, "remove the parentheses")
        return names

    def _declarations(self, head: str, body: tuple[SNode, ...]) -> tuple[Declaration, ...]:
        decls: list[Declaration] = []
        pending: list[Name] = []
        items = list(body)
        i = 0
        while i < len(items):
            item = items[i]
            if not isinstance(item, SAtom):
                self.error("bad-declaration", f"{head} holds 'name - category' pairs",
                           item.span, "write e.g. plate_1 - plate")
                i += 1
                continue
            if item.text == "-":
                nxt = items[i + 1] if i + 1 < len(items) else None
                if not isinstance(nxt, SAtom) or nxt.text == "-":
                    self.error("missing-category", "'-' must be followed by a category",
                               item.span, "write e.g. plate_1 - plate")
                    i += 1
                    continue
                if not pending:
                    self.error("bad-declaration", f"category '{nxt.text}' names no object",
                               nxt.span, "put the object names before ' - category'")
                decls.extend(Declaration(n.text, nxt.text, n.span) for n in pending)
                pending = []
                i += 2
                continue
            pending.append(Name(item.text, item.span))
            i += 1
        for name in pending:
            self.error("missing-category", f"'{name.text}' has no category", name.span,
                       f"write {name.text} - <category>")
        return tuple(decls)

    def _region(self, node: SNode) -> Region | None:
        if not isinstance(node, SList) or not node.items or not isinstance(node.items[0], SAtom):
            self.error("bad-region", "a region is (NAME (:target ...) ...)", node.span,
                       "write e.g. (plate_region (:target kitchen_table) "
                       "(:ranges ((x0 y0 x1 y1))))")
            return None
        name = node.items[0].text
        target = ""
        ranges: tuple[tuple[float, ...], ...] = ()
        yaw: tuple[tuple[float, ...], ...] = ()
        rgba: tuple[float, ...] | None = None
        for attr in node.items[1:]:
            head = attr.head.lower() if isinstance(attr, SList) and attr.head else None
            if head not in REGION_ATTRIBUTES:
                self.error("bad-region-attribute", f"unknown attribute in region '{name}'",
                           attr.span, f"allowed: {', '.join(REGION_ATTRIBUTES)}")
                continue
            assert isinstance(attr, SList)
            values = attr.items[1:]
            if head == ":target":
                if len(values) != 1 or not isinstance(values[0], SAtom):
                    self.error("bad-region-attribute", "(:target NAME) takes one name",
                               attr.span, "name the fixture or object the region belongs to")
                else:
                    target = values[0].text
            elif head == ":rgba":
                row = self._numbers(values, 4, attr.span, ":rgba")
                rgba = row if row is not None else None
            else:
                width = 4 if head == ":ranges" else 2
                rows = self._rows(values, width, attr.span, head)
                if head == ":ranges":
                    ranges = rows
                else:
                    yaw = rows
        if not target:
            self.error("missing-target", f"region '{name}' has no (:target ...)", node.span,
                       "add (:target <fixture or object name>)")
            return None
        return Region(name, target, ranges, yaw, rgba, node.span)  # type: ignore[arg-type]

    def _rows(self, values: tuple[SNode, ...], width: int, span: Span, head: str
              ) -> tuple[tuple[float, ...], ...]:
        if len(values) != 1 or not isinstance(values[0], SList):
            self.error("bad-region-attribute", f"({head} (...)) holds one list of rows", span,
                       f"write ({head} (({' '.join(['v'] * width)})))")
            return ()
        rows = []
        for row in values[0].items:
            if not isinstance(row, SList):
                self.error("bad-region-attribute", f"each row of {head} is a parenthesised list",
                           row.span, f"write ({' '.join(['v'] * width)})")
                continue
            parsed = self._numbers(row.items, width, row.span, head)
            if parsed is not None:
                rows.append(parsed)
        return tuple(rows)

    def _numbers(self, items: tuple[SNode, ...], width: int, span: Span, head: str
                 ) -> tuple[float, ...] | None:
        if len(items) != width:
            self.error("bad-region-attribute",
                       f"{head} rows have {width} numbers, found {len(items)}", span,
                       "x_min y_min x_max y_max" if head == ":ranges" else f"give {width} numbers")
            return None
        out = []
        for item in items:
            if not isinstance(item, SAtom) or not NUMBER_RE.fullmatch(item.text):
                self.error("not-a-number", f"expected a number in {head}", item.span,
                           "write a decimal number such as 0.25")
                return None
            if not self._finite(item):
                return None
            out.append(float(item.text))
        return tuple(out)

    def _finite(self, atom: SAtom) -> bool:
        """A number literal must fit a float: `1e309` would silently become infinity."""
        if math.isfinite(float(atom.text)):
            return True
        self.error("number-out-of-range", f"{atom.text} is too large for a number",
                   atom.span, "write a value of ordinary size (a distance in metres, a fraction)")
        return False

    # --- formulas ---------------------------------------------------------------------

    def formula(self, node: SNode) -> Formula | None:
        if isinstance(node, SAtom):
            self.error("expected-formula", f"expected a formula in parentheses, found "
                       f"'{node.text}'", node.span, f"write ({node.text} ...)")
            return None
        if not node.items:
            self.error("empty-formula", "empty parentheses '()' are not a formula", node.span,
                       "delete them or write a predicate such as (Open x)")
            return None
        head = node.items[0]
        if not isinstance(head, SAtom):
            self.error("expected-predicate", "a formula starts with a predicate name",
                       head.span, "write (Predicate arg ...)")
            return None
        word = head.text.lower()
        if word in ("and", "or"):
            children = tuple(c for c in (self.formula(x) for x in node.items[1:]) if c is not None)
            return And(children, node.span) if word == "and" else Or(children, node.span)
        if word == "not":
            if len(node.items) != 2:
                self.error("not-arity", f"(Not ...) takes one formula, found {len(node.items) - 1}",
                           node.span, "write (Not (Predicate ...)); use (And ...) inside for more")
                return None
            child = self.formula(node.items[1])
            return Not(child, node.span) if child is not None else None
        args: list[Arg] = []
        for item in node.items[1:]:
            if isinstance(item, SList):
                self.error("nested-in-atom", f"argument of {head.text} is an expression; "
                           "predicate arguments are names or numbers", item.span,
                           "combine formulas with (And ...), (Or ...) or (Not ...) instead")
                continue
            if NUMBER_RE.fullmatch(item.text) and not self._finite(item):
                continue
            args.append(_argument(item))
        known = lookup(head.text)
        return Atom(known.name if known else head.text, tuple(args), node.span)


def _argument(atom: SAtom) -> Arg:
    if NUMBER_RE.fullmatch(atom.text):
        return Number(float(atom.text), atom.span)
    if atom.text.startswith("?") and len(atom.text) > 1:
        return Variable(atom.text[1:], atom.span)
    return Name(atom.text, atom.span)

