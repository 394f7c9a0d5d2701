r"""Coarse-mesh smoothing: move nodes so the coarse quads come close to squares.

Two kinds of vectorised sweep, each over all nodes at once:

- length-weighted Laplacian: a node goes to the mean of its edge neighbours weighted by edge length;
- ideal-square (in the spirit of GETMe, Vartziotis et al.): every quad proposes, for each corner,
  the corner of its least-squares best-fit square (same centre, rotation and size fitted); a node
  goes to the mean of its quads' proposals::

        quad corners z_k (complex)      r = (-1-1j, 1-1j, 1+1j, -1+1j)
        centre c = mean z_k             a = sum conj(r_k) (z_k - c) / 8
        proposal z_k' = c + a r_k       (rotation + scale of the best square)

then a max-min pass: a few rounds in which independent nodes of the worst quads each try 17
positions and keep the one that maximises the smallest scaled Jacobian around them.

Nodes on the boundary: input vertices stay fixed; nodes inside an input edge slide along that
edge only, kept between their boundary neighbours. Nodes whose quads are all squares to within
``settled`` do not move, so exact squares stay exact. After every sweep the quads that became
non-convex, or whose scaled Jacobian fell below the worst one before smoothing, have their nodes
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

    Only the quads ``corners`` (K, 4) are scored; returns the accepted positions (N, 2) and the
    scaled Jacobian of those quads there (K,).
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


def _lift_worst(xy, corners, movable, slide_dir, rounds: int, below: float):
    """Max-min optimisation of the nodes of quads scoring under ``below``.

    Each round takes an independent set of their movable nodes (each the worst-ranked candidate
    in all its quads, so no two share a quad) and moves each to whichever of 17 trial positions
    (the current one, 8 directions x 2 radii scaled to its edges; along the input edge only for
    sliding nodes, whose ``slide_dir`` (N, 2) is the unit edge direction, zero elsewhere)
    maximises the smallest scaled Jacobian of its quads. No quad's score falls below the
    smallest score around the node before the move.
    """
    n = len(xy)
    angle = np.arange(8) * np.pi / 4
    unit = np.column_stack([np.cos(angle), np.sin(angle)])
    steps = np.concatenate([np.zeros((1, 2))] + [r * unit for r in (0.25, 0.06)])  # (K, 2)
    k = len(steps)
    incidence = np.argsort(corners.ravel(), kind="stable")  # (4M,) slots 4 q + corner, by node
    inc_node = corners.ravel()[incidence]
    inc_start = np.flatnonzero(np.r_[True, inc_node[1:] != inc_node[:-1]])
    nodes = inc_node[inc_start]  # (U,) nodes used by quads
    inc_quad = incidence // 4
    inc_group = np.repeat(np.arange(len(nodes)), np.diff(np.r_[inc_start, len(inc_node)]))
    candidate_nodes = movable[nodes]
    big = np.iinfo(np.int64).max
    for _ in range(rounds):
        sj = scaled_jacobian(xy, corners)
        worst = np.minimum.reduceat(sj[inc_quad], inc_start)  # (U,)
        cand = np.flatnonzero(candidate_nodes & (worst < below))
        if not len(cand):
            break
        rank = np.full(n, big, dtype=np.int64)
        rank[nodes[cand[np.lexsort((cand, worst[cand]))]]] = np.arange(len(cand))
        best = rank[corners].min(axis=1)  # (M,) best-ranked candidate of every quad
        around = np.minimum.reduceat(best[inc_quad], inc_start)  # (U,)
        chosen = cand[around[cand] == rank[nodes[cand]]]  # indices into nodes
        pick = np.isin(inc_group, chosen)
        slot, group = incidence[pick], inc_group[pick]
        first = np.flatnonzero(np.r_[True, group[1:] != group[:-1]])
        quad, corner, node = slot // 4, slot % 4, nodes[group]
        p = xy[corners[quad]]  # (R, 4, 2)
        edge = np.sqrt(((p[:, [1, 2, 3, 0]] - p) ** 2).sum(axis=2)).mean(axis=1)
        local = np.minimum.reduceat(edge, first)  # (S,)
        direction = slide_dir[node[first]]
        offsets = np.where(
            (direction != 0).any(axis=1)[:, None, None],
            steps[None, :, :1] * direction[:, None, :],  # sliding: along the input edge only
            steps[None],
        ) * local[:, None, None]  # (S, K, 2)
        row_node = np.repeat(np.arange(len(first)), np.diff(np.r_[first, len(group)]))
        trial = np.repeat(p[:, None], k, axis=1)  # (R, K, 4, 2)
        trial[np.arange(len(slot)), :, corner] = xy[node][:, None, :] + offsets[row_node]
        score = scaled_jacobian(trial.reshape(-1, 2), np.arange(4 * len(slot) * k).reshape(-1, 4))
        score = np.minimum.reduceat(score.reshape(len(slot), k), first, axis=0)  # (S, K)
        move = np.argmax(score, axis=1)
        xy = xy.copy()
        xy[node[first]] += offsets[np.arange(len(first)), move]
    return xy


def smooth(
    mesh: Mesh,
    sweeps: int = 8,
    laplacian_sweeps: int = 2,
    settled: float = 1e-5,
    lift_rounds: int = 4,
    lift_below: float = 0.9,
) -> Mesh:
    """A copy of the quad4 ``mesh`` with its nodes moved towards square quads (see module doc).

    Node ids, cells and boundary tags are unchanged; input vertices stay where they are and
    boundary nodes stay on their input edge. No quad gets a scaled Jacobian below the smallest
    one of ``mesh``. Nodes whose quads all score above 1 - ``settled`` are left alone in a sweep
    (squares stay exact squares; the work goes where the mesh is irregular). Last,
    ``lift_rounds`` rounds of max-min optimisation move the nodes of quads scoring under
    ``lift_below`` (:func:`_lift_worst`).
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
        active = np.flatnonzero(restless[corners].any(axis=1))  # every quad of a restless node
        if sweep < laplacian_sweeps:
            near = edges[restless[edges].any(axis=1)]
            target = _neighbour_mean(xy, near, n)
        else:
            target = _ideal_square(xy, corners[active], n)
        still = pinned | ~restless
        target[still] = xy[still]
        if len(slide):
            a, b = xy[prv], xy[nxt]
            d = b - a
            t = ((target[slide] - a) * d).sum(axis=1) / (d * d).sum(axis=1)
            target[slide] = np.where(still[slide, None], xy[slide], a + np.clip(t, 0.25, 0.75)[:, None] * d)
        xy, sj[active] = _accept(xy, target, corners[active], floor)
    slide_dir = np.zeros((n, 2))
    if len(slide):
        d = xy[nxt] - xy[prv]
        slide_dir[slide] = d / np.linalg.norm(d, axis=1)[:, None]
    xy = _lift_worst(xy, corners, ~pinned, slide_dir, lift_rounds, lift_below)
    return mesh.replace(points=xy)
