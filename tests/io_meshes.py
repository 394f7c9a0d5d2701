"""Test meshes for the io tests, built without the pipeline: structured quads on polygonal domains.

``lshape_with_hole(n, kind)``: the L [0,3]^2 minus [1.5,3]^2 with the square hole [0.5,1]^2,
cells of size 0.5/n, interior corners moved by a smooth map that fixes every line x or y = k/2
(so the boundary stays put and cells are general quadrilaterals), then higher-order nodes placed on
each cell's bilinear map (shared edge nodes stored once). Boundary tags: ring "outer" with named
edges, ring "hole-0" without.
"""

from __future__ import annotations

import numpy as np

from autoquad.elements import element
from autoquad.mesh import Mesh, edge_table

OUTER = np.array([[0, 0], [3, 0], [3, 1.5], [1.5, 1.5], [1.5, 3], [0, 3]], dtype=float)
HOLE = np.array([[0.5, 0.5], [0.5, 1], [1, 1], [1, 0.5]], dtype=float)  # clockwise
OUTER_EDGES = ("bottom", "right", "step-top", "step-side", "top", "left")


def bilinear(corners: np.ndarray, xi: np.ndarray) -> np.ndarray:
    """(M, S, 2) points of the bilinear maps of quads (M, 4, 2) at reference points xi (S, 2)."""
    n = element("quad4").shape(xi)  # (S, 4)
    return np.einsum("sk,mkd->msd", n, corners)


def upgrade(points: np.ndarray, quads: np.ndarray, kind: str):
    """Points and cells of ``kind`` with every extra node on its cell's bilinear map."""
    el = element(kind)
    p = el.order
    if p == 1:
        return points, quads
    table = edge_table(quads, len(points))
    t = np.arange(1, p) / p
    a, b = points[table.edges[:, 0]], points[table.edges[:, 1]]
    edge_pts = a[:, None] + t[None, :, None] * (b - a)[:, None]  # (E, p-1, 2) from lo to hi
    edge_ids = len(points) + np.arange(len(table.edges) * (p - 1)).reshape(-1, p - 1)
    local = np.where(table.forward[..., None], edge_ids[table.cell_edges], edge_ids[table.cell_edges][..., ::-1])
    n_inner = el.n_nodes - 4 * p
    inner_xi = el.nodes[4 * p :]
    inner_pts = bilinear(points[quads], inner_xi).reshape(-1, 2)
    start = len(points) + edge_ids.size
    inner_ids = start + np.arange(len(quads) * n_inner).reshape(len(quads), n_inner)
    cells = np.concatenate([quads, local.reshape(len(quads), -1), inner_ids], axis=1)
    return np.concatenate([points, edge_pts.reshape(-1, 2), inner_pts]), cells


def _classify(points, edges, rings):
    """Ring and segment of each boundary edge (B, 2) by its midpoint's nearest ring segment."""
    mid = points[edges].mean(axis=1)
    best = np.full(len(mid), np.inf)
    ring = np.zeros(len(mid), dtype=np.int64)
    segment = np.zeros(len(mid), dtype=np.int64)
    for r, verts in enumerate(rings):
        a, b = verts, np.roll(verts, -1, axis=0)
        d = b - a
        s = np.clip(np.einsum("msd,sd->ms", mid[:, None] - a[None], d) / (d * d).sum(1), 0, 1)
        dist = np.linalg.norm(mid[:, None] - (a[None] + s[..., None] * d[None]), axis=2)
        near, arg = dist.min(1), dist.argmin(1)
        better = near < best
        best, ring[better], segment[better] = np.where(better, near, best), r, arg[better]
    return ring, segment


def lshape_with_hole(n: int = 2, kind: str = "quad4", wobble: float = 0.04) -> Mesh:
    h = 0.5 / n
    g = np.arange(0, 3 + h / 2, h)
    x, y = np.meshgrid(g, g, indexing="ij")
    k = len(g)
    ids = np.arange(k * k).reshape(k, k)
    quads = np.stack([ids[:-1, :-1], ids[1:, :-1], ids[1:, 1:], ids[:-1, 1:]], axis=-1).reshape(-1, 4)
    cx, cy = (x[:-1, :-1] + h / 2).ravel(), (y[:-1, :-1] + h / 2).ravel()
    keep = ~((cx > 1.5) & (cy > 1.5)) & ~((cx > 0.5) & (cx < 1) & (cy > 0.5) & (cy < 1))
    quads = quads[keep]
    used, quads = np.unique(quads, return_inverse=True)
    quads = quads.reshape(-1, 4)
    pts = np.stack([x.ravel(), y.ravel()], axis=1)[used]
    pts = pts + wobble * np.sin(2 * np.pi * pts[:, ::-1]) * np.sin(2 * np.pi * pts) * [1, -1]
    points, cells = upgrade(pts, quads, kind)
    base = Mesh(points, cells, kind)
    ring, segment = _classify(points, base.boundary_edges, [OUTER, HOLE])
    return Mesh(
        points, cells, kind, base.boundary_edges, ring, segment,
        ring_names=("outer", "hole-0"), edge_names=(OUTER_EDGES, None),
    )
