"""Can a top-down hand put an object into a fixture under a roof (task 5: the mug into the
microwave)? A scripted controller on held-object starts built by the samplers.

From each of ``--episodes`` of LIBERO's initial states (seeded) the samplers build ``--grasp``
(the object in a closed pinch), then the controller, in the plan's control mode:

1. lifts the object so that its origin is ``--clearance`` m above the region box's floor (its
   lower z bound plus LIBERO's 1 cm, the fixture's floor);
2. turns the hand about the vertical until the object lies ahead of the hand, in the
   direction from the object's start to the region's centre ("inward");
3. carries it, at that height, until the hand is ``--stop`` m short of the region box's near
   face (the hand stays out from under the fixture's roof) with the object's origin
   ``--lateral`` m beside the region's centre across the inward direction;
4. with ``--push`` off (strategy "held"): keeps pushing inward while holding until the goal
   holds or the horizon ends; with ``--push`` on (strategy "set down and push"): lowers the
   object onto the floor, opens the fingers, backs the hand out of the grasp, closes the
   fingers and pushes the object's near side inward until its origin is 1 cm past the region's
   near face (or the hand 2 cm past where it stopped), then retracts.

Success is the plan's `In` literal (the object's origin inside the region box); "let go" also
asks the gripper to be out of the region and not touching the object (`PlaceIn` +
`GripperOut`).

    PYTHONPATH=src python3 benchmarks/scripted_insert.py mug \\
        --grasp "(Grasp white_yellow_mug_1_handle_region)" --push --episodes 12
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
from result_line import report  # benchmarks/result_line.py

from leacl.plan import load_plan, resolve_plan
from leacl.plan.plan import Plan
from leacl.sim.env import LiberoEnv
from leacl.sim.predicates import compile_formula
from leacl.sim.samplers import ConstructionError
from leacl.sim.samplers.sampler import InitSampler
from leacl.sim.scene import BENCHMARK_SCENES
from leacl.spec import SpecError, parse_formula
from leacl.spec.instance import Instance
from leacl.spec.model import Name, atoms

FLOOR_MARGIN = 0.01
"""LIBERO's `In` lowers the region box's floor by 1 cm; the fixture's floor is that far up."""


def in_literal(plan: Plan) -> tuple[str, str]:
    """(object, region) of the first `In` literal among the plan's subtask goals."""
    for subtask in plan.subtasks:
        for atom in atoms(subtask.goal):
            if atom.predicate == "In":
                obj, region = (str(getattr(a, "text", a)) for a in atom.args[:2])
                return obj, region
    raise SystemExit("error: no subtask goal of this plan has an (In x region) literal")


