"""Regions and interfaces in every file format, read back by autoquad, Gmsh, meshio and VTK."""

import json
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import autoquad
import autoquad.io as aio
from autoquad.errors import FormatError
from autoquad.io._common import HOLDS
from io_meshes import abaqus_blocks, abaqus_surface
from region_meshes import layers, parcels, voronoi

meshio = pytest.importorskip("meshio")


def fine(kind="quad4", which=layers, divisions=2):
    return autoquad.upgrade(autoquad.refine(which(), divisions), kind)


def rows(a) -> list:
    return sorted(map(tuple, np.asarray(a).tolist()))


def same_regions(back, m, segments=True):
    assert back.region_names == m.region_names
    assert np.array_equal(back.regions, m.regions)
    assert back.interface_names == m.interface_names
    for name in m.interface_names:
        assert rows(back.boundary(name).edges) == rows(m.boundary(name).edges)
    if segments:
        assert rows(np.column_stack([back.interface_edges, back.interface_segment])) == rows(
            np.column_stack([m.interface_edges, m.interface_segment]))
    autoquad.check(back)


def with_segments(m):
    return m.replace(interface_edges=m.interface_edges, interface_regions=m.interface_regions,
                     interface_segment=np.arange(len(m.interface_edges)) % 5)


CASES = [(s, k) for s in aio.READERS for k in ("quad4", "quad9", "quad16", "quad17") if k in HOLDS[s][1]]


@pytest.mark.parametrize("suffix, kind", CASES)
def test_round_trip_keeps_regions_and_interfaces(tmp_path, suffix, kind):
    m = with_segments(fine(kind, parcels))
    back = aio.read(aio.write(m, tmp_path / f"m{suffix}"))
    same_regions(back, m, segments=suffix in (".npz", ".json", ".vtu", ".msh"))
    assert rows(back.boundary("boundary").edges) == rows(m.boundary("boundary").edges)


def test_msh_22_keeps_regions(tmp_path):
    m = with_segments(fine("quad9", voronoi, 1))
    same_regions(aio.read(aio.write(m, tmp_path / "m.msh", version="2.2")), m)


@pytest.mark.parametrize("version", ["4.1", "2.2"])
@pytest.mark.parametrize("kind", ["quad4", "quad9", "quad16"])
def test_gmsh_reads_a_physical_surface_per_region_and_a_curve_per_interface(session, tmp_path, kind, version):
    m = fine(kind, voronoi, 1)
    session.clear()
    session.open(str(aio.write(m, tmp_path / "m.msh", version=version)))
    groups = {session.model.getPhysicalName(d, t): (d, t) for d, t in session.model.getPhysicalGroups()}
    assert set(groups) == {*m.boundary_names, *m.region_names}
    for r, name in enumerate(m.region_names):
        dim, tag = groups[name]
        assert dim == 2
        ids = np.concatenate([session.model.mesh.getElements(2, e)[1][0]
                              for e in session.model.getEntitiesForPhysicalGroup(dim, tag)])
        assert np.array_equal(np.sort(ids).astype(int) - 1, np.flatnonzero(m.regions == r))
    for name in m.interface_names:
        dim, tag = groups[name]
        assert dim == 1
        lines = np.concatenate([session.model.mesh.getElements(1, e)[2][0].reshape(-1, m.order + 1)
                                for e in session.model.getEntitiesForPhysicalGroup(dim, tag)]).astype(int) - 1
        assert rows(lines) == rows(m.boundary(name).edges)


def test_a_file_gmsh_rewrites_reads_back_with_its_regions(session, tmp_path):
    """Gmsh writes the file again (no $AutoquadBoundary): regions from its physical surfaces,
    interfaces from the regions, the outer boundary from its lines used by one cell."""
    m = fine("quad9", parcels)
    session.clear()
    session.open(str(aio.write(m, tmp_path / "m.msh")))
    session.write(str(tmp_path / "again.msh"))
    text = (tmp_path / "again.msh").read_text()
    start, end = text.index("$AutoquadBoundary"), text.index("$EndAutoquadBoundary\n")
    (tmp_path / "again.msh").write_text(text[:start] + text[end + len("$EndAutoquadBoundary\n"):])  # Gmsh keeps it
    back = aio.read(tmp_path / "again.msh")
    same_regions(back, m, segments=False)
    assert back.ring_names == ("boundary",)


