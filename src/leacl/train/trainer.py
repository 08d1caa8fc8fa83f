"""Train (or resume) a run: SB3 PPO through the curriculum's stages, with checkpoints.

One `model.learn` covers the whole budget; `CurriculumCallback` moves from stage to stage when
a stage is done (its teacher is at the target and held-out success at the target parameters
reaches the threshold) or its share of the budget is spent. Training stops early only when the
last stage is done *and* the chained task works: held-out chained episodes (all subtasks in
turn, as the final evaluation runs them) must reach the threshold too (why: docs/training.md,
"Subtask completion"). Run directory layout: docs/training.md, "The run directory".
"""

from __future__ import annotations

import json
import os
import time
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np
from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn
from stable_baselines3 import PPO
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv, VecMonitor

from leacl.fileio import atomic_write_text
from leacl.plan import Plan, dump_plan, load_plan, resolve_plan
from leacl.train.capacity import check_env_count, cpu_cores, envs_per_worker
from leacl.train.checkpoint import latest_checkpoint, read_checkpoint, save_checkpoint
from leacl.train.config import TrainConfig
from leacl.train.curriculum import Curriculum
from leacl.train.episode_env import EpisodeEnv
from leacl.train.episode_pool import EpisodePool
from leacl.train.ppo import fast_distributions, load_ppo, new_ppo
from leacl.train.stages import Stage, stages_for
from leacl.train.vec import CurriculumVecEnv


@dataclass
class RunResult:
    run_dir: Path
    steps: int
    wall_s: float
    stages: list[dict[str, Any]]


def make_episode_env(bddl: str, horizon: int, goal_dim: int,
                     render_mode: str | None = None) -> EpisodeEnv:
    """A `LiberoEnv` wrapped to run queued episodes (module-level so worker processes can
    unpickle the factory)."""
    from leacl.sim.env import LiberoEnv

    return EpisodeEnv(LiberoEnv(bddl, horizon=horizon, goal_dim=goal_dim,
                                render_mode=render_mode))


def make_vec_env(bddl: str, horizon: int, goal_dim: int, n_envs: int,
                 envs_per_worker: int = 1) -> VecEnv:
    factory = partial(make_episode_env, bddl, horizon, goal_dim)
    if n_envs == 1:
        return DummyVecEnv([factory])
    from leacl.sim.vec_env import LiberoVecEnv

    return LiberoVecEnv([factory] * n_envs, envs_per_worker=envs_per_worker)


def stage_success(model: BaseAlgorithm, pool: EpisodePool, env_args: tuple[str, int, int],
                  curriculum: Curriculum, k: int, episodes: int, seed: int) -> float:
    """Held-out success of stage `k` at its target parameters (deterministic policy, episode
    i reset with seed + i, in parallel); the successful end states join stage k's start-state
    buffer in episode order."""
    items = [(curriculum.episode_for(k, None), seed + i) for i in range(episodes)]
    results = pool.stage_episodes(model.policy, env_args, items)
    for success, end_state in results:
        if success and end_state is not None:
            curriculum.add_start_state(k, end_state)
    return sum(success for success, _ in results) / episodes


