"""A run's config.yaml: what a new run writes, and how a run saved by older code loads."""

from __future__ import annotations

import pytest
import yaml

from leacl.sim.robot import WRIST_MARGIN
from leacl.train.config import UNSAVED_WRIST_MARGIN, TrainConfig, parse_settings


def test_a_new_run_saves_the_wrist_margin_it_acts_under(tmp_path):
    TrainConfig(plan="p.yaml", out="o").save(tmp_path / "config.yaml")
    assert yaml.safe_load((tmp_path / "config.yaml").read_text())["wrist_margin"] == WRIST_MARGIN
    assert TrainConfig.load(tmp_path / "config.yaml").wrist_margin == WRIST_MARGIN


def test_a_run_saved_before_the_wrist_margin_existed_loads_with_the_yaw_never_cut(tmp_path):
    """Its policies learned to act with the yaw free to push the wrist against its stop; they
    replay so (a margin of 0 would cut that push and change their episodes)."""
    data = {k: v for k, v in TrainConfig(plan="p.yaml", out="o").__dict__.items()
            if k != "wrist_margin"}
    (tmp_path / "config.yaml").write_text(yaml.safe_dump(data))
    loaded = TrainConfig.load(tmp_path / "config.yaml")
    assert loaded.wrist_margin is UNSAVED_WRIST_MARGIN is None
    assert loaded.plan == "p.yaml"


def test_the_wrist_margin_is_a_setting():
    config = TrainConfig.from_overrides(plan="p.yaml", out="o",
                                        **parse_settings(["wrist_margin=0.3"]))
    assert config.wrist_margin == 0.3
    assert TrainConfig.from_overrides(plan="p.yaml", out="o",
                                      **parse_settings(["wrist_margin=null"])).wrist_margin is None
    assert TrainConfig.from_overrides(plan="p.yaml", out="o",
                                      **parse_settings(["wrist_margin=0"])).wrist_margin == 0.0
    for bad in (-0.1, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="wrist_margin must be a finite number >= 0"):
            TrainConfig(plan="p.yaml", out="o", wrist_margin=bad)