class Inserter:
    """The scripted controller of one episode (phases as in the module docstring)."""

    def __init__(self, env: LiberoEnv, sampler: InitSampler, obj: str, region: str,
                 args: argparse.Namespace) -> None:
        self.env, self.args = env, args
        self.obj = sampler.resolver.place(Name(obj)).box
        box = sampler.resolver.place(Name(region)).box
        data = env.scene.data
        low, high = box.aabb(data)
        self.centre = box.position(data).copy()
        start = self.obj.position(data)
        inward = self.centre[:2] - start[:2]
        self.inward = inward / np.linalg.norm(inward)
        self.across = np.array([self.inward[1], -self.inward[0]])
        corners = np.array([[x, y] for x in (low[0], high[0]) for y in (low[1], high[1])])
        self.near_face = float(np.min(corners @ self.inward))
        self.height = low[2] + FLOOR_MARGIN + args.clearance
        self.phase, self.since = "lift", 0

    def action(self, step: int) -> np.ndarray:
        d, args = self.env.scene.data, self.args
        p = self.obj.position(d)
        eef = d.site_xpos[self.env.scene.index.eef_site_id]
        act = np.zeros(self.env.action_space.shape, dtype=np.float32)
        act[-1] = 1.0
        hold_height = float(np.clip((self.height - p[2]) / 0.05, -1.0, 1.0))
        ahead = p[:2] - eef[:2]
        turn = float(np.arctan2(ahead @ self.across, ahead @ self.inward))

        def go(phase: str) -> None:
            self.phase, self.since = phase, step

        if self.phase == "lift":
            act[2] = hold_height
            if p[2] > self.height - 0.005:
                go("turn")
        elif self.phase == "turn":
            act[2], act[3] = hold_height, np.clip(turn / 0.3, -1.0, 1.0)
            if abs(turn) < np.radians(6):
                go("carry")
        elif self.phase in ("carry", "hold_push"):
            hand_to = (0.05 if self.phase == "hold_push"
                       else self.near_face - args.stop - eef[:2] @ self.inward)
            side = args.lateral - (p[:2] - self.centre[:2]) @ self.across
            move = hand_to * self.inward + side * self.across
            act[:2] = np.clip(move / 0.04, -1.0, 1.0)
            act[2], act[3] = hold_height, np.clip(turn / 0.3, -1.0, 1.0)
            if self.phase == "carry" and np.linalg.norm(move) < 0.006:
                go("lower" if args.push else "hold_push")
        elif self.phase == "lower":
            act[2] = -0.3
            if p[2] < self.height - 0.012 or step - self.since > 15:
                go("open")
        elif self.phase == "open":
            act[-1] = -1.0
            if step - self.since > 8:
                go("back")
        elif self.phase == "back":  # out of the grasp, away from the fixture
            act[-1] = -1.0
            act[:2] = -0.5 * self.inward
            if (p[:2] - eef[:2]) @ self.inward > args.back:
                go("close")
        elif self.phase == "close":
            act[2] = np.clip((p[2] + args.push_height - eef[2]) / 0.03, -1.0, 1.0)
            if step - self.since > 8:
                go("push")
        elif self.phase == "push":
            act[:2] = 0.4 * self.inward
            act[2] = np.clip((p[2] + args.push_height - eef[2]) / 0.03, -1.0, 1.0)
            pushed_in = p[:2] @ self.inward > self.near_face + 0.01
            if pushed_in or eef[:2] @ self.inward > self.near_face - args.stop + 0.02:
                go("retract")
        elif self.phase == "retract":
            act[:2], act[2] = -0.6 * self.inward, 0.3
        return act


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("plan", help="a built-in plan's task (mug) or a plan file")
    parser.add_argument("--grasp", required=True, help="the held start, e.g. a Grasp literal")
    parser.add_argument("--push", action="store_true", help="set down, let go, push (else hold)")
    parser.add_argument("--episodes", type=int, default=12)
    parser.add_argument("--horizon", type=int, default=300)
    parser.add_argument("--clearance", type=float, default=0.018,
                        help="object origin above the fixture's floor while carried (m)")
    parser.add_argument("--stop", type=float, default=0.062,
                        help="the hand stops this far (m) short of the region's near face")
    parser.add_argument("--lateral", type=float, default=-0.037,
                        help="object origin's offset (m) across the inward direction")
    parser.add_argument("--back", type=float, default=0.098,
                        help="after letting go the hand backs out to this distance (m) "
                             "behind the object's origin")
    parser.add_argument("--push-height", type=float, default=0.05,
                        help="the fingertips push this high (m) above the object's origin")
    parser.add_argument("--out", type=Path, default=None, help="append the result here (.md)")
    args = parser.parse_args()
    try:
        plan = load_plan(resolve_plan(BENCHMARK_SCENES.get(args.plan, args.plan)))
    except (FileNotFoundError, ValueError) as exc:
        sys.exit(f"error: {args.plan}: {exc}")
    literal, diagnostics = parse_formula(args.grasp)
    if literal is None:
        sys.exit(f"error: --grasp {args.grasp!r}: {SpecError(diagnostics)}")
    obj, region = in_literal(plan)
    env = LiberoEnv(plan.spec.target.bddl, control=plan.control, grasp_rule=plan.grasp_rule)
    sampler = InitSampler(env.scene)

    def test(text: str):
        return compile_formula(parse_formula(text)[0], env.scene.model, sampler.problem,
                               resolver=sampler.resolver)

    inside = test(f"(In {obj} {region})")
    let_go = test(f"(And (PlaceIn {obj} {region}) (GripperOut {region}))")
    built = put_in = released = 0
    for i in range(args.episodes):
        try:
            env.reset(seed=i, options={"sim_state": env.init_states[i % len(env.init_states)],
                                       "instance": Instance(goal=literal, init=(literal,))})
        except ConstructionError:
            continue
        except SpecError as exc:  # a name the scene does not have
            sys.exit(f"error: --grasp {args.grasp!r}: {exc}")
        built += 1
        controller = Inserter(env, sampler, obj, region, args)
        for step in range(args.horizon):
            env.step(controller.action(step))
            if controller.phase == "retract" and let_go(env.scene.data):
                break
        put_in += bool(inside(env.scene.data))
        released += bool(let_go(env.scene.data))
    env.close()
    strategy = "set down and push" if args.push else "held"
    report(f"- {plan.spec.target.bddl}, {args.grasp}, strategy {strategy}: built {built} of "
           f"{args.episodes} starts; (In {obj} {region}) at the end in {put_in}, let go with "
           f"the hand out in {released} (grasp rule {plan.grasp_rule}, control "
           f"{plan.control})", args.out, "benchmarks/scripted_insert.py")


if __name__ == "__main__":
    main()
