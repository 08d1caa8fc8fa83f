"""The predicate vocabulary: one table that the validator, the LLM prompts, the docs and the
simulator all read.

It holds every predicate of stock LIBERO (`libero/libero/envs/predicates/__init__.py`) and of
LIBERO+ (the LEACL authors' parameterized extension; semantics in docs/task-language.md),
with typed signatures.
Numeric parameters carry their unit, range, default and which direction is easier, because the
meta-task generator needs to know which way to move a parameter to make a subtask easier, and
the validator needs ranges to reject `(Open drawer 3)`.

Predicate names are case-insensitive in BDDL (LIBERO lower-cases them); `lookup` accepts any
case and the printer writes the canonical spelling from this table.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum


class ArgKind(str, Enum):
    """What an argument of a predicate may name."""

    MOVABLE = "movable"
    """An object declared in `:objects` (free body: bowls, mugs, ...)."""
    ENTITY = "entity"
    """A movable object or a fixture (`:objects` or `:fixtures`)."""
    PLACE = "place"
    """Anything with a location: an object, a fixture, or a region/site."""
    REGION = "region"
    """A region or site: `<target>_<region>` as declared in `:regions` (e.g.
    `microwave_1_heating_region`, `kitchen_table_plate_init_region`)."""
    ARTICULATED = "articulated"
    """A fixture with joints (cabinet, microwave, stove), or a region of one that LIBERO maps to a
    single joint (`wooden_cabinet_1_bottom_region` -> the bottom drawer)."""
    EFFECTOR = "effector"
    """The robot's end effector (`robot0_gripper`); implied when omitted."""
    NUMBER = "number"
    """A numeric literal, or a `?variable` slot filled by the curriculum."""
    ANY = "any"
    """Any declared name (used by predicates whose argument LIBERO+ ignores)."""


EFFECTOR_NAMES = ("robot0_gripper", "robot0_eef", "gripper")
"""Names that denote the end effector where a predicate accepts one."""


class Easier(str, Enum):
    """Which direction of a numeric parameter makes the predicate easier to satisfy."""

    LOW = "low"
    HIGH = "high"


@dataclass(frozen=True)
class NumberSpec:
    unit: str
    low: float
    high: float
    default: float
    easier: Easier
    meaning: str


@dataclass(frozen=True)
class Param:
    name: str
    kind: ArgKind
    optional: bool = False
    number: NumberSpec | None = None

    def describe(self) -> str:
        if self.number is not None:
            n = self.number
            text = (
                f"{self.name}: {n.meaning} ({n.unit}, {n.low:g}..{n.high:g}, "
                f"default {n.default:g}, "
                f"easier when {n.easier.value}er)"
            )
        else:
            text = f"{self.name}: {self.kind.value}"
        return f"[{text}]" if self.optional else text


@dataclass(frozen=True)
class Predicate:
    """A predicate's signature and meaning.

    `init_realizable`: the simulator can construct a start state where the literal holds, so it
    may appear in `:init`. `negation_of`: the predicate that is this one's complement on the
    same joint (Close is "not Open"), used to detect contradictory literals.
    """

    name: str
    params: tuple[Param, ...]
    meaning: str
    source: str
    init_realizable: bool = False
    negation_of: str | None = None
    aliases: tuple[str, ...] = field(default=())

    @property
    def min_arity(self) -> int:
        return sum(1 for p in self.params if not p.optional)

    @property
    def max_arity(self) -> int:
        return len(self.params)

    @property
    def number_params(self) -> tuple[Param, ...]:
        return tuple(p for p in self.params if p.kind is ArgKind.NUMBER)

    def signature(self) -> str:
        """`(Open x [f])`-style signature for messages and prompts."""
        parts = [p.name if not p.optional else f"[{p.name}]" for p in self.params]
        return "(" + " ".join([self.name, *parts]) + ")"


def _fraction(meaning: str, default: float = 1.0, easier: Easier = Easier.LOW) -> NumberSpec:
    return NumberSpec("fraction", 0.0, 1.0, default, easier, meaning)


def _metres(meaning: str, low: float, high: float, default: float, easier: Easier) -> NumberSpec:
    return NumberSpec("m", low, high, default, easier, meaning)


