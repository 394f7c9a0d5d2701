"""VTK XML unstructured grid (.vtu), base64 binary, with quality and boundary-tag data.

Cell types: quad4 / quad8 / quad9 as 9 / 23 / 28 (node order = Gmsh's), quad16 / quad25 as
VTK_LAGRANGE_QUADRILATERAL (70) with the permutation of ``_common.VTK_PERM``:

    Gmsh quad16          VTK Lagrange quad16   (edge 2 runs 3 -> 2, edge 3 runs 0 -> 3,
     3  9  8  2           3  8  9  2          interior nodes a tensor grid, r fastest)
    10 15 14  7          11 14 15  7
    11 12 13  6          10 12 13  6
     0  4  5  1           0  4  5  1

Data: cell quality (Verdict metrics of the corners, as VTK's vtkMeshQuality computes them:
``scaled_jacobian``, ``min_angle``, ``max_angle``, ``aspect_ratio``, ``skew``, ``area``; and
``valid``, 1 where all corner cross products are > 0 against +z), ``coarse_cell`` and ``region``
(index into the region names); point ``boundary_tag`` (id of the most specific tag through the
node, interfaces included, 0 elsewhere); field data ``boundary_edges``, ``boundary_ring``,
``boundary_segment``, ``interface_edges``, ``interface_regions``, ``interface_segment`` and
``autoquad_tags`` (UTF-8 JSON bytes: tag and region ids, ring, edge and region names) for round
trips; ``crs`` (UTF-8 bytes of Mesh.crs, e.g. "EPSG:32632") when the mesh has one.

VTK has no CRS convention: geo tools built on VTK (GeoVista) keep it as field data, as here. Text
would be a VTK string array (``<Array type="String">``), which meshio cannot read, so the CRS is
stored as bytes like ``autoquad_tags``: ``bytes(meshio.read(f).field_data["crs"]).decode()``.
"""

from __future__ import annotations

import base64
import json

import numpy as np

from ..boundary import edge_chains
from ..errors import FormatError
from ..mesh import Mesh
from ..quality import corner_quality
from ._common import VTK_PERM, Tags, require_kind, write_text

__all__ = ["write", "read", "VTK_TYPE", "CELL_METRICS"]

CELL_METRICS = ("scaled_jacobian", "min_angle", "max_angle", "aspect_ratio", "skew", "area")

VTK_TYPE = {"quad4": 9, "quad8": 23, "quad9": 28, "quad16": 70, "quad25": 70}
_VTK_NAME = {np.dtype(np.float64): "Float64", np.dtype(np.int64): "Int64", np.dtype(np.int32): "Int32",
             np.dtype(np.uint8): "UInt8"}


def _array(name: str | None, data, components: int | None = None, tuples: bool = False) -> str:
    data = np.ascontiguousarray(data)
    raw = data.astype(data.dtype.newbyteorder("<"), copy=False).tobytes()
    payload = base64.b64encode(np.uint64(len(raw)).tobytes() + raw).decode("ascii")
    attrs = f'type="{_VTK_NAME[data.dtype]}"' + (f' Name="{name}"' if name else "")
    if components:
        attrs += f' NumberOfComponents="{components}"'
    if tuples:
        attrs += f' NumberOfTuples="{len(data)}"'
    return f'<DataArray {attrs} format="binary">{payload}</DataArray>\n'


