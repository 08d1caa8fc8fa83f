"""File safety: bounded YAML reads (no alias bombs), writes that keep modes and symlinks."""

from __future__ import annotations

import os
import stat
import time
import tracemalloc

import pytest

from leacl.fileio import atomic_write_text, read_yaml
from leacl.plan import PlanError, load_plan
from leacl.train.config import TrainConfig

BOMB = "\n".join(
    ["a: &a [" + ",".join(['"lol"'] * 9) + "]"]
    + [f"{c}: &{c} [" + ",".join([f"*{p}"] * 9) + "]" for p, c in zip("abcdefgh", "bcdefghi",
                                                                        strict=True)]
    + ["version: 1"])


def test_an_alias_bomb_is_refused_fast_and_small(tmp_path):
    path = tmp_path / "bomb.yaml"
    path.write_text(BOMB)
    assert len(BOMB) < 2048
    tracemalloc.start()
    start = time.perf_counter()
    with pytest.raises(PlanError, match=r"aliases \(\*name\) expand to more than 100,000"):
        load_plan(path)
    with pytest.raises(ValueError, match="aliases"):
        TrainConfig.load(path)
    elapsed = time.perf_counter() - start
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert elapsed < 1.0 and peak < 200 * 2**20, (elapsed, peak)


def test_anchors_in_unknown_keys_are_bounded_too(tmp_path):
    path = tmp_path / "config.yaml"
    path.write_text("plan: p\nout: o\n" + BOMB.replace("version: 1", ""))
    start = time.perf_counter()
    with pytest.raises(ValueError, match="aliases"):
        TrainConfig.load(path)
    assert time.perf_counter() - start < 1.0


def test_modest_aliases_are_fine(tmp_path):
    path = tmp_path / "anchors.yaml"
    path.write_text("a: &p [1, 2, 3]\nb: *p\nc: *p\n")
    assert read_yaml(path) == {"a": [1, 2, 3], "b": [1, 2, 3], "c": [1, 2, 3]}


def test_oversized_and_non_utf8_files_are_named(tmp_path):
    big = tmp_path / "big.yaml"
    big.write_text("x: " + "a" * (2 << 20))
    with pytest.raises(ValueError, match="larger than 1,048,576 bytes"):
        read_yaml(big)
    latin = tmp_path / "latin.yaml"
    latin.write_bytes("name: caf\xe9\n".encode("latin-1"))
    with pytest.raises(ValueError, match="not UTF-8 text"):
        read_yaml(latin)


def test_a_byte_order_mark_is_accepted(tmp_path):
    path = tmp_path / "bom.yaml"
    path.write_bytes(b"\xef\xbb\xbfsteps: 5\n")
    assert read_yaml(path) == {"steps": 5}


def test_written_files_get_the_umask_mode_or_keep_their_own(tmp_path):
    old = os.umask(0o022)
    try:
        fresh = atomic_write_text(tmp_path / "fresh.txt", "a")
        assert stat.S_IMODE(fresh.stat().st_mode) == 0o644
        kept = tmp_path / "kept.txt"
        kept.write_text("old")
        kept.chmod(0o640)
        atomic_write_text(kept, "new")
        assert stat.S_IMODE(kept.stat().st_mode) == 0o640 and kept.read_text() == "new"
    finally:
        os.umask(old)


def test_a_symlink_stays_a_symlink(tmp_path):
    target = tmp_path / "real.yaml"
    target.write_text("old")
    link = tmp_path / "link.yaml"
    link.symlink_to(target)
    atomic_write_text(link, "new")
    assert link.is_symlink() and target.read_text() == "new"