_F_OPEN = _fraction("how far past the closed edge toward the open threshold (1 = LIBERO's Open)")
_F_CLOSE = _fraction("how far from the open threshold back to closed (1 = fully closed)")
_F_ON = _fraction("how far toward LIBERO's turn-on threshold (1 = LIBERO's TurnOn)")
_F_OFF = _fraction("how far from the turn-on threshold back to off (1 = fully off)")
_D_REACH = _metres("distance tolerance from the target", 0.0, 1.0, 0.0, Easier.HIGH)
_D_NEAR = _metres("distance tolerance from the goal place", 0.0, 1.0, 0.0, Easier.HIGH)
_A_GRASP = _fraction("required gripper closure (1 = a real two-finger grasp)")
_H_LIFT = _metres("height above the reference top (negative = partial lift)", -0.15, 0.5, 0.0,
                  Easier.LOW)

PREDICATES: tuple[Predicate, ...] = (
    # --- stock LIBERO ---------------------------------------------------------------------
    Predicate("True", (), "always holds", "libero", init_realizable=True),
    Predicate("False", (), "never holds", "libero"),
    Predicate(
        "In",
        (Param("x", ArgKind.ENTITY), Param("region", ArgKind.REGION)),
        "x's root body is strictly inside the region's box (lower z bound lowered by 1 cm)",
        "libero",
        init_realizable=True,
    ),
    Predicate(
        "On",
        (Param("x", ArgKind.ENTITY), Param("support", ArgKind.PLACE)),
        "x rests on the support: above it, within its xy extent (region) or 3 cm (object), "
        "and touching it",
        "libero",
        init_realizable=True,
    ),
    Predicate("Up", (Param("x", ArgKind.MOVABLE),), "x is lifted above its start height",
              "libero"),
    Predicate(
        "PrintJointState",
        (Param("x", ArgKind.ARTICULATED),),
        "debugging aid: LIBERO prints the joint state; always holds",
        "libero",
    ),
    # --- stock LIBERO, parameterized by LIBERO+ -------------------------------------------
    Predicate(
        "Open",
        (Param("x", ArgKind.ARTICULATED), Param("f", ArgKind.NUMBER, True, _F_OPEN)),
        "a joint of x is past f of the way from its closed edge to LIBERO's open threshold",
        "libero+",
        init_realizable=True,
    ),
    Predicate(
        "Close",
        (Param("x", ArgKind.ARTICULATED), Param("f", ArgKind.NUMBER, True, _F_CLOSE)),
        "not Open(x, 1 - f): x is closed at least f of the way back",
        "libero+",
        init_realizable=True,
        negation_of="Open",
    ),
    Predicate(
        "TurnOn",
        (Param("x", ArgKind.ARTICULATED), Param("f", ArgKind.NUMBER, True, _F_ON)),
        "x's knob is past f of the way from off to LIBERO's turn-on threshold",
        "libero+",
        init_realizable=True,
    ),
    Predicate(
        "TurnOff",
        (Param("x", ArgKind.ARTICULATED), Param("f", ArgKind.NUMBER, True, _F_OFF)),
        "not TurnOn(x, 1 - f)",
        "libero+",
        init_realizable=True,
        negation_of="TurnOn",
    ),
    # --- LIBERO+ additions ----------------------------------------------------------------
    Predicate(
        "Reach",
        (
            Param("effector", ArgKind.EFFECTOR, optional=True),
            Param("x", ArgKind.PLACE),
            Param("d", ArgKind.NUMBER, True, _D_REACH),
        ),
        "the end effector is inside x's bounding box or within max(d, 0.01) m of x",
        "libero+",
        init_realizable=True,
    ),
    Predicate(
        "Grasp",
        (Param("x", ArgKind.PLACE), Param("a", ArgKind.NUMBER, True, _A_GRASP)),
        "the end effector is inside x's box and x is grasped (or, for a < 1, the fingers are "
        "closed at least a of the way)",
        "libero+",
        init_realizable=True,
    ),
    Predicate(
        "Lift",
        (
            Param("x", ArgKind.MOVABLE),
            Param("reference", ArgKind.PLACE, optional=True),
            Param("h", ArgKind.NUMBER, True, _H_LIFT),
        ),
        "x is grasped, touches nothing but the gripper, and its bottom is h m above the "
        "reference's top (default: the table top)",
        "libero+",
        init_realizable=True,
    ),
    Predicate(
        "Align",
        (
            Param("x", ArgKind.MOVABLE),
            Param("goal", ArgKind.PLACE),
            Param("d", ArgKind.NUMBER, True, _D_NEAR),
        ),
        "x is grasped and above the goal's xy extent, or within max(d, 0.01) m of it in xy",
        "libero+",
        init_realizable=True,
    ),
    Predicate(
        "Proximity",
        (
            Param("x", ArgKind.MOVABLE),
            Param("goal", ArgKind.PLACE),
            Param("d", ArgKind.NUMBER, True, _D_NEAR),
        ),
        "x is grasped and inside the goal's box, or within max(d, 0.01) m of it in 3-D",
        "libero+",
        init_realizable=True,
    ),
    Predicate("Contact", (Param("x", ArgKind.PLACE),), "the gripper touches x", "libero+"),
    Predicate(
        "PlaceIn",
        (Param("x", ArgKind.MOVABLE), Param("region", ArgKind.REGION)),
        "In(x, region) and the gripper does not touch x (x was let go)",
        "libero+",
    ),
    Predicate(
        "Reset",
        (Param("x", ArgKind.ANY, optional=True),),
        "the arm is back within 0.03 rad (norm) of its initial joint configuration; x is ignored",
        "libero+",
        init_realizable=True,
    ),
    Predicate(
        "GripperOut",
        (Param("region", ArgKind.PLACE),),
        "the end effector is outside the region's box",
        "libero+",
        init_realizable=True,
    ),
    Predicate("Persist", (), "never holds: keeps an episode running after the goal", "libero+"),
)

