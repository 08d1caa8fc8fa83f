"""A Stable-Baselines3 ``VecEnv`` over worker processes that each step several envs, with
shared-memory buffers.

SB3's ``SubprocVecEnv`` runs one env per process and pickles every observation and info dict
through a pipe; at ~1 ms per env step that costs as much as the physics. Here actions,
observations, terminal observations, rewards and flags live in shared memory; a step is one short
message to each worker, which steps its envs back to back and replies with one message. Info
dicts travel (pickled) only on episode ends, where SB3 needs them. Hosting several envs per
worker (``envs_per_worker``) amortises that message and the policy's forward pass over more env
steps (docs/training.md, "The rollout loop").

Calls that must reach a worker before its next step but need no answer (the trainer queueing the
next episode) go through :meth:`LiberoVecEnv.queue_env_method`: they ride on the next message to
that worker instead of a round trip each.

Infos follow ``SubprocVecEnv``: every step carries ``is_success`` and ``sim_unstable``; on an
episode end the worker auto-resets and the info adds ``terminal_observation``,
``TimeLimit.truncated`` and whatever else the env put in its final info. Extra info keys of
non-final steps are not forwarded (put per-step diagnostics in observations or use
``env_method``). Wrap with ``VecMonitor`` for episode statistics.

A worker that dies (killed, out of memory) makes the next step or call raise
:class:`WorkerError` naming the worker, its envs and its exit code.
"""

from __future__ import annotations

import multiprocessing as mp
import pickle
import time
import traceback
from collections.abc import Callable, Sequence
from functools import partial
from multiprocessing import resource_tracker, shared_memory
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import (
    CloudpickleWrapper,
    VecEnv,
    VecEnvIndices,
    VecEnvStepReturn,
)

_STEP = b"s"
_CALL = b"c"
_OK = b"0"
_ERR = b"1"
# flag columns
_TERMINATED, _TRUNCATED, _SUCCESS, _UNSTABLE = range(4)


class WorkerError(RuntimeError):
    """An exception raised inside a worker process (message carries its traceback)."""


class _Buffers:
    """Numpy views over named shared-memory blocks; pickles by name so workers can attach."""

    _FIELDS = ("obs", "terminal_obs", "actions", "rewards", "flags", "busy")
    obs: np.ndarray
    terminal_obs: np.ndarray
    actions: np.ndarray
    rewards: np.ndarray
    flags: np.ndarray
    busy: np.ndarray

    def __init__(self, n_envs: int, obs_shape: tuple[int, ...], obs_dtype: np.dtype, act_dim: int):
        self.n_envs, self.obs_shape, self.act_dim = n_envs, tuple(obs_shape), act_dim
        self.obs_dtype = np.dtype(obs_dtype)
        self._owner = True
        self._shm = {
            name: shared_memory.SharedMemory(create=True, size=max(self._spec(name)[1], 1))
            for name in self._FIELDS
        }
        self._views()

    def _spec(self, name: str) -> tuple[tuple[int, ...], int, np.dtype]:
        n = self.n_envs
        shape, dtype = {
            "obs": ((n, *self.obs_shape), self.obs_dtype),
            "terminal_obs": ((n, *self.obs_shape), self.obs_dtype),
            "actions": ((n, self.act_dim), np.dtype(np.float64)),
            "rewards": ((n,), np.dtype(np.float64)),
            "flags": ((n, 4), np.dtype(np.uint8)),
            "busy": ((n,), np.dtype(np.float64)),  # seconds each env spent in step + reset
        }[name]
        return shape, int(np.prod(shape)) * dtype.itemsize, dtype

    def _views(self) -> None:
        for name in self._FIELDS:
            shape, _, dtype = self._spec(name)
            setattr(self, name, np.ndarray(shape, dtype=dtype, buffer=self._shm[name].buf))

    def __getstate__(self) -> dict[str, Any]:
        return {"n_envs": self.n_envs, "obs_shape": self.obs_shape, "act_dim": self.act_dim,
                "obs_dtype": self.obs_dtype, "names": {k: v.name for k, v in self._shm.items()}}

    def __setstate__(self, state: dict[str, Any]) -> None:
        names = state.pop("names")
        self.__dict__.update(state)
        self._owner = False
        # Workers share the parent's resource tracker (started before them, see LiberoVecEnv), so
        # attaching re-registers the same names and the parent's unlink clears them.
        self._shm = {k: shared_memory.SharedMemory(name=v) for k, v in names.items()}
        self._views()

    def release(self) -> None:
        """Drop the views and the mappings; the creating process also frees the memory. A second
        call does nothing."""
        for name in self._FIELDS:
            setattr(self, name, None)
        for shm in self._shm.values():
            shm.close()
            if self._owner:
                shm.unlink()
        self._shm = {}


