"""A Mesh as a ``meshio.Mesh`` in memory (``Mesh.to_meshio()``), regions and edge tags included.

meshio's quadrilateral cell types and their node orders (meshio reorders no quad nodes: its
quad8 / quad9 are VTK's types 23 / 28, whose order is Gmsh's; its quad16 / quad25 exist for Gmsh
files only, in Gmsh's order), so the cells go over unpermuted:

    autoquad   quad4   quad8   quad9   quad16   quad25       (quad12, quad17: meshio has none)
    meshio     quad    quad8   quad9   quad16   quad25
    lines      line    line3   line3   line4    line5        (tagged edges, Gmsh line order:
                                                              the two ends, then the interior)

Blocks, so that each is one Gmsh entity with one physical tag (as meshio's Gmsh 4.1 writer needs):
the elements in one block per region (in region order; within a region in mesh order, so a mesh
of one region keeps its element order), then the tagged edges (boundary edges with the domain on
the left, interface edges with their first region on the left) in one block per most specific tag
(an edge's name, else its ring or interface). Tags:

- ``cell_sets``: every edge tag (ring names, input-edge names, interfaces "a|b"; they may overlap)
  and every region, as index arrays per block (the form meshio's Gmsh 4.1 reader gives and
  scikit-fem's ``from_meshio`` reads);
- ``cell_data["gmsh:physical"]``: the region's id on the elements, the block's tag id on the
  lines, with ``field_data`` {name: [id, dim]} as Gmsh's physical names (ids of
  :class:`autoquad.io._common.Tags`: 1..T edge tags, T+1.. regions); ``"gmsh:geometrical"`` the
  same ids as entity tags; ``point_data["gmsh:dim_tags"]`` (N, 2): the entity of each node (a line
  through it, else an element's region). meshio's Gmsh writers turn these into physical groups;
- ``cell_data`` of every tag of :func:`autoquad.io._common.cell_tags` (``region``,
  ``coarse_cell``), a line carrying the values of the element on its left.

Points are (N, 2): meshio's writers that want 3-D points pad them with z = 0.
"""

from __future__ import annotations

import numpy as np

from ..boundary import edge_chains
from ..errors import FormatError
from ..extras import require
from ._common import Tags, by_region, cell_tags, formats_holding

__all__ = ["to_meshio", "MESHIO_TYPE", "MESHIO_LINE"]

MESHIO_TYPE = {"quad4": "quad", "quad8": "quad8", "quad9": "quad9", "quad16": "quad16", "quad25": "quad25"}
#: meshio line type of element order p
MESHIO_LINE = {1: "line", 2: "line3", 3: "line4", 4: "line5"}


def _groups(keys: np.ndarray) -> tuple[np.ndarray, list[np.ndarray]]:
    """The distinct ``keys`` (G,) and the rows of each, stable."""
    order, present, starts = by_region(keys)
    return present, np.split(order, starts[1:-1])


def to_meshio(mesh):
    """``mesh`` as a ``meshio.Mesh`` (see the module docstring); FormatError for quad12 / quad17."""
    if mesh.kind not in MESHIO_TYPE:
        raise FormatError(
            f"meshio has no {mesh.kind} cell: it holds {', '.join(MESHIO_TYPE)} "
            f"(as {', '.join(MESHIO_TYPE.values())}); {mesh.kind} goes to the files "
            f"{', '.join(formats_holding(mesh.kind))} (autoquad.io.write)"
        )
    meshio = require("meshio", "Mesh.to_meshio()")
    tags = Tags(mesh)
    chains, owner, _ = edge_chains(mesh)
    regions, cell_rows = _groups(np.asarray(mesh.regions, dtype=np.int64))
    line_tags, line_rows = _groups(np.asarray(tags.finest, dtype=np.int64)) if len(chains) else ((), [])
    quad, line = MESHIO_TYPE[mesh.kind], MESHIO_LINE[mesh.order]
    cells = [meshio.CellBlock(quad, mesh.cells[rows]) for rows in cell_rows]
    cells += [meshio.CellBlock(line, chains[rows]) for rows in line_rows]
    ids = [*tags.region_ids[regions], *line_tags]
    sizes = [len(rows) for rows in (*cell_rows, *line_rows)]
    physical = [np.full(n, i, dtype=np.int64) for n, i in zip(sizes, ids)]
    none = np.zeros(0, dtype=np.int64)
    sets = {
        name: [none] * len(cell_rows) + [np.flatnonzero(tags.member[rows, t]) for rows in line_rows]
        for t, name in enumerate(tags.names)
    }
    block_of = dict(zip(regions.tolist(), range(len(regions))))  # regions without elements have none
    for r, name in enumerate(mesh.region_names):
        sets[name] = [np.arange(sizes[b]) if b == block_of.get(r) else none for b in range(len(cells))]
    per_cell = {
        name: [v[rows] for rows in cell_rows] + [v[owner[rows]] for rows in line_rows]
        for name, v in cell_tags(mesh).items()
    }
    dim_tags = np.tile(np.array([2, ids[0]], dtype=np.int64), (mesh.n_points, 1))
    dim_tags[mesh.cells] = np.stack([np.full(mesh.n_cells, 2), tags.cell_ids], axis=1)[:, None]
    dim_tags[chains] = np.stack([np.ones(len(chains), dtype=np.int64), tags.finest], axis=1)[:, None]
    field = {name: np.array([i + 1, 1]) for i, name in enumerate(tags.names)}
    field.update({name: np.array([i, 2]) for name, i in zip(mesh.region_names, tags.region_ids)})
    return meshio.Mesh(
        mesh.points,
        cells,
        point_data={"gmsh:dim_tags": dim_tags},
        cell_data={"gmsh:physical": physical, "gmsh:geometrical": [p.copy() for p in physical], **per_cell},
        field_data=field,
        cell_sets=sets,
    )