CONNECTIVES = ("And", "Or", "Not")
"""Logical connectives of goal formulas (LIBERO+ allows them nested)."""

_BY_LOWER: dict[str, Predicate] = {}
for _p in PREDICATES:
    for _key in (_p.name, *_p.aliases):
        _BY_LOWER[_key.lower()] = _p


def lookup(name: str) -> Predicate | None:
    """The predicate named `name` in any letter case, or None."""
    return _BY_LOWER.get(name.lower())


def predicate_names() -> list[str]:
    return [p.name for p in PREDICATES]


@dataclass(frozen=True)
class Articulation:
    """How LIBERO judges an articulated fixture category (`objects/articulated_objects.py`).

    `open_range` / `close_range` (or `on_range` / `off_range` for knobs) are LIBERO's default
    ranges; the LIBERO+ fractional predicates interpolate between their inner edges.
    """

    category: str
    mode: str  # "open_close" or "turn_on_off"
    active_range: tuple[float, float]  # open or turn-on range
    rest_range: tuple[float, float]  # close or turn-off range

    @property
    def predicates(self) -> tuple[str, str]:
        return ("Open", "Close") if self.mode == "open_close" else ("TurnOn", "TurnOff")


ARTICULATIONS: dict[str, Articulation] = {
    a.category: a
    for a in (
        Articulation("microwave", "open_close", (-2.094, -1.3), (-0.005, 0.0)),
        Articulation("short_cabinet", "open_close", (0.10, 0.16), (-0.005, 0.0)),
        Articulation("short_fridge", "open_close", (2.0, 2.7), (-0.005, 0.0)),
        Articulation("wooden_cabinet", "open_close", (-0.16, -0.14), (0.0, 0.005)),
        Articulation("yellow_cabinet", "open_close", (-0.16, -0.14), (0.0, 0.005)),
        Articulation("white_cabinet", "open_close", (-0.16, -0.14), (0.0, 0.005)),
        Articulation("flat_stove", "turn_on_off", (0.5, 2.1), (-0.005, 0.0)),
        Articulation("yellow_stove", "turn_on_off", (0.5, 2.1), (-0.005, 0.0)),
    )
}
"""Articulated categories with LIBERO's thresholds, checked against LIBERO in the tests."""


