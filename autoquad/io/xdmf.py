"""XDMF 3 + HDF5 in the layout dolfinx's ``XDMFFile`` reads: mesh, cell tags and facet tags.

    <Grid Name="mesh">        Topology Quadrilateral / _8 / _9 / _16 (VTK node order), Geometry XY
    <Grid Name="facet_tags">  boundary and interface edges with all p+1 nodes (PolyLine, or
                              Edge_3 for p = 2), value = id of the edge's most specific tag (int32)
    <Grid Name="ring_tags">   (only if edge names exist) the same edges, value = ring or interface tag id
    <Grid Name="cell_tags">   every cell, value = its region's id (one region "domain" without regions)
    <Information Name="tags"> JSON {tag or region name: id}
    <Information Name="crs">  the mesh's CRS as Mesh.crs keeps it ("EPSG:32632", WKT), if it has one

Interface facets ("a|b") are interior facets: in dolfinx they are integrated with ``dS`` and the
tags as ``subdomain_data``; cell tags select the regions in ``dx``. Reading back, cell tags become
the regions and facets used by two cells are dropped (the interfaces follow from the regions).

dolfinx (``XDMFFile.read_mesh(name="mesh")``, ``read_meshtags(mesh, "facet_tags")``,
``read_information("tags")``, ``read_information("crs")``) reads quad4, quad9 and quad16; quad8 is written as
Quadrilateral_8 for ParaView and meshio (dolfinx has no serendipity geometry). Data lives in
``<stem>.h5`` next to the .xdmf. ``tags=False`` writes the mesh grid only (what meshio can read; no CRS then, as meshio
refuses any other element beside the grid).
"""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from ..boundary import edge_chains, tag_table
from ..errors import AutoquadError, FormatError
from ..mesh import Mesh
from ._common import VTK_PERM, Tags, atomic_path, interior_edges, require_kind, write_text

__all__ = ["write", "read"]

XI = "http://www.w3.org/2001/XInclude"
TOPOLOGY = {"quad4": "Quadrilateral", "quad8": "Quadrilateral_8", "quad9": "Quadrilateral_9",
            "quad16": "Quadrilateral_16"}


def _item(parent, h5name: str, dataset: str, data: np.ndarray, number: str, precision: int):
    dims = " ".join(map(str, data.shape))
    item = ET.SubElement(parent, "DataItem", Dimensions=dims, NumberType=number,
                         Precision=str(precision), Format="HDF")
    item.text = f"{h5name}:{dataset}"


def _grid(domain, h5name, name, topo_type, topo, values=None, geometry=None):
    grid = ET.SubElement(domain, "Grid", Name=name, GridType="Uniform")
    if geometry is None:
        ET.SubElement(grid, f"{{{XI}}}include", xpointer="xpointer(/Xdmf/Domain/Grid[@Name='mesh']/Geometry)")
    topology = ET.SubElement(grid, "Topology", TopologyType=topo_type, NumberOfElements=str(len(topo)),
                             NodesPerElement=str(topo.shape[1]))
    base = "Mesh/mesh" if values is None else f"MeshTags/{name}"
    _item(topology, h5name, f"/{base}/topology", topo, "Int", 8)
    if geometry is not None:
        geo = ET.SubElement(grid, "Geometry", GeometryType="XY")
        _item(geo, h5name, "/Mesh/mesh/geometry", geometry, "Float", 8)
    if values is not None:
        attr = ET.SubElement(grid, "Attribute", Name=name, AttributeType="Scalar", Center="Cell")
        _item(attr, h5name, f"/{base}/Values", values, "Int", 4)
    return {f"/{base}/topology": topo, **({f"/{base}/Values": values} if values is not None else {})}


