"""Task spaces: validation, the normalised view, ladders and plain-data round trips."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from leacl.teachers import Dim, TaskSpace


def mixed_space(**kwargs) -> TaskSpace:
    return TaskSpace([Dim("gap", 0.0, 0.3, easy="low"), Dim("height", -1.0, 1.0, easy="high"),
                      Dim("n", 1, 4, easy="low", kind="int"),
                      Dim("obj", kind="categorical", choices=("cube", "bowl", "mug"), easy="low")],
                     **kwargs)


LADDER = [{"gap": 0.0, "height": 1.0, "n": 1, "obj": "cube"},
          {"gap": 0.1, "height": 0.0, "n": 2, "obj": "bowl"},
          {"gap": 0.3, "height": -1.0, "n": 4, "obj": "mug"}]


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"name": "x", "low": 1.0, "high": 0.0}, "ordered low < high"),
    ({"name": "x", "low": 0.0, "high": 0.0}, "ordered low < high"),
    ({"name": "x", "low": 0.0, "high": float("inf")}, "finite number"),
    ({"name": "", "low": 0.0, "high": 1.0}, "non-empty"),
    ({"name": "x", "low": 0.0, "high": 1.0, "kind": "vector"}, "kind must be one of"),
    ({"name": "x", "low": 0.5, "high": 3, "kind": "int"}, "integers"),
    ({"name": "x", "low": 0.0, "high": 1.0, "easy": 2.0}, "outside the bounds"),
    ({"name": "x", "kind": "categorical", "choices": ("a",)}, "at least 2 choices"),
    ({"name": "x", "kind": "categorical", "choices": ("a", "a")}, "unique"),
    ({"name": "x", "kind": "categorical", "choices": ("a", "b"), "easy": "c"}, "not one of"),
    ({"name": "x", "low": 0.0, "high": 1.0, "kind": "categorical", "choices": ("a", "b")},
     "not low/high"),
])
def test_dim_validation(kwargs, message) -> None:
    with pytest.raises(ValueError, match=message):
        Dim(**kwargs)


def test_space_validation() -> None:
    with pytest.raises(ValueError, match="unique; repeated: \\['a'\\]"):
        TaskSpace([Dim("a", 0, 1), Dim("a", 0, 2)])
    with pytest.raises(ValueError, match="D >= 2"):
        mixed_space(ladder=LADDER[:1])
    with pytest.raises(ValueError, match="ladder rung 1 value 0.5 lies outside"):
        mixed_space(ladder=[LADDER[0], {**LADDER[1], "gap": 0.5}])
    with pytest.raises(ValueError, match="ladder rung 0: missing \\['obj'\\]"):
        mixed_space(ladder=[{k: v for k, v in LADDER[0].items() if k != "obj"}, LADDER[1]])
    with pytest.raises(ValueError, match="not one of"):
        mixed_space(ladder=[LADDER[0], {**LADDER[1], "obj": "plate"}])
    with pytest.raises(ValueError, match="not an integer"):
        mixed_space(initial={**LADDER[0], "n": 1.5})
    with pytest.raises(ValueError, match="unknown keys \\['hihg'\\]"):
        TaskSpace.from_dict({"dims": [{"name": "a", "low": 0, "hihg": 1}]})


def test_unit_view_is_oriented_easy_to_hard() -> None:
    space = mixed_space()
    assert space.to_unit(LADDER[0]).tolist() == [0.0, 0.0, 0.0, 0.0]
    assert space.to_unit(LADDER[-1]).tolist() == [1.0, 1.0, 1.0, 1.0]
    assert space.from_unit([0.0, 0.0, 0.0, 0.0]) == LADDER[0]
    assert space.from_unit([1.0, 1.0, 1.0, 1.0]) == LADDER[-1]
    assert space.from_unit([-3.0, 7.0, 0.5, 0.5]) == {"gap": 0.0, "height": -1.0, "n": 3,
                                                       "obj": "bowl"}
    assert space.initial_unit.tolist() == [0.0, 0.0, 0.0, 0.0]


def test_discrete_values_are_equally_likely_under_uniform_units() -> None:
    space = mixed_space()
    units = np.random.default_rng(0).random((8000, 4))
    counts = {}
    for u in units:
        params = space.from_unit(u)
        counts[params["n"]] = counts.get(params["n"], 0) + 1
    assert sorted(counts) == [1, 2, 3, 4]
    assert max(counts.values()) / min(counts.values()) < 1.15


def test_interior_easy_value_and_initial_point() -> None:
    dim = Dim("x", -1.0, 1.0, easy=0.5)
    assert dim.easy_unit == 0.75 and dim.to_unit(-1.0) == 0.0
    assert TaskSpace([Dim("x", 0, 1)]).initial_unit is None
    assert TaskSpace([Dim("x", 0, 2)], initial={"x": 1.0}).initial_unit.tolist() == [0.5]
    laddered = TaskSpace([Dim("x", 0, 2)], ladder=[[0.5], [2.0]])
    assert laddered.initial_unit.tolist() == [0.25]  # no easy end: the first rung


def test_ladder_interpolation() -> None:
    space = mixed_space(ladder=LADDER)
    assert space.ladder_point(0.0).tolist() == space.to_unit(LADDER[0]).tolist()
    assert space.ladder_point(2.0).tolist() == [1.0, 1.0, 1.0, 1.0]
    halfway = space.ladder_point(1.5)
    np.testing.assert_allclose(halfway, (space.ladder_unit[1] + space.ladder_unit[2]) / 2)
    with pytest.raises(ValueError, match="no ladder"):
        mixed_space().ladder_point(0.5)


def test_plain_data_round_trip() -> None:
    space = mixed_space(ladder=LADDER, initial=LADDER[1])
    data = json.loads(json.dumps(space.to_dict()))
    assert TaskSpace.from_dict(data) == space
    assert TaskSpace.from_dict(data).to_dict() == space.to_dict()


@given(st.lists(st.floats(0.0, 1.0), min_size=4, max_size=4))
def test_space_decoder_matches_dimension_decoders(unit: list[float]) -> None:
    space = mixed_space()
    assert space.from_unit(np.array(unit)) == {d.name: d.from_unit(u)
                                               for d, u in zip(space.dims, unit, strict=False)}


@given(st.floats(-5.0, 5.0), st.sampled_from(["low", "high", None]))
def test_float_round_trip(value: float, easy: str | None) -> None:
    dim = Dim("x", -5.0, 5.0, easy=easy)
    assert dim.from_unit(dim.to_unit(value)) == pytest.approx(value, abs=1e-12)


@given(st.integers(-3, 9), st.sampled_from(["low", "high"]))
def test_int_round_trip(value: int, easy: str) -> None:
    dim = Dim("x", -3, 9, easy=easy, kind="int")
    assert dim.from_unit(dim.to_unit(value)) == value