def test_meshio_sees_a_cell_set_per_region(tmp_path):
    m = fine("quad9", layers)
    data = meshio.read(aio.write(m, tmp_path / "m.msh"))
    blocks = [b for b in data.cells]
    for r, name in enumerate(m.region_names):
        picked = np.concatenate([b.data[idx] for b, idx in zip(blocks, data.cell_sets[name]) if len(idx)])
        assert rows(picked) == rows(m.cells[m.regions == r])
    for name in m.interface_names:
        picked = np.concatenate([b.data[idx] for b, idx in zip(blocks, data.cell_sets[name]) if len(idx)])
        assert rows(picked) == rows(m.boundary(name).edges)


def test_vtk_reads_the_region_array(tmp_path):
    vtk = pytest.importorskip("vtk")
    from vtk.util.numpy_support import vtk_to_numpy

    m = fine("quad16", voronoi, 1)
    reader = vtk.vtkXMLUnstructuredGridReader()
    reader.SetFileName(str(aio.write(m, tmp_path / "m.vtu")))
    reader.Update()
    region = vtk_to_numpy(reader.GetOutput().GetCellData().GetArray("region"))
    assert np.array_equal(region, m.regions)


def test_xdmf_cell_tags_are_regions_and_interfaces_are_facet_tags(tmp_path):
    import h5py

    m = fine("quad9", parcels)
    path = aio.write(m, tmp_path / "m.xdmf")
    root = ET.parse(path).getroot()
    ids = json.loads(next(i for i in root.iter("Information") if i.get("Name") == "tags").get("Value"))
    assert set(ids) == {*m.boundary_names, *m.region_names}
    assert len(set(ids.values())) == len(ids)
    with h5py.File(tmp_path / "m.h5", "r") as f:
        cell_values = f["/MeshTags/cell_tags/Values"][()]
        facets, values = f["/MeshTags/facet_tags/topology"][()], f["/MeshTags/facet_tags/Values"][()]
    assert np.array_equal(cell_values, np.array([ids[n] for n in m.region_names])[m.regions])
    for name in m.interface_names:
        assert rows(facets[values == ids[name]]) == rows(m.boundary(name).edges)
    assert len(facets) == len(m.boundary_edges) + len(m.interface_edges)


def test_abaqus_writes_an_element_set_per_region(tmp_path):
    m = fine("quad8", layers)
    text = aio.write(m, tmp_path / "m.inp", element="CPE8R").read_text()
    blocks = abaqus_blocks(text)
    for r, name in enumerate(m.region_names):
        body = blocks[f"ELEMENT, TYPE=CPE8R, ELSET={name}"]
        table = np.array([line.split(",") for line in body.splitlines() if line], dtype=int)
        assert np.array_equal(table[:, 0] - 1, np.flatnonzero(m.regions == r))
        assert np.array_equal(table[:, 1:] - 1, m.cells[m.regions == r])
    b = m.boundary("rock|clay")
    assert abaqus_surface(blocks, "rock_clay") == set(zip(b.cells.tolist(), b.local_edges.tolist()))
    assert (m.regions[b.cells] == 0).all()  # the rock side


def test_region_names_that_are_also_tags_are_refused(tmp_path):
    m = fine().replace(region_names=("rock", "boundary", "sand"))
    with pytest.raises(FormatError, match="also boundary tags"):
        aio.write(m, tmp_path / "m.msh")


def test_files_from_before_regions_read_as_one_region(tmp_path):
    m = fine("quad4", parcels)
    path = aio.write(m, tmp_path / "m.npz")
    with np.load(path) as data:
        old = {k: data[k] for k in data.files if not k.startswith(("region", "interface"))}
    np.savez(tmp_path / "old.npz", **old)
    back = aio.read(tmp_path / "old.npz")
    assert back.region_names == ("domain",) and back.interface_names == ()
    assert np.array_equal(back.cells, m.cells)
