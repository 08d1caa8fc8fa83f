"""Which held starts slip: the grasp's geometry at the start against whether a still arm keeps it.

Takes a run's newest checkpoint and starts subtask ``--stage`` from the end states kept for the
subtask before it (or, with ``--constructed``, from its init literals built by the samplers),
then holds the arm still with the fingers closed for ``--steps`` policy steps, as
`stage_failures.py --still` does. For every start that holds the object its goal names first
(each finger pad on it, under the plan's grasp rule) it records, at the start: how far below the
object's top the pads touch it (median over the pad contacts), how far those contacts are from
the object's vertical axis, how many pad contacts there are, the fingers' opening and the
object's tilt from upright; and whether the hold was lost within the steps. Per feature: the
medians over the starts that kept the hold and over those that lost it. With ``--middle HALF``
also the kept and lost starts among those whose hand (the end effector's site) was within HALF m
of the object's vertical axis along both horizontal axes of the object's own frame (as a grasp
sees it while the object stands upright; the frame turns with the object, so a tilt after the
grasp does not move the hand out), and among the others. Shows whether a slip
is foretold by how the grasp sits (a shallow pinch, one off the object's middle) or comes
regardless.

    python3 benchmarks/grasp_slip.py runs/bench_bowl_v23/leacl-s0 --stage carry_bowl
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from typing import Any

import numpy as np
from result_line import report  # benchmarks/result_line.py
from run_dir import moved_object  # benchmarks/run_dir.py
from scripted_starts import add_arguments, scripted_starts  # benchmarks/scripted_starts.py

from leacl.sim.names import Place
from leacl.sim.predicates import grasped_test
from leacl.sim.samplers.sampler import InitSampler
from leacl.spec.model import Name

FEATURES = ("depth below top (m)", "off the axis (m)", "pad contacts", "finger opening (m)",
            "tilt (rad)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_arguments(parser, "held")
    parser.add_argument("--seed", type=int, default=0, help="draws the starts")
    parser.add_argument("--steps", type=int, default=None,
                        help="policy steps to hold still (default: the subtask's horizon)")
    parser.add_argument("--middle", type=float, default=None, metavar="HALF",
                        help="split the starts by whether the hand is within HALF m of the "
                             "object's axis (in the object's frame, along x and y)")
    args = parser.parse_args()
    if args.middle is not None and args.middle <= 0:
        sys.exit(f"error: --middle must be > 0 (m), got {args.middle}")
    starts = scripted_starts(args)
    scene_env = starts.scene_env
    still = np.zeros(scene_env.action_space.shape, dtype=np.float32)
    still[-1] = 1.0  # the gripper action closes at +1
    resolver = InitSampler(scene_env.scene).resolver
    obj = moved_object(starts.target.goal, scene_env.scene)
    if obj is None:
        sys.exit(f"error: the goal of {args.stage} names no object to hold")
    place = resolver.place(Name(obj))
    held = grasped_test(resolver, place)
    _, _, left, right = resolver.gripper()
    pads = left | right
    finger = resolver.finger_qpos_adr()
    eef = scene_env.scene.index.eef_site_id
    steps = args.steps or starts.stage.horizon
    rng = np.random.default_rng(args.seed)
    rows: list[tuple[list[float], bool, bool]] = []  # features, hand near the axis, lost
    unheld = 0
    for i in range(args.episodes):
        starts.reset(i, rng)
        data = scene_env.scene.data
        if not held(data):
            unheld += 1
            continue
        features = grasp_features(data, place, pads, finger)
        in_middle = args.middle is not None and near_axis(
            data, place.box.body, data.site_xpos[eef], args.middle)
        rows.append((features, in_middle, slipped(scene_env, still, held, steps)))
    kept = np.array([f for f, _, lost in rows if not lost])
    lost = np.array([f for f, _, lost in rows if lost])
    parts = "; ".join(
        f"{name}: kept {median(kept, j)}, lost {median(lost, j)}"
        for j, name in enumerate(FEATURES))
    report(f"- {args.run}, checkpoint {starts.checkpoint.name} ({starts.steps:,} env steps), "
           f"{args.stage} from {starts.description}, {args.episodes} starts ({unheld} not "
           f"holding {obj}), arm still {steps} steps: kept {len(kept)}, lost {len(lost)}; "
           f"medians {parts}{middle_split(args.middle, rows)}", args.out,
           "benchmarks/grasp_slip.py")


def grasp_features(data: Any, place: Place, pads: np.ndarray, finger: int) -> list[float]:
    """`FEATURES` of the hold in ``data``: the pads' contacts with ``place``'s geoms."""
    points = [data.contact[c].pos.copy() for c in range(data.ncon)
              if (pads[data.contact[c].geom1] and place.geoms[data.contact[c].geom2])
              or (pads[data.contact[c].geom2] and place.geoms[data.contact[c].geom1])]
    top = float(place.box.aabb(data)[1][2])
    axis = place.box.position(data)
    contact = np.array(points)
    depth = float(np.median(top - contact[:, 2]))
    off_axis = float(np.median(np.linalg.norm(contact[:, :2] - axis[:2], axis=1)))
    opening = float(data.qpos[finger] - data.qpos[finger + 1])
    upright = float(np.clip(data.xmat[place.box.body][8], -1.0, 1.0))
    return [depth, off_axis, float(len(points)), opening, float(np.arccos(upright))]


def slipped(scene_env: Any, still: np.ndarray, held: Callable[[Any], bool], steps: int
            ) -> bool:
    """Whether the hold is lost within ``steps`` still steps."""
    for _ in range(steps):
        scene_env.step(still)
        if not held(scene_env.scene.data):
            return True
    return False


def near_axis(data: Any, body: int, point: np.ndarray, half: float) -> bool:
    """Whether ``point`` is within ``half`` of ``body``'s vertical axis along both horizontal
    axes of the body's own frame."""
    local = data.xmat[body].reshape(3, 3).T @ (point - data.xpos[body])
    return bool(np.all(np.abs(local[:2]) <= half))


def middle_split(half: float | None, rows: list[tuple[list[float], bool, bool]]) -> str:
    """The kept and lost starts with the hand within ``half`` of the axis and beyond it."""
    if half is None:
        return ""
    return "; " + "; ".join(
        f"hand {where} {half} m of the axis: "
        f"kept {sum(not lost for _, near, lost in rows if near == inside)}, "
        f"lost {sum(lost for _, near, lost in rows if near == inside)}"
        for where, inside in (("within", True), ("beyond", False)))


def median(values: np.ndarray, j: int) -> str:
    return f"{np.median(values[:, j]):.3f}" if len(values) else "-"


if __name__ == "__main__":
    main()
