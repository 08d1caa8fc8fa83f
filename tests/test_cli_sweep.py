"""Every command on bad input: a non-zero exit, one `error:` line (a located diagnostic for
spec files), no traceback, and nothing written in the working directory."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

DRAWER = "libero_90/KITCHEN_SCENE1_open_the_bottom_drawer_of_the_cabinet.bddl"

CASES = [
    (["spec", "check", "missing.bddl"], "error[unreadable]"),
    (["spec", "fmt", "missing.bddl"], "error[unreadable]"),
    (["spec", "show", "missing.bddl"], "error[unreadable]"),
    (["tasks", "--suite", "nope"], "error: unknown suite"),
    (["tasks", "--search", "drawer", "--limit", "0"], "error: --limit must be >= 1"),
    (["tasks", "--search", "x" * 5000], "error: the goal is 5,000 characters"),
    (["sim", "bench", "--steps", "0"], "error: steps must be >= 1"),
    (["train"], "error: give a PLAN"),
    (["train", "missing.yaml"], "error: no plan file"),
    (["train", DRAWER, "--steps", "-5"], "error: steps must be >= 1"),
    (["train", DRAWER, "--envs", "0"], "error: envs must be >= 1"),
    (["train", DRAWER, "--method", "magic"], "error: method must be one of"),
    (["train", DRAWER, "--teacher", "nope"], "error: unknown teacher"),
    (["train", DRAWER, "--set", "colour=blue"], "error: --set 'colour=blue': unknown setting"),
    (["train", "--resume", "."], "error: . is not a run directory"),
    (["evaluate", "."], "error: . is not a run directory"),
    (["run", "juggle three flaming torches"], "error: no LIBERO task matches"),
    (["run", "open the bottom drawer of the cabinet", "--episodes", "0"],
     "error: episodes must be >= 1"),
    (["plan", "juggle three flaming torches", "--model", "m", "--llm-base-url",
      "http://127.0.0.1:9/v1"], "error: no LIBERO task matches"),
]


@pytest.mark.parametrize("args, message", CASES, ids=[" ".join(a)[:60] for a, _ in CASES])
def test_bad_input_ends_in_one_clear_line(args, message, tmp_path):
    env = {**os.environ, "LEACL_LLM_BASE_URL": "", "LEACL_LLM_MODEL": "",
           "LEACL_LLM_CACHE": str(tmp_path / "cache")}
    work = tmp_path / "work"
    work.mkdir()
    proc = subprocess.run([sys.executable, "-m", "leacl", *args], cwd=work, env=env,
                          capture_output=True, text=True, timeout=300, stdin=subprocess.DEVNULL)
    output = proc.stdout + proc.stderr
    lines = [line for line in output.splitlines()
             if line.strip() and not line.startswith(("[robosuite WARNING]", "note:"))
             and "file(s) checked" not in line]
    assert proc.returncode != 0, output
    assert "Traceback" not in output, output
    assert len(lines) == 1 and message in lines[0], output
    assert list(work.iterdir()) == [], list(work.iterdir())