@dataclass(frozen=True)
class VirtualSite:
    """A named place on a fixture or object that stock LIBERO's XML does not name but LIBERO+
    predicates target (the drawer handles, the microwave handle, the stove knob, the moka pot's
    handle, the ketchup bottle's grasp region), a grasp needs (the white-yellow mug's handle) or a
    placement or a grasp aims at (the plate's and the white bowl's middles).

    The LIBERO+ authors added these as XML sites in their LIBERO fork; we keep the assets
    untouched and define the sites as data: the owning body (without the `<entity>_` prefix),
    the centre in that body's frame and a half-size box, taken from the collision geoms of the
    built model. The full name is `<entity>_<name>`, e.g. `wooden_cabinet_1_bottom_handle`,
    `moka_pot_1_handle_region`.
    """

    category: str
    name: str
    body: str
    pos: tuple[float, float, float]
    half_size: tuple[float, float, float]
    grip: bool = True  # fingers go here (a handle, knob or grasp region); False: a place to aim at


def _cabinet_handles(category: str) -> tuple[VirtualSite, ...]:
    heights = {"top": 0.18393, "middle": 0.11041, "bottom": 0.04114}
    return tuple(
        VirtualSite(category, f"{level}_handle", f"cabinet_{level}", (-0.00278, -0.10161, z),
                    (0.04445, 0.0077, 0.00817))
        for level, z in heights.items()
    )


VIRTUAL_SITES: tuple[VirtualSite, ...] = (
    *_cabinet_handles("wooden_cabinet"),
    *_cabinet_handles("white_cabinet"),
    *_cabinet_handles("yellow_cabinet"),
    VirtualSite("microwave", "handle_region", "microdoorroot", (0.2375, -0.054, 0.0),
                (0.01, 0.01, 0.075)),
    VirtualSite("flat_stove", "knob_region", "button", (0.0, 0.0, 0.0), (0.02, 0.02, 0.02)),
    # Objects: the body is the object's root `<object>_main`. The moka pot's handle is the loop
    # of collision geoms on its +y side; the ketchup bottle's grasp region is its neck below the
    # cap (the bottle stands with its local y axis up), the part fingers reach from above; the
    # white-yellow mug's handle is the loop on its +x side, its upper half, where fingers from
    # above close across the loop (a hand holding the mug there is beside it, not over it).
    VirtualSite("moka_pot", "handle_region", "main", (0.0, 0.064, 0.03), (0.0066, 0.03, 0.035)),
    VirtualSite("ketchup", "grasp_region", "main", (0.0, 0.035, 0.0), (0.02, 0.025, 0.018)),
    # The white bowl's middle (8 cm across, 3.5 cm tall, origin at its base): the hand over
    # its axis, the fingers closed on its wall across its middle. Of 40 kept lift end states
    # held still, those with the hand in this box at the grasp kept the bowl 19 of 19 times,
    # the others (grasps across a chord or on the rim) lost it 14 of 21 times (docs/plans.md,
    # "Where the bowl is grasped"). A place to aim the hand at, not a grasp pose: the open hand
    # does not fit round the bowl, so the samplers still build holds by the rim.
    VirtualSite("white_bowl", "center_region", "main", (0.0, 0.0, 0.015), (0.018, 0.018, 0.02),
                grip=False),
    VirtualSite("white_yellow_mug", "handle_region", "main", (0.055, 0.0, 0.072),
                (0.01, 0.0088, 0.015)),
    # The plate's middle: a 3 x 3 cm box from the plate's origin up 2 cm (its floor's top is
    # 0.55 cm above the origin, its rim reaches 5.5 cm out). LIBERO's `On(x, plate)` wants x's
    # origin within 3 cm of the plate's in xy; `Align`/`Proximity` to `plate_1` count anywhere
    # over the plate, to this site only over its middle.
    VirtualSite("plate", "center_region", "main", (0.0, 0.0, 0.01), (0.015, 0.015, 0.01),
                grip=False),
)
"""Extra named sites per fixture category (see `VirtualSite`)."""


def virtual_sites_for(category: str) -> tuple[VirtualSite, ...]:
    return tuple(s for s in VIRTUAL_SITES if s.category == category)
