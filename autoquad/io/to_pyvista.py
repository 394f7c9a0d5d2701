"""A Mesh as a ``pyvista.UnstructuredGrid`` in memory (``Mesh.to_pyvista()``), quality included.

Cells as the .vtu writer writes them (:mod:`autoquad.io.vtu`): quad4 / quad8 / quad9 as VTK types
9 / 23 / 28 in Gmsh's order, quad16 / quad25 as VTK_LAGRANGE_QUADRILATERAL (70) through
``_common.VTK_PERM``; VTK has no quad12 or quad17 cell. Points get z = 0.

Data:
    cell data    every metric of :func:`autoquad.quality.quality` (``valid`` as 0 / 1) and every
                 per-element tag of :func:`autoquad.io._common.cell_tags` (``region``, ``coarse_cell``)
    point data   ``boundary_tag``: id of the most specific edge tag through the node, 0 elsewhere
    field data   ``boundary_names``: edge tag names (interfaces too), id i + 1 for
                 ``boundary_names[i]``; ``region_names``; ``kind``

``boundary=True`` appends the tagged edges (boundary, then interface edges) as line cells
(VTK_LINE, VTK_QUADRATIC_EDGE, or VTK_LAGRANGE_CURVE (68) for orders 3 and 4; VTK's order is
Gmsh's: the two ends, then the interior) with cell data ``boundary_tag`` (the edge's most specific
tag id; 0 on the elements). On the lines the quality metrics are NaN and the element tags those of
the element on the line's left.
"""

from __future__ import annotations

import numpy as np

from ..boundary import edge_chains
from ..errors import FormatError
from ..extras import require
from ..quality import quality as compute_quality
from ._common import HOLDS, VTK_PERM, Tags, cell_tags, formats_holding
from .vtu import VTK_TYPE

__all__ = ["to_pyvista", "VTK_LINE_TYPE"]

#: VTK cell type of a boundary line of element order p
VTK_LINE_TYPE = {1: 3, 2: 21, 3: 68, 4: 68}


def _cell_array(cells: np.ndarray) -> np.ndarray:
    """VTK's flat cell array: each row prefixed by its node count."""
    return np.column_stack([np.full(len(cells), cells.shape[1], dtype=np.int64), cells]).ravel()


def to_pyvista(mesh, *, boundary: bool = False, quality=None):
    """``mesh`` as a ``pyvista.UnstructuredGrid`` (see the module docstring).

    quality   precomputed :func:`autoquad.quality` of ``mesh`` (computed when None)
    """
    kinds = HOLDS[".vtu"][1]
    if mesh.kind not in kinds:
        raise FormatError(
            f"VTK has no {mesh.kind} cell: it holds {', '.join(sorted(kinds))}; "
            f"{mesh.kind} goes to the files {', '.join(formats_holding(mesh.kind))} (autoquad.io.write)"
        )
    pv = require("pyvista", "Mesh.to_pyvista()")
    q = compute_quality(mesh) if quality is None else quality
    tags = Tags(mesh)
    chains, owner, _ = edge_chains(mesh)
    m, b = mesh.n_cells, len(chains) if boundary else 0
    connectivity = [_cell_array(mesh.cells[:, VTK_PERM[mesh.kind]])]
    types = [np.full(m, VTK_TYPE[mesh.kind], dtype=np.uint8)]
    metrics = {name: np.asarray(v, dtype=np.float64) for name, v in q.as_dict().items() if name != "valid"}
    data = {
        **{name: np.concatenate([v, np.full(b, np.nan)]) for name, v in metrics.items()},
        "valid": np.concatenate([q.valid, np.zeros(b, dtype=bool)]).astype(np.uint8),
        **{name: np.concatenate([v, v[owner[:b]]]) for name, v in cell_tags(mesh).items()},
    }
    if b:
        connectivity.append(_cell_array(chains))
        types.append(np.full(b, VTK_LINE_TYPE[mesh.order], dtype=np.uint8))
        data["boundary_tag"] = np.concatenate([np.zeros(m, dtype=np.int64), tags.finest])
    points = np.column_stack([mesh.points, np.zeros(mesh.n_points)])
    grid = pv.UnstructuredGrid(np.concatenate(connectivity), np.concatenate(types), points)
    for name, values in data.items():
        grid.cell_data[name] = values
    grid.point_data["boundary_tag"] = tags.point_tags(mesh.n_points, chains)
    grid.field_data["boundary_names"] = np.array(tags.names, dtype=str)
    grid.field_data["region_names"] = np.array(mesh.region_names, dtype=str)
    grid.field_data["kind"] = np.array([mesh.kind])
    if mesh.crs is not None:
        grid.field_data["crs"] = np.array([mesh.crs])
    return grid
