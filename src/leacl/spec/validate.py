"""Check a `Problem` against the vocabulary and its scene; return every finding at once.

Diagnostics go verbatim to an LLM in the reflection loop, so each message names the offending
text and each hint says what to write instead (closest valid name, allowed range, the right
predicate). The validator never raises on a well-typed `Problem`.
"""

from __future__ import annotations

from dataclasses import dataclass

from leacl.spec.diagnostics import Diagnostic, Severity, Span
from leacl.spec.libero_names import OBJECT_CATEGORIES, PROBLEM_CLASSES, WORKSPACE_FIXTURES
from leacl.spec.model import (
    Arg,
    Atom,
    Formula,
    Name,
    Not,
    Number,
    Problem,
    Variable,
    atoms,
    conjuncts,
)
from leacl.spec.printer import format_formula
from leacl.spec.suggest import closest
from leacl.spec.vocabulary import (
    ARTICULATIONS,
    CONNECTIVES,
    EFFECTOR_NAMES,
    PREDICATES,
    ArgKind,
    Param,
    Predicate,
    lookup,
    predicate_names,
    virtual_sites_for,
)

_KNOWN_CATEGORIES = frozenset(OBJECT_CATEGORIES) | frozenset(WORKSPACE_FIXTURES)
_KIND_WORDS = {
    ArgKind.MOVABLE: "a movable object (from :objects)",
    ArgKind.ENTITY: "an object or fixture",
    ArgKind.PLACE: "an object, fixture, region or site",
    ArgKind.REGION: "a region (<target>_<region>, from :regions)",
    ArgKind.ARTICULATED: "an articulated fixture or one of its regions",
    ArgKind.EFFECTOR: "the end effector (robot0_gripper)",
    ArgKind.NUMBER: "a number",
    ArgKind.ANY: "a declared name",
}


@dataclass(frozen=True)
class SceneNames:
    """Every name a spec may use in a scene, with what each name is.

    Built from a problem's declarations (`SceneNames.of(problem)`); subtask specs are checked
    against the target's scene so an LLM cannot invent objects.
    """

    objects: dict[str, str]
    fixtures: dict[str, str]
    regions: dict[str, str]  # full region name -> target
    sites: dict[str, str]  # virtual site full name -> owning fixture or object
    grip_sites: frozenset[str]  # the sites fingers go to (handles, knobs, grasp regions)

    @classmethod
    def of(cls, problem: Problem) -> SceneNames:
        fixtures = {d.name: d.category for d in problem.fixtures}
        objects = {d.name: d.category for d in problem.objects}
        specs = {
            f"{name}_{site.name}": (name, site)
            for name, category in (*fixtures.items(), *objects.items())
            for site in virtual_sites_for(category)
        }
        return cls(
            objects=objects,
            fixtures=fixtures,
            regions={r.full_name: r.target for r in problem.regions},
            sites={full: owner for full, (owner, _) in specs.items()},
            grip_sites=frozenset(full for full, (_, site) in specs.items() if site.grip),
        )

    def grip_sites_of(self, owner: str) -> list[str]:
        """The sites fingers go to on the fixture or object ``owner``, in vocabulary order."""
        return [s for s, o in self.sites.items() if o == owner and s in self.grip_sites]

    def articulation_of(self, name: str) -> str | None:
        """The articulated fixture `name` refers to (itself or a region's target), or None."""
        owner = name if name in self.fixtures else self.regions.get(name)
        if owner is not None and self.fixtures.get(owner) in ARTICULATIONS:
            return owner
        return None

    def category_of(self, name: str) -> str:
        """The category of a declared fixture or object (KeyError otherwise)."""
        return self.fixtures[name] if name in self.fixtures else self.objects[name]

    def kinds_of(self, name: str) -> set[ArgKind]:
        kinds: set[ArgKind] = set()
        if name in self.objects:
            kinds |= {ArgKind.MOVABLE, ArgKind.ENTITY, ArgKind.PLACE, ArgKind.ANY}
        if name in self.fixtures:
            kinds |= {ArgKind.ENTITY, ArgKind.PLACE, ArgKind.ANY}
        if name in self.regions:
            kinds |= {ArgKind.REGION, ArgKind.PLACE, ArgKind.ANY}
        if name in self.sites:
            kinds |= {ArgKind.PLACE, ArgKind.ANY}
        if self.articulation_of(name):
            kinds.add(ArgKind.ARTICULATED)
        return kinds

    def names_of_kind(self, kind: ArgKind) -> list[str]:
        pool = [*self.objects, *self.fixtures, *self.regions, *self.sites]
        return [n for n in pool if kind in self.kinds_of(n)]


