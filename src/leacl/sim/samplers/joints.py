"""Open / Close / TurnOn / TurnOff: the mapped joints get a value where the literal holds."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import mujoco
import numpy as np

from leacl.sim.geometry import body_geoms, subtree_bodies
from leacl.sim.predicates import CompiledFormula
from leacl.sim.samplers.base import ConstructionError, _Constructor
from leacl.spec.model import Name

if TYPE_CHECKING:
    from leacl.sim.samplers.sampler import InitSampler


_PENETRATION = 0.005
"""A joint write may leave at most this much interpenetration (m) between moved and other parts."""


# --- Open / Close / TurnOn / TurnOff --------------------------------------------------------


@dataclass(frozen=True)
class _JointInterval:
    """Where one joint may be put: [low, high], inside its range; the strict end of a LIBERO
    threshold is excluded by re-checking the predicate after the draw."""

    qpos_adr: int
    dof_adr: int
    low: float
    high: float


class _JointConstructor(_Constructor):
    """Draws the mapped joint(s) uniformly from the satisfying interval (LIBERO+ semantics).

    Open(x, f) / TurnOn(x, f) need *some* joint strictly past ``f·active + (1−f)·rest`` (inner
    edges of LIBERO's open/close ranges) toward the active side: one mapped joint, chosen at
    random, is drawn there. Close(x, f) = not Open(x, 1−f) needs *every* joint on the rest side
    of ``(1−f)·active + f·rest``; the one-argument stock forms use LIBERO's own thresholds. The
    mapping is the goal predicates' (`NameResolver.joints`, LIBERO's site→joint mapping).
    """

    def __init__(self, sampler: InitSampler, family: str, text: str, test: CompiledFormula,
                 name: str, fraction: float | None):
        super().__init__(family, text, test)
        self._sampler = sampler
        model = sampler.scene.model
        rule = sampler.resolver.joints(Name(name))
        owner = sampler.names.articulation_of(name)
        assert owner is not None  # compile_formula validated an ARTICULATED argument
        if rule.joint_ids.size == 0:
            raise ConstructionError(text, f"LIBERO maps '{name}' to no joint, so nothing can "
                                    f"make it hold; name the fixture '{owner}' or a region that "
                                    "carries a joint")
        self._any = family in ("Open", "TurnOn")
        threshold = rule.threshold(self._any, fraction)
        # Which side of the threshold satisfies the literal: active side for Open/TurnOn.
        low_side = rule.decreasing if self._any else not rule.decreasing
        self._intervals: list[_JointInterval] = []
        for joint in rule.joint_ids:
            lo, hi = (float(v) for v in model.jnt_range[joint])
            low, high = (lo, min(hi, threshold)) if low_side else (max(lo, threshold), hi)
            if low >= high:
                joint_name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, int(joint))
                raise ConstructionError(text, f"threshold {threshold:g} of joint '{joint_name}' "
                                        f"is outside its range [{lo:g}, {hi:g}]")
            self._intervals.append(_JointInterval(int(model.jnt_qposadr[joint]),
                                                  int(model.jnt_dofadr[joint]), low, high))
        moved = np.zeros(model.nbody, dtype=bool)
        for joint in rule.joint_ids:
            moved |= subtree_bodies(model, int(model.jnt_bodyid[joint]))
        self._moved_geoms = body_geoms(model, moved)
        owner_body = sampler.resolver.entity_body(Name(owner))
        self._owner_geoms = body_geoms(model, subtree_bodies(model, owner_body))

    def construct(self, rng: np.random.Generator, max_attempts: int) -> None:
        m, d = self._sampler.scene.model, self._sampler.scene.data
        for _ in range(max_attempts):
            chosen = ([self._intervals[int(rng.integers(len(self._intervals)))]] if self._any
                      else self._intervals)
            saved = [d.qpos[j.qpos_adr] for j in chosen]
            for j in chosen:
                d.qpos[j.qpos_adr] = rng.uniform(j.low, j.high)
                d.qvel[j.dof_adr] = 0.0
            mujoco.mj_forward(m, d)
            if self.holds(d) and not self._penetrates(d):
                return
            for j, q in zip(chosen, saved, strict=False):
                d.qpos[j.qpos_adr] = q
        mujoco.mj_forward(m, d)
        raise ConstructionError(self.text, "no sampled joint value kept the moved part out of "
                                f"other bodies (overlap > {_PENETRATION * 1000:g} mm) while "
                                "satisfying the literal", max_attempts)

    def _penetrates(self, d: mujoco.MjData) -> bool:
        """A moved part (drawer, door, knob) sunk into something that is not its own fixture."""
        n = d.ncon
        if n == 0:
            return False
        pairs, dist = d.contact.geom[:n], d.contact.dist[:n]
        a, b = pairs[:, 0], pairs[:, 1]
        moved, own = self._moved_geoms, self._owner_geoms
        hit = (moved[a] & ~own[b]) | (moved[b] & ~own[a])
        return bool(np.any(hit & (dist < -_PENETRATION)))


