"""The catalogue finds the scene for a natural-language goal, from the library and the CLI."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from leacl.cli import app
from leacl.spec.catalogue import catalogue, normalize

BENCHMARK_GOALS = {
    "open the bottom drawer of the cabinet":
        "libero_90/KITCHEN_SCENE1_open_the_bottom_drawer_of_the_cabinet.bddl",
    "put the white bowl on the plate":
        "libero_90/KITCHEN_SCENE7_put_the_white_bowl_on_the_plate.bddl",
    "pick up the ketchup and put it in the basket":
        "libero_90/LIVING_ROOM_SCENE1_pick_up_the_ketchup_and_put_it_in_the_basket.bddl",
    "turn on the stove and put the moka pot on it":
        "libero_10/KITCHEN_SCENE3_turn_on_the_stove_and_put_the_moka_pot_on_it.bddl",
    "put the yellow and white mug in the microwave and close it":
        "libero_10/KITCHEN_SCENE6_put_the_yellow_and_white_mug_in_the_microwave_and_close_it.bddl",
}

runner = CliRunner()


def test_indexes_every_suite():
    cat = catalogue()
    assert len(cat.entries) >= 700
    assert {"libero_90", "libero_10", "libero_goal", "libero_object", "libero_spatial"} <= set(
        cat.suites)
    assert all(e.language for e in cat.entries)


@pytest.mark.parametrize("goal, key", BENCHMARK_GOALS.items())
def test_benchmark_goals_resolve_to_their_files(goal, key):
    match = catalogue().lookup(goal)
    assert match is not None and match.exact
    assert match.entry.key == key


def test_lookup_ignores_case_and_punctuation():
    match = catalogue().lookup("Open the bottom drawer of the cabinet!")
    assert match.entry.key == BENCHMARK_GOALS["open the bottom drawer of the cabinet"]


def test_fuzzy_search_prefers_the_right_words():
    best = catalogue().search("open the drawer at the bottom of the cabinet", suite="libero_90")[0]
    assert not best.exact and "bottom_drawer" in best.entry.name


def test_nonsense_goal_does_not_resolve():
    assert catalogue().lookup("juggle three flaming torches") is None


def test_resolve_by_key():
    key = BENCHMARK_GOALS["put the white bowl on the plate"]
    assert catalogue().resolve(key).key == key
    assert catalogue().resolve(key.removesuffix(".bddl")).key == key


def test_normalize():
    assert normalize("Put the  white-bowl, on the plate.") == "put the white bowl on the plate"


def test_cli_search_finds_the_drawer_task():
    result = runner.invoke(app, ["tasks", "--search", "open the bottom drawer of the cabinet",
                                 "--json"])
    assert result.exit_code == 0, result.output
    rows = json.loads(result.output)
    assert rows[0]["key"] == BENCHMARK_GOALS["open the bottom drawer of the cabinet"]
    assert rows[0]["score"] == 1.0


def test_cli_lists_a_suite():
    result = runner.invoke(app, ["tasks", "--suite", "libero_10", "--json"])
    assert result.exit_code == 0
    assert len(json.loads(result.output)) == 10


def test_cli_rejects_unknown_suite():
    result = runner.invoke(app, ["tasks", "--suite", "libero_9000"])
    assert result.exit_code != 0
    assert "unknown suite" in result.output


def test_an_overlong_goal_is_refused_at_once():
    import time

    from leacl.spec.catalogue import MAX_GOAL_CHARS, catalogue

    start = time.perf_counter()
    with pytest.raises(ValueError, match=f"at most {MAX_GOAL_CHARS}"):
        catalogue().search("open the drawer " * 1000)
    assert time.perf_counter() - start < 0.5