def write(mesh, path) -> None:
    """Write ``mesh`` to ``path`` as a .vtu file (see the module docstring)."""
    require_kind(mesh.kind, ".vtu", " (VTK has no such cell)")
    tags = Tags(mesh)
    chains, _, _ = edge_chains(mesh)
    m, k = mesh.cells.shape
    cells = mesh.cells[:, VTK_PERM[mesh.kind]]
    meta = {
        "kind": mesh.kind,
        "tags": tags.as_dict(),
        "ring_names": list(mesh.ring_names),
        "edge_names": [None if e is None else list(e) for e in mesh.edge_names],
        "region_names": list(mesh.region_names),
    }
    points = np.column_stack([mesh.points, np.zeros(mesh.n_points)])
    metrics = corner_quality(mesh.points[mesh.corners])
    quality = "".join(_array(name, metrics[name]) for name in CELL_METRICS)
    quality += _array("valid", metrics["valid"].astype(np.uint8))
    text = (
        '<?xml version="1.0"?>\n'
        '<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" header_type="UInt64">\n'
        "<UnstructuredGrid>\n<FieldData>\n"
        + _array("boundary_edges", mesh.boundary_edges, 2, True)
        + _array("boundary_ring", mesh.boundary_ring, None, True)
        + _array("boundary_segment", mesh.boundary_segment, None, True)
        + _array("interface_edges", mesh.interface_edges, 2, True)
        + _array("interface_regions", mesh.interface_regions, 2, True)
        + _array("interface_segment", mesh.interface_segment, None, True)
        + _array("autoquad_tags", np.frombuffer(json.dumps(meta).encode(), dtype=np.uint8), None, True)
        + (_array("crs", np.frombuffer(mesh.crs.encode(), dtype=np.uint8), None, True) if mesh.crs else "")
        + f'</FieldData>\n<Piece NumberOfPoints="{mesh.n_points}" NumberOfCells="{m}">\n'
        + '<PointData Scalars="boundary_tag">\n'
        + _array("boundary_tag", tags.point_tags(mesh.n_points, chains))
        + '</PointData>\n<CellData Scalars="scaled_jacobian">\n'
        + quality
        + _array("coarse_cell", mesh.coarse_cells)
        + _array("region", mesh.regions)
        + "</CellData>\n<Points>\n"
        + _array("Points", points, 3)
        + "</Points>\n<Cells>\n"
        + _array("connectivity", cells.ravel())
        + _array("offsets", np.arange(1, m + 1, dtype=np.int64) * k)
        + _array("types", np.full(m, VTK_TYPE[mesh.kind], dtype=np.uint8))
        + "</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n"
    )
    write_text(path, text)


def read(path) -> Mesh:
    """A Mesh from a .vtu file of one quadrilateral cell type (read with meshio)."""
    import meshio

    try:
        data = meshio.read(path, file_format="vtu")
    except Exception as exc:  # meshio raises many types for bad files
        raise FormatError(f"{path}: cannot read as .vtu ({exc})") from None
    if len(data.cells) != 1:
        raise FormatError(f"{path}: expected one block of quadrilateral cells, got {len(data.cells)} blocks")
    block = data.cells[0].data
    width = block.shape[1]
    kinds = [k for k, perm in VTK_PERM.items() if len(perm) == width]
    if not kinds:
        raise FormatError(f"{path}: expected quadrilaterals with 4, 8, 9, 16 or 25 nodes, got {width}")
    kind = kinds[0]
    cells = np.empty_like(block)
    cells[:, VTK_PERM[kind]] = block
    field = data.field_data
    points = np.asarray(data.points, dtype=np.float64)[:, :2]
    crs = np.asarray(field["crs"], dtype=np.uint8).tobytes().decode() if "crs" in field else None
    if "autoquad_tags" not in field:
        return Mesh(points, cells, kind, crs=crs)
    meta = json.loads(np.asarray(field["autoquad_tags"], dtype=np.uint8).tobytes().decode())
    interfaces = {}
    if "interface_edges" in field:
        interfaces = dict(
            interface_edges=np.asarray(field["interface_edges"]).reshape(-1, 2),
            interface_regions=np.asarray(field["interface_regions"]).reshape(-1, 2),
            interface_segment=np.asarray(field["interface_segment"]).ravel(),
        )
    cell_data = {name: np.asarray(values[0]) for name, values in data.cell_data.items()}
    return Mesh(
        points, cells, meta["kind"],
        np.asarray(field["boundary_edges"]).reshape(-1, 2), field["boundary_ring"], field["boundary_segment"],
        tuple(meta["ring_names"]), tuple(None if e is None else tuple(e) for e in meta["edge_names"]),
        cell_data.get("coarse_cell"),
        regions=cell_data.get("region"), region_names=tuple(meta.get("region_names", ())), **interfaces,
        crs=crs,
    )
