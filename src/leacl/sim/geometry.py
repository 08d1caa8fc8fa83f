"""Geometry for predicates on raw MuJoCo state: geom masks, contact tests, boxes.

Everything that depends only on the model (which geoms belong to what, box half-sizes, bounding
radii) is computed once when a predicate is compiled; the functions called per evaluation only
read `MjData` arrays. Contact tests are vectorised over `data.contact.geom[:data.ncon]` with
boolean geom masks folded into per-geom codes (`pair_codes`): three numpy calls instead of
robosuite's per-contact Python loop with four `geom_id2name` calls (40-137 µs for LIBERO's
On(obj, obj)).

The two LIBERO box tests (`libero_in_box`, `libero_under`) reproduce `objects/site_object.py`
including its quirks; the axis-aligned boxes (`GeomsBox`, `SiteBox`, `VirtualBox`) serve the
LIBERO+ predicates, which need "is the end effector inside x" for objects and sites alike.
"""

from __future__ import annotations

import mujoco
import numpy as np

BOX = int(mujoco.mjtGeom.mjGEOM_BOX)


# --- model structure ------------------------------------------------------------------------


def subtree_bodies(model: mujoco.MjModel, root: int) -> np.ndarray:
    """Boolean body mask of `root` and all its descendants.

    MuJoCo numbers bodies in depth-first order with parents first, so one pass suffices.
    """
    mask = np.zeros(model.nbody, dtype=bool)
    mask[root] = True
    for body in range(root + 1, model.nbody):
        mask[body] = mask[model.body_parentid[body]]
    return mask


def body_geoms(model: mujoco.MjModel, bodies: np.ndarray,
               collision_only: bool = True) -> np.ndarray:
    """Boolean geom mask of the geoms attached to the bodies in mask `bodies`.

    `collision_only` keeps group-0 geoms, which is exactly robosuite's `contact_geoms` (its XML
    filter takes geoms with group None or "0"); visual geoms (group 1) never collide anyway.
    """
    mask = bodies[model.geom_bodyid].copy()
    if collision_only:
        mask &= model.geom_group == 0
    return mask


# --- contacts -------------------------------------------------------------------------------


def contact_pairs(data: mujoco.MjData) -> np.ndarray:
    """The (ncon, 2) geom ids of the active contacts, as a view (valid until the next step)."""
    return data.contact.geom[: data.ncon]


def pair_codes(mask_a: np.ndarray, mask_b: np.ndarray) -> np.ndarray:
    """Per-geom codes for `any_contact`: bit 0 = in `mask_a`, bit 1 = in `mask_b`.

    Precomputed once per test, so that an evaluation is one gather, one table lookup and one
    reduction, whatever the sizes of the two sets.
    """
    return mask_a.astype(np.uint8) | (mask_b.astype(np.uint8) << 1)


def _pair_table() -> np.ndarray:
    """`table[c1 + 256 * c2]`: does a contact between geoms coded c1 and c2 join the sets?"""
    table = np.zeros(4 * 256, dtype=bool)
    for c1 in range(4):
        for c2 in range(4):
            table[c1 + 256 * c2] = bool((c1 & 1 and c2 & 2) or (c1 & 2 and c2 & 1))
    return table


_PAIR_HIT = _pair_table()


def any_contact(pairs: np.ndarray, codes: np.ndarray) -> bool:
    """True if some contact joins a geom of set A with a geom of set B, in either order
    (`codes = pair_codes(A, B)`); robosuite's `check_contact(A, B)` for named geoms.

    Each gathered row of two uint8 codes is read as one uint16 (c1 + 256·c2 on any byte
    order, since the table is symmetric), so the whole test is three numpy calls.
    """
    return bool(_PAIR_HIT[codes[pairs].view(np.uint16)].any())


def pinches(data: mujoco.MjData, pairs: np.ndarray, left_pad: int, right_pad: int,
            target: np.ndarray, min_cos: float) -> bool:
    """Whether each finger pad presses a geom of mask `target` toward the other pad: some
    contact of the pad with `target` has its normal, oriented pad → target, within
    arccos(`min_cos`) of the line from this pad to the other one. `pairs` is
    `contact_pairs(data)`; MuJoCo's contact normal (first row of `contact.frame`) points from
    geom 1 to geom 2."""
    axis = data.geom_xpos[right_pad] - data.geom_xpos[left_pad]
    length = float(np.linalg.norm(axis))
    if length < 1e-9:
        return False
    normals = data.contact.frame[: len(pairs), :3]
    for pad, toward in ((left_pad, axis / length), (right_pad, -axis / length)):
        as_first = (pairs[:, 0] == pad) & target[pairs[:, 1]]
        as_second = (pairs[:, 1] == pad) & target[pairs[:, 0]]
        if not ((normals[as_first] @ toward >= min_cos).any()
                or (normals[as_second] @ toward <= -min_cos).any()):
            return False
    return True


