"""`leacl run` picks its plan source and says which it used."""

from __future__ import annotations

import pytest
import typer

from leacl.cli.train import _plan_for

DRAWER = "libero_90/KITCHEN_SCENE1_open_the_bottom_drawer_of_the_cabinet.bddl"
BOWL = "libero_90/KITCHEN_SCENE7_put_the_white_bowl_on_the_plate.bddl"


@pytest.fixture
def no_endpoint(monkeypatch):
    for var in ("LEACL_LLM_BASE_URL", "LEACL_LLM_MODEL"):
        monkeypatch.delenv(var, raising=False)


def test_auto_without_endpoint_takes_the_team_plan(no_endpoint, tmp_path):
    path, used = _plan_for("open the bottom drawer of the cabinet", DRAWER, tmp_path, "auto")
    assert used == "team" and path.name == "drawer.yaml"


def test_llm_author_needs_an_endpoint(no_endpoint, tmp_path):
    with pytest.raises(typer.BadParameter, match="LEACL_LLM_BASE_URL"):
        _plan_for("open the bottom drawer of the cabinet", DRAWER, tmp_path, "llm")


def test_no_team_plan_and_no_endpoint_says_how_to_fix(no_endpoint, tmp_path):
    with pytest.raises(typer.BadParameter, match="no team-written plan"):
        _plan_for("put the white bowl on the plate", BOWL, tmp_path, "auto")
