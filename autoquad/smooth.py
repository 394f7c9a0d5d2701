r"""Coarse-mesh smoothing: move nodes so the coarse quads come close to squares.

Two vectorised sweeps, both over all nodes at once:

- length-weighted Laplacian: a node goes to the mean of its edge neighbours weighted by edge length;
- ideal-square (in the spirit of GETMe, Vartziotis et al.): every quad proposes, for each corner,
  the corner of its least-squares best-fit square (same centre, rotation and size fitted); a node
  goes to the mean of its quads' proposals::

        quad corners z_k (complex)      r = (-1-1j, 1-1j, 1+1j, -1+1j)
        centre c = mean z_k             a = sum conj(r_k) (z_k - c) / 8
        proposal z_k' = c + a r_k       (rotation + scale of the best square)

Nodes on the boundary: input vertices stay fixed; nodes inside an input edge slide along that
edge only, kept between their boundary neighbours. After every sweep the quads that became
non-convex, or whose scaled Jacobian fell below the worst one before the sweep, have their nodes
put back (repeated until none), so the mesh stays valid and its minimum never drops.
"""

from __future__ import annotations

import numpy as np

from .errors import OptionError
from .mesh import Mesh

__all__ = ["smooth", "scaled_jacobian"]

SQUARE = np.array([-1 - 1j, 1 - 1j, 1 + 1j, -1 + 1j])


def scaled_jacobian(points: np.ndarray, corners: np.ndarray) -> np.ndarray:
    """(M,) Verdict scaled Jacobian: min over corners of L_{k-1} x L_k / (|L_{k-1}| |L_k|)."""
    x, y = points[corners, 0], points[corners, 1]  # (M, 4) each
    ex, ey = x[:, [1, 2, 3, 0]] - x, y[:, [1, 2, 3, 0]] - y  # edge k leaves corner k
    length = np.sqrt(ex * ex + ey * ey)
    px, py, plen = ex[:, [3, 0, 1, 2]], ey[:, [3, 0, 1, 2]], length[:, [3, 0, 1, 2]]
    norm = length * plen
    return ((px * ey - py * ex) / np.where(norm > 0, norm, np.inf)).min(axis=1)


def _boundary_roles(mesh: Mesh):
    """Sliding nodes (S,) with their previous and next boundary nodes (S,), and fixed nodes (F,)."""
    edges = mesh.boundary_edges
    n = mesh.n_points
    out_count = np.bincount(edges[:, 0], minlength=n)
    in_count = np.bincount(edges[:, 1], minlength=n)
    on_boundary = np.flatnonzero((out_count + in_count) > 0)
    nxt = np.full(n, -1, dtype=np.int64)
    prv = np.full(n, -1, dtype=np.int64)
    out_edge = np.full(n, -1, dtype=np.int64)
    in_edge = np.full(n, -1, dtype=np.int64)
    nxt[edges[:, 0]], out_edge[edges[:, 0]] = edges[:, 1], np.arange(len(edges))
    prv[edges[:, 1]], in_edge[edges[:, 1]] = edges[:, 0], np.arange(len(edges))
    simple = (out_count[on_boundary] == 1) & (in_count[on_boundary] == 1)
    cand = on_boundary[simple]
    same = (mesh.boundary_ring[out_edge[cand]] == mesh.boundary_ring[in_edge[cand]]) & (
        mesh.boundary_segment[out_edge[cand]] == mesh.boundary_segment[in_edge[cand]]
    ) & (mesh.boundary_segment[out_edge[cand]] >= 0)
    slide = cand[same]
    fixed = np.setdiff1d(on_boundary, slide)
    return slide, prv[slide], nxt[slide], fixed


def _neighbour_mean(points, edges, n):
    """(N, 2) length-weighted mean of edge neighbours."""
    d = points[edges[:, 1]] - points[edges[:, 0]]
    w = np.sqrt((d * d).sum(axis=1))
    ends = edges.ravel()
    other = edges[:, ::-1].ravel()
    ww = np.repeat(w, 2)
    total = np.bincount(ends, weights=ww, minlength=n)
    acc = np.stack([np.bincount(ends, weights=ww * points[other, k], minlength=n) for k in range(2)], axis=1)
    return acc / np.where(total > 0, total, 1.0)[:, None]


def _ideal_square(points, corners, n):
    """(N, 2) mean over incident quads of the corner of each quad's best-fit square."""
    z = points[corners, 0] + 1j * points[corners, 1]  # (M, 4)
    centre = z.mean(axis=1, keepdims=True)
    fit = (np.conj(SQUARE) * (z - centre)).sum(axis=1, keepdims=True) / 8.0
    target = (centre + fit * SQUARE).ravel()
    ids = corners.ravel()
    count = np.bincount(ids, minlength=n)
    xy = np.stack(
        [np.bincount(ids, weights=target.real, minlength=n), np.bincount(ids, weights=target.imag, minlength=n)],
        axis=1,
    )
    return xy / np.maximum(count, 1)[:, None]


def _accept(old, new, corners, floor):
    """Put back the nodes of quads that fall below ``floor`` (or turn invalid); repeat until none.

    Returns the accepted positions (N, 2) and the scaled Jacobian of every quad there (M,).
    """
    moved = new.copy()
    while True:
        sj = scaled_jacobian(moved, corners)
        bad = ~(sj >= floor)
        if not bad.any():
            return moved, sj
        back = np.unique(corners[bad].ravel())
        back = back[(moved[back] != old[back]).any(axis=1)]
        if not len(back):
            return moved, sj
        moved[back] = old[back]


def smooth(mesh: Mesh, sweeps: int = 8, laplacian_sweeps: int = 2, settled: float = 1e-3) -> Mesh:
    """A copy of the quad4 ``mesh`` with its nodes moved towards square quads (see module doc).

    Node ids, cells and boundary tags are unchanged; input vertices stay where they are and
    boundary nodes stay on their input edge. No quad gets a scaled Jacobian below the smallest
    one of ``mesh``. Nodes whose quads all score above 1 - ``settled`` are left alone in a sweep
    (squares stay exact squares; the work goes where the mesh is irregular).
    """
    if mesh.kind != "quad4":
        raise OptionError(f"smooth: expected a quad4 (coarse) mesh, got {mesh.kind}")
    n = mesh.n_points
    corners = mesh.corners
    if not len(corners):
        return mesh
    slide, prv, nxt, fixed = _boundary_roles(mesh)
    pinned = np.zeros(n, dtype=bool)
    pinned[fixed] = True
    edges = mesh.edge_table.edges
    xy = mesh.points.copy()
    sj = scaled_jacobian(xy, corners)
    floor = max(min(float(sj.min()), 1.0) - 1e-12, 1e-6)
    for sweep in range(laplacian_sweeps + sweeps):
        restless = np.bincount(corners[sj < 1.0 - settled].ravel(), minlength=n) > 0
        if not restless.any():
            break
        if sweep < laplacian_sweeps:
            target = _neighbour_mean(xy, edges, n)
        else:
            target = _ideal_square(xy, corners, n)
        still = pinned | ~restless
        target[still] = xy[still]
        if len(slide):
            a, b = xy[prv], xy[nxt]
            d = b - a
            t = ((target[slide] - a) * d).sum(axis=1) / (d * d).sum(axis=1)
            target[slide] = np.where(still[slide, None], xy[slide], a + np.clip(t, 0.25, 0.75)[:, None] * d)
        xy, sj = _accept(xy, target, corners, floor)
    return mesh.replace(points=xy)