def write(mesh, path, tags: bool = True) -> None:
    """Write ``mesh`` to ``path`` (.xdmf) and its data to the .h5 beside it."""
    import h5py

    require_kind(mesh.kind, ".xdmf", " (XDMF has no such topology)")
    path = Path(path)
    h5path = path.with_suffix(".h5")
    if h5path == path:
        raise FormatError(f"{path}: expected a .xdmf file name (the data goes to a .h5 beside it)")
    ids = Tags(mesh)
    ET.register_namespace("xi", XI)
    root = ET.Element("Xdmf", Version="3.0")
    domain = ET.SubElement(root, "Domain")
    cells = mesh.cells[:, VTK_PERM[mesh.kind]].astype(np.int64)
    datasets = _grid(domain, h5path.name, "mesh", TOPOLOGY[mesh.kind], cells, geometry=mesh.points)
    datasets["/Mesh/mesh/geometry"] = mesh.points
    if tags:
        chains, _, _ = edge_chains(mesh)
        line = "Edge_3" if chains.shape[1] == 3 else "PolyLine"
        table = tag_table(mesh)
        datasets |= _grid(domain, h5path.name, "facet_tags", line, chains, ids.finest.astype(np.int32))
        if (table.edge_tag >= 0).any():
            datasets |= _grid(domain, h5path.name, "ring_tags", line, chains, (table.ring_tag + 1).astype(np.int32))
        datasets |= _grid(domain, h5path.name, "cell_tags", TOPOLOGY[mesh.kind], cells, ids.cell_ids)
        ET.SubElement(domain, "Information", Name="tags", Value=json.dumps(ids.as_dict()))
        if mesh.crs:
            ET.SubElement(domain, "Information", Name="crs", Value=mesh.crs)
    ET.indent(root)
    with atomic_path(h5path) as tmp:
        with h5py.File(tmp, "w") as f:
            for name, data in datasets.items():
                f.create_dataset(name, data=data)
        write_text(path, '<?xml version="1.0"?>\n' + ET.tostring(root, encoding="unicode") + "\n")


def read(path) -> Mesh:
    """A Mesh from an .xdmf + .h5 pair written in the layout above (facet tags become the boundary)."""
    try:
        return _read(Path(path))
    except AutoquadError:
        raise
    except (ValueError, IndexError, KeyError, AttributeError, OSError) as exc:
        raise FormatError(f"{path}: malformed XDMF / HDF5 data ({type(exc).__name__}: {exc})") from None


def _read(path: Path) -> Mesh:
    import h5py

    try:
        root = ET.parse(path).getroot()
    except (ET.ParseError, OSError) as exc:
        raise FormatError(f"{path}: cannot read as XDMF ({exc})") from None
    grids = {g.get("Name"): g for g in root.iter("Grid")}
    if "mesh" not in grids:
        raise FormatError(f"{path}: expected a Grid named 'mesh', found {sorted(grids)}")

    def data(grid, tag):
        item = grid.find(f"{tag}/DataItem")
        h5name, dataset = item.text.strip().split(":")
        with h5py.File(path.parent / h5name, "r") as f:
            return f[dataset][()]

    topo_type = grids["mesh"].find("Topology").get("TopologyType")
    kind = {v.lower(): k for k, v in TOPOLOGY.items()}.get(topo_type.lower())
    if kind is None:
        raise FormatError(f"{path}: expected topology {', '.join(TOPOLOGY.values())}, got {topo_type}")
    block = data(grids["mesh"], "Topology")
    cells = np.empty_like(block)
    cells[:, VTK_PERM[kind]] = block
    points = data(grids["mesh"], "Geometry")[:, :2]
    infos = {i.get("Name"): i.get("Value") for i in root.iter("Information")}
    names = {v: k for k, v in json.loads(infos["tags"]).items()} if "tags" in infos else {}
    crs = infos.get("crs")
    regions = {}
    if "cell_tags" in grids:
        used, index = np.unique(data(grids["cell_tags"], "Attribute"), return_inverse=True)
        regions = dict(regions=index.ravel(), region_names=tuple(names.get(int(u), f"tag-{u}") for u in used))
    if "facet_tags" not in grids:
        return Mesh(points, cells, kind, **regions, crs=crs)
    edges = data(grids["facet_tags"], "Topology")[:, :2]
    ring_ids = data(grids["ring_tags" if "ring_tags" in grids else "facet_tags"], "Attribute").ravel()
    outer = ~interior_edges(cells, edges, len(points))  # interface facets: from the regions
    used, ring = np.unique(ring_ids[outer], return_inverse=True)
    ring_names = tuple(names.get(int(u), f"tag-{u}") for u in used)
    return Mesh(points, cells, kind, edges[outer], ring.ravel(), None, ring_names, **regions, crs=crs)