def _worker(conn: Any, first: int, env_fns: CloudpickleWrapper) -> None:
    """Build this worker's envs (global indices ``first, first + 1, ...``), report their spaces,
    attach the buffers, then serve commands until ``close`` or a closed pipe.

    Steps go through shared memory; everything else through pickled calls. Every command may
    carry deferred calls (``(local_index, method, args, kwargs)``), run before the command.
    """
    try:
        envs = [fn() for fn in env_fns.var]
        conn.send_bytes(_OK + pickle.dumps([
            (env.observation_space, env.action_space, getattr(env, "render_mode", None))
            for env in envs]))
    except Exception:
        conn.send_bytes(_ERR + pickle.dumps(
            f"env worker for envs {first}..{first + len(env_fns.var) - 1}:\n"
            f"{traceback.format_exc()}"))
        conn.close()
        return
    buffers: _Buffers = pickle.loads(conn.recv_bytes())
    rows = range(first, first + len(envs))
    while True:
        try:
            message = conn.recv_bytes()
        except (EOFError, KeyboardInterrupt):
            break
        try:
            kind = message[:1]
            deferred: list[tuple[int, str, tuple, dict]] = []
            payload: Any = None
            if len(message) > 1:
                deferred, payload = pickle.loads(message[1:])
            for local, name, args, kwargs in deferred:
                envs[local].get_wrapper_attr(name)(*args, **kwargs)
            if kind == _STEP:
                ended = [_step(env, i, buffers) for env, i in zip(envs, rows, strict=True)]
                ended = [e for e in ended if e is not None]
                conn.send_bytes(_OK + pickle.dumps(ended) if ended else _OK)
                continue
            cmd, indices, data = payload
            if cmd == "close":
                for env in envs:
                    env.close()
                buffers.release()
                conn.send_bytes(_OK + pickle.dumps(None))
                break
            conn.send_bytes(_OK + pickle.dumps(
                [_call(envs[i - first], cmd, data, buffers.obs[i]) for i in indices]))
        except Exception:  # reported to the parent, which raises WorkerError
            conn.send_bytes(_ERR + pickle.dumps(
                f"env worker for envs {rows[0]}..{rows[-1]}:\n{traceback.format_exc()}"))
    conn.close()


def _step(env: gym.Env, i: int, buffers: _Buffers) -> tuple[int, dict, dict] | None:
    """Step env ``i`` with its action row; on an episode end reset it and return what the
    parent needs for the infos."""
    start = time.perf_counter()
    flags = buffers.flags[i]
    obs, reward, terminated, truncated, info = env.step(buffers.actions[i].astype(np.float32))
    buffers.rewards[i] = reward
    flags[_TERMINATED], flags[_TRUNCATED] = terminated, truncated
    flags[_SUCCESS] = bool(info.get("is_success", False))
    flags[_UNSTABLE] = bool(info.get("sim_unstable", False))
    if terminated or truncated:
        buffers.terminal_obs[i] = obs
        obs, reset_info = env.reset()
        buffers.obs[i] = obs
        buffers.busy[i] += time.perf_counter() - start
        return i, info, reset_info
    buffers.obs[i] = obs
    buffers.busy[i] += time.perf_counter() - start
    return None