class CurriculumCallback(BaseCallback):
    """Stage switching, TensorBoard scalars, checkpoints and the progress bar."""

    def __init__(self, config: TrainConfig, run_dir: Path, curriculum: Curriculum,
                 cvenv: CurriculumVecEnv, env_args: tuple[str, int, int],
                 chain_args: tuple[Plan, list[Stage], Any], progress: Progress | None,
                 stage_start: int, history: list[dict[str, Any]]):
        super().__init__()
        self.config = config
        self.run_dir = run_dir
        self.curriculum = curriculum
        self.cvenv = cvenv
        self._env_args = env_args
        self._chain_args = chain_args
        self._pool = EpisodePool(config.eval_workers or cpu_cores())
        self.progress = progress
        self._task = progress.add_task("training", total=config.steps) if progress else None
        self.stage_start = stage_start
        self.history = history
        self._last_eval = -config.eval_every
        self._last_ckpt = 0
        self._stop = False
        self._t0 = time.perf_counter()
        self._steps0 = 0
        self._times = {"rollout": 0.0, "update": 0.0, "checks": 0.0}
        self._mark: tuple[str, float] | None = None

    def _lap(self, phase: str | None) -> None:
        """Charge the time since the last mark to the phase that was running, start ``phase``."""
        now = time.perf_counter()
        if self._mark is not None:
            self._times[self._mark[0]] += now - self._mark[1]
        self._mark = (phase, now) if phase is not None else None

    def _on_training_start(self) -> None:
        self._last_ckpt = self.num_timesteps
        self._steps0 = self.num_timesteps

    def _on_rollout_start(self) -> None:
        self._lap("rollout")  # the time since the last rollout ended was SB3's PPO update

    def _on_step(self) -> bool:
        if self.progress is not None and self._task is not None and self.n_calls % 64 == 0:
            self.progress.update(self._task, completed=self.num_timesteps,
                                 description=f"stage {self._stage_label()}")
        return not self._stop

    def _on_rollout_end(self) -> None:
        self._lap("checks")
        cur = self.curriculum
        for key, value in cur.metrics().items():
            self.logger.record(key, value)
        lengths = self.cvenv.episode_lengths[-100:]
        if lengths:
            self.logger.record("curriculum/episode_length", float(np.mean(lengths)))
        elapsed = time.perf_counter() - self._t0
        self.logger.record("time/env_steps_per_s", (self.num_timesteps - self._steps0) / elapsed)
        self.history.append({"steps": self.num_timesteps, "wall_s": elapsed, **cur.metrics()})
        if not cur.finished:
            self._maybe_advance()
        if cur.finished:
            self._stop = True
        self._lap("update")
        for phase, seconds in self._times.items():
            self.logger.record(f"time/{phase}_s", seconds)
            self.history[-1][f"time/{phase}_s"] = seconds
        if self.num_timesteps - self._last_ckpt >= self.config.checkpoint_every or self._stop:
            self.checkpoint()

    def _maybe_advance(self) -> None:
        cur, cfg = self.curriculum, self.config
        k = cur.stage
        in_stage = self.num_timesteps - self.stage_start
        stages_left = len(cur.stages) - k
        budget = (cfg.steps - self.stage_start) / stages_left
        if cur.target_reached() and self.num_timesteps - self._last_eval >= cfg.eval_every:
            self._last_eval = self.num_timesteps
            rate = stage_success(self.model, self._pool, self._env_args, cur, k,
                                 cfg.eval_episodes, cfg.seed + 10_000 + self.num_timesteps)
            self.logger.record(f"eval/{cur.current.name}_success", rate)
            if rate >= cfg.success_threshold and self._chain_works(stages_left):
                self._advance("mastered", rate)
                return
        if in_stage >= budget and stages_left > 1:
            self._advance("budget", None)

    def _chain_works(self, stages_left: int) -> bool:
        """Before the last of several stages ends training: held-out chained success (noisy
        starts, never the final evaluation's exact ones) must reach the threshold as well;
        otherwise the last stage keeps training, replays included, to its budget or a later
        check."""
        if stages_left > 1 or len(self.curriculum.stages) == 1:
            return True
        episodes = self._pool.chained_episodes(
            self.model.policy, self._chain_args, self.config.chain_episodes,
            self.config.seed + 20_000 + self.num_timesteps, exact_starts=False)
        rate = sum(e.success for e in episodes) / self.config.chain_episodes
        self.logger.record("eval/chained_success", rate)
        self.history[-1]["eval/chained_success"] = rate
        return rate >= self.config.success_threshold

    def _advance(self, reason: str, rate: float | None) -> None:
        self.curriculum.advance(reason, rate)
        self.stage_start = self.num_timesteps
        self._last_eval = -self.config.eval_every
        if not self.curriculum.finished:
            self.cvenv.requeue()

    def _stage_label(self) -> str:
        cur = self.curriculum
        return "done" if cur.finished else f"{cur.stage + 1}/{len(cur.stages)} {cur.current.name}"

    def progress_dict(self) -> dict[str, Any]:
        return {"steps": self.num_timesteps, "stage_start": self.stage_start,
                "stage": self.curriculum.stage, "finished": self.curriculum.finished,
                "records": [r.as_dict() for r in self.curriculum.records]}

    def checkpoint(self) -> None:
        save_checkpoint(self.run_dir, self.num_timesteps, self.model,
                        self.curriculum.state_dict(), self.curriculum.buffers_arrays(),
                        self.progress_dict())
        atomic_write_text(self.run_dir / "history.json", json.dumps(self.history))
        self._last_ckpt = self.num_timesteps

    def close(self) -> None:
        """Stop the held-out episode workers."""
        self._pool.close()


