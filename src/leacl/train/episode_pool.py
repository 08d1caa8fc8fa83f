"""Held-out episodes in parallel: worker processes that run whole greedy episodes.

The trainer's completion checks (a stage at its target, the chained task) and the final chained
evaluation run many deterministic episodes while the training envs idle. Here each episode runs
start to finish inside a worker process with a copy of the policy (a 2x128 MLP: pickling it
costs ~3 ms and ~0.55 MB per batch, benchmarks/results/train_costs.md; each frozen subtask copy
of `subtask_policies.py` adds ~0.2 MB), so episodes need no
message per step and the workers share the cores. Workers are started once and keep the envs
they built (keyed by what was built), so a check after the first costs only its episodes.

Results do not depend on the number of workers: every stage-check episode resets with its own
seed, and chained episode ``e`` draws its start noise at position ``e`` of the seed's stream
(:meth:`ChainedEvaluator.episodes` with ``only``), exactly as a sequential run does.
"""

from __future__ import annotations

import multiprocessing as mp
import pickle
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import numpy as np

from leacl.sim.robot import ArmStops
from leacl.train.chain import ChainedEpisode
from leacl.train.episode_env import EnvArgs, EpisodeSpec

_BUILT: dict[Any, Any] = {}
"""Per worker process: envs and evaluators built so far, by their construction arguments."""


def _init_worker() -> None:
    import torch

    torch.set_num_threads(1)


def _policy(policy_bytes: bytes) -> Any:
    policy = pickle.loads(policy_bytes)

    def act(observation: np.ndarray) -> np.ndarray:
        return policy.predict(observation, deterministic=True)[0]

    return act


def _stage_chunk(env_args: EnvArgs, policy_bytes: bytes,
                 items: list[tuple[EpisodeSpec, int]]) -> list[tuple[bool, np.ndarray | None]]:
    """Run stage episodes (spec, reset seed) to their end; (success, end state on success)."""
    from leacl.train.ppo import fast_distributions

    key = ("stage", env_args)
    if key not in _BUILT:
        _BUILT[key] = env_args.build()
    env, act = _BUILT[key], _policy(policy_bytes)
    results: list[tuple[bool, np.ndarray | None]] = []
    with fast_distributions():
        for spec, seed in items:
            env.queue_episode(spec)
            obs, _ = env.reset(seed=seed)
            while True:
                obs, _, terminated, truncated, info = env.step(act(obs))
                if terminated or truncated:
                    success = bool(info.get("is_success"))
                    results.append((success, info.get("end_state") if success else None))
                    break
    return results


def _chain_chunk(evaluator_args: bytes, policy_bytes: bytes, n: int, seed: int,
                 exact_starts: bool, only: list[int], recover_after: int
                 ) -> list[ChainedEpisode]:
    """Chained episodes ``only`` of the ``n``-episode run with ``seed``."""
    from leacl.train.chain import ChainedEvaluator
    from leacl.train.ppo import fast_distributions

    key = ("chain", evaluator_args)
    if key not in _BUILT:
        plan, stages, encoder, stops = pickle.loads(evaluator_args)
        _BUILT[key] = ChainedEvaluator(plan, stages, encoder, stops=stops)
    evaluator, act = _BUILT[key], _policy(policy_bytes)
    with fast_distributions():
        return list(evaluator.episodes(act, n, seed, exact_starts=exact_starts, only=only,
                                       recover_after=recover_after))


def _chunks(n: int, parts: int) -> list[list[int]]:
    """``0..n-1`` dealt round-robin into at most ``parts`` non-empty lists (balanced load when
    episode lengths drift with the index)."""
    return [list(range(start, n, parts)) for start in range(min(parts, n))]


class EpisodePool:
    """``workers`` processes running held-out episodes of the current policy.

    :param workers: processes to start (at the first batch, not here).
    """

    def __init__(self, workers: int) -> None:
        if workers < 1:
            raise ValueError(f"workers must be >= 1, got {workers}")
        self.workers = workers
        self._executor: ProcessPoolExecutor | None = None

    def _pool(self) -> ProcessPoolExecutor:
        if self._executor is None:
            method = "forkserver" if "forkserver" in mp.get_all_start_methods() else "spawn"
            self._executor = ProcessPoolExecutor(self.workers, mp_context=mp.get_context(method),
                                                 initializer=_init_worker)
        return self._executor

    def stage_episodes(self, policy: Any, env_args: EnvArgs,
                       items: Sequence[tuple[EpisodeSpec, int]]
                       ) -> list[tuple[bool, np.ndarray | None]]:
        """Each (spec, seed) as one greedy episode on ``env_args.build()``;
        (success, end state on success) in input order."""
        blob = pickle.dumps(policy)
        return self._map(len(items), lambda part: (_stage_chunk, env_args, blob,
                                                   [items[i] for i in part]))

    def chained_episodes(self, policy: Any, evaluator_args: tuple[Any, Any, Any, ArmStops],
                         n: int, seed: int, *, exact_starts: bool = True,
                         recover_after: int = 0) -> list[ChainedEpisode]:
        """The ``n`` chained episodes of ``ChainedEvaluator(plan, stages, encoder,
        stops=s).episodes(...)`` for ``evaluator_args = (plan, stages, encoder, s)``, in
        episode order (no frames)."""
        blob, args = pickle.dumps(policy), pickle.dumps(evaluator_args)
        return self._map(n, lambda part: (_chain_chunk, args, blob, n, seed, exact_starts,
                                          part, recover_after))

    def _map(self, n: int, call_for: Callable[[list[int]], tuple[Any, ...]]) -> list[Any]:
        """Items ``0..n-1`` dealt over the workers; ``call_for(part)`` is ``(fn, *args)`` whose
        result lists the part's items in order. The results come back in item order."""
        parts = _chunks(n, self.workers)
        futures = [self._pool().submit(*call_for(part)) for part in parts]
        out: list[Any] = [None] * n
        for part, future in zip(parts, futures, strict=True):
            for i, result in zip(part, future.result(), strict=True):
                out[i] = result
        return out

    def close(self) -> None:
        if self._executor is not None:
            self._executor.shutdown(wait=True, cancel_futures=True)
            self._executor = None
