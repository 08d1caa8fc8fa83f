"""Constructive initial-state samplers: make a subtask's init literals true by writing state.

A curriculum instance (:class:`leacl.spec.instance.Instance`) starts from a base state (LIBERO's
own initial state or the end state of the previous subtask) and asks for literals such as
``(Open wooden_cabinet_1_bottom_region 0.5)`` or ``(Reach robot0_gripper <handle> 0.1)`` to hold.
Rolling a policy out until they happen would be slow and would bias the start distribution, so
each literal family has a constructor that writes the state directly, drawing every random
choice from an injected ``np.random.Generator``:

* Open / Close / TurnOn / TurnOff: the mapped joint(s) get a value drawn uniformly from the
  interval where the literal holds (LIBERO+ thresholds from ``ARTICULATIONS``, joint range).
* Reach: a target point near the place, on the robot's side of it, then damped least-squares IK
  on the arm that keeps the hand's orientation; collisions and misses are rejected.
* On / In: the movable object is dropped a few millimetres above the surface found by ray casts
  inside the region / on the support, then settled with a few physics steps while everything
  else is held.
* Reset, GripperOut: the arm goes to its rest posture. True: nothing.

Every literal is checked with :func:`leacl.sim.predicates.compile_formula`, the same evaluator the
env uses for goals, so "constructed" means "the predicate holds". A literal that already holds is
left alone (the ``Instance`` contract), which keeps what a previous subtask achieved. The XML is
never reloaded; the state is finished with :func:`leacl.sim.state.commit` (``mj_forward`` plus a
controller resync), so no stale controller goal or gripper command survives.
"""

from leacl.sim.samplers.base import CONSTRUCTIBLE, ConstructionError
from leacl.sim.samplers.sampler import InitSampler, constructible_signatures, realize, sampler_for

__all__ = ["CONSTRUCTIBLE", "ConstructionError", "InitSampler", "constructible_signatures",
           "realize", "sampler_for"]
