"""RIAC, Robust Intelligent Adaptive Curiosity (Baranes & Oudeyer 2009; TMA ``riac.py``).

The unit cube is split recursively into boxes. Each leaf keeps its recent (task, performance)
pairs in arrival order; its absolute learning progress is
``|mean(older half) - mean(newer half)|`` of its last ``max_region_size`` results. A leaf that
grows past ``max_region_size`` tries ``nb_split_attempts`` random axis cuts and keeps the one
maximising ``n0 * n1 * |ALP0 - ALP1|``, provided both children hold at least
``max_region_size / 20`` points and span at least ``min_dims_range_ratio`` of the range along
the cut; if no cut qualifies, its oldest ``discard_ratio`` share of points is dropped.

Sampling (TMA's three modes): 70 % pick a leaf in proportion to its ALP and draw uniformly
inside it; 20 % uniform over the cube; 10 % pick a leaf by ALP, take its lowest-performing task
and perturb it with ``N(0, mutation_std)`` noise, clipped to the leaf.

Differences from TeachMyAgent: noise and minimum sizes are in unit coordinates, not raw units
(docs/teachers.md, "Pitfalls avoided"); only leaves are sampled (TMA also samples parent
regions by default); and the split score really uses the children's sizes (TMA multiplies
``len`` of the two-element ``[rewards, tasks]`` pairs, a constant 4, so its score reduces to the
ALP gap).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from leacl.teachers import _kernels
from leacl.teachers.base import Task, Teacher
from leacl.teachers.space import TaskSpace


@dataclass
class _Region:
    """A leaf box and its recent results in arrival order.

    ``prefix[i]`` is the sum of the first ``i`` performances, so the ALP of the newest window
    costs O(1) per update instead of two sums over up to ``max_region_size`` values.
    """

    lo: np.ndarray
    hi: np.ndarray
    units: list[np.ndarray] = field(default_factory=list)
    perfs: list[float] = field(default_factory=list)
    alp: float = 0.0
    prefix: list[float] = field(default_factory=lambda: [0.0])
    width: np.ndarray = field(init=False, repr=False)  # hi - lo, for uniform draws

    def __post_init__(self) -> None:
        self.width = self.hi - self.lo

    def add(self, unit: np.ndarray, performance: float) -> None:
        self.units.append(unit)
        self.perfs.append(performance)
        self.prefix.append(self.prefix[-1] + performance)

    def drop_oldest(self, count: int) -> None:
        del self.units[:count], self.perfs[:count]
        self.rebuild()

    def rebuild(self) -> None:
        """Recompute the prefix sums from ``perfs`` (after drops, splits and loads)."""
        self.prefix = [0.0]
        for performance in self.perfs:
            self.prefix.append(self.prefix[-1] + performance)

    def update_alp(self, window: int) -> float:
        """Absolute progress between the older and newer halves of the last ``window`` results."""
        n = len(self.perfs)
        if n <= 2:
            self.alp = 0.0
        else:
            width = min(n, window)
            half = width // 2
            p = self.prefix
            older = (p[n - half] - p[n - width]) / (width - half)
            newer = (p[n] - p[n - half]) / half
            self.alp = abs(older - newer)
        return self.alp


def _alp_batch(members: np.ndarray, perfs: np.ndarray, window: int) -> np.ndarray:
    """:meth:`_Region.update_alp` of many subsets at once (a numba loop).

    ``members`` is an (attempts, n) boolean mask over the region's results in arrival order.
    """
    return _kernels.subset_alps(np.ascontiguousarray(members, dtype=np.bool_),
                                np.ascontiguousarray(perfs, dtype=float), int(window))


class RIACTeacher(Teacher):
    """Region splitting on absolute learning progress.

    :param max_region_size: points a leaf holds before it splits. Default 150 (TMA CLI; Class 200).
    :param nb_split_attempts: random cuts tried per split. Default 75 (TMA CLI; Class 50).
    :param min_dims_range_ratio: smallest child extent along the cut, as a share of the unit
        range. Default 0.1 (TMA CLI; Class 1/6).
    :param discard_ratio: share of oldest points dropped when no cut qualifies. Default 0.25
        (TMA Class).
    :param mutation_std: noise of the mutation mode, in unit coordinates. Default 0.1 (TMA uses
        0.1 in raw units).
    """

    name = "riac"
    description = "Robust Intelligent Adaptive Curiosity (Baranes & Oudeyer 2009): split " \
                  "regions by learning progress."

    def __init__(self, space: TaskSpace, *, max_region_size: int = 150,
                 nb_split_attempts: int = 75, min_dims_range_ratio: float = 0.1,
                 discard_ratio: float = 0.25, mutation_std: float = 0.1,
                 **kwargs: Any) -> None:
        super().__init__(space, **kwargs)
        if int(max_region_size) != max_region_size or max_region_size < 20:
            raise ValueError(f"riac: max_region_size must be an integer >= 20, "
                             f"got {max_region_size}")
        if int(nb_split_attempts) != nb_split_attempts or nb_split_attempts < 1:
            raise ValueError(f"riac: nb_split_attempts must be a positive integer, "
                             f"got {nb_split_attempts}")
        if not 0.0 <= min_dims_range_ratio < 0.5:
            raise ValueError(f"riac: min_dims_range_ratio must lie in [0, 0.5), "
                             f"got {min_dims_range_ratio}")
        if not 0.0 < discard_ratio < 1.0:
            raise ValueError(f"riac: discard_ratio must lie in (0, 1), got {discard_ratio}")
        if not mutation_std > 0.0:
            raise ValueError(f"riac: mutation_std must be positive, got {mutation_std}")
        self.config = {"max_region_size": int(max_region_size),
                       "nb_split_attempts": int(nb_split_attempts),
                       "min_dims_range_ratio": min_dims_range_ratio,
                       "discard_ratio": discard_ratio, "mutation_std": mutation_std}
        d = space.ndim
        # Node i is either split (dim, cut, left, right) or a leaf with a region.
        self._splits: list[tuple[int, float, int, int] | None] = [None]
        self._regions: dict[int, _Region] = {0: _Region(np.zeros(d), np.ones(d))}
        self._leaf_ids: list[int] = [0]
        self._index_leaves()

    def _leaf_of(self, unit: np.ndarray) -> int:
        unit = unit.tolist()  # Python floats: indexing and comparing them is ~5x cheaper
        node = 0
        split = self._splits[0]
        while split is not None:
            dim, cut, left, right = split
            node = left if unit[dim] < cut else right
            split = self._splits[node]
        return node

    def _index_leaves(self) -> None:
        """Rebuild the leaf position table and the ALP array sampling draws from.

        ``_position[node]`` is the node's index in ``_leaf_ids`` (-1 for split nodes);
        ``_cumulative[:_valid]`` holds the running sums of ``_alps`` that are still current
        (every ALP change lowers ``_valid`` to its position).
        """
        self._position = np.full(len(self._splits), -1, dtype=np.int64)
        self._position[self._leaf_ids] = np.arange(len(self._leaf_ids))
        self._alps = np.array([self._regions[i].alp for i in self._leaf_ids])
        self._cumulative = np.empty_like(self._alps)
        self._valid = 0

    def _set_alp(self, leaf: int, alp: float) -> None:
        position = self._position[leaf]
        self._alps[position] = alp
        self._valid = min(self._valid, position)

    def _pick_leaf(self) -> int:
        """A leaf chosen in proportion to its ALP (uniformly when no leaf shows progress).

        The running sums are those of ``np.cumsum`` (sequential additions), recomputed only
        from the first changed position, in a numba loop.
        """
        total = _kernels.running_sum(self._alps, self._cumulative, self._valid)
        self._valid = len(self._alps)
        if total > 0.0:
            index = _kernels.search_right(self._cumulative, self._rng.random() * total)
            index = min(index, len(self._leaf_ids) - 1)
        else:
            index = int(self._rng.integers(len(self._leaf_ids)))
        return self._leaf_ids[index]

    def _propose(self) -> tuple[np.ndarray, dict[str, Any]]:
        mode = self._rng.random()
        d = self.space.ndim
        if 0.1 <= mode < 0.3:
            return self._rng.random(d), {}
        leaf = self._pick_leaf()
        region = self._regions[leaf]
        if mode < 0.1 and region.perfs:
            perfs = region.perfs
            worst = region.units[perfs.index(min(perfs))]  # the first lowest, as min(key=) gave
            point = worst + self.config["mutation_std"] * self._rng.standard_normal(d)
            point = np.minimum(np.maximum(point, region.lo), region.hi)
            return point, {"region": leaf, "mutated": True}
        return region.lo + self._rng.random(d) * region.width, {"region": leaf}

    def _observe(self, task: Task, performance: float) -> None:
        leaf = self._leaf_of(task.unit)
        region = self._regions[leaf]
        region.add(task.unit, performance)
        if len(region.perfs) > self.config["max_region_size"]:
            self._split_or_discard(leaf)
        else:
            self._set_alp(leaf, region.update_alp(self.config["max_region_size"]))

    def _split_or_discard(self, leaf: int) -> None:
        cfg = self.config
        region = self._regions[leaf]
        units, perfs = np.array(region.units), np.array(region.perfs)
        attempts = cfg["nb_split_attempts"]
        dims = self._rng.integers(self.space.ndim, size=attempts)
        cuts = region.lo[dims] + self._rng.random(attempts) * (region.hi[dims] - region.lo[dims])
        left = (units[:, dims] < cuts).T
        n_left = left.sum(axis=1)
        n_right = len(perfs) - n_left
        min_points = cfg["max_region_size"] / 20
        ratio = cfg["min_dims_range_ratio"]
        valid = ((n_left >= min_points) & (n_right >= min_points)
                 & (cuts - region.lo[dims] >= ratio) & (region.hi[dims] - cuts >= ratio))
        if not valid.any():
            region.drop_oldest(int(cfg["max_region_size"] * cfg["discard_ratio"]))
            self._set_alp(leaf, region.update_alp(cfg["max_region_size"]))
            return
        window = cfg["max_region_size"]
        alps = _alp_batch(np.concatenate([left, ~left]), perfs, window)
        gap = np.abs(alps[:attempts] - alps[attempts:])
        score = np.where(valid, n_left * n_right * gap, -1.0)
        best = int(np.argmax(score))
        dim, cut = int(dims[best]), float(cuts[best])
        children = []
        for mask, side in ((left[best], 0), (~left[best], 1)):
            lo, hi = region.lo.copy(), region.hi.copy()
            (hi if side == 0 else lo)[dim] = cut
            child = _Region(lo, hi, [region.units[i] for i in np.flatnonzero(mask)],
                            [region.perfs[i] for i in np.flatnonzero(mask)])
            child.rebuild()
            child.update_alp(window)
            children.append(child)
        left_id, right_id = len(self._splits), len(self._splits) + 1
        self._splits[leaf] = (dim, cut, left_id, right_id)
        self._splits += [None, None]
        del self._regions[leaf]
        self._regions[left_id], self._regions[right_id] = children
        position = int(self._position[leaf])
        self._leaf_ids[position:position + 1] = [left_id, right_id]
        # Shift the positions after the split leaf instead of rebuilding the tables.
        positions = self._position
        positions[positions > position] += 1
        positions[leaf] = -1
        self._position = np.append(positions, [position, position + 1])
        self._alps[position] = children[0].alp
        self._alps = np.insert(self._alps, position + 1, children[1].alp)
        self._cumulative = np.insert(self._cumulative, position + 1, 0.0)  # prefix kept
        self._valid = min(self._valid, position)

    def _metrics(self) -> dict[str, float]:
        return {"riac/regions": float(len(self._leaf_ids)),
                "riac/max_alp": float(self._alps.max())}

    def _algo_state(self) -> dict[str, Any]:
        return {"splits": [None if s is None else list(s) for s in self._splits],
                "leaf_ids": list(self._leaf_ids),
                "regions": [[i, r.lo.tolist(), r.hi.tolist(), [u.tolist() for u in r.units],
                             list(r.perfs)] for i, r in self._regions.items()]}

    def _load_algo_state(self, state: Mapping[str, Any]) -> None:
        self._splits = [None if s is None else (int(s[0]), float(s[1]), int(s[2]), int(s[3]))
                        for s in state["splits"]]
        self._leaf_ids = [int(i) for i in state["leaf_ids"]]
        self._regions = {}
        for i, lo, hi, units, perfs in state["regions"]:
            region = _Region(np.asarray(lo, dtype=float), np.asarray(hi, dtype=float),
                             [np.asarray(u, dtype=float) for u in units],
                             [float(p) for p in perfs])
            region.rebuild()
            region.update_alp(self.config["max_region_size"])
            self._regions[int(i)] = region
        self._index_leaves()