def validate(
    problem: Problem,
    scene: Problem | SceneNames | None = None,
    *,
    allow_variables: bool = False,
    file: str = "",
) -> list[Diagnostic]:
    """All diagnostics for `problem`, in source order.

    `scene`: the scene the problem must live in (the target task's problem); names the problem
    declares must exist there with the same category. `allow_variables`: accept `?slots` (a
    task template before instantiation).
    """
    checker = _Checker(problem, scene, allow_variables)
    checker.run()
    ordered = sorted(checker.found, key=lambda d: (d.span.line, d.span.col))
    return [d.located(file) for d in ordered]


class _Checker:
    def __init__(self, problem: Problem, scene: Problem | SceneNames | None,
                 allow_variables: bool):
        self.problem = problem
        self.names = SceneNames.of(problem)
        self.scene = SceneNames.of(scene) if isinstance(scene, Problem) else scene
        self.allow_variables = allow_variables
        self.found: list[Diagnostic] = []

    def add(self, code: str, message: str, span: Span, hint: str = "",
            severity: Severity = Severity.ERROR) -> None:
        self.found.append(Diagnostic(code, message, span, hint, severity))

    def run(self) -> None:
        self._header()
        self._declarations()
        self._regions()
        for name in self.problem.obj_of_interest:
            self._name_exists(name, ArgKind.PLACE, ":obj_of_interest")
        self._init()
        self._goal()
        if self.scene is not None:
            self._fits_scene(self.scene)

    # --- sections ---------------------------------------------------------------------

    def _header(self) -> None:
        p = self.problem
        if p.problem_class and p.problem_class.lower() not in PROBLEM_CLASSES:
            guess = closest(p.problem_class, PROBLEM_CLASSES)
            self.add("unknown-problem-class", f"unknown problem class '{p.problem_class}'",
                     p.span, f"use {guess!r}" if guess else f"one of: {', '.join(PROBLEM_CLASSES)}")
        if p.domain != "robosuite":
            self.add("unknown-domain", f"domain '{p.domain}' is not supported", p.span,
                     "write (:domain robosuite)")

    def _declarations(self) -> None:
        for group in (self.problem.fixtures, self.problem.objects):
            last_category = None
            closed: set[str] = set()
            for decl in group:
                if decl.category in closed and decl.category != last_category:
                    self.add("split-category", f"category '{decl.category}' is declared in two "
                             "places; LIBERO keeps only the last group, losing the earlier names",
                             decl.span, f"list all {decl.category} names together: "
                             f"a_1 a_2 - {decl.category}")
                closed.add(decl.category)
                last_category = decl.category
        seen: dict[str, Span] = {}
        for decl in (*self.problem.fixtures, *self.problem.objects):
            if decl.name in seen:
                self.add("duplicate-name", f"'{decl.name}' is declared twice (first at "
                         f"{seen[decl.name]})", decl.span, "give each object a unique name")
            seen[decl.name] = decl.span
            if decl.category not in _KNOWN_CATEGORIES:
                guess = closest(decl.category, _KNOWN_CATEGORIES)
                self.add("unknown-category", f"'{decl.category}' is not a LIBERO object category",
                         decl.span, f"did you mean '{guess}'?" if guess
                         else "see `leacl spec vocabulary` for the categories")

    def _regions(self) -> None:
        seen: dict[str, Span] = {}
        entities = {**self.names.objects, **self.names.fixtures}
        for region in self.problem.regions:
            if region.full_name in seen:
                self.add("duplicate-name", f"region '{region.full_name}' is declared twice",
                         region.span, "remove one of the two declarations")
            seen[region.full_name] = region.span
            if region.target not in entities:
                # LIBERO builds sites only on bodies that exist and skips the rest, so shipped
                # files that keep a region of a removed object still load: a warning, unless a
                # formula actually uses the region (then `unknown-name` is reported there).
                guess = closest(region.target, entities)
                self.add("dangling-region", f"region '{region.name}' targets '{region.target}', "
                         "which is not a declared object or fixture", region.span,
                         f"did you mean '{guess}'?" if guess else "declare it, or delete the "
                         "region", Severity.WARNING)
            for x0, y0, x1, y1 in region.ranges:
                if x0 > x1 or y0 > y1:
                    self.add("bad-range", f"region '{region.name}' has a range with min > max: "
                             f"({x0:g} {y0:g} {x1:g} {y1:g})", region.span,
                             "write (x_min y_min x_max y_max) with x_min <= x_max, y_min <= y_max")
            for lo, hi in region.yaw_rotation:
                if lo > hi:
                    self.add("bad-range", f"region '{region.name}' has yaw range {lo:g} > {hi:g}",
                             region.span, "write (yaw_min yaw_max)")

    def _init(self) -> None:
        for literal in self.problem.init:
            if isinstance(literal, Not) and isinstance(literal.child, Atom):
                self._atom(literal.child)
                self.add("init-unrealizable", f"negated initial literal "
                         f"{format_formula(literal)} cannot be constructed", literal.span,
                         "state what holds instead, e.g. (Close x) rather than (Not (Open x))")
                continue
            if not isinstance(literal, Atom):
                self.add("init-not-literal", f"{format_formula(literal)} in :init is not a "
                         "literal", literal.span, "list plain atoms in :init, one per line")
                continue
            pred = self._atom(literal)
            if pred is not None and not pred.init_realizable:
                realizable = [p.name for p in _realizable()]
                self.add("init-unrealizable", f"({pred.name} ...) cannot be set up as an initial "
                         "condition", literal.span,
                         f"in :init use only {', '.join(realizable)}; make it a goal instead")
        self._contradictions(list(self.problem.init), ":init")

    def _goal(self) -> None:
        goal = self.problem.goal
        if goal is None or not list(atoms(goal)):
            self.add("empty-goal", "the problem has no goal condition", self.problem.span,
                     "add (:goal (And (Predicate ...))) with at least one atom")
            return
        for atom in atoms(goal):
            self._atom(atom)
        parts = conjuncts(goal)
        self._contradictions(parts, ":goal")
        for part in parts:
            if isinstance(part, Atom) and part.predicate in ("False", "Persist"):
                self.add("unsatisfiable-goal", f"({part.predicate}) never holds, so this goal "
                         "can never be reached", part.span, "remove it from the conjunction")

    def _fits_scene(self, scene: SceneNames) -> None:
        for decl in (*self.problem.objects, *self.problem.fixtures):
            category = scene.objects.get(decl.name, scene.fixtures.get(decl.name))
            if category is None:
                guess = closest(decl.name, [*scene.objects, *scene.fixtures])
                self.add("not-in-scene", f"'{decl.name}' is not in the scene", decl.span,
                         f"use the scene's own names: did you mean '{guess}'?" if guess
                         else "use only the scene's objects and fixtures")
            elif category != decl.category:
                self.add("not-in-scene", f"'{decl.name}' is a {category} in the scene, not a "
                         f"{decl.category}", decl.span, f"write {decl.name} - {category}")
        for region in self.problem.regions:
            if region.full_name not in scene.regions:
                self.add("not-in-scene", f"region '{region.full_name}' is not in the scene",
                         region.span, "copy the scene's :regions unchanged")

    # --- atoms ------------------------------------------------------------------------

    def _atom(self, atom: Atom) -> Predicate | None:
        pred = lookup(atom.predicate)
        if pred is None:
            word = "a connective" if atom.predicate.lower() in ("and", "or", "not") else None
            guess = closest(atom.predicate, [*predicate_names(), *CONNECTIVES])
            self.add("unknown-predicate", f"unknown predicate '{atom.predicate}'"
                     + (f" ({word})" if word else ""), atom.span,
                     f"did you mean '{guess}'?" if guess
                     else f"use one of: {', '.join(predicate_names())}")
            return None
        binding = _bind(pred, atom.args)
        if binding is None:
            self._arity(pred, atom)
            return pred
        for param, arg in binding:
            self._argument(pred, param, arg, atom)
        return pred

    def _arity(self, pred: Predicate, atom: Atom) -> None:
        lo, hi = pred.min_arity, pred.max_arity
        count = f"{lo}" if lo == hi else f"{lo} to {hi}"
        details = "; ".join(p.describe() for p in pred.params) or "no arguments"
        got = len(atom.args)
        # An argument of the wrong class (a name where a number belongs) fails binding like a
        # wrong count would; when the count is right, point at the argument itself.
        positional = (pred.params if got == hi else
                      tuple(p for p in pred.params if not p.optional) if got == lo else ())
        for param, arg in zip(positional, atom.args, strict=False):
            if param.kind is ArgKind.NUMBER and isinstance(arg, Name):
                assert param.number is not None
                self.add("not-a-number", f"{param.name} in {format_formula(atom)} must be a "
                         f"number, found '{arg.text}'", arg.span,
                         f"write a number in [{param.number.low:g}, {param.number.high:g}] "
                         f"({param.number.meaning}) or a ?slot")
                return
            if param.kind is not ArgKind.NUMBER and not isinstance(arg, Name):
                self.add("wrong-kind", f"argument {param.name} of {format_formula(atom)} must be "
                         f"{_KIND_WORDS[param.kind]}, found a number", arg.span,
                         f"write {pred.signature()}")
                return
        if lo <= got <= hi:
            message = (f"arguments of {format_formula(atom)} do not match {pred.signature()}: "
                       f"{details}")
        else:
            message = f"{pred.name} takes {count} argument(s), got {got} in {format_formula(atom)}"
        self.add("wrong-arity", message, atom.span, f"write {pred.signature()} — {details}")

    def _argument(self, pred: Predicate, param: Param, arg: Arg, atom: Atom) -> None:
        if param.kind is ArgKind.NUMBER:
            if isinstance(arg, Variable):
                if not self.allow_variables:
                    self.add("unbound-variable", f"parameter slot ?{arg.name} has no value",
                             arg.span, f"replace ?{arg.name} with a number, or instantiate the "
                             "template with a value for it")
                return
            assert isinstance(arg, Number) and param.number is not None
            spec = param.number
            if not spec.low <= arg.value <= spec.high:
                self.add("out-of-range", f"{param.name} = {arg.value:g} in {format_formula(atom)}"
                         f" is outside [{spec.low:g}, {spec.high:g}] {spec.unit}", arg.span,
                         f"use a value in [{spec.low:g}, {spec.high:g}]; {spec.meaning}; "
                         f"{spec.easier.value}er is easier")
            return
        if param.kind is ArgKind.EFFECTOR:
            return
        assert isinstance(arg, Name)
        self._name_exists(arg, param.kind, f"argument {param.name} of {pred.name}", pred)

    def _name_exists(self, name: Name, kind: ArgKind, where: str,
                     pred: Predicate | None = None) -> None:
        kinds = self.names.kinds_of(name.text)
        wanted = _KIND_WORDS[kind]
        if not kinds:
            guess = closest(name.text, self.names.names_of_kind(kind))
            self.add("unknown-name", f"unknown name '{name.text}' ({where} must be {wanted})",
                     name.span, f"did you mean '{guess}'?" if guess
                     else f"use one of: {', '.join(self.names.names_of_kind(kind)) or 'none'}")
            return
        if kind not in kinds:
            options = self.names.names_of_kind(kind)
            self.add("wrong-kind", f"'{name.text}' is {_describe(kinds)}, but {where} must be "
                     f"{wanted}", name.span,
                     f"use one of: {', '.join(options)}" if options
                     else "this scene has no such name; choose another predicate")
            return
        if kind is ArgKind.ARTICULATED and pred is not None:
            owner = self.names.articulation_of(name.text)
            assert owner is not None
            art = ARTICULATIONS[self.names.fixtures[owner]]
            if pred.name not in art.predicates:
                verbs = "opened and closed" if art.mode == "open_close" else "turned on and off"
                self.add("wrong-kind", f"{owner} ({art.category}) is {verbs}"
                         f", so ({pred.name} {name.text}) can never hold", name.span,
                         f"use ({art.predicates[0]} {name.text}) or ({art.predicates[1]} "
                         f"{name.text})")

    # --- contradictions ---------------------------------------------------------------

    def _contradictions(self, literals: list[Formula], section: str) -> None:
        by_key: dict[tuple[str, str], list[tuple[float, Atom]]] = {}
        positives: dict[str, Atom] = {}
        for lit in literals:
            if isinstance(lit, Atom):
                positives[format_formula(lit)] = lit
                joint = _joint_literal(lit)
                if joint is not None:
                    by_key.setdefault(joint[0], []).append((joint[1], lit))
        for lit in literals:
            if isinstance(lit, Not) and format_formula(lit.child) in positives:
                self.add("contradiction", f"{section} requires both {format_formula(lit.child)} "
                         f"and {format_formula(lit)}", lit.span, "remove one of the two")
        for (_family, target), entries in by_key.items():
            actives = [(f, a) for f, a in entries if a.predicate in ("Open", "TurnOn")]
            rests = [(f, a) for f, a in entries if a.predicate in ("Close", "TurnOff")]
            for f_active, a_active in actives:
                for f_rest, a_rest in rests:
                    if f_active + f_rest >= 1.0:
                        self.add("contradiction", f"{section} requires both "
                                 f"{format_formula(a_active)} and {format_formula(a_rest)}: the "
                                 f"same joint of {target} cannot be both", a_rest.span,
                                 "keep one, or use fractions that sum to less than 1 for a "
                                 "partly open joint")


