"""Dense shaping for the LEAGUE baseline: a potential in [0, 1] per goal formula that grows as
the state approaches the goal (docs/training.md, "LEAGUE's dense rewards").

The terms follow robosuite 1.4's staged rewards (``Lift``/``PickPlace``: reaching
``1 - tanh(10 d)``, here widened, a grasp bonus, lifting, hovering over the target; ``Door``:
joint progress) and LEAGUE's per-skill shaping:

| atom | potential |
|---|---|
| Reach(x, d) | close(max(‖eef − x‖ − d, 0)) |
| Grasp(x) | ½ close(‖eef − x‖) + ½ grasped |
| Lift(x, ref, h) | ¼ close(‖eef − x‖) + ¼ grasped + ½ grasped · clip(height / (h + 2 cm)) |
| Align(x, goal, d) | ¼ close(‖eef − x‖) + ¼ grasped + ½ grasped · close(max(xy − d, 0)) |
| Proximity(x, goal, d) | as Align with the 3-D distance |
| On(x, y), In(x, r), PlaceIn(x, r) | close(‖x − y‖) |
| Open/TurnOn(x) | ¼ close(‖eef − g‖) + ¼ grasped(g) + ½ progress (g: see below) |
| Close/TurnOff(x) | 1 − progress |
| any other atom | 1 when it holds, else 0 |
| And / Or / Not | mean / max / 0 |

with progress the joint's share of the way from LIBERO's rest edge to its active edge, g the
grip site on the part x's joints move (a drawer's handle, the microwave door's handle, the
stove's knob; without one Open/TurnOn is progress alone), and
``close(d) = ½(1 − tanh(10 d)) + ½(1 − tanh(2 d))`` (robosuite's reaching reward and a wide
term whose slope reaches across the workspace), distances between the eef site and a place's
centre or between two places' centres, in metres. Each step pays ``success + w·(1 − γ)·φ(s')``
(γ = PPO's discount): the dense term is paid directly, as LIBERO+'s dense baseline pays its terms,
so the policy keeps preferring states nearer the goal after its critic has learnt their values
(potential differences ``γ·φ(s') − φ(s)`` cancel out of the advantages once it has). Its
discounted sum over any stretch of steps is below ``w`` times that of stopping there with
success, so for w ≤ 1 lingering short of the goal never out-earns finishing; success still ends
the episode.
"""

from __future__ import annotations

from collections.abc import Callable

import mujoco
import numpy as np

from leacl.sim.names import NameResolver, Place
from leacl.sim.predicates import bind_atom, compile_formula, grasped_test
from leacl.spec.model import And, Atom, Formula, Name, Not, Or, Problem
from leacl.spec.vocabulary import lookup

Potential = Callable[[mujoco.MjData], float]
GAMMA = 0.99
"""PPO's discount (SB3's default, which the trainer uses): the dense term is scaled by 1 − γ."""
_LIFT_MARGIN = 0.02


SHARP_SCALE = 10.0
"""1/m: robosuite's reaching reward ``1 - tanh(10 d)``, steep within ~15 cm, flat beyond ~30."""
WIDE_SCALE = 2.0
"""1/m: a second term with a slope across the arm's workspace (task 1's hand starts ~36 cm from
the handle, where robosuite's term is 0.002 and changes 0.0005 per cm)."""


def close(distance: float) -> float:
    """Closeness in [0, 1]: the mean of robosuite's reaching reward and a wide term,
    ``½(1 − tanh(10 d)) + ½(1 − tanh(2 d))``: 1 at distance 0, ~0.52 at 10 cm, ~0.23 at 30 cm,
    ~0.02 at 1 m, decreasing everywhere (docs/training.md, "LEAGUE's dense rewards")."""
    return 1.0 - 0.5 * float(np.tanh(SHARP_SCALE * distance) + np.tanh(WIDE_SCALE * distance))


def compile_potential(formula: Formula, model: mujoco.MjModel, problem: Problem,
                      resolver: NameResolver) -> Potential:
    """The potential of ``formula`` (validated, no unbound slots) on one scene."""
    if isinstance(formula, And):
        parts = [compile_potential(c, model, problem, resolver) for c in formula.children]
        return lambda data: sum(p(data) for p in parts) / len(parts)
    if isinstance(formula, Or):
        parts = [compile_potential(c, model, problem, resolver) for c in formula.children]
        return lambda data: max(p(data) for p in parts)
    if isinstance(formula, Not):
        return lambda data: 0.0
    assert isinstance(formula, Atom)
    names, numbers, _ = bind_atom(formula)
    predicate = lookup(formula.predicate)
    builder = _TERMS.get(predicate.name) if predicate is not None else None
    if builder is None:
        holds = compile_formula(formula, model, problem, resolver=resolver)
        return lambda data: float(holds(data))
    return builder(resolver, names, numbers)


Term = Callable[[NameResolver, dict[str, Name], dict[str, float]], Potential]


