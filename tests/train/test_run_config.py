"""A run's config.yaml: what a new run writes, and how a run saved by older code loads."""

from __future__ import annotations

import pytest
import yaml

from leacl.sim.robot import ELBOW_MARGIN, WRIST_MARGIN, ArmStops
from leacl.train.config import TrainConfig, parse_settings


def test_a_new_run_saves_the_arm_stops_it_acts_under(tmp_path):
    TrainConfig(plan="p.yaml", out="o").save(tmp_path / "config.yaml")
    saved = yaml.safe_load((tmp_path / "config.yaml").read_text())
    assert (saved["wrist_margin"], saved["elbow_margin"]) == (WRIST_MARGIN, ELBOW_MARGIN)
    assert TrainConfig.load(tmp_path / "config.yaml").arm_stops == ArmStops(WRIST_MARGIN,
                                                                             ELBOW_MARGIN)


@pytest.mark.parametrize("missing", [("wrist_margin", "elbow_margin"), ("elbow_margin",)])
def test_a_run_saved_before_a_stop_existed_loads_without_it(tmp_path, missing):
    """Its policies learned to act with the yaw free to push the wrist against its stop, or the
    arm free to straighten; they replay so (a margin of 0 would cut the push and change their
    episodes)."""
    config = TrainConfig(plan="p.yaml", out="o", wrist_margin=0.2)
    data = {k: v for k, v in config.__dict__.items() if k not in missing}
    (tmp_path / "config.yaml").write_text(yaml.safe_dump(data))
    loaded = TrainConfig.load(tmp_path / "config.yaml")
    assert loaded.elbow_margin is None
    assert loaded.wrist_margin == (None if "wrist_margin" in missing else 0.2)
    assert loaded.plan == "p.yaml"


def test_the_margins_are_settings():
    config = TrainConfig.from_overrides(plan="p.yaml", out="o",
                                        **parse_settings(["wrist_margin=0.3"]))
    assert config.wrist_margin == 0.3
    assert TrainConfig.from_overrides(plan="p.yaml", out="o",
                                      **parse_settings(["wrist_margin=null"])).wrist_margin is None
    assert TrainConfig.from_overrides(plan="p.yaml", out="o",
                                      **parse_settings(["wrist_margin=0"])).wrist_margin == 0.0
    for name in ("wrist_margin", "elbow_margin"):
        for bad in (-0.1, float("nan"), float("inf")):
            with pytest.raises(ValueError, match=f"{name} must be a finite number >= 0"):
                TrainConfig(plan="p.yaml", out="o", **{name: bad})
