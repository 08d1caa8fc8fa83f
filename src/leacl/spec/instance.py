"""A concrete task the simulator can run: a goal plus how to set up the start.

The curriculum turns a subtask template and a parameter vector into an `Instance`; the env
accepts it through `reset(options={"instance": ...})`. It is declarative data, so it can be
logged, pickled to worker processes and compared.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from leacl.spec.model import Formula


@dataclass(frozen=True)
class Instance:
    """`goal`: the success condition. `init`: literals the simulator's constructive samplers make
    true after the base start state (e.g. `(Open drawer 0.5)`); a literal that already holds is
    left alone. `start`: where the base start state comes from — "reset" (LIBERO's own initial
    states) or "previous" (an end state in which the previous subtask succeeded).
    `label`/`params`: which subtask and parameter values produced it, for logs."""

    goal: Formula
    init: tuple[Formula, ...] = ()
    start: str = "reset"
    label: str = ""
    params: tuple[tuple[str, float], ...] = field(default=())