def _grasped(resolver: NameResolver, place: Place) -> Callable[[mujoco.MjData], float]:
    """robosuite's grasp test (both finger pads touch the place) as 0 or 1."""
    test = grasped_test(resolver, place)
    return lambda data: float(test(data))


def _hand_to(resolver: NameResolver, place: Place) -> Callable[[mujoco.MjData], float]:
    eef, box = resolver.eef_site, place.box
    return lambda data: float(np.linalg.norm(data.site_xpos[eef] - box.position(data)))


def _reach(resolver: NameResolver, names: dict[str, Name], numbers: dict[str, float]) -> Potential:
    hand = _hand_to(resolver, resolver.place(names["x"]))
    d = numbers["d"]
    return lambda data: close(max(hand(data) - d, 0.0))


def _grasp(resolver: NameResolver, names: dict[str, Name], numbers: dict[str, float]) -> Potential:
    place = resolver.place(names["x"])
    hand, grasped = _hand_to(resolver, place), _grasped(resolver, place)
    return lambda data: 0.5 * close(hand(data)) + 0.5 * grasped(data)


def _held(resolver: NameResolver, place: Place,
          progress: Callable[[mujoco.MjData], float]) -> Potential:
    """¼ reach + ¼ grasp + ½ grasp · progress: carrying counts only with the object held."""
    hand, grasped = _hand_to(resolver, place), _grasped(resolver, place)

    def potential(data: mujoco.MjData) -> float:
        g = grasped(data)
        return 0.25 * close(hand(data)) + 0.25 * g + 0.5 * g * progress(data)
    return potential


def _lift(resolver: NameResolver, names: dict[str, Name], numbers: dict[str, float]) -> Potential:
    place = resolver.place(names["x"])
    box = place.box
    reference = resolver.place(names["reference"]).box if "reference" in names else None
    table = resolver.table_top_z
    goal = max(numbers["h"], 0.0) + _LIFT_MARGIN

    def progress(data: mujoco.MjData) -> float:
        top = float(reference.aabb(data)[1][2]) if reference is not None else table
        return float(np.clip((box.aabb(data)[0][2] - top) / goal, 0.0, 1.0))
    return _held(resolver, place, progress)


def _toward(dims: slice) -> Term:
    def build(resolver: NameResolver, names: dict[str, Name],
              numbers: dict[str, float]) -> Potential:
        place = resolver.place(names["x"])
        box, goal = place.box, resolver.place(names["goal"]).box
        d = numbers["d"]

        def progress(data: mujoco.MjData) -> float:
            gap = float(np.linalg.norm((box.position(data) - goal.position(data))[dims]))
            return close(max(gap - d, 0.0))
        return _held(resolver, place, progress)
    return build


def _placed(target: str) -> Term:
    def build(resolver: NameResolver, names: dict[str, Name],
              numbers: dict[str, float]) -> Potential:
        box, dest = resolver.place(names["x"]).box, resolver.place(names[target]).box
        return lambda data: close(float(np.linalg.norm(box.position(data)
                                                       - dest.position(data))))
    return build


def _joint(active: bool) -> Term:
    def build(resolver: NameResolver, names: dict[str, Name],
              numbers: dict[str, float]) -> Potential:
        rule = resolver.joints(names["x"])

        def progress(data: mujoco.MjData) -> float:
            return rule.progress(data) if active else 1.0 - rule.progress(data)
        grip = _grip_on_moving_part(resolver, names["x"], rule.joint_ids) if active else None
        if grip is None:
            return progress
        hand, grasped = _hand_to(resolver, grip), _grasped(resolver, grip)
        return lambda data: (0.25 * close(hand(data)) + 0.25 * grasped(data)
                             + 0.5 * progress(data))
    return build


def _grip_on_moving_part(resolver: NameResolver, x: Name, joint_ids: np.ndarray) -> Place | None:
    """The grip site (a handle or knob) on the part that ``x``'s joints move, when its fixture
    has one: a drawer's handle for its region, the microwave door's handle, the stove's knob."""
    model = resolver.model
    owner = resolver.names.articulation_of(x.text)
    assert owner is not None  # x has joints
    moving = {int(b) for b in model.jnt_bodyid[joint_ids]}
    for site in resolver.names.grip_sites_of(owner):
        place = resolver.place(Name(site, x.span))
        body = place.box.body
        while body > 0 and body not in moving:  # the site's body or one it hangs from
            body = int(model.body_parentid[body])
        if body > 0:
            return place
    return None


_TERMS: dict[str, Term] = {
    "Reach": _reach,
    "Grasp": _grasp,
    "Lift": _lift,
    "Align": _toward(slice(0, 2)),
    "Proximity": _toward(slice(0, 3)),
    "On": _placed("support"),
    "In": _placed("region"),
    "PlaceIn": _placed("region"),
    "Open": _joint(active=True),
    "TurnOn": _joint(active=True),
    "Close": _joint(active=False),
    "TurnOff": _joint(active=False),
}
