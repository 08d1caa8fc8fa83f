"""Shared fixtures for the task-language tests."""

from __future__ import annotations

from pathlib import Path

import pytest

from leacl.libero_setup import bddl_root

DRAWER = "libero_90/KITCHEN_SCENE1_open_the_bottom_drawer_of_the_cabinet.bddl"
MUG = "libero_10/KITCHEN_SCENE6_put_the_yellow_and_white_mug_in_the_microwave_and_close_it.bddl"


@pytest.fixture(scope="session")
def libero_files() -> list[Path]:
    files = sorted(bddl_root().glob("*/*.bddl"))
    assert files, f"no BDDL files under {bddl_root()}"
    return files


@pytest.fixture(scope="session")
def drawer_text() -> str:
    return (bddl_root() / DRAWER).read_text(encoding="utf-8")


@pytest.fixture(scope="session")
def mug_text() -> str:
    return (bddl_root() / MUG).read_text(encoding="utf-8")
