"""A Mesh as a scikit-fem mesh in memory (``Mesh.to_skfem()``): tags as ``boundaries``, regions as ``subdomains``.

    autoquad   scikit-fem                 geometry
    quad4      MeshQuad1                  points and cells as they are (node ids kept)
    quad9      MeshQuad2                  scikit-fem's quad9 order is Gmsh's (corners, edge
                                          nodes of local edges 0-1, 1-2, 2-3, 3-0, centre)
    quad8      MeshQuad2                  plus each element's centre on its serendipity map,
                                          x(0, 0) = sum(edge nodes) / 2 - sum(corners) / 4: the
                                          biquadratic map through the nine nodes is the
                                          serendipity map itself (use ElementQuadS2 or Quad2)
    others     none                       scikit-fem has no cubic or quartic quadrilateral
                                          geometry: FormatError

MeshQuad2 numbers its nodes its own way: corners first (in increasing autoquad id), then a node
per facet and one per element. ``Basis(m, ElementQuad2()).element_dofs[:, e]`` lists element e's
nodes in autoquad's order, so ``u[basis.element_dofs.T]`` lines up with ``mesh.cells``.

``boundaries``: every edge tag (ring names, input-edge names, interfaces "a|b"; they may overlap)
as an array of scikit-fem facet indices, in the order of the tagged edges (boundary edges, then
interface edges; an interface's facets are interior facets, for integrals over it).
``subdomains``: every region's element indices.
"""

from __future__ import annotations

import numpy as np

from ..boundary import tag_table, tagged_edges
from ..errors import ConformityError, FormatError
from ..extras import require

__all__ = ["to_skfem", "SKFEM_KINDS", "facet_ids"]

SKFEM_KINDS = ("quad4", "quad8", "quad9")


def _serendipity_centres(mesh) -> np.ndarray:
    """(M, 2) image of the reference centre under each quad8 element's own map."""
    nodes = mesh.points[mesh.cells]  # (M, 8, 2)
    return 0.5 * nodes[:, 4:].sum(axis=1) - 0.25 * nodes[:, :4].sum(axis=1)


def facet_ids(skmesh, vertex_of: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """(B,) index into ``skmesh.facets`` of each corner edge ``edges`` (B, 2) given in autoquad ids.

    vertex_of  (N,) scikit-fem vertex of each autoquad node (-1 for nodes that are no corner)
    """
    facets = np.sort(skmesh.facets, axis=0)
    base = np.int64(skmesh.p.shape[1])
    keys = facets[0].astype(np.int64) * base + facets[1]
    order = np.argsort(keys)
    ends = np.sort(vertex_of[edges], axis=1)
    wanted = ends[:, 0] * base + ends[:, 1]
    pos = np.minimum(np.searchsorted(keys[order], wanted), len(keys) - 1)
    missing = (keys[order][pos] != wanted) | (ends[:, 0] < 0)
    if missing.any():
        b = int(np.flatnonzero(missing)[0])
        raise ConformityError(
            f"boundary edge {b} {edges[b].tolist()}: expected a facet of the scikit-fem mesh, found none "
            f"({int(missing.sum())} such edges)"
        )
    return order[pos]


def to_skfem(mesh):
    """``mesh`` as a scikit-fem MeshQuad1 / MeshQuad2 with ``boundaries`` (see the module docstring)."""
    if mesh.kind not in SKFEM_KINDS:
        raise FormatError(
            f"scikit-fem has no {mesh.kind} geometry: its quadrilateral meshes are MeshQuad1 and MeshQuad2, "
            f"which hold {', '.join(SKFEM_KINDS)}; mesh with kind='quad9' (or 'quad4', 'quad8') for scikit-fem"
        )
    skfem = require("skfem", "Mesh.to_skfem()")
    points, cells = mesh.points, mesh.cells
    if mesh.kind == "quad8":
        points = np.concatenate([points, _serendipity_centres(mesh)])
        cells = np.column_stack([cells, mesh.n_points + np.arange(mesh.n_cells)])
    kind = skfem.MeshQuad1 if mesh.kind == "quad4" else skfem.MeshQuad2
    # (2, N) and (k, M) C-contiguous, as scikit-fem stores them (else it copies and warns)
    skmesh = kind(np.ascontiguousarray(points.T), np.ascontiguousarray(cells.T, dtype=np.int32))
    vertex_of = np.full(mesh.n_points, -1, dtype=np.int64)
    vertex_of[mesh.corners] = skmesh.t.T
    facets = facet_ids(skmesh, vertex_of, tagged_edges(mesh)[0])
    table = tag_table(mesh)
    member = table.member()
    regions = np.asarray(mesh.regions)
    return skmesh.with_boundaries({name: facets[member[:, t]] for t, name in enumerate(table.names)}).with_subdomains(
        {name: np.flatnonzero(regions == r) for r, name in enumerate(mesh.region_names)}
    )
