"""The completion check's confirmation, without a simulator: held-out rates are scripted."""

from __future__ import annotations

from types import SimpleNamespace

import pytest

from leacl.plan import builtin_plan_for, load_plan
from leacl.train import callbacks
from leacl.train.config import TrainConfig
from leacl.train.curriculum import Curriculum
from leacl.train.stages import stages_for

DRAWER = "libero_90/KITCHEN_SCENE1_open_the_bottom_drawer_of_the_cabinet.bddl"


class _Logger:
    def __init__(self) -> None:
        self.values: dict[str, float] = {}

    def record(self, key: str, value: float) -> None:
        self.values[key] = value


def _callback(monkeypatch, rates: list[float], **config):
    """A CurriculumCallback on the drawer plan (no-acl: always at the target) whose held-out
    checks return ``rates`` in turn; returns it and the episodes each check asked for."""
    cfg = TrainConfig(plan=DRAWER, out="unused", method="no-acl", **config)
    stages = stages_for(load_plan(builtin_plan_for(DRAWER)), "no-acl")
    cur = Curriculum(stages, teacher=cfg.teacher, teacher_hp={}, seed=0, replay_fraction=0.0,
                     start_buffer=4)
    asked: list[int] = []

    def scripted(policy, pool, env_args, curriculum, k, episodes, seed):
        asked.append(episodes)
        return rates.pop(0)

    monkeypatch.setattr(callbacks, "stage_success", scripted)
    cb = callbacks.CurriculumCallback(cfg, cur, SimpleNamespace(requeue=lambda: None),
                                      ("", 0, 0), (None, stages, None), None, 0, [])
    logger = _Logger()
    cb.model = SimpleNamespace(logger=logger, policy=None)
    return cb, cur, asked, logger


def test_a_lucky_check_is_not_confirmed(monkeypatch):
    cb, cur, asked, logger = _callback(monkeypatch, [1.0, 0.5])
    cb.num_timesteps = 10_000
    cb._maybe_advance()
    assert cur.stage == 0 and asked == [20, 40]
    assert logger.values["eval/reach_handle_confirmed"] == pytest.approx(40 / 60)


def test_a_confirmed_check_ends_the_subtask_with_the_pooled_rate(monkeypatch):
    cb, cur, asked, _ = _callback(monkeypatch, [0.95, 0.9])
    cb.num_timesteps = 10_000
    cb._maybe_advance()
    assert cur.stage == 1 and asked == [20, 40]
    assert cur.records[0].reason == "mastered"
    assert cur.records[0].eval_success == pytest.approx((19 + 36) / 60)


def test_a_failed_check_asks_for_no_confirmation(monkeypatch):
    cb, cur, asked, _ = _callback(monkeypatch, [0.85])
    cb.num_timesteps = 10_000
    cb._maybe_advance()
    assert cur.stage == 0 and asked == [20]


def test_confirmation_can_be_turned_off(monkeypatch):
    cb, cur, asked, _ = _callback(monkeypatch, [0.9], confirm_episodes=0)
    cb.num_timesteps = 10_000
    cb._maybe_advance()
    assert cur.stage == 1 and asked == [20]