def _call(env: gym.Env, cmd: str, data: Any, obs_row: np.ndarray) -> Any:
    from stable_baselines3.common.env_util import is_wrapped

    if cmd == "reset":
        seed, options = data
        obs, info = env.reset(seed=seed, **({"options": options} if options else {}))
        obs_row[...] = obs
        return info
    if cmd == "env_method":
        name, args, kwargs = data
        return env.get_wrapper_attr(name)(*args, **kwargs)
    if cmd == "get_attr":
        return env.get_wrapper_attr(data)
    if cmd == "has_attr":
        try:
            env.get_wrapper_attr(data)
            return True
        except AttributeError:
            return False
    if cmd == "set_attr":
        return env.set_wrapper_attr(data[0], data[1])
    if cmd == "is_wrapped":
        return is_wrapped(env, data)
    if cmd == "render":
        return env.render()
    raise ValueError(f"unknown worker command {cmd!r}")


class LiberoVecEnv(VecEnv):
    """N envs in ceil(N / envs_per_worker) processes (each env builds its own scene), lockstep,
    shared-memory transport.

    :param env_fns: callables building one Gymnasium env each (picklable with cloudpickle); the
        observation space must be a ``Box``.
    :param envs_per_worker: envs hosted and stepped back to back by one worker process (the last
        worker takes the remainder).
    :param start_method: ``"forkserver"`` (default where available), ``"spawn"`` or ``"fork"``.
    """

    def __init__(self, env_fns: Sequence[Callable[[], gym.Env]], envs_per_worker: int = 1,
                 start_method: str | None = None):
        if not env_fns:
            raise ValueError("need at least one env")
        if envs_per_worker < 1:
            raise ValueError(f"envs_per_worker must be >= 1, got {envs_per_worker}")
        if start_method is None:
            start_method = "forkserver" if "forkserver" in mp.get_all_start_methods() else "spawn"
        ctx: Any = mp.get_context(start_method)
        # Start the shared-memory resource tracker before any worker, so that every start method
        # hands the same tracker to the workers; a worker with its own tracker would "clean up"
        # (unlink) the parent's buffers when it exits.
        resource_tracker.ensure_running()
        self.closed = False
        self.waiting = False
        n = len(env_fns)
        self._firsts = list(range(0, n, envs_per_worker))
        self._worker_of = [i // envs_per_worker for i in range(n)]
        self._conns: list[Any] = []
        self._processes: list[Any] = []
        self._deferred: list[list[tuple[int, str, tuple, dict]]] = [[] for _ in self._firsts]
        for first in self._firsts:
            fns = list(env_fns[first:first + envs_per_worker])
            parent, child = ctx.Pipe()
            process = ctx.Process(target=_worker, args=(child, first, CloudpickleWrapper(fns)),
                                  daemon=True)
            process.start()
            child.close()
            self._conns.append(parent)
            self._processes.append(process)
        spaces = []
        for w in range(len(self._firsts)):
            try:
                spaces.extend(pickle.loads(_payload(self._recv_raw(w))))
            except WorkerError:
                self._terminate()
                raise
        observation_space, action_space, render_mode = spaces[0]
        if not isinstance(observation_space, gym.spaces.Box):
            self._terminate()
            raise TypeError(f"LiberoVecEnv needs a Box observation space, got {observation_space}")
        if any(s[0] != observation_space or s[1] != action_space for s in spaces):
            self._terminate()
            raise ValueError("all envs of a LiberoVecEnv must share observation and action spaces")
        self._buffers = _Buffers(n, observation_space.shape, observation_space.dtype,
                                 int(np.prod(action_space.shape)))
        message = pickle.dumps(self._buffers)
        for conn in self._conns:
            conn.send_bytes(message)
        self.render_mode = render_mode
        super().__init__(n, observation_space, action_space)

    @property
    def n_workers(self) -> int:
        return len(self._conns)

    @property
    def pids(self) -> list[int | None]:
        """Worker process ids, in worker order."""
        return [p.pid for p in self._processes]

    def _terminate(self) -> None:
        """Stop workers after a failed start or a dead worker (nothing worth a clean shutdown)."""
        for process in self._processes:
            if process.is_alive():
                process.terminate()
            process.join(timeout=10)
        for conn in self._conns:
            conn.close()
        self.closed = True

    # ------------------------------------------------------------------------ hot path
    def step_async(self, actions: np.ndarray) -> None:
        self._buffers.actions[...] = np.asarray(actions, dtype=np.float64).reshape(
            self.num_envs, -1)
        for w in range(self.n_workers):
            self._send_raw(w, _STEP + self._pack(w, None) if self._deferred[w] else _STEP)
        self.waiting = True

    def step_wait(self) -> VecEnvStepReturn:
        replies = [self._recv_raw(w) for w in range(self.n_workers)]
        self.waiting = False
        buf = self._buffers
        flags = buf.flags.astype(bool)
        dones = flags[:, _TERMINATED] | flags[:, _TRUNCATED]
        success, unstable = flags[:, _SUCCESS].tolist(), flags[:, _UNSTABLE].tolist()
        infos: list[dict[str, Any]] = [
            {"is_success": s, "sim_unstable": u} for s, u in zip(success, unstable, strict=True)]
        for reply in replies:
            payload = _payload(reply)
            if not payload:
                continue
            for i, info, reset_info in pickle.loads(payload):
                self.reset_infos[i] = reset_info
                info = dict(info)
                info["terminal_observation"] = buf.terminal_obs[i].copy()
                info["TimeLimit.truncated"] = bool(
                    flags[i, _TRUNCATED] and not flags[i, _TERMINATED])
                info["is_success"], info["sim_unstable"] = success[i], unstable[i]
                infos[i] = info
        return buf.obs.copy(), buf.rewards.astype(np.float32), dones, infos

    def busy_seconds(self) -> np.ndarray:
        """Seconds each env has spent inside its steps (auto-resets included) since the start:
        the physics' share of the wall time, for throughput accounting."""
        return self._buffers.busy.copy()

    def queue_env_method(self, method_name: str, *method_args: Any,
                         indices: VecEnvIndices = None, **method_kwargs: Any) -> None:
        """Call ``method_name`` on the given envs before their next step or call, without
        waiting for (or returning) a result; an error surfaces at that next step or call."""
        for i in self._get_indices(indices):
            w = self._worker_of[i]
            self._deferred[w].append((i - self._firsts[w], method_name, method_args,
                                      method_kwargs))

    # ---------------------------------------------------------------------- control path
    def reset(self) -> np.ndarray:
        for i in range(self.num_envs):
            self._send_call(i, "reset", (self._seeds[i], self._options[i]))
        self.reset_infos = [self._recv_call(i) for i in range(self.num_envs)]
        self._reset_seeds()
        self._reset_options()
        return self._buffers.obs.copy()

    def close(self) -> None:
        if self.closed:
            return
        try:
            if self.waiting:
                for w in range(self.n_workers):
                    self._recv_raw(w)
            for w in range(self.n_workers):
                self._send_raw(w, _CALL + self._pack(w, ("close", [], None)))
                self._recv_raw(w)
        except WorkerError:
            pass  # a worker is gone already; the others are stopped below
        for process in self._processes:
            process.join(timeout=10)
            if process.is_alive():
                process.terminate()
                process.join(timeout=10)
        for conn in self._conns:
            conn.close()
        self._buffers.release()
        self.closed = True

    def get_images(self) -> Sequence[np.ndarray | None]:
        return self._broadcast("render", None, None)

    def has_attr(self, attr_name: str) -> bool:
        return all(self._broadcast("has_attr", attr_name, None))

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        return self._broadcast("get_attr", attr_name, indices)

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        self._broadcast("set_attr", (attr_name, value), indices)

    def env_method(self, method_name: str, *method_args: Any, indices: VecEnvIndices = None,
                   **method_kwargs: Any) -> list[Any]:
        return self._broadcast("env_method", (method_name, method_args, method_kwargs), indices)

    def env_is_wrapped(self, wrapper_class: type[gym.Wrapper],
                       indices: VecEnvIndices = None) -> list[bool]:
        return self._broadcast("is_wrapped", wrapper_class, indices)

    def _broadcast(self, cmd: str, data: Any, indices: VecEnvIndices) -> list[Any]:
        """One message per worker that holds a target env; results in target order. Every
        worker's reply is read before an error is raised, so no stale reply is left in a pipe."""
        targets = list(self._get_indices(indices))
        by_worker: dict[int, list[int]] = {}
        for i in targets:
            by_worker.setdefault(self._worker_of[i], []).append(i)
        for w, envs in by_worker.items():
            self._send_raw(w, _CALL + self._pack(w, (cmd, envs, data)))
        replies = {w: self._recv_raw(w) for w in by_worker}
        results: dict[int, Any] = {}
        for w, reply in replies.items():
            results.update(zip(by_worker[w], pickle.loads(_payload(reply)), strict=True))
        return [results[i] for i in targets]

    def _send_call(self, i: int, cmd: str, data: Any) -> None:
        w = self._worker_of[i]
        self._send_raw(w, _CALL + self._pack(w, (cmd, [i], data)))

    def _recv_call(self, i: int) -> Any:
        return pickle.loads(_payload(self._recv_raw(self._worker_of[i])))[0]

    def _pack(self, w: int, payload: Any) -> bytes:
        """Pickle ``payload`` with worker ``w``'s deferred calls (which it runs first)."""
        deferred, self._deferred[w] = self._deferred[w], []
        return pickle.dumps((deferred, payload))

    def _send_raw(self, w: int, message: bytes) -> None:
        try:
            self._conns[w].send_bytes(message)
        except (BrokenPipeError, ConnectionResetError, OSError) as exc:
            raise self._died(w) from exc

    def _recv_raw(self, w: int) -> bytes:
        try:
            return self._conns[w].recv_bytes()
        except (EOFError, ConnectionResetError, OSError) as exc:
            raise self._died(w) from exc

    def _died(self, w: int) -> WorkerError:
        """The error for dead worker ``w``; stops the other workers (their replies are out of
        step now) and frees the buffers, so the vector env is closed."""
        process = self._processes[w]
        process.join(timeout=1)
        last = self._firsts[w + 1] - 1 if w + 1 < len(self._firsts) else len(self._worker_of) - 1
        error = WorkerError(f"env worker {w} (pid {process.pid}, envs {self._firsts[w]}..{last}) "
                            f"died with exit code {process.exitcode}")
        self.waiting = False
        self._terminate()
        if hasattr(self, "_buffers"):
            self._buffers.release()
        return error


def _payload(reply: bytes) -> bytes:
    """A worker's reply without its status byte; a reported exception raises ``WorkerError``."""
    if reply[:1] != _OK:
        raise WorkerError(pickle.loads(reply[1:]))
    return reply[1:]


def _make_libero_env(kwargs: dict[str, Any]) -> gym.Env:
    from leacl.sim.env import LiberoEnv

    return LiberoEnv(**kwargs)


def make_libero_vec_env(n_envs: int, envs_per_worker: int = 1, start_method: str | None = None,
                        **env_kwargs: Any) -> LiberoVecEnv:
    """``n_envs`` copies of ``LiberoEnv(**env_kwargs)``, ``envs_per_worker`` per process."""
    return LiberoVecEnv([partial(_make_libero_env, env_kwargs) for _ in range(n_envs)],
                        envs_per_worker=envs_per_worker, start_method=start_method)