def _joint_literal(atom: Atom) -> tuple[tuple[str, str], float] | None:
    """((family, target), fraction) for Open/Close/TurnOn/TurnOff atoms with a name argument."""
    families = {"Open": "open", "Close": "open", "TurnOn": "on", "TurnOff": "on"}
    if atom.predicate not in families or not atom.args or not isinstance(atom.args[0], Name):
        return None
    fraction = 1.0
    if len(atom.args) > 1:
        if not isinstance(atom.args[1], Number):
            return None
        fraction = atom.args[1].value
    return (families[atom.predicate], atom.args[0].text), fraction


def _bind(pred: Predicate, args: tuple[Arg, ...]) -> list[tuple[Param, Arg]] | None:
    """Match arguments to parameters (optional ones may be skipped), or None if they don't fit.

    Arguments are matched by class: numbers and `?slots` fill NUMBER parameters, effector names
    fill EFFECTOR ones, other names fill the rest. Greedy left to right is unambiguous because
    no two adjacent optional parameters accept the same class.
    """
    bound: list[tuple[Param, Arg]] = []
    i = 0
    for param in pred.params:
        if i < len(args) and _fits(param, args[i]):
            bound.append((param, args[i]))
            i += 1
        elif not param.optional:
            return None
    return bound if i == len(args) else None


bind_arguments = _bind  # public: the simulator's predicate compiler binds atoms the same way


def _fits(param: Param, arg: Arg) -> bool:
    if param.kind is ArgKind.NUMBER:
        return isinstance(arg, (Number, Variable))
    if not isinstance(arg, Name):
        return False
    if param.kind is ArgKind.EFFECTOR:
        return arg.text in EFFECTOR_NAMES
    return True


def _describe(kinds: set[ArgKind]) -> str:
    if ArgKind.MOVABLE in kinds:
        return "a movable object"
    if ArgKind.ARTICULATED in kinds and ArgKind.ENTITY in kinds:
        return "an articulated fixture"
    if ArgKind.ENTITY in kinds:
        return "a fixture"
    if ArgKind.REGION in kinds:
        return "a region"
    return "a site"


def _realizable() -> list[Predicate]:
    return [p for p in PREDICATES if p.init_realizable]
