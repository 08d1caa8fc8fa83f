"""Located, structured findings about a task spec.

A `Diagnostic` is what the validator returns and what the LLM reflection loop feeds back to the
model verbatim, so its `message` says what is wrong and its `hint` says exactly what to change.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum


class Severity(str, Enum):
    ERROR = "error"
    WARNING = "warning"


@dataclass(frozen=True, order=True)
class Span:
    """1-based line and column of the first character, and of the character after the last."""

    line: int = 0
    col: int = 0
    end_line: int = 0
    end_col: int = 0

    @property
    def known(self) -> bool:
        return self.line > 0

    def __str__(self) -> str:
        return f"{self.line}:{self.col}" if self.known else "?:?"


NO_SPAN = Span()


@dataclass(frozen=True)
class Diagnostic:
    """One problem found in a spec: a stable `code`, a message, where, and how to fix it."""

    code: str
    message: str
    span: Span = NO_SPAN
    hint: str = ""
    severity: Severity = Severity.ERROR
    file: str = field(default="", compare=False)

    def located(self, file: str) -> Diagnostic:
        """The same diagnostic, attributed to `file` (for `file:line:col` output)."""
        return Diagnostic(self.code, self.message, self.span, self.hint, self.severity, file)

    def format(self) -> str:
        """`file:line:col: severity[code]: message (hint: ...)`, the compiler convention."""
        where = f"{self.file or '<input>'}:{self.span}"
        text = f"{where}: {self.severity.value}[{self.code}]: {self.message}"
        return f"{text} (hint: {self.hint})" if self.hint else text

    def as_dict(self) -> dict[str, object]:
        return {
            "code": self.code,
            "severity": self.severity.value,
            "message": self.message,
            "hint": self.hint,
            "file": self.file,
            "line": self.span.line,
            "col": self.span.col,
            "end_line": self.span.end_line,
            "end_col": self.span.end_col,
        }


def errors(diagnostics: list[Diagnostic]) -> list[Diagnostic]:
    return [d for d in diagnostics if d.severity is Severity.ERROR]


class SpecError(ValueError):
    """Raised where a caller asked for a valid spec and got diagnostics instead."""

    def __init__(self, diagnostics: list[Diagnostic]):
        self.diagnostics = list(diagnostics)
        super().__init__("\n".join(d.format() for d in self.diagnostics) or "invalid spec")
