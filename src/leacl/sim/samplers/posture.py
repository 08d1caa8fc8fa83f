"""Reset / GripperOut: the arm goes to its rest posture."""

from __future__ import annotations

from typing import TYPE_CHECKING

import mujoco
import numpy as np

from leacl.sim import state
from leacl.sim.predicates import CompiledFormula
from leacl.sim.samplers.base import ConstructionError, _Constructor

if TYPE_CHECKING:
    from leacl.sim.samplers.sampler import InitSampler


# --- Reset / GripperOut -----------------------------------------------------------------------


class _RestPostureConstructor(_Constructor):
    """Reset (arm at its rest ``init_qpos``) and GripperOut (eef not in a box): both are made
    true by putting the arm at rest, fingers untouched."""

    def __init__(self, sampler: InitSampler, family: str, text: str, test: CompiledFormula):
        super().__init__(family, text, test)
        self._sampler = sampler

    def construct(self, rng: np.random.Generator, max_attempts: int) -> None:
        scene = self._sampler.scene
        gripper = scene.data.qpos[scene.index.gripper_qpos_adr].copy()
        state.set_robot_joints(scene, scene.index.arm_init_qpos, gripper)
        mujoco.mj_forward(scene.model, scene.data)
        if not self.holds(scene.data):
            raise ConstructionError(self.text, "it does not hold with the arm at its rest "
                                    "posture either", 1)


