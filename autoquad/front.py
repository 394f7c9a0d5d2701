r"""Front stage: a validated Domain becomes a conforming coarse mesh of convex, CCW quads.

``split``: a constrained quality triangulation (Shewchuk's Triangle, minimum-angle bound, holes
respected), then every triangle into three quads through its edge midpoints and centroid::

          c                      each triangle (a, b, c), CCW, gives
         / \                       (a, m_ab, g, m_ca), (b, m_bc, g, m_ab), (c, m_ca, g, m_bc)
     m_ca   m_bc                 midpoints are shared with the neighbouring triangle, so the
       /  g  \                   quad mesh is conforming; each quad is convex because the three
      a--m_ab-b                  vectors g -> m sum to zero.

``manual``: the paper's mode, where the user gives the coarse quads; they are checked later.

Boundary edges carry the input ring and input edge they lie on (Triangle's segment markers).
"""

from __future__ import annotations

import numpy as np
import triangle

from .errors import OptionError
from .geometry import Domain, as_domain
from .mesh import Mesh, edge_table

__all__ = ["triangulate", "split", "manual", "FRONTS"]

MARKER_OFFSET = 2  # Triangle reserves markers 0 and 1


def _pslg(domain: Domain, part: int):
    """Vertices, segments, segment ids (global ring, edge) and hole points of one part."""
    rings = domain.rings()
    first_ring = next(r for r, (p, _) in enumerate(rings) if p == part)
    verts, segs, ring_ids, edge_ids = [], [], [], []
    offset = 0
    for r, (p, coords) in enumerate(rings):
        if p != part:
            continue
        n = len(coords)
        verts.append(coords)
        local = np.arange(n)
        segs.append(offset + np.stack([local, (local + 1) % n], axis=1))
        ring_ids.append(np.full(n, r))
        edge_ids.append(local)
        offset += n
    poly = domain.polygon.geoms[part]
    holes = np.array([np.asarray(h.representative_point().coords[0]) for h in map(type(poly), poly.interiors)])
    return (
        np.concatenate(verts),
        np.concatenate(segs),
        np.concatenate(ring_ids),
        np.concatenate(edge_ids),
        holes.reshape(-1, 2),
        first_ring,
    )


def triangulate(domain, min_angle: float = 30.0, max_area: float | None = None):
    """Constrained quality triangulation of every part of ``domain``.

    Returns points (N, 2), triangles (T, 3) CCW, and for the triangle edges on the boundary:
    seg_edges (S, 2), seg_ring (S,), seg_edge (S,). Parts are triangulated apart, so parts that
    touch at a point do not share a node.
    """
    domain = as_domain(domain)
    if not 0.0 < min_angle <= 33.0:
        raise OptionError(f"min_angle: expected a value in (0, 33] degrees (Triangle may not terminate above), got {min_angle}")
    points, tris, seg_edges, seg_ring, seg_edge = [], [], [], [], []
    offset = 0
    for part in range(len(domain.polygon.geoms)):
        verts, segs, ring_ids, edge_ids, holes, _ = _pslg(domain, part)
        steiner_cap = 50 * len(verts) + 20000
        opts = f"pq{min_angle:g}S{steiner_cap}Q"
        if max_area is not None:
            opts += f"a{max_area:.17g}"
        pslg = dict(vertices=verts, segments=segs, segment_markers=np.arange(len(segs)) + MARKER_OFFSET)
        if len(holes):
            pslg["holes"] = holes
        out = triangle.triangulate(pslg, opts)
        source = out["segment_markers"].ravel() - MARKER_OFFSET
        points.append(out["vertices"])
        tris.append(out["triangles"] + offset)
        seg_edges.append(out["segments"] + offset)
        seg_ring.append(ring_ids[source])
        seg_edge.append(edge_ids[source])
        offset += len(out["vertices"])
    points = np.concatenate(points)
    tris = np.concatenate(tris).astype(np.int64)
    a, b, c = (points[tris[:, k]] for k in range(3))
    clockwise = (b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0] < 0
    tris[clockwise] = tris[clockwise][:, ::-1]
    return (
        points,
        tris,
        np.concatenate(seg_edges).astype(np.int64),
        np.concatenate(seg_ring).astype(np.int64),
        np.concatenate(seg_edge).astype(np.int64),
    )


def _triangle_edges(tris: np.ndarray, n_points: int):
    """Unique edges of triangles: keys (E,), and the edge id of each triangle side (T, 3)."""
    ends = tris[:, [[0, 1], [1, 2], [2, 0]]]
    keys = np.minimum(ends[..., 0], ends[..., 1]) * n_points + np.maximum(ends[..., 0], ends[..., 1])
    uniq, inverse = np.unique(keys.ravel(), return_inverse=True)
    return uniq, inverse.reshape(-1, 3)


def split(domain, min_angle: float = 30.0, max_area: float | None = None) -> Mesh:
    """Coarse all-quad mesh: triangulate, then split every triangle into three quads."""
    domain = as_domain(domain)
    points, tris, seg_edges, seg_ring, seg_edge = triangulate(domain, min_angle, max_area)
    n, t = len(points), len(tris)
    keys, tri_edge = _triangle_edges(tris, n)
    lo, hi = keys // n, keys % n
    mid = n + tri_edge  # (T, 3): node id of the midpoint of side ab, bc, ca
    centre = n + len(keys) + np.arange(t)
    quads = np.stack(
        [
            np.stack([tris[:, 0], mid[:, 0], centre, mid[:, 2]], axis=1),
            np.stack([tris[:, 1], mid[:, 1], centre, mid[:, 0]], axis=1),
            np.stack([tris[:, 2], mid[:, 2], centre, mid[:, 1]], axis=1),
        ],
        axis=1,
    ).reshape(-1, 4)
    coords = np.concatenate([points, 0.5 * (points[lo] + points[hi]), points[tris].mean(axis=1)])

    # boundary: quad edges used once; the midpoint end tells which triangle edge they halve
    table = edge_table(quads, len(coords))
    cell, local = np.nonzero(table.counts[table.cell_edges] == 1)
    b_edges = quads[cell[:, None], np.array([[0, 1], [1, 2], [2, 3], [3, 0]])[local]]
    half_of = np.where(b_edges[:, 0] >= n, b_edges[:, 0], b_edges[:, 1]) - n
    seg_keys = np.minimum(seg_edges[:, 0], seg_edges[:, 1]) * n + np.maximum(seg_edges[:, 0], seg_edges[:, 1])
    order = np.argsort(seg_keys)
    where = order[np.searchsorted(seg_keys, keys[half_of], sorter=order)]
    return Mesh(
        coords,
        quads,
        "quad4",
        boundary_edges=b_edges,
        boundary_ring=seg_ring[where],
        boundary_segment=seg_edge[where],
        ring_names=domain.ring_names,
        edge_names=domain.edge_names,
        domain=domain.polygon,
    )


def manual(points, quads, domain=None) -> Mesh:
    """The paper's manual mode: user-given coarse quads (points (N, 2), quads (C, 4))."""
    mesh = Mesh(points, quads)
    if mesh.kind != "quad4":
        raise OptionError(f"manual coarse quads: expected (C, 4) cells, got width {mesh.cells.shape[1]}")
    if domain is None:
        return mesh
    return mesh.replace(domain=as_domain(domain).polygon)


FRONTS = {"split": split}
