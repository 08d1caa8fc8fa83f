"""A Stable-Baselines3 ``VecEnv`` with one worker process per env and shared-memory buffers.

SB3's ``SubprocVecEnv`` pickles every observation and info dict through a pipe; at ~1 ms per
env step that costs as much as the physics. Here actions, observations, terminal observations,
rewards and flags live in shared memory; a step is one byte sent to each worker and an empty
reply back. Info dicts travel (pickled) only on episode ends, where SB3 needs them.

Infos follow ``SubprocVecEnv``: every step carries ``is_success`` and ``sim_unstable``; on an
episode end the worker auto-resets and the info adds ``terminal_observation``,
``TimeLimit.truncated`` and whatever else the env put in its final info. Extra info keys of
non-final steps are not forwarded (put per-step diagnostics in observations or use
``env_method``). Wrap with ``VecMonitor`` for episode statistics.
"""

from __future__ import annotations

import multiprocessing as mp
import pickle
import traceback
from multiprocessing import resource_tracker, shared_memory
from collections.abc import Callable, Sequence
from functools import partial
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

    _FIELDS = ("obs", "terminal_obs", "actions", "rewards", "flags")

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
        """Drop the views and the mappings; the creating process also frees the memory."""
        for name in self._FIELDS:
            setattr(self, name, None)
        for shm in self._shm.values():
            shm.close()
            if self._owner:
                shm.unlink()


