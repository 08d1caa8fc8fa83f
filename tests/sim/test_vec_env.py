"""Shared-memory multi-process VecEnv behaves like SB3's SubprocVecEnv."""

from __future__ import annotations

import os
import signal
import time
from functools import partial

import gymnasium as gym
import numpy as np
import pytest

from leacl.sim.vec_env import LiberoVecEnv, WorkerError, make_libero_vec_env

HORIZON = 4


class CountingEnv(gym.Env):
    """No-physics env: observation = number of steps since reset; ends after 3 steps."""

    observation_space = gym.spaces.Box(-np.inf, np.inf, (2,), np.float32)
    action_space = gym.spaces.Box(-1.0, 1.0, (7,), np.float32)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.t = 0
        return np.zeros(2, np.float32), {}

    def step(self, action):
        self.t += 1
        obs = np.array([self.t, action[0]], np.float32)
        return obs, float(self.t), self.t == 3, False, {"is_success": self.t == 3}


class SleepyEnv(CountingEnv):
    """Each step blocks 50 ms without using a CPU, so parallel stepping is visible under load."""

    def step(self, action):
        time.sleep(0.05)
        return super().step(action)


def test_workers_step_concurrently() -> None:
    venv = LiberoVecEnv([SleepyEnv, SleepyEnv], start_method="fork")
    try:
        venv.reset()
        actions = np.zeros((2, 7), np.float32)
        start = time.perf_counter()
        for _ in range(6):
            venv.step(actions)
        elapsed = time.perf_counter() - start
    finally:
        venv.close()
    assert elapsed < 0.45, f"6 lockstep steps of 2 x 50 ms took {elapsed:.2f} s (serial: 0.6 s)"


@pytest.mark.parametrize("start_method", ["fork", "forkserver", "spawn"])
def test_start_methods_share_memory_and_free_it_on_close(start_method: str) -> None:
    venv = LiberoVecEnv([CountingEnv, CountingEnv], start_method=start_method)
    names = [shm.name for shm in venv._buffers._shm.values()]
    try:
        venv.reset()
        actions = np.array([[0.5] + [0.0] * 6, [-0.5] + [0.0] * 6], np.float32)
        for _ in range(2):
            obs, rewards, dones, _ = venv.step(actions)
        np.testing.assert_array_equal(obs, [[2, 0.5], [2, -0.5]])
        obs, rewards, dones, infos = venv.step(actions)
        assert dones.all() and rewards.tolist() == [3.0, 3.0] and infos[0]["is_success"]
        np.testing.assert_array_equal(infos[1]["terminal_observation"], [3, -0.5])
        np.testing.assert_array_equal(obs, 0.0)  # auto-reset
    finally:
        venv.close()
    if os.path.isdir("/dev/shm"):
        assert not any(os.path.exists(f"/dev/shm/{n.lstrip('/')}") for n in names)


@pytest.fixture(scope="module")
def venv() -> LiberoVecEnv:
    env = make_libero_vec_env(2, bddl="moka", horizon=HORIZON)
    yield env
    env.close()


@pytest.mark.sim
def test_steps_auto_reset_and_report_terminal_observation(venv) -> None:
    obs = venv.reset()
    assert obs.shape == (2, *venv.observation_space.shape) and obs.dtype == np.float32
    actions = np.tile(np.array([0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -1.0], dtype=np.float32), (2, 1))
    for step in range(1, HORIZON + 1):
        obs, rewards, dones, infos = venv.step(actions)
        assert rewards.shape == (2,) and dones.shape == (2,)
        assert all("is_success" in info for info in infos)
        assert dones.all() == (step == HORIZON)
    for i, info in enumerate(infos):
        assert info["TimeLimit.truncated"]
        terminal = info["terminal_observation"]
        assert terminal.shape == obs[i].shape and not np.array_equal(terminal, obs[i])


@pytest.mark.sim
def test_seeded_resets_are_reproducible(venv) -> None:
    venv.seed(11)
    first = venv.reset()
    venv.seed(11)
    np.testing.assert_array_equal(venv.reset(), first)


@pytest.mark.sim
def test_attribute_and_method_access(venv) -> None:
    assert venv.get_attr("horizon") == [HORIZON, HORIZON]
    venv.set_attr("horizon", 9, indices=[1])
    assert venv.get_attr("horizon") == [HORIZON, 9]
    venv.set_attr("horizon", HORIZON)
    states = venv.env_method("get_sim_state", indices=0)
    assert len(states) == 1 and states[0].ndim == 1
    assert venv.env_is_wrapped(object) == [False, False]


