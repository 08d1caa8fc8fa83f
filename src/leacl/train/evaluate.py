"""Chained evaluation: run the target task with the trained policy, switching subtasks.

Episodes start from LIBERO's own initial states of the target task (in file order); beyond the
file's states, from a file state with seeded noise on the arm joints (±0.02 rad), so every
episode is a distinct, reproducible start. The policy is conditioned on subtask 1 at its target
parameters; the step subtask k's goal holds it switches to k+1; an episode succeeds when the
target's LIBERO goal holds within the total horizon (the plan's summed subtask horizons).
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass
from pathlib import Path
from collections.abc import Callable
from typing import Any

import numpy as np
from stable_baselines3 import PPO

from leacl.fileio import atomic_write_text
from leacl.plan import instantiate
from leacl.train.stages import GoalEncoder, stages_for
from leacl.train.trainer import load_run

ARM_NOISE = 0.02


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
    from leacl.train.checkpoint import latest_checkpoint

    ckpt = latest_checkpoint(run_dir)
    if ckpt is None:
        raise FileNotFoundError(f"{run_dir} has no final model and no checkpoint")
    return ckpt / "model.zip"


def evaluate_run(run_dir: str | Path, episodes: int, *, seed: int = 0, video: int = 0,
                 write: bool = True) -> EvalResult:
    """Evaluate a run directory's policy on chained episodes of its target task."""
    from leacl.sim import state
    from leacl.sim.env import LiberoEnv
    from leacl.sim.instances import InstanceApplier

    run_dir = Path(run_dir)
    config, plan = load_run(run_dir)
    stages = stages_for(plan, config.method)
    encoder = GoalEncoder(stages)
    model = PPO.load(find_model(run_dir), device="cpu")
    horizon = plan.total_horizon
    env = LiberoEnv(str(plan.bddl_path), horizon=horizon, goal_dim=encoder.dim,
                    render_mode="rgb_array" if video else None)
    applier = InstanceApplier(env.scene)
    assert plan.problem.goal is not None
    target = applier.compiled(plan.problem.goal)
    env.set_goal_fn(lambda scene: target(scene.data))
    goals = [applier.compiled(instantiate(s.subtask).goal) for s in stages]
    codes = [encoder.encode(k, s.subtask.target_params) for k, s in enumerate(stages)]
    init_states = env.init_states if env.init_states is not None else [env.get_sim_state()]
    rng = np.random.default_rng(seed)
    successes, steps_total = 0, 0
    reached = np.zeros(len(stages), dtype=np.int64)
    frames_dir = run_dir / "videos"

    def policy(observation: np.ndarray) -> np.ndarray:
        return model.predict(observation, deterministic=True)[0]

    for e in range(episodes):
        obs, _ = env.reset(seed=seed + e, options={"sim_state": init_states[e % len(init_states)],
                                                   "goal_encoding": codes[0]})
        if e >= len(init_states):
            arm = env.scene.data.qpos[env.scene.index.arm_qpos_adr].copy()
            state.set_robot_joints(env.scene, arm + rng.uniform(-ARM_NOISE, ARM_NOISE, arm.shape))
            state.commit(env.scene)
            obs = env._observe()
        episode = chained_episode(env, policy, obs, goals, codes, horizon, record=e < video)
        reached[: episode.reached] += 1
        success, t, frames = episode.success, episode.steps, episode.frames
        successes += success
        steps_total += t
        if frames:
            _write_video(frames_dir / f"episode_{e:03d}.mp4", frames)
    env.close()
    result = EvalResult(episodes, successes, successes / episodes,
                        wilson_interval(successes, episodes), [s.name for s in stages],
                        (reached / episodes).tolist(), steps_total / episodes, seed, str(run_dir))
    if write:
        atomic_write_text(run_dir / f"eval_seed{seed}_n{episodes}.json",
                          json.dumps(result.as_dict(), indent=2))
    return result


@dataclass
class ChainedEpisode:
    success: bool
    steps: int
    reached: int  # subtasks whose goal was reached, in order
    switch_steps: list[int]  # env step after which each reached subtask's goal held
    frames: list[np.ndarray]


def chained_episode(env: Any, policy: Callable[[np.ndarray], np.ndarray], obs: np.ndarray,
                    goals: list[Callable[[Any], bool]], codes: list[np.ndarray], horizon: int,
                    *, record: bool = False) -> ChainedEpisode:
    """Run one episode conditioned on subtask k, moving to k+1 the step k's goal holds.

    `env` is a `LiberoEnv` whose goal test is the target's goal (so `terminated` = success);
    `goals[k]` tests subtask k's goal on `env.scene.data`; `codes[k]` is its goal encoding.
    Several subtasks may complete on the same step (each goal is checked in turn).
    """
    k, frames, switches, t = 0, [], [], 0
    for t in range(1, horizon + 1):
        obs, _, terminated, truncated, _ = env.step(policy(obs))
        if record:
            frames.append(env.render())
        while k < len(goals) and goals[k](env.scene.data):
            switches.append(t)
            k += 1
            if k < len(goals):
                env.set_goal_encoding(codes[k])
                obs[env.layout["goal"]] = codes[k]
        if terminated or truncated:
            return ChainedEpisode(bool(terminated), t, k, switches, frames)
    return ChainedEpisode(False, t, k, switches, frames)


def _write_video(path: Path, frames: list[np.ndarray]) -> None:
    import imageio.v2 as imageio

    path.parent.mkdir(parents=True, exist_ok=True)
    imageio.mimwrite(path, frames, fps=20, macro_block_size=1)
