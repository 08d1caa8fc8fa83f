"""Evaluate a run: chained episodes of its target task (`chain.py`), with a 95% CI and videos.

Episodes start from LIBERO's own initial states of the target task (in file order); beyond the
file's states, from a file state with seeded noise on the arm joints (±0.02 rad), so every
episode is a distinct, reproducible start. The policy is conditioned on subtask 1 at its target
parameters; the step subtask k's goal holds it switches to k+1; an episode succeeds when the
target's LIBERO goal holds within the total horizon (the plan's summed subtask horizons). A
subtask whose start condition stays lost hands back to an earlier one (the run's
`chain_recover_after`, overridable here; `chain.py`).
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from leacl.fileio import atomic_write_text
from leacl.plan import Plan
from leacl.sim.robot import ArmStops
from leacl.train.capacity import cpu_cores
from leacl.train.chain import ChainedEpisode, ChainedEvaluator, greedy_policy
from leacl.train.checkpoint import latest_checkpoint, load_run
from leacl.train.episode_pool import EpisodePool
from leacl.train.ppo import fast_distributions, load_ppo
from leacl.train.stages import GoalEncoder, Stage, stages_for
from leacl.train.subtask_policies import SubtaskPolicies, load_frozen


@dataclass
class EvalResult:
    episodes: int
    successes: int
    success_rate: float
    ci95: tuple[float, float]
    stage_names: list[str]
    stage_reach_rate: list[float]
    mean_steps: float
    seed: int
    run_dir: str
    recover_after: int = 0
    mean_recoveries: float = 0.0
    frozen_subtasks: list[str] = field(default_factory=list)
    """Subtasks that acted with their frozen copy (``freeze_subtasks``); the rest with the
    final policy."""

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


def wilson_interval(successes: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """95% Wilson score interval for a success rate (well behaved at 0% and 100%)."""
    if n == 0:
        return (0.0, 1.0)
    p = successes / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return (max(0.0, centre - half), min(1.0, centre + half))


def find_model(run_dir: Path) -> Path:
    final = run_dir / "final" / "model.zip"
    if final.is_file():
        return final
    ckpt = latest_checkpoint(run_dir)
    if ckpt is None:
        raise FileNotFoundError(f"{run_dir} has no final model and no checkpoint")
    return ckpt / "model.zip"


def record_file(folder: Path) -> Path | None:
    """The record of the model in ``folder`` (which subtasks it holds frozen copies of):
    ``summary.json`` in ``final/``, ``progress.json`` in a checkpoint; None without either."""
    return next((folder / name for name in ("summary.json", "progress.json")
                 if (folder / name).is_file()), None)


def load_run_policy(run_dir: Path, folder: Path | None = None,
                    stages: list[Stage] | None = None) -> SubtaskPolicies:
    """What acts for each subtask of the run in ``run_dir``: the model in ``folder`` (default:
    ``final/``, else the newest checkpoint) with the frozen subtask policies its record
    (``summary.json`` in ``final/``, else ``progress.json``) lists; FileNotFoundError when
    one of those is missing. ``stages``: the run's stages when the caller has them already
    (default: read from its config and plan)."""
    model_path = find_model(run_dir) if folder is None else folder / "model.zip"
    if stages is None:
        config, plan = load_run(run_dir)
        stages = stages_for(plan, config.method)
    live = load_ppo(model_path, None, "cpu").policy
    record_path = record_file(model_path.parent)
    record = json.loads(record_path.read_text()) if record_path is not None else {}
    return SubtaskPolicies.for_encoder(live, load_frozen(model_path.parent, live, record),
                                       GoalEncoder(stages))


def evaluate_run(run_dir: str | Path, episodes: int, *, seed: int = 0, video: int = 0,
                 write: bool = True, out: str | Path | None = None, force: bool = False,
                 workers: int | None = None, recover_after: int | None = None) -> EvalResult:
    """Evaluate a run directory's policy on chained episodes of its target task, in
    ``workers`` processes (default one per CPU core; the result does not depend on it).
    ``recover_after``: as `chained_episode` (None: the run's `chain_recover_after`).

    With ``write``, ``eval_seed<S>_n<N>.json`` (and ``videos/``) go to ``out`` (default: the run
    directory); an existing result there is replaced only with ``force``. Bad arguments and an
    occupied destination are refused before any episode runs."""
    run_dir = Path(run_dir)
    if episodes < 1:
        raise ValueError(f"episodes must be >= 1, got {episodes}")
    if recover_after is not None and recover_after < 0:
        raise ValueError(f"recover_after must be >= 0, got {recover_after}")
    if not 0 <= video <= episodes:
        raise ValueError(f"video must be between 0 and the number of episodes ({episodes}), "
                         f"got {video}")
    if not (run_dir / "config.yaml").is_file():
        raise FileNotFoundError(f"{run_dir} is not a run directory (no config.yaml); give a "
                                "directory `leacl train --out` wrote")
    dest = Path(out) if out is not None else run_dir
    target = dest / f"eval_seed{seed}_n{episodes}.json"
    if write and not force:
        taken = [p for p in (target, dest / "videos") if p.exists()
                 and (p == target or (video and any(p.iterdir())))]
        if taken:
            raise FileExistsError(f"{taken[0]} already exists; pass --out DIR to write "
                                  "elsewhere, or --force to replace it")
    config, plan = load_run(run_dir)
    stages = stages_for(plan, config.method)
    policy = load_run_policy(run_dir, stages=stages)
    recover = config.chain_recover_after if recover_after is None else recover_after
    successes, steps_total, recoveries = 0, 0, 0
    reached = np.zeros(len(stages), dtype=np.int64)
    for e, episode in enumerate(_episodes(policy, plan, stages, config.arm_stops, episodes,
                                          seed, video, workers, recover)):
        reached[: episode.reached] += 1
        successes += episode.success
        steps_total += episode.steps
        recoveries += episode.recoveries
        if episode.frames:
            _write_video(dest / "videos" / f"episode_{e:03d}.mp4", episode.frames)
    result = EvalResult(episodes, successes, successes / episodes,
                        wilson_interval(successes, episodes), [s.name for s in stages],
                        (reached / episodes).tolist(), steps_total / episodes, seed, str(run_dir),
                        recover, recoveries / episodes,
                        [stages[k].name for k in sorted(policy.frozen)])
    if write:
        atomic_write_text(target, json.dumps(result.as_dict(), indent=2))
    return result


def _episodes(policy: SubtaskPolicies, plan: Plan, stages: list[Stage], stops: ArmStops,
              n: int, seed: int, video: int, workers: int | None,
              recover_after: int) -> list[ChainedEpisode]:
    """The run's chained episodes (under its arm stops): in this process when recording
    video, else in a pool."""
    with fast_distributions():
        if video:
            evaluator = ChainedEvaluator(plan, stages, GoalEncoder(stages),
                                         stops=stops, render=True)
            try:
                return list(evaluator.episodes(greedy_policy(policy), n, seed, record=video,
                                               recover_after=recover_after))
            finally:
                evaluator.close()
        pool = EpisodePool(workers or cpu_cores())
        try:
            return pool.chained_episodes(policy, (plan, stages, GoalEncoder(stages),
                                                  stops), n,
                                         seed, recover_after=recover_after)
        finally:
            pool.close()


def _write_video(path: Path, frames: list[Any]) -> None:
    import imageio.v2 as imageio

    path.parent.mkdir(parents=True, exist_ok=True)
    imageio.mimwrite(path, frames, fps=20, macro_block_size=1)
