"""Apply a task `Instance` to a scene: construct its init literals, compile its goal.

This is what `reset(options={"instance": ...})` does after the base start state is restored.
Compiled goals are cached per formula (a curriculum revisits the same ladder rungs), so an
instance costs the samplers' time plus, on first sight of a goal, one compilation.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Callable

import numpy as np

from leacl.sim.predicates import CompiledFormula, compile_formula
from leacl.sim.samplers import sampler_for
from leacl.sim.scene import Scene
from leacl.sim.shaping import Potential, compile_potential
from leacl.spec.instance import Instance
from leacl.spec.model import Formula

GoalFn = Callable[[Scene], bool]

_CACHE_SIZE = 1024


class InstanceApplier:
    """Per-scene helper: `apply(instance, rng)` sets up the start and returns the goal test
    with the number of init literals it had to construct."""

    def __init__(self, scene: Scene):
        self.scene = scene
        sampler = sampler_for(scene)
        self.problem = sampler.problem
        self._resolver = sampler.resolver
        self._goals: OrderedDict[Formula, CompiledFormula] = OrderedDict()
        self._potentials: dict[Formula, Potential] = {}

    def compiled(self, goal: Formula) -> CompiledFormula:
        """The goal compiled against this scene (raises `SpecError` if it does not fit)."""
        found = self._goals.get(goal)
        if found is None:
            found = compile_formula(goal, self.scene.model, self.problem,
                                    resolver=self._resolver)
            self._goals[goal] = found
            if len(self._goals) > _CACHE_SIZE:
                self._goals.popitem(last=False)
        else:
            self._goals.move_to_end(goal)
        return found

    def potential(self, goal: Formula) -> Potential:
        """LEAGUE's shaping potential of ``goal`` on this scene (cached per formula)."""
        found = self._potentials.get(goal)
        if found is None:
            self.compiled(goal)  # validates the goal against the scene first
            found = compile_potential(goal, self.scene.model, self.problem, self._resolver)
            if len(self._potentials) >= _CACHE_SIZE:
                self._potentials.clear()
            self._potentials[goal] = found
        return found

    def goal_fn(self, goal: Formula) -> GoalFn:
        compiled = self.compiled(goal)
        return lambda scene: compiled(scene.data)

    def apply(self, instance: Instance, rng: np.random.Generator) -> tuple[GoalFn, int]:
        """Construct `instance.init` on the current state; return the goal test and how many
        init literals had to be constructed (0: the state already satisfied them all).

        The goal is compiled first so that a goal that does not fit the scene fails before any
        state is modified.
        """
        goal = self.goal_fn(instance.goal)
        built = sampler_for(self.scene).realize(instance.init, rng) if instance.init else 0
        return goal, built