@pytest.mark.sim
def test_worker_errors_surface_with_traceback(venv) -> None:
    with pytest.raises(WorkerError, match="no_such_method"):
        venv.env_method("no_such_method")
    venv.reset()  # the workers survive the failed call


@pytest.mark.sim
def test_sb3_ppo_trains_on_it(venv) -> None:
    from stable_baselines3 import PPO

    model = PPO("MlpPolicy", venv, n_steps=8, batch_size=16, n_epochs=1, device="cpu", seed=0)
    model.learn(total_timesteps=16)
    assert model.num_timesteps >= 16


class RecordingEnv(CountingEnv):
    """Remembers the tags queued on it; observation = (steps, last tag)."""

    def __init__(self, offset: float = 0.0):
        self.offset = offset
        self.tag = 0.0

    def set_tag(self, tag: float) -> None:
        self.tag = tag

    def step(self, action):
        obs, reward, terminated, truncated, info = super().step(action)
        obs[1] = self.tag + self.offset
        return obs, reward, terminated, truncated, info


def _recording_fns(n: int) -> list:
    return [partial(RecordingEnv, float(10 * i)) for i in range(n)]


@pytest.mark.parametrize("envs_per_worker", [1, 2, 3, 5])
def test_envs_per_worker_routes_steps_and_calls_to_the_right_env(envs_per_worker: int) -> None:
    venv = LiberoVecEnv(_recording_fns(5), envs_per_worker=envs_per_worker, start_method="fork")
    try:
        assert venv.n_workers == -(-5 // envs_per_worker)
        venv.reset()
        assert venv.get_attr("offset") == [0.0, 10.0, 20.0, 30.0, 40.0]
        assert venv.get_attr("offset", indices=[4, 1]) == [40.0, 10.0]
        venv.env_method("set_tag", 1.0, indices=[3])
        obs, rewards, dones, _ = venv.step(np.zeros((5, 7), np.float32))
        np.testing.assert_array_equal(obs[:, 1], [0.0, 10.0, 20.0, 31.0, 40.0])
        np.testing.assert_array_equal(rewards, 1.0)
        assert not dones.any()
    finally:
        venv.close()


def test_queued_calls_run_before_the_next_step_in_order() -> None:
    venv = LiberoVecEnv(_recording_fns(4), envs_per_worker=2, start_method="fork")
    try:
        venv.reset()
        venv.queue_env_method("set_tag", 1.0, indices=[0, 3])
        venv.queue_env_method("set_tag", 2.0, indices=[3])  # later call wins
        obs, _, _, _ = venv.step(np.zeros((4, 7), np.float32))
        np.testing.assert_array_equal(obs[:, 1], [1.0, 10.0, 20.0, 32.0])
        venv.queue_env_method("set_tag", 5.0, indices=[1])
        assert venv.get_attr("tag") == [1.0, 5.0, 0.0, 2.0]  # flushed before a call too
    finally:
        venv.close()


def test_busy_seconds_count_each_envs_stepping() -> None:
    venv = LiberoVecEnv([SleepyEnv, SleepyEnv, SleepyEnv], envs_per_worker=2, start_method="fork")
    try:
        venv.reset()
        for _ in range(2):
            venv.step(np.zeros((3, 7), np.float32))
        busy = venv.busy_seconds()
    finally:
        venv.close()
    assert busy.shape == (3,) and np.all(busy >= 0.1) and np.all(busy < 0.5), busy


def test_a_killed_worker_raises_an_error_that_names_it() -> None:
    venv = LiberoVecEnv(_recording_fns(4), envs_per_worker=2, start_method="fork")
    try:
        venv.reset()
        os.kill(venv.pids[1], signal.SIGKILL)
        with pytest.raises(WorkerError, match=r"env worker 1 \(pid \d+, envs 2\.\.3\) died with "
                                              r"exit code -9"):
            for _ in range(3):  # the first step may be sent before the kernel closes the pipe
                venv.step(np.zeros((4, 7), np.float32))
    finally:
        venv.close()  # closes the surviving worker without hanging
    assert venv.closed and not any(p.is_alive() for p in venv._processes)


def test_invalid_envs_per_worker_is_refused() -> None:
    with pytest.raises(ValueError, match="envs_per_worker must be >= 1"):
        LiberoVecEnv(_recording_fns(2), envs_per_worker=0)