def train(config: TrainConfig, *, resume: bool = False, console: Console | None = None,
          show_progress: bool = True) -> RunResult:
    """Run `config` into `config.out`; with `resume`, continue from its latest checkpoint."""
    run_dir = Path(config.out)
    ckpt = latest_checkpoint(run_dir)
    if resume:
        if ckpt is None:
            raise FileNotFoundError(f"{run_dir} has no checkpoint to resume from")
        config = TrainConfig.load(run_dir / "config.yaml")
    per_worker = envs_per_worker(config.envs, config.envs_per_worker)
    check_env_count(config.envs, per_worker, config.eval_workers or cpu_cores())
    if resume:
        plan = load_plan(run_dir / "plan.yaml")
    else:
        if ckpt is not None:
            raise FileExistsError(f"{run_dir} already holds a run; use --resume to continue it "
                                  "or choose another --out")
        plan = load_plan(resolve_plan(config.plan))
        run_dir.mkdir(parents=True, exist_ok=True)
        config.save(run_dir / "config.yaml")
        atomic_write_text(run_dir / "plan.yaml", dump_plan(plan))
    import torch

    torch.set_num_threads(config.torch_threads)
    stages = stages_for(plan, config.method)
    curriculum = Curriculum(stages, teacher=config.teacher, teacher_hp=config.teacher_hp,
                            seed=config.seed, replay_fraction=config.replay_fraction,
                            start_buffer=config.start_buffer)
    history: list[dict[str, Any]] = []
    stage_start = 0
    if resume:
        assert ckpt is not None
        state, buffers, progress_state = read_checkpoint(ckpt)
        curriculum.load_state_dict(state, buffers)
        stage_start = int(progress_state["stage_start"])
        history_file = run_dir / "history.json"
        if history_file.is_file():
            history = [h for h in json.loads(history_file.read_text())
                       if h["steps"] <= progress_state["steps"]]
    bddl, horizon = str(plan.bddl_path), max(s.horizon for s in stages)
    goal_dim = curriculum.encoder.dim
    venv = VecMonitor(make_vec_env(bddl, horizon, goal_dim, config.envs, per_worker))
    cvenv = CurriculumVecEnv(venv, curriculum)
    if resume and ckpt is not None:
        model = load_ppo(ckpt / "model.zip", cvenv, config.device)
    else:
        model = new_ppo(config, cvenv, run_dir / "tensorboard")
    start = time.perf_counter()
    console = console or Console()
    columns = (TextColumn("[bold]{task.description}"), BarColumn(),
               TextColumn("{task.completed:,.0f}/{task.total:,.0f} steps"), TimeElapsedColumn(),
               TextColumn("ETA"), TimeRemainingColumn())
    progress = Progress(*columns, console=console, disable=not show_progress)
    callback = CurriculumCallback(config, run_dir, curriculum, cvenv, (bddl, horizon, goal_dim),
                                  (plan, stages, curriculum.encoder), progress, stage_start,
                                  history)
    try:
        with progress, fast_distributions():
            remaining = max(config.steps - model.num_timesteps, 0)
            if remaining and not curriculum.finished:
                model.learn(total_timesteps=remaining, callback=callback,
                            reset_num_timesteps=False, tb_log_name="ppo")
    finally:
        cvenv.close()
        callback.close()
    _finish(run_dir, model, curriculum, callback, stages)
    return RunResult(run_dir, model.num_timesteps, time.perf_counter() - start,
                     [r.as_dict() for r in curriculum.records])


def _finish(run_dir: Path, model: PPO, curriculum: Curriculum, callback: CurriculumCallback,
            stages: list[Stage]) -> None:
    """Final checkpoint, final model and the stage records (budget-exhausted stages marked)."""
    for k in range(curriculum.stage, len(stages)):
        rec = curriculum.records[k]
        if not rec.done:
            rec.reason = "budget"
    callback.checkpoint()
    final = run_dir / "final"
    final.mkdir(parents=True, exist_ok=True)
    model.save(final / ".model.tmp.zip")
    os.replace(final / ".model.tmp.zip", final / "model.zip")
    summary = {"steps": model.num_timesteps, "stages": [r.as_dict() for r in curriculum.records],
               "encoder_dim": curriculum.encoder.dim}
    atomic_write_text(run_dir / "final" / "summary.json", json.dumps(summary, indent=2))
