"""Points near segments, in numpy: proximity queries of validation and the check.

``near_segments(points, a, b, reach)`` gives every pair (point, segment) with the point within
``reach`` of the segment. Candidates come from a uniform grid whose cells are about the mean
segment's length: each segment's bounding box (grown by ``reach``) names the cells it covers,
each point the one it falls in, and a sort of the points' cells with a binary search per covered
cell pairs them; the exact distance then decides. From about a hundred segments on this costs
less than an STRtree, which needs a GEOS geometry per segment and point (4,778 boundary edges of
water2's coarse mesh: 1.8 ms against 4.6). Below GRID_MIN segments, or where the grid would give
many candidates per segment (segments of very different lengths, clusters), the STRtree answers.
"""

from __future__ import annotations

import numpy as np
import shapely

from .arrays import ranks, sort_runs

__all__ = ["near_segments", "segment_distance"]

GRID_BUDGET = 64
"""Cells or candidate pairs per segment above which the STRtree answers."""
GRID_MIN = 128
"""Segments below which the STRtree answers (the grid's fixed cost: 0.09 ms; the tree's for 20
segments 0.04 ms, for 100 as the grid's, for 3,200 2.3x the grid's)."""


def segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(P,) distance of points p (P, 2) to segments a -> b (P, 2)."""
    return _distance(p[:, 0], p[:, 1], a[:, 0], a[:, 1], b[:, 0], b[:, 1])


def _distance(px, py, ax, ay, bx, by) -> np.ndarray:
    """:func:`segment_distance` on coordinate arrays (P,) (reductions over a short axis are slow)."""
    abx, aby, apx, apy = bx - ax, by - ay, px - ax, py - ay
    t = np.clip((apx * abx + apy * aby) / np.maximum(abx * abx + aby * aby, np.finfo(float).tiny), 0.0, 1.0)
    return np.hypot(apx - t * abx, apy - t * aby)


def near_segments(points: np.ndarray, a: np.ndarray, b: np.ndarray, reach: float, *, grid: bool = True):
    """Pairs (point ids (K,), segment ids (K,)) of points (P, 2) within ``reach`` of segments
    a -> b (S, 2), by the grid (``grid``) or the STRtree (see the module doc)."""
    points, a, b = (np.asarray(v, dtype=np.float64).reshape(-1, 2) for v in (points, a, b))
    if not len(points) or not len(a):
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    found = _by_grid(points, a, b, reach) if grid and len(a) >= GRID_MIN else None
    return found if found is not None else _by_tree(points, a, b, reach)


def _by_grid(points, a, b, reach):
    """:func:`near_segments` through the grid, or None where the STRtree is the better answer."""
    px, py, ax, ay, bx, by = (np.ascontiguousarray(v[:, k]) for v in (points, a, b) for k in (0, 1))
    x0, x1 = np.minimum(ax, bx) - reach, np.maximum(ax, bx) + reach  # grown bounding boxes (S,)
    y0, y1 = np.minimum(ay, by) - reach, np.maximum(ay, by) + reach
    cell = float(np.hypot(bx - ax, by - ay).mean()) + 2.0 * reach
    ox, oy = min(float(x0.min()), float(px.min())), min(float(y0.min()), float(py.min()))
    top = max(float(x1.max()), float(px.max()), float(y1.max()), float(py.max()))
    if not (cell > 0 and np.isfinite([cell, ox, oy, top]).all() and (top - min(ox, oy)) / cell < 2.0**31):
        return None  # non-finite, or more cells along a side than int64 keys of two indices hold
    cx0, cx1 = ((x0 - ox) // cell).astype(np.int64), ((x1 - ox) // cell).astype(np.int64)
    cy0, cy1 = ((y0 - oy) // cell).astype(np.int64), ((y1 - oy) // cell).astype(np.int64)
    wide = cx1 - cx0 + 1
    covered = wide * (cy1 - cy0 + 1)  # cells each segment's box covers
    if int(covered.sum()) > GRID_BUDGET * len(ax):
        return None
    at_x, at_y = ((px - ox) // cell).astype(np.int64), ((py - oy) // cell).astype(np.int64)
    height = int(max(cy1.max(), at_y.max())) + 1
    order, keys, first = sort_runs(at_x * height + at_y)  # points by cell
    cells, start = keys[first], np.flatnonzero(first)
    size = np.diff(np.append(start, len(keys)))
    seg, k = ranks(covered)
    wanted = (cx0[seg] + k % wide[seg]) * height + cy0[seg] + k // wide[seg]
    slot = np.minimum(np.searchsorted(cells, wanted), len(cells) - 1)
    count = np.where(cells[slot] == wanted, size[slot], 0)
    if int(count.sum()) > GRID_BUDGET * len(ax):
        return None
    which, j = ranks(count)
    pair_seg, pair_point = seg[which], order[start[slot[which]] + j]
    qx, qy = px[pair_point], py[pair_point]
    inside = (qx >= x0[pair_seg]) & (qx <= x1[pair_seg]) & (qy >= y0[pair_seg]) & (qy <= y1[pair_seg])
    pair_seg, pair_point = pair_seg[inside], pair_point[inside]
    near = _distance(px[pair_point], py[pair_point], ax[pair_seg], ay[pair_seg], bx[pair_seg], by[pair_seg]) <= reach
    pair_point, pair_seg = pair_point[near], pair_seg[near]
    order = np.lexsort((pair_seg, pair_point))  # as the tree gives them: by point, then segment
    return pair_point[order], pair_seg[order]


def _by_tree(points, a, b, reach):
    """:func:`near_segments` through an STRtree of the segments (GEOS's exact distance)."""
    tree = shapely.STRtree(shapely.linestrings(np.stack([a, b], axis=1)))
    return tree.query(shapely.points(points), predicate="dwithin", distance=reach)
