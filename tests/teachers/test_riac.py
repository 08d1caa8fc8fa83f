"""RIAC's region bookkeeping: ALP formula, vectorised split scoring, splits partition points."""

from __future__ import annotations

import numpy as np
import pytest

from leacl.teachers import make
from leacl.teachers.riac import _alp_batch, _Region
from leacl.teachers.toy_students import toy_space


def region_with(perfs: list[float]) -> _Region:
    region = _Region(np.zeros(2), np.ones(2), [np.zeros(2)] * len(perfs), list(perfs))
    region.rebuild()
    return region


def test_region_alp_is_the_gap_between_older_and_newer_halves() -> None:
    assert region_with([0.0, 0.0, 1.0, 1.0]).update_alp(150) == 1.0
    assert region_with([0.0, 1.0, 0.0, 1.0]).update_alp(150) == 0.0
    assert region_with([1.0, 0.0]).update_alp(150) == 0.0  # too few results
    # Only the last `window` results count: the leading 5.0 falls out of a window of 4.
    assert region_with([5.0, 0.0, 0.0, 1.0, 1.0]).update_alp(4) == 1.0


def test_vectorised_alp_matches_the_region_formula() -> None:
    rng = np.random.default_rng(0)
    perfs = rng.random(151)
    members = rng.random((40, 151)) < rng.random((40, 1))
    batch = _alp_batch(members, perfs, 150)
    for mask, value in zip(members, batch, strict=False):
        assert value == pytest.approx(region_with(list(perfs[mask])).update_alp(150), abs=1e-12)


def test_splits_partition_the_results_into_leaves() -> None:
    teacher = make("riac", toy_space(), seed=0, max_region_size=40)
    rng = np.random.default_rng(1)
    for _ in range(2000):
        task = teacher.sample()
        teacher.update(task.id, float(task.unit[0] < 0.3) + 0.1 * rng.random())
    leaves = [teacher._regions[i] for i in teacher._leaf_ids]
    assert len(leaves) > 1
    assert sum(len(r.perfs) for r in leaves) <= 2000
    for region in leaves:
        assert len(region.perfs) <= 40
        assert np.all(region.hi - region.lo >= 0.1 - 1e-12)  # min_dims_range_ratio
        for unit in region.units:
            assert np.all(unit >= region.lo) and np.all(unit <= region.hi)
    assert teacher.metrics()["teacher/riac/regions"] == len(leaves)
