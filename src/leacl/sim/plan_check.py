"""The simulator check of a plan: every subtask's start can be built, its goal is not already
met there, and a short random rollout from it stays stable.

Each subtask is checked at the easy end of its ladder and at its target, from LIBERO's own
initial states (the fallback start of a ``start: previous`` subtask whose predecessor has no
end state yet; docs/plans.md, "Held-object starts"). Findings are one line each, naming the
subtask and the rung, so a model can be told by reflection and a person can fix the file.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from leacl.plan.plan import Plan, Subtask, instantiate
from leacl.sim.env import LiberoEnv
from leacl.sim.samplers import ConstructionError
from leacl.spec.instance import Instance

SEEDS = (0, 1, 2)
"""Initial states each rung is built on."""
ROLLOUT_STEPS = 20
"""Random control steps (1 s) a built start must survive without MuJoCo warnings or NaN."""


class PlanChecker:
    """Checks subtasks of plans for one scene; holds one env per grasp rule and control mode
    it was asked for (build cost ~1 s each), ``close()`` it. A subtask is checked under its
    plan's settings (`Plan.grasp_rule`, `Plan.control`), an instance under the ones given."""

    def __init__(self, bddl: str, *, seeds: Sequence[int] = SEEDS,
                 rollout_steps: int = ROLLOUT_STEPS):
        self.bddl = bddl
        self.seeds = tuple(seeds)
        self.rollout_steps = rollout_steps
        self._envs: dict[tuple[str, str], LiberoEnv] = {}

    def env(self, grasp_rule: str = "contact", control: str = "pose") -> LiberoEnv:
        """The scene's env under these settings (built on first use)."""
        key = (grasp_rule, control)
        if key not in self._envs:
            self._envs[key] = LiberoEnv(self.bddl, horizon=self.rollout_steps + 1,
                                        grasp_rule=grasp_rule, control=control)
        return self._envs[key]

    def close(self) -> None:
        for env in self._envs.values():
            env.close()
        self._envs.clear()

    def __enter__(self) -> PlanChecker:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def check_plan(self, plan: Plan) -> list[str]:
        """Findings for every subtask of ``plan`` (empty: it passes)."""
        return [finding for sub in plan.subtasks for finding in self.check_subtask(sub, plan)]

    def check_subtask(self, sub: Subtask, plan: Plan) -> list[str]:
        """Findings for ``sub``, a subtask of ``plan``, at both ends of its ladder."""
        ladder = sub.spec.ladder
        rungs = {"easy end": dict(ladder[0]), "target": dict(ladder[-1])} if ladder else {
            "target": {}}
        findings: list[str] = []
        for label, values in rungs.items():
            where = f"subtask '{sub.name}' at its {label}" + (f" {values}" if values else "")
            found = self.check_instance(instantiate(sub, values),
                                        goal_may_hold=label != "target" or not sub.spec.params,
                                        grasp_rule=plan.grasp_rule, control=plan.control)
            findings += [f"{where}: {f}" for f in found]
        return findings

    def check_instance(self, instance: Instance, *, goal_may_hold: bool = False,
                       grasp_rule: str = "contact", control: str = "pose") -> list[str]:
        """Findings for one instance: an unbuildable start (the sampler's reason), a goal that
        already holds at every start (unless ``goal_may_hold``: a subtask without parameters
        is judged by its chained start alone, which LIBERO's initial states cannot show), an
        unstable rollout."""
        env = self.env(grasp_rule, control)
        findings: list[str] = []
        holds = []
        rng = np.random.default_rng(0)
        for seed in self.seeds:
            try:
                _, info = env.reset(seed=seed, options={"instance": instance})
            except ConstructionError as err:
                return [f"its start cannot be built: {err}"]
            holds.append(bool(info["is_success"]))
            for _ in range(self.rollout_steps):
                _, _, terminated, truncated, step_info = env.step(
                    rng.uniform(-1.0, 1.0, env.action_space.shape).astype(np.float32))
                if step_info.get("sim_unstable"):
                    findings.append(f"the simulation became unstable within "
                                    f"{self.rollout_steps} random steps (initial state {seed})")
                    break
                if terminated or truncated:
                    break
        if holds and all(holds) and not goal_may_hold:
            findings.append("its goal already holds at the start, so the subtask teaches "
                            "nothing; tighten the goal or change the start")
        return findings
