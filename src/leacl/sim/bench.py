"""Side-by-side speed of our simulator and stock LIBERO on the five benchmark scenes.

Each scene is measured in one process, alternating ours / stock / raw-physics rounds so that
load from other processes on a shared machine hits all three alike; the ratios within a run are
what matter. Single-process rates are counted per CPU second of the measuring process
(``time.process_time``), which approximates an idle core; even so, other jobs on a shared machine
slow a process down (caches, hyper-threads), never speed it up, so the best round is reported
(as ``timeit`` does) and wall-clock rates (median) are kept alongside. The vector-env figure is
necessarily wall clock (it measures parallelism); its best round is reported too.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from typing import Any

import mujoco
import numpy as np
from mujoco import rollout

from leacl.sim.scene import BENCHMARK_SCENES


@dataclass(frozen=True)
class BenchConfig:
    """What ``leacl sim bench`` measures."""

    scenes: tuple[str, ...] = tuple(BENCHMARK_SCENES)
    """Benchmark keys (``drawer`` …) or BDDL paths."""
    steps: int = 300
    """Env steps per timing round (actions uniform in ±0.5; docs/simulator.md, Benchmark)."""
    rounds: int = 5
    """Alternating rounds per measurement; the best is reported."""
    resets: int = 30
    """Resets timed per round (stock hard resets: ``min(resets, 5)``, they take ~0.3 s each)."""
    vec_scene: str | None = "drawer"
    """Scene for the 1- vs 2-worker vector-env figure (``None`` skips it)."""
    vec_steps: int = 600
    seed: int = 0

    def __post_init__(self) -> None:
        for name in ("steps", "rounds", "resets", "vec_steps"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name} must be >= 1, got {getattr(self, name)}")
        if not self.scenes:
            raise ValueError("give at least one scene")


@dataclass
class SceneResult:
    scene: str
    ours_env_sps: float
    """``LiberoEnv.step`` (control + physics + observation + the task goal, compiled)."""
    ours_env_nogoal_sps: float
    """``LiberoEnv.step`` with a constant goal function: the cost once predicates are fast."""
    stock_sps: float
    """Stock ``ControlEnv.step`` (robosuite controller, observables, goal check twice)."""
    ceiling_sps: float
    """Raw physics: 25 ``mj_step`` per env step in C, replaying our per-substep controls."""
    ours_reset_ms: float
    """``LiberoEnv.reset`` from a LIBERO init state (soft: state writes + ``mj_forward``)."""
    stock_reset_ms: float
    """Stock ``ControlEnv.reset`` as LIBERO ships it (``hard_reset=True``: XML rebuild)."""
    stock_soft_reset_ms: float
    """Stock ``ControlEnv(hard_reset=False).reset`` (still re-samples the placement)."""
    wall_sps: dict[str, float] = field(default_factory=dict)
    """The same step rates by wall clock (``ours``, ``nogoal``, ``stock``, ``ceiling``)."""
    ceiling_replay_deviation: float = 0.0
    """Max |state| difference between the replayed and our final state (0: same trajectory)."""

    @property
    def speedup(self) -> float:
        return self.ours_env_sps / self.stock_sps

    @property
    def ceiling_fraction(self) -> float:
        return self.ours_env_sps / self.ceiling_sps


@dataclass
class VecResult:
    scene: str
    in_process_sps: float
    one_worker_sps: float
    two_workers_sps: float

    @property
    def scaling(self) -> float:
        return self.two_workers_sps / self.one_worker_sps


@dataclass
class BenchResult:
    config: BenchConfig
    scenes: list[SceneResult] = field(default_factory=list)
    vec: VecResult | None = None

    def to_dict(self) -> dict:
        out: dict[str, Any] = {"config": asdict(self.config), "scenes": [], "vec": None}
        for r in self.scenes:
            out["scenes"].append({**asdict(r), "speedup": r.speedup,
                                  "ceiling_fraction": r.ceiling_fraction})
        if self.vec is not None:
            out["vec"] = {**asdict(self.vec), "scaling": self.vec.scaling}
        return out


def _rates(n: int, fn: Callable[[], object]) -> tuple[float, float]:
    """(calls per CPU second, calls per wall second) of ``n`` calls."""
    cpu, wall = time.process_time(), time.perf_counter()
    for _ in range(n):
        fn()
    return n / (time.process_time() - cpu), n / (time.perf_counter() - wall)


def _wall_rate(n: int, fn: Callable[[], object]) -> float:
    return _rates(n, fn)[1]


def _median_ms(n: int, fn: Callable[[], object]) -> float:
    """Median CPU milliseconds per call (``process_time`` has ~µs resolution on Linux)."""
    times = []
    for _ in range(n):
        start = time.process_time()
        fn()
        times.append(time.process_time() - start)
    return 1e3 * statistics.median(times)


def bench_scene(key: str, cfg: BenchConfig) -> SceneResult:
    """Measure one scene; the stock hard reset comes last because it rebuilds the sim."""
    from leacl.sim.env import LiberoEnv

    env = LiberoEnv(key, horizon=10**9)
    scene, stock = env.scene, env.scene.control_env
    stock.env.ignore_done = True  # timing runs exceed LIBERO's 1000-step horizon without a reset
    rng = np.random.default_rng(cfg.seed)
    actions = rng.uniform(-0.5, 0.5, size=(cfg.steps, 7))
    init = env.init_states[0] if env.init_states is not None else env.get_sim_state()
    m, d = scene.model, scene.data

    def run_ours() -> tuple[float, float]:
        env.reset(options={"sim_state": init})
        it = iter(actions)
        return _rates(cfg.steps, lambda: env.step(next(it)))

    def run_ours_nogoal() -> tuple[float, float]:
        env.reset(options={"sim_state": init, "goal_fn": lambda _scene: False})
        it = iter(actions)
        return _rates(cfg.steps, lambda: env.step(next(it)))

    def run_stock() -> tuple[float, float]:
        stock.set_init_state(init)
        it = iter(actions)
        return _rates(cfg.steps, lambda: stock.step(next(it)))

    # The ceiling replays, open loop in C (mujoco.rollout), the per-substep controls of our
    # run, so it integrates exactly our trajectory: same contacts, same solver work.
    n_sub = scene.index.n_substeps
    controls = np.zeros((cfg.steps, n_sub, m.nu))
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    start_state = np.zeros(mujoco.mj_stateSize(m, spec))

    def record_controls() -> None:
        env.reset(options={"sim_state": init})
        mujoco.mj_getState(m, d, start_state, spec)
        for i, action in enumerate(actions):
            scene.controller.step(action, ctrl_log=controls[i])
        replayed = rollout.rollout(m, d, start_state, controls.reshape(1, -1, m.nu))[0][0, -1]
        final = np.zeros_like(start_state)
        mujoco.mj_getState(m, d, final, spec)
        deviation["ceiling"] = float(np.abs(replayed - final).max())

    def run_ceiling() -> tuple[float, float]:
        env.reset(options={"sim_state": init})
        flat = controls.reshape(1, -1, m.nu)
        cpu, wall = time.process_time(), time.perf_counter()
        rollout.rollout(m, d, start_state, flat)
        return cfg.steps / (time.process_time() - cpu), cfg.steps / (time.perf_counter() - wall)

    deviation: dict[str, float] = {}
    record_controls()  # also the warm-up: numba cache load, first-step work
    run_stock()
    runs = {"ours": run_ours, "nogoal": run_ours_nogoal, "stock": run_stock,
            "ceiling": run_ceiling}
    samples: dict[str, list[tuple[float, float]]] = {k: [] for k in runs}
    for _ in range(cfg.rounds):
        for name, run in runs.items():
            samples[name].append(run())

    def cpu(name: str) -> float:
        return max(s[0] for s in samples[name])

    ours_reset = min(
        _median_ms(cfg.resets, lambda: env.reset(options={"sim_state": init}))
        for _ in range(cfg.rounds))
    stock_soft = _median_ms(min(cfg.resets, 10), stock.reset)
    stock.env.hard_reset = True  # from here on the scene's MjData is replaced: measure last
    stock_hard = _median_ms(min(cfg.resets, 5), stock.reset)
    env.close()
    scene.close()
    return SceneResult(
        scene=key,
        ours_env_sps=cpu("ours"),
        ours_env_nogoal_sps=cpu("nogoal"),
        stock_sps=cpu("stock"),
        ceiling_sps=cpu("ceiling"),
        ours_reset_ms=ours_reset,
        stock_reset_ms=stock_hard,
        stock_soft_reset_ms=stock_soft,
        wall_sps={k: statistics.median(s[1] for s in v) for k, v in samples.items()},
        ceiling_replay_deviation=deviation["ceiling"],
    )


def bench_vec(key: str, cfg: BenchConfig) -> VecResult:
    """Total steps/s of the shared-memory vector env with 1 and 2 workers (plus in-process)."""
    from leacl.sim.env import LiberoEnv
    from leacl.sim.vec_env import make_libero_vec_env

    rng = np.random.default_rng(cfg.seed)

    def vec_rate(n_envs: int) -> float:
        venv = make_libero_vec_env(n_envs, bddl=key, horizon=200)
        try:
            venv.reset()
            actions = rng.uniform(-0.5, 0.5, size=(cfg.vec_steps, n_envs, 7)).astype(np.float32)
            for a in actions[:20]:
                venv.step(a)
            it = iter(actions)
            rates = [_wall_rate(cfg.vec_steps // cfg.rounds, lambda: venv.step(next(it)))
                     for _ in range(cfg.rounds)]
            return n_envs * max(rates)
        finally:
            venv.close()

    env = LiberoEnv(key, horizon=200)
    env.reset(seed=cfg.seed)
    actions = rng.uniform(-0.5, 0.5, size=(cfg.vec_steps, 7))
    it = iter(actions)

    def step() -> None:
        _, _, terminated, truncated, _ = env.step(next(it))
        if terminated or truncated:
            env.reset()

    in_process = _wall_rate(cfg.vec_steps, step)
    env.close()
    return VecResult(scene=key, in_process_sps=in_process, one_worker_sps=vec_rate(1),
                     two_workers_sps=vec_rate(2))


def run_bench(cfg: BenchConfig, progress: Callable[[str], None] | None = None) -> BenchResult:
    result = BenchResult(config=cfg)
    for key in cfg.scenes:
        if progress:
            progress(f"scene {key}")
        result.scenes.append(bench_scene(key, cfg))
    if cfg.vec_scene:
        if progress:
            progress(f"vector env on {cfg.vec_scene}")
        result.vec = bench_vec(cfg.vec_scene, cfg)
    return result


def format_markdown(result: BenchResult) -> str:
    """The scenes side by side (one column each), then the vector-env line.

    Step rates are per CPU second of the measuring process; resets are CPU milliseconds.
    """
    names = [r.scene for r in result.scenes]
    rows: list[tuple[str, Callable[[SceneResult], str]]] = [
        ("ours: env steps/s (task goal check)", lambda r: f"{r.ours_env_sps:.0f}"),
        ("ours: env steps/s (constant goal)", lambda r: f"{r.ours_env_nogoal_sps:.0f}"),
        ("stock ControlEnv steps/s", lambda r: f"{r.stock_sps:.0f}"),
        ("raw physics ceiling (mj_step x25, same trajectory)", lambda r: f"{r.ceiling_sps:.0f}"),
        ("ours / stock", lambda r: f"{r.speedup:.2f}x"),
        ("ours / ceiling", lambda r: f"{100 * r.ceiling_fraction:.0f}%"),
        ("ours (constant goal) / ceiling",
         lambda r: f"{100 * r.ours_env_nogoal_sps / r.ceiling_sps:.0f}%"),
        ("ours: soft reset ms", lambda r: f"{r.ours_reset_ms:.3f}"),
        ("stock reset ms (hard, LIBERO default)", lambda r: f"{r.stock_reset_ms:.0f}"),
        ("stock reset ms (hard_reset=False)", lambda r: f"{r.stock_soft_reset_ms:.1f}"),
        ("wall clock: ours / stock / ceiling steps/s",
         lambda r: " / ".join(f"{r.wall_sps.get(k, float('nan')):.0f}"
                              for k in ("ours", "stock", "ceiling"))),
    ]
    lines = ["| | " + " | ".join(names) + " |", "|---|" + "---|" * len(names)]
    for label, cell in rows:
        lines.append(f"| {label} | " + " | ".join(cell(r) for r in result.scenes) + " |")
    if result.vec is not None:
        v = result.vec
        lines += [
            "",
            f"Vector env ({v.scene}, total steps/s): in-process {v.in_process_sps:.0f}, "
            f"1 worker {v.one_worker_sps:.0f}, 2 workers {v.two_workers_sps:.0f} "
            f"-> {v.scaling:.2f}x with 2 workers vs 1.",
        ]
    return "\n".join(lines)
