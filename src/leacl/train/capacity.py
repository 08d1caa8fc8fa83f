"""How many envs this machine can hold: the worker layout and a memory check before any build.

Measured resident memory of a training worker on the drawer scene (docs/training.md, "Env
count and memory"): ~1.0 GB for the process (Python, torch, robosuite, MuJoCo) plus ~0.3 GB per
LIBERO scene it hosts. The trainer process and the held-out episode workers add about one worker
each.
"""

from __future__ import annotations

import math
import os

WORKER_GB = 1.0
"""Resident memory of one env worker process before its first scene."""
ENV_GB = 0.3
"""Resident memory of one LIBERO scene (MuJoCo model and data, robosuite objects)."""


def cpu_cores() -> int:
    """CPU cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def envs_per_worker(envs: int, requested: int | None) -> int:
    """``requested``, or by default as many envs per worker as spread ``envs`` over the cores."""
    return requested if requested is not None else max(math.ceil(envs / cpu_cores()), 1)


def available_gb() -> float | None:
    """Memory available to new processes (Linux ``MemAvailable``), None where unknown."""
    try:
        with open("/proc/meminfo", encoding="ascii") as meminfo:
            for line in meminfo:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) / 2 ** 20
    except OSError:
        return None
    return None


def needed_gb(envs: int, per_worker: int, eval_workers: int) -> float:
    """Estimated resident memory of a training run with this layout."""
    workers = math.ceil(envs / per_worker)
    return (workers + 1 + eval_workers) * WORKER_GB + (envs + eval_workers) * ENV_GB


def check_env_count(envs: int, per_worker: int, eval_workers: int) -> None:
    """Raise ``ValueError`` (with the limit) for env counts this machine cannot hold (counts
    below 1 are refused by ``TrainConfig``)."""
    have = available_gb()
    need = needed_gb(envs, per_worker, eval_workers)
    if have is not None and need > have:
        fits = max((n for n in range(1, envs) if needed_gb(n, per_worker, eval_workers) <= have),
                   default=0)
        raise ValueError(
            f"envs={envs} with {per_worker} per worker needs ~{need:.1f} GB of memory "
            f"({WORKER_GB:g} GB per process + {ENV_GB:g} GB per scene) but {have:.1f} GB is "
            f"available; at most {fits} envs fit (or raise envs_per_worker)")
