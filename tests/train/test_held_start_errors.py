"""A plan whose held-object start cannot be built ends `leacl train` with one line naming the
literal and the reason (after the retries on other initial states), not a traceback."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

pytestmark = pytest.mark.sim

PLAN = """\
version: 1
target:
  bddl: libero_90/KITCHEN_SCENE7_put_the_white_bowl_on_the_plate.bddl
subtasks:
- name: place_bowl
  text: put the bowl down on the plate
  goal: (On white_bowl_1 plate_1)
  init:
  - (Proximity white_bowl_1 plate_1 0)
  horizon: 20
"""


@pytest.mark.parametrize("envs", ["1", "2"], ids=["in-process env", "env worker"])
def test_an_unbuildable_held_start_is_one_error_line(tmp_path, envs):
    plan = tmp_path / "plan.yaml"
    plan.write_text(PLAN)
    env = dict(os.environ, COLUMNS="400")
    proc = subprocess.run([sys.executable, "-m", "leacl", "train", str(plan), "--steps", "512",
                           "--envs", envs, "--out", str(tmp_path / "run")], env=env,
                          capture_output=True, text=True, timeout=600, stdin=subprocess.DEVNULL)
    assert proc.returncode == 1
    error = [line for line in proc.stderr.splitlines() if line.startswith("error:")]
    assert len(error) == 1, proc.stderr
    assert "cannot construct (Proximity white_bowl_1 plate_1 0)" in error[0]
    assert "cannot come within 0.01 m" in error[0]
    assert "Traceback" not in proc.stderr + proc.stdout
