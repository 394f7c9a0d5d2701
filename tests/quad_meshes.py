"""Meshes built by hand for the quality, report and plot tests (independent of the pipeline).

- ``grid``: a structured nx x ny quad mesh of a rectangle;
- ``split_triangles``: a real unstructured all-quad mesh of a polygon: Triangle's quality
  triangulation, each triangle cut into three quads through its centroid and edge midpoints;
- ``upgrade``: the same mesh as a higher-order kind, extra nodes on each element's bilinear map,
  shared nodes merged (straight-sided elements, Gmsh node order).
"""

from __future__ import annotations

import numpy as np
import shapely
import triangle

from autoquad.elements import element
from autoquad.mesh import Mesh

NINE_GON = np.array(
    [(0.25, 0), (0.75, 0.5), (0.75, 0), (1, 0.5), (0.875, 0.625), (0.75, 0.75), (0.75, 0.85), (0.5, 1), (0, 0.75), (0.25, 0.5)]
)
"""The paper's nonconvex 9-gon (ten vertices, one collinear)."""


def grid(nx: int = 3, ny: int = 2, width: float = 3.0, height: float = 2.0) -> Mesh:
    x, y = np.meshgrid(np.linspace(0, width, nx + 1), np.linspace(0, height, ny + 1), indexing="ij")
    points = np.stack([x.ravel(), y.ravel()], axis=1)
    ids = np.arange(len(points)).reshape(nx + 1, ny + 1)
    cells = np.stack([ids[:-1, :-1].ravel(), ids[1:, :-1].ravel(), ids[1:, 1:].ravel(), ids[:-1, 1:].ravel()], axis=1)
    return Mesh(points, cells, coarse_cells=np.arange(len(cells)) // 2)


def split_triangles(ring: np.ndarray = NINE_GON, max_area: float = 0.01) -> Mesh:
    """All-quad mesh of the polygon ``ring`` (n, 2), counter-clockwise quads; coarse cell = triangle."""
    n = len(ring)
    segments = np.stack([np.arange(n), (np.arange(n) + 1) % n], axis=1)
    tri = triangle.triangulate({"vertices": ring, "segments": segments}, f"pq30a{max_area}")
    verts, tris = tri["vertices"], tri["triangles"]
    ends = np.sort(tris[:, [[0, 1], [1, 2], [2, 0]]], axis=2).reshape(-1, 2)
    edges, inverse = np.unique(ends, axis=0, return_inverse=True)
    mid_ids = len(verts) + inverse.reshape(-1, 3)  # midpoint of edge (k, k+1) of each triangle
    centre_ids = len(verts) + len(edges) + np.arange(len(tris))
    points = np.concatenate([verts, verts[edges].mean(axis=1), verts[tris].mean(axis=1)])
    # corner k, midpoint of edge k, centre, midpoint of edge k-1: counter-clockwise like the triangle
    cells = np.stack(
        [np.stack([tris[:, k], mid_ids[:, k], centre_ids, mid_ids[:, (k - 1) % 3]], axis=1) for k in range(3)],
        axis=1,
    ).reshape(-1, 4)
    return Mesh(points, cells, coarse_cells=np.repeat(np.arange(len(tris)), 3), domain=shapely.Polygon(ring))


def upgrade(mesh: Mesh, kind: str) -> Mesh:
    """``mesh`` (quad4) as ``kind``: nodes at the bilinear images of the kind's reference nodes."""
    ref = element(kind).nodes
    bilinear = element("quad4").shape(ref)  # (k, 4)
    placed = np.einsum("kc,mcd->mkd", bilinear, mesh.points[mesh.corners]).reshape(-1, 2)
    scale = np.abs(mesh.points).max()
    keys = np.round(placed / scale * 1e9).astype(np.int64)
    _, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    cells = inverse.reshape(len(mesh.cells), -1)
    return Mesh(placed[first], cells, kind=kind, coarse_cells=mesh.coarse_cells, domain=mesh.domain)
