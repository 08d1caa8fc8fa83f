"""Open / Close / TurnOn / TurnOff: the mapped joints get a value where the literal holds."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import mujoco
import numpy as np

from leacl.sim.geometry import body_geoms, subtree_bodies
from leacl.sim.predicates import CompiledFormula
from leacl.sim.samplers.base import ConstructionError, _Constructor
from leacl.spec.vocabulary import ARTICULATIONS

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
    mapping is LIBERO's: a fixture's joints, or a region's ``SiteObject.joints``.
    """

    def __init__(self, sampler: InitSampler, family: str, text: str, test: CompiledFormula,
                 name: str, fraction: float | None):
        super().__init__(family, text, test)
        self._sampler = sampler
        scene = sampler.scene
        model, index = scene.model, scene.index
        owner = sampler.names.articulation_of(name)
        assert owner is not None  # compile_formula validated an ARTICULATED argument
        if name == owner:
            joints = list(index.fixtures[owner].articulations)
        else:
            joints = list(getattr(scene.problem.object_sites_dict[name], "joints", None) or [])
        if not joints:
            raise ConstructionError(text, f"LIBERO maps '{name}' to no joint, so nothing can "
                                    f"make it hold; name the fixture '{owner}' or a region that "
                                    "carries a joint")
        art = ARTICULATIONS[sampler.names.fixtures[owner]]
        decreasing = max(art.active_range) <= min(art.rest_range)
        active_inner = max(art.active_range) if decreasing else min(art.active_range)
        rest_inner = min(art.rest_range) if decreasing else max(art.rest_range)
        self._any = family in ("Open", "TurnOn")
        if fraction is None:
            threshold = active_inner if self._any else rest_inner
        elif self._any:
            threshold = fraction * active_inner + (1.0 - fraction) * rest_inner
        else:
            threshold = (1.0 - fraction) * active_inner + fraction * rest_inner
        # Which side of the threshold satisfies the literal: active side for Open/TurnOn.
        low_side = decreasing if self._any else not decreasing
        self._intervals: list[_JointInterval] = []
        for joint in joints:
            ref = index.articulations[joint]
            lo, hi = ref.range
            low, high = (lo, min(hi, threshold)) if low_side else (max(lo, threshold), hi)
            if low >= high:
                raise ConstructionError(text, f"threshold {threshold:g} of joint '{joint}' is "
                                        f"outside its range [{lo:g}, {hi:g}]")
            self._intervals.append(_JointInterval(ref.qpos_adr, ref.dof_adr, low, high))
        moved = np.zeros(model.nbody, dtype=bool)
        for joint in joints:
            joint_body = int(model.jnt_bodyid[index.articulations[joint].joint_id])
            moved |= subtree_bodies(model, joint_body)
        self._moved_geoms = body_geoms(model, moved)
        self._owner_geoms = body_geoms(model, subtree_bodies(model, index.fixtures[owner].body_id))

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