def codes_except(mask: np.ndarray, allowed: np.ndarray) -> np.ndarray:
    """Codes for "a geom of `mask` touches a geom outside `allowed`" (LIBERO+'s "touches
    something other than the gripper"); a contact between two geoms of `mask` counts, as in
    LIBERO+'s `check_contact_excluding_gripper`. Use with `any_contact`."""
    return pair_codes(mask, ~allowed)


# --- LIBERO's site tests (objects/site_object.py) -------------------------------------------


def libero_in_box(pos: np.ndarray, mat: np.ndarray, size: np.ndarray, point: np.ndarray) -> bool:
    """`SiteObject.in_box`: `point` strictly inside pos ± |mat @ size|, lower z bound minus 1 cm.

    Note `|R·size|` rather than `|R|·size`: for a rotated site this is not the box's extent,
    but it is what LIBERO judges with.
    """
    half = np.abs(mat @ size)
    low = pos - half
    low[2] -= 0.01
    return bool((point > low).all() and (point < pos + half).all())


def libero_under(pos: np.ndarray, mat: np.ndarray, size: np.ndarray, point: np.ndarray,
                 other_height: float = 0.10) -> bool:
    """`SiteObject.under`: `point` rests on the site (LIBERO's On with a region).

    Δ = R·(point − pos), with R and not Rᵀ as in LIBERO (identical at zero yaw);
    size_z − 0.005 < Δz < size_z + 0.10 and |Δxy| < size_xy componentwise.
    """
    delta = mat @ (point - pos)
    return bool(size[2] - 0.005 < delta[2] < size[2] + other_height
                and (np.abs(delta[:2]) < size[:2]).all())


# --- boxes and places -----------------------------------------------------------------------


def inside(low: np.ndarray, high: np.ndarray, point: np.ndarray) -> bool:
    """`point` strictly inside the axis-aligned box [low, high] (all given coordinates)."""
    return bool((point > low).all() and (point < high).all())


class GeomsBox:
    """Axis-aligned box around a set of geoms, positioned by a body (an object or fixture).

    Box geoms contribute their rotated extent (|R|·half-size); every other geom type
    contributes its bounding sphere (`geom_rbound`), as LIBERO+'s `compute_bounding_box` does.
    """

    def __init__(self, model: mujoco.MjModel, body: int, geoms: np.ndarray):
        ids = np.flatnonzero(geoms)
        is_box = model.geom_type[ids] == BOX
        self.body = body
        self._box_ids = ids[is_box]
        self._box_half = model.geom_size[self._box_ids].copy()
        self._ball_ids = ids[~is_box]
        self._ball_radius = model.geom_rbound[self._ball_ids][:, None].copy()

    def position(self, data: mujoco.MjData) -> np.ndarray:
        return data.xpos[self.body]

    def aabb(self, data: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
        lows, highs = [], []
        if self._box_ids.size:
            centre = data.geom_xpos[self._box_ids]
            rot = np.abs(data.geom_xmat[self._box_ids].reshape(-1, 3, 3))
            extent = np.einsum("nij,nj->ni", rot, self._box_half)
            lows.append((centre - extent).min(axis=0))
            highs.append((centre + extent).max(axis=0))
        if self._ball_ids.size:
            centre = data.geom_xpos[self._ball_ids]
            lows.append((centre - self._ball_radius).min(axis=0))
            highs.append((centre + self._ball_radius).max(axis=0))
        if not lows:
            point = data.xpos[self.body]
            return point, point
        if len(lows) == 1:
            return lows[0], highs[0]
        return np.minimum(lows[0], lows[1]), np.maximum(highs[0], highs[1])


class SiteBox:
    """A box site of the model (a BDDL region such as `microwave_1_heating_region`)."""

    def __init__(self, model: mujoco.MjModel, site: int):
        self.site = site
        self.body = int(model.site_bodyid[site])
        self.half = model.site_size[site].copy()

    def position(self, data: mujoco.MjData) -> np.ndarray:
        return data.site_xpos[self.site]

    def frame(self, data: mujoco.MjData) -> np.ndarray:
        return data.site_xmat[self.site].reshape(3, 3)

    def aabb(self, data: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
        centre = data.site_xpos[self.site]
        extent = np.abs(self.frame(data)) @ self.half
        return centre - extent, centre + extent


class VirtualBox:
    """A box fixed to a body by a local offset: the handle/knob sites that LIBERO+ added to
    its fork's XML and leacl keeps as data (`spec.vocabulary.VIRTUAL_SITES`)."""

    def __init__(self, body: int, offset: tuple[float, float, float],
                 half: tuple[float, float, float]):
        self.body = body
        self._offset = np.array(offset, dtype=np.float64)
        self.half = np.array(half, dtype=np.float64)

    def position(self, data: mujoco.MjData) -> np.ndarray:
        return data.xpos[self.body] + self.frame(data) @ self._offset

    def frame(self, data: mujoco.MjData) -> np.ndarray:
        return data.xmat[self.body].reshape(3, 3)

    def aabb(self, data: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
        rot = self.frame(data)
        centre = data.xpos[self.body] + rot @ self._offset
        extent = np.abs(rot) @ self.half
        return centre - extent, centre + extent
