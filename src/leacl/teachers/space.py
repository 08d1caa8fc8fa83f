"""Task parameter spaces: named dimensions, a normalised view with 0 = easy, an optional ladder.

Teachers never see raw units. Every dimension maps onto [0, 1], oriented so that 0 is the easy
end when the easy end is known; this removes the unit dependence of kNN and mutation noise that
TeachMyAgent suffers from (docs/teachers.md, "Pitfalls avoided") and makes an "easy corner"
well defined.

Integer and categorical dimensions use a floor mapping, ``index = min(floor(t * n), n - 1)``, so
a uniform draw in [0, 1] is uniform over the ``n`` values, while ``to_unit(index) = index/(n-1)``
puts the first and last values exactly on 0 and 1 and ``from_unit(to_unit(v)) == v``.

A space is plain data: ``TaskSpace.from_dict(space.to_dict())`` rebuilds it, so a YAML plan file
can hold it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

Kind = Literal["float", "int", "categorical"]
_KINDS = ("float", "int", "categorical")
_DIM_KEYS = ("name", "low", "high", "easy", "kind", "choices")
_SPACE_KEYS = ("dims", "ladder", "initial")


@dataclass(frozen=True)
class Dim:
    """One named task parameter.

    :param name: unique name; it is the key of the parameter in ``Task.params``.
    :param low: lower bound (float and int kinds; inclusive).
    :param high: upper bound (float and int kinds; inclusive), strictly above ``low``.
    :param easy: which end is easy: ``"low"``, ``"high"``, a value inside the bounds (the unit
        view then stays low -> 0, high -> 1 and only the easy *point* is known), or ``None`` when
        nobody knows (teachers that need an easy point will refuse the space).
    :param kind: ``"float"``, ``"int"`` or ``"categorical"``.
    :param choices: categorical values, listed from easiest to hardest when an order is known.
    """

    name: str
    low: float | None = None
    high: float | None = None
    easy: str | float | int | None = None
    kind: Kind = "float"
    choices: tuple[Any, ...] = ()

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f"dimension name must be a non-empty string, got {self.name!r}")
        if self.kind not in _KINDS:
            raise ValueError(f"dimension {self.name!r}: kind must be one of {_KINDS}, "
                             f"got {self.kind!r}")
        if self.kind == "categorical":
            self._check_categorical()
        else:
            self._check_numeric()
        if self.easy is not None and self.easy not in ("low", "high"):
            self._check_value(self.easy, what="easy value")

    def _check_categorical(self) -> None:
        object.__setattr__(self, "choices", tuple(self.choices))
        if self.low is not None or self.high is not None:
            raise ValueError(f"dimension {self.name!r}: categorical dimensions take `choices`, "
                             "not low/high")
        if len(self.choices) < 2:
            raise ValueError(f"dimension {self.name!r}: a categorical dimension needs at least "
                             f"2 choices, got {list(self.choices)}")
        if len(set(map(repr, self.choices))) != len(self.choices):
            raise ValueError(f"dimension {self.name!r}: choices must be unique, "
                             f"got {list(self.choices)}")

    def _check_numeric(self) -> None:
        if self.choices:
            raise ValueError(f"dimension {self.name!r}: only categorical dimensions take choices")
        for label, bound in (("low", self.low), ("high", self.high)):
            if not isinstance(bound, (int, float)) or isinstance(bound, bool) or not math.isfinite(
                    bound):
                raise ValueError(f"dimension {self.name!r}: {label} must be a finite number, "
                                 f"got {bound!r}")
            if self.kind == "int" and bound != int(bound):
                raise ValueError(f"dimension {self.name!r}: int bounds must be integers, "
                                 f"got {label}={bound!r}")
        if not self.low < self.high:  # type: ignore[operator]
            raise ValueError(f"dimension {self.name!r}: bounds must be ordered low < high, "
                             f"got low={self.low!r}, high={self.high!r}")

    def _check_value(self, value: Any, *, what: str) -> None:
        """Raise ValueError unless ``value`` is a legal value of this dimension."""
        if self.kind == "categorical":
            if value not in self.choices:
                raise ValueError(f"dimension {self.name!r}: {what} {value!r} is not one of "
                                 f"{list(self.choices)}")
            return
        if not isinstance(value, (int, float, np.integer, np.floating)) or isinstance(value, bool):
            raise ValueError(f"dimension {self.name!r}: {what} must be a number, got {value!r}")
        if not self.low <= value <= self.high:  # type: ignore[operator]
            raise ValueError(f"dimension {self.name!r}: {what} {value!r} lies outside the bounds "
                             f"[{self.low}, {self.high}]")
        if self.kind == "int" and value != int(value):
            raise ValueError(f"dimension {self.name!r}: {what} {value!r} is not an integer")

    @property
    def flipped(self) -> bool:
        """Whether the unit view runs from ``high`` (0) to ``low`` (1)."""
        return self.easy == "high"

    @property
    def n_values(self) -> int:
        """Number of distinct values (0 for float dimensions)."""
        if self.kind == "categorical":
            return len(self.choices)
        if self.kind == "int":
            return int(self.high) - int(self.low) + 1  # type: ignore[arg-type]
        return 0

    def to_unit(self, value: Any) -> float:
        """Map a legal value to [0, 1] (0 = easy end when ``easy`` is "low" or "high")."""
        self._check_value(value, what="value")
        if self.kind == "categorical":
            t = self.choices.index(value) / (len(self.choices) - 1)
        elif self.kind == "int":
            t = (int(value) - int(self.low)) / (self.n_values - 1)  # type: ignore[arg-type]
        else:
            t = (float(value) - self.low) / (self.high - self.low)  # type: ignore[operator]
        return 1.0 - t if self.flipped else t

    def from_unit(self, u: float) -> Any:
        """Map a unit coordinate (clipped to [0, 1]) back to a value of this dimension."""
        t = min(max(float(u), 0.0), 1.0)
        if self.flipped:
            t = 1.0 - t
        if self.kind == "float":
            return float(self.low + t * (self.high - self.low))  # type: ignore[operator]
        index = min(max(math.floor(t * self.n_values), 0), self.n_values - 1)
        if self.kind == "categorical":
            return self.choices[index]
        return int(self.low) + index  # type: ignore[arg-type]

    @property
    def easy_unit(self) -> float | None:
        """The easy point in unit coordinates, or None when unknown."""
        if self.easy is None:
            return None
        if self.easy in ("low", "high"):
            return 0.0
        return self.to_unit(self.easy)

    def to_dict(self) -> dict[str, Any]:
        """Plain-data form (omits unset fields), the inverse of :meth:`from_dict`."""
        out: dict[str, Any] = {"name": self.name, "kind": self.kind}
        if self.kind == "categorical":
            out["choices"] = list(self.choices)
        else:
            out["low"], out["high"] = self.low, self.high
        if self.easy is not None:
            out["easy"] = self.easy
        return out

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Dim:
        """Build from plain data; unknown keys are an error so YAML typos do not pass silently."""
        unknown = set(data) - set(_DIM_KEYS)
        if unknown:
            raise ValueError(f"dimension {data.get('name')!r}: unknown keys {sorted(unknown)}; "
                             f"allowed: {list(_DIM_KEYS)}")
        fields = dict(data)
        if "choices" in fields:
            fields["choices"] = tuple(fields["choices"])
        return cls(**fields)


class TaskSpace:
    """A product of named dimensions, with an optional difficulty ladder and initial point.

    :param dims: the dimensions; names must be unique.
    :param ladder: ``D >= 2`` parameter vectors ordered from easiest to the real target, each a
        mapping name -> value or a sequence in ``dims`` order (the LEACL paper's LLM-generated
        difficulty measure).
    :param initial: an explicit easy starting point (name -> value). Without it the initial point
        is the easy corner when every dimension has an ``easy`` end, else the ladder's first rung,
        else unknown.
    """

    def __init__(self, dims: Sequence[Dim], ladder: Sequence[Mapping[str, Any] | Sequence[Any]]
                 | None = None, initial: Mapping[str, Any] | None = None) -> None:
        self.dims: tuple[Dim, ...] = tuple(dims)
        if not self.dims:
            raise ValueError("a task space needs at least one dimension")
        names = [d.name for d in self.dims]
        duplicates = sorted({n for n in names if names.count(n) > 1})
        if duplicates:
            raise ValueError(f"dimension names must be unique; repeated: {duplicates}")
        self.names: tuple[str, ...] = tuple(names)
        self._by_name = {d.name: d for d in self.dims}
        self._decoders = [(d.name, d.kind, 0.0 if d.low is None else float(d.low),
                           0.0 if d.high is None or d.low is None
                           else float(d.high) - float(d.low),
                           d.flipped, d.n_values, d.choices) for d in self.dims]

        self.ladder: tuple[dict[str, Any], ...] | None = None
        self.ladder_unit: np.ndarray | None = None
        if ladder is not None:
            if len(ladder) < 2:
                raise ValueError(f"a ladder needs D >= 2 rungs (easiest ... target), "
                                 f"got {len(ladder)}")
            self.ladder = tuple(self._as_params(r, what=f"ladder rung {i}")
                                for i, r in enumerate(ladder))
            self.ladder_unit = np.array([self.to_unit(r) for r in self.ladder])
            self.ladder_unit.flags.writeable = False

        self.initial: dict[str, Any] | None = None
        if initial is not None:
            self.initial = self._as_params(initial, what="initial point")
        self.initial_unit: np.ndarray | None = self._initial_unit()

    def _as_params(self, point: Mapping[str, Any] | Sequence[Any], *, what: str) -> dict[str, Any]:
        """Validate a point given as a mapping or an ordered sequence; return it as a dict."""
        if not isinstance(point, Mapping):
            if isinstance(point, (str, bytes)) or len(point) != len(self.dims):
                raise ValueError(f"{what}: expected {len(self.dims)} values in the order "
                                 f"{list(self.names)}, got {point!r}")
            point = dict(zip(self.names, point, strict=False))
        missing = [n for n in self.names if n not in point]
        extra = sorted(set(point) - set(self.names))
        if missing or extra:
            raise ValueError(f"{what}: missing {missing}, unknown {extra}; "
                             f"dimensions are {list(self.names)}")
        for name in self.names:
            self._by_name[name]._check_value(point[name], what=f"{what} value")
        return {n: point[n] for n in self.names}

    def _initial_unit(self) -> np.ndarray | None:
        if self.initial is not None:
            out = self.to_unit(self.initial)
        elif all(d.easy is not None for d in self.dims):
            out = np.array([d.easy_unit for d in self.dims], dtype=float)
        elif self.ladder_unit is not None:
            out = self.ladder_unit[0].copy()
        else:
            return None
        out.flags.writeable = False
        return out

    @property
    def ndim(self) -> int:
        """Number of dimensions ``d`` of the unit cube."""
        return len(self.dims)

    @property
    def has_initial(self) -> bool:
        """Whether an easy starting point is known (explicit, easy corner or first rung)."""
        return self.initial_unit is not None

    def __getitem__(self, name: str) -> Dim:
        try:
            return self._by_name[name]
        except KeyError:
            raise KeyError(f"no dimension {name!r}; dimensions are {list(self.names)}") from None

    def to_unit(self, params: Mapping[str, Any]) -> np.ndarray:
        """Map a parameter dict to a point of [0, 1]^d."""
        return np.array([d.to_unit(params[d.name]) for d in self.dims], dtype=float)

    def from_unit(self, unit: np.ndarray | Sequence[float]) -> dict[str, Any]:
        """Map a point of [0, 1]^d (clipped) to a parameter dict of plain Python values.

        Same result as ``Dim.from_unit`` per dimension, through precomputed decoders: teachers
        call this once per task, and the per-dimension method calls dominated its cost.
        """
        values = unit.tolist() if isinstance(unit, np.ndarray) else list(unit)
        out: dict[str, Any] = {}
        decoders = zip(self._decoders, values, strict=False)
        for (name, kind, low, span, flip, n, choices), u in decoders:
            t = 0.0 if u <= 0.0 else (1.0 if u >= 1.0 else float(u))
            if flip:
                t = 1.0 - t
            if kind == "float":
                out[name] = low + t * span
            else:
                index = min(math.floor(t * n), n - 1)
                out[name] = choices[index] if kind == "categorical" else int(low) + index
        return out

    def ladder_point(self, position: float) -> np.ndarray:
        """Unit point at a ladder position in [0, D-1], interpolating linearly between rungs."""
        if self.ladder_unit is None:
            raise ValueError("this task space has no ladder")
        top = len(self.ladder_unit) - 1
        position = min(max(float(position), 0.0), float(top))
        low = min(int(position), top - 1)
        frac = position - low
        return self.ladder_unit[low] + frac * (self.ladder_unit[low + 1] - self.ladder_unit[low])

    def to_dict(self) -> dict[str, Any]:
        """Plain-data form (lists, numbers, strings), the inverse of :meth:`from_dict`."""
        out: dict[str, Any] = {"dims": [d.to_dict() for d in self.dims]}
        if self.ladder is not None:
            out["ladder"] = [dict(r) for r in self.ladder]
        if self.initial is not None:
            out["initial"] = dict(self.initial)
        return out

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> TaskSpace:
        """Build from plain data such as a plan file's ``space:`` block."""
        unknown = set(data) - set(_SPACE_KEYS)
        if unknown:
            raise ValueError(f"task space: unknown keys {sorted(unknown)}; "
                             f"allowed: {list(_SPACE_KEYS)}")
        if "dims" not in data:
            raise ValueError("task space: missing `dims`")
        return cls([Dim.from_dict(d) for d in data["dims"]], ladder=data.get("ladder"),
                   initial=data.get("initial"))

    def __eq__(self, other: object) -> bool:
        return isinstance(other, TaskSpace) and self.to_dict() == other.to_dict()

    def __hash__(self) -> int:
        return hash(repr(self.to_dict()))

    def __repr__(self) -> str:
        rungs = f", ladder={len(self.ladder)} rungs" if self.ladder else ""
        return f"TaskSpace({list(self.names)}{rungs})"