def _worker(conn: Any, index: int, env_fn: CloudpickleWrapper) -> None:
    """Build one env, report its spaces, attach the buffers, then serve commands.

    Steps go through shared memory; everything else through pickled calls.
    """
    try:
        env = env_fn.var()
        conn.send_bytes(_OK + pickle.dumps(
            (env.observation_space, env.action_space, getattr(env, "render_mode", None))))
    except Exception:
        conn.send_bytes(_ERR + pickle.dumps(f"worker {index}:\n{traceback.format_exc()}"))
        conn.close()
        return
    buffers: _Buffers = pickle.loads(conn.recv_bytes())
    obs_row, term_row = buffers.obs[index], buffers.terminal_obs[index]
    action, flags = buffers.actions[index], buffers.flags[index]
    rewards = buffers.rewards
    while True:
        try:
            message = conn.recv_bytes()
        except (EOFError, KeyboardInterrupt):
            break
        try:
            if message == _STEP:
                obs, reward, terminated, truncated, info = env.step(action.astype(np.float32))
                rewards[index] = reward
                flags[_TERMINATED], flags[_TRUNCATED] = terminated, truncated
                flags[_SUCCESS] = bool(info.get("is_success", False))
                flags[_UNSTABLE] = bool(info.get("sim_unstable", False))
                if terminated or truncated:
                    term_row[...] = obs
                    obs, reset_info = env.reset()
                    obs_row[...] = obs
                    conn.send_bytes(_OK + pickle.dumps((info, reset_info)))
                else:
                    obs_row[...] = obs
                    conn.send_bytes(_OK)
                continue
            cmd, data = pickle.loads(message[1:])
            if cmd == "close":
                env.close()
                buffers.release()
                conn.send_bytes(_OK + pickle.dumps(None))
                break
            conn.send_bytes(_OK + pickle.dumps(_call(env, cmd, data, obs_row)))
        except Exception:  # reported to the parent, which raises WorkerError
            conn.send_bytes(_ERR + pickle.dumps(f"worker {index}:\n{traceback.format_exc()}"))
    conn.close()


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
    """N envs in N processes (each builds its own scene), lockstep, shared-memory transport.

    :param env_fns: callables building one Gymnasium env each (picklable with cloudpickle); the
        observation space must be a ``Box``.
    :param start_method: ``"forkserver"`` (default where available), ``"spawn"`` or ``"fork"``.
    """

    def __init__(self, env_fns: Sequence[Callable[[], gym.Env]], start_method: str | None = None):
        if not env_fns:
            raise ValueError("need at least one env")
        if start_method is None:
            start_method = "forkserver" if "forkserver" in mp.get_all_start_methods() else "spawn"
        ctx = mp.get_context(start_method)
        # Start the shared-memory resource tracker before any worker, so that every start method
        # hands the same tracker to the workers; a worker with its own tracker would "clean up"
        # (unlink) the parent's buffers when it exits.
        resource_tracker.ensure_running()
        self.closed = False
        self.waiting = False
        self._conns: list[Any] = []
        self._processes: list[Any] = []
        for i, fn in enumerate(env_fns):
            parent, child = ctx.Pipe()
            process = ctx.Process(target=_worker, args=(child, i, CloudpickleWrapper(fn)),
                                  daemon=True)
            process.start()
            child.close()
            self._conns.append(parent)
            self._processes.append(process)
        spaces = []
        for i in range(len(env_fns)):
            status, payload = _split(self._conns[i].recv_bytes())
            if status != _OK:
                self._terminate()
                raise WorkerError(pickle.loads(payload))
            spaces.append(pickle.loads(payload))
        observation_space, action_space, render_mode = spaces[0]
        if not isinstance(observation_space, gym.spaces.Box):
            self._terminate()
            raise TypeError(f"LiberoVecEnv needs a Box observation space, got {observation_space}")
        if any(s[0] != observation_space or s[1] != action_space for s in spaces):
            self._terminate()
            raise ValueError("all envs of a LiberoVecEnv must share observation and action spaces")
        self._buffers = _Buffers(len(env_fns), observation_space.shape, observation_space.dtype,
                                 int(np.prod(action_space.shape)))
        message = pickle.dumps(self._buffers)
        for conn in self._conns:
            conn.send_bytes(message)
        self.render_mode = render_mode
        super().__init__(len(env_fns), observation_space, action_space)

    def _terminate(self) -> None:
        """Stop workers after a failed start (they hold nothing worth a clean shutdown)."""
        for process in self._processes:
            process.terminate()
            process.join(timeout=10)
        for conn in self._conns:
            conn.close()
        self.closed = True

    # ------------------------------------------------------------------------ hot path
    def step_async(self, actions: np.ndarray) -> None:
        self._buffers.actions[...] = np.asarray(actions, dtype=np.float64).reshape(
            self.num_envs, -1)
        for conn in self._conns:
            conn.send_bytes(_STEP)
        self.waiting = True

    def step_wait(self) -> VecEnvStepReturn:
        replies = [conn.recv_bytes() for conn in self._conns]
        self.waiting = False
        buf = self._buffers
        flags = buf.flags.astype(bool)
        dones = flags[:, _TERMINATED] | flags[:, _TRUNCATED]
        infos: list[dict[str, Any]] = []
        for i, reply in enumerate(replies):
            status, payload = _split(reply)
            if status != _OK:
                raise WorkerError(pickle.loads(payload))
            if payload:
                info, self.reset_infos[i] = pickle.loads(payload)
                info = dict(info)
                info["terminal_observation"] = buf.terminal_obs[i].copy()
                info["TimeLimit.truncated"] = bool(
                    flags[i, _TRUNCATED] and not flags[i, _TERMINATED])
            else:
                info = {}
            info["is_success"] = bool(flags[i, _SUCCESS])
            info["sim_unstable"] = bool(flags[i, _UNSTABLE])
            infos.append(info)
        return buf.obs.copy(), buf.rewards.astype(np.float32), dones, infos

    # ---------------------------------------------------------------------- control path
    def reset(self) -> np.ndarray:
        for i in range(self.num_envs):
            self._send(i, "reset", (self._seeds[i], self._options[i]))
        self.reset_infos = self._recv_all(range(self.num_envs))
        self._reset_seeds()
        self._reset_options()
        return self._buffers.obs.copy()

    def close(self) -> None:
        if self.closed:
            return
        if self.waiting:
            for conn in self._conns:
                conn.recv_bytes()
        for i in range(self.num_envs):
            try:
                self._send(i, "close", None)
                self._recv(i)
            except (BrokenPipeError, EOFError, WorkerError):
                pass  # the worker is gone already; nothing left to close
        for process in self._processes:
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
        targets = list(self._get_indices(indices))
        for i in targets:
            self._send(i, cmd, data)
        return self._recv_all(targets)

    def _send(self, i: int, cmd: str, data: Any) -> None:
        self._conns[i].send_bytes(_CALL + pickle.dumps((cmd, data)))

    def _recv(self, i: int) -> Any:
        return self._recv_all([i])[0]

    def _recv_all(self, targets: Sequence[int]) -> list[Any]:
        """Read every target's reply before raising, so no stale reply is left in a pipe."""
        replies = [_split(self._conns[i].recv_bytes()) for i in targets]
        for status, payload in replies:
            if status != _OK:
                raise WorkerError(pickle.loads(payload))
        return [pickle.loads(payload) for _, payload in replies]


def _split(message: bytes) -> tuple[bytes, bytes]:
    return message[:1], message[1:]


def _make_libero_env(kwargs: dict[str, Any]) -> gym.Env:
    from leacl.sim.env import LiberoEnv

    return LiberoEnv(**kwargs)


def make_libero_vec_env(n_envs: int, start_method: str | None = None,
                        **env_kwargs: Any) -> LiberoVecEnv:
    """``n_envs`` copies of ``LiberoEnv(**env_kwargs)``, one process each."""
    return LiberoVecEnv([partial(_make_libero_env, env_kwargs) for _ in range(n_envs)],
                        start_method=start_method)
