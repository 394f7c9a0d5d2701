"""autoquad.io: format choice by suffix, refusals, atomic writes, round trips through our readers."""

import json
import os

import numpy as np
import pytest

import autoquad.io as aio
from autoquad.errors import FormatError
from autoquad.io import abaqus
from autoquad.io._common import HOLDS
from io_meshes import KINDS, OUTER_EDGES, abaqus_blocks, abaqus_surface, lshape, ninegon

CAN = {suffix: kinds for suffix, (_, kinds) in HOLDS.items()}


def boundary_rows(m):
    """Boundary edges with ring and segment, as a sorted set of rows (order-free comparison)."""
    return sorted(map(tuple, np.column_stack([m.boundary_edges, m.boundary_ring, m.boundary_segment]).tolist()))


def same_mesh(a, b, boundary_order=True):
    assert a.kind == b.kind
    assert np.array_equal(a.points, b.points)
    assert np.array_equal(a.cells, b.cells)
    assert a.ring_names == b.ring_names
    if boundary_order:
        assert np.array_equal(a.boundary_edges, b.boundary_edges)
        assert np.array_equal(a.boundary_ring, b.boundary_ring)
        assert np.array_equal(a.boundary_segment, b.boundary_segment)
    else:
        assert boundary_rows(a) == boundary_rows(b)


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("suffix", [".npz", ".json"])
def test_native_round_trip_is_exact(tmp_path, kind, suffix):
    m = lshape(kind, 2)
    back = aio.read(aio.write(m, tmp_path / f"m{suffix}"))
    same_mesh(m, back)
    assert back.edge_names == m.edge_names
    assert np.array_equal(back.coarse_cells, m.coarse_cells)
    assert back.domain.equals_exact(m.domain, 0)
    assert back.boundary("step-top").edges.tolist() == m.boundary("step-top").edges.tolist()


def test_npz_loads_with_plain_numpy(tmp_path):
    m = ninegon("quad17", 2)
    with np.load(aio.write(m, tmp_path / "m.npz")) as data:  # allow_pickle is False by default
        assert str(data["kind"]) == "quad17"
        assert np.array_equal(data["points"], m.points)
        assert np.array_equal(data["cells"], m.cells)
        assert data["ring_names"].tolist() == ["outer"]


def test_json_is_plain_json(tmp_path):
    m = ninegon("quad12", 1)
    record = json.loads((aio.write(m, tmp_path / "m.json")).read_text())
    assert record["kind"] == "quad12"
    assert len(record["cells"]) == m.n_cells and len(record["cells"][0]) == 12


@pytest.mark.parametrize("kind", sorted(CAN[".msh"]))
@pytest.mark.parametrize("version", ["4.1", "2.2"])
def test_gmsh_round_trip(tmp_path, kind, version):
    m = lshape(kind, 2)
    back = aio.read(aio.write(m, tmp_path / "m.msh", version=version))
    same_mesh(m, back, boundary_order=False)
    assert back.edge_names == m.edge_names
    for name in m.boundary_names:
        assert sorted(map(tuple, back.boundary(name).edges.tolist())) == sorted(
            map(tuple, m.boundary(name).edges.tolist())
        )


@pytest.mark.parametrize("kind", sorted(CAN[".vtu"]))
def test_vtu_round_trip(tmp_path, kind):
    m = lshape(kind, 2)
    back = aio.read(aio.write(m, tmp_path / "m.vtu"))
    same_mesh(m, back)
    assert back.edge_names == m.edge_names


@pytest.mark.parametrize("kind", sorted(CAN[".xdmf"]))
def test_xdmf_round_trip_keeps_mesh_and_ring_tags(tmp_path, kind):
    m = lshape(kind, 2)
    back = aio.read(aio.write(m, tmp_path / "m.xdmf"))
    assert back.kind == m.kind
    assert np.array_equal(back.points, m.points) and np.array_equal(back.cells, m.cells)
    assert back.ring_names == ("outer", "hole-0")
    assert np.array_equal(back.boundary_edges, m.boundary_edges)
    assert np.array_equal(back.boundary_ring, m.boundary_ring)


def test_foreign_gmsh_file_takes_rings_from_physical_names(tmp_path):
    m = ninegon("quad8", 1)
    path = aio.write(m, tmp_path / "m.msh")
    text = path.read_text()
    start = text.index("$AutoquadBoundary")
    path.write_text(text[:start])
    back = aio.read(path)
    assert back.ring_names == ("outer",)
    assert boundary_rows(back) == sorted((a, b, 0, -1) for a, b in m.boundary_edges.tolist())


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("suffix", [".msh", ".vtu", ".xdmf", ".inp"])
def test_refusal_names_the_formats_that_hold_the_kind(tmp_path, kind, suffix):
    m = ninegon(kind, 1)
    target = tmp_path / f"m{suffix}"
    options = {"element": "M3D9R"} if (suffix == ".inp" and kind == "quad9") else {}
    if kind in CAN[suffix]:
        aio.write(m, target, **options)
        assert target.stat().st_size > 0
    else:
        holders = [s for s in CAN if kind in CAN[s]]
        with pytest.raises(FormatError, match=f"cannot hold {kind}.*write {kind} to one of {', '.join(holders)}"):
            aio.write(m, target)
        assert not target.exists()
    assert not [p for p in os.listdir(tmp_path) if p.endswith(".tmp")]


def test_quad17_goes_only_to_native_formats():
    assert aio.formats_holding("quad17") == [".npz", ".json"]
    assert aio.formats_holding("quad12") == [".msh", ".npz", ".json"]


def test_unknown_suffix_is_refused(tmp_path):
    with pytest.raises(FormatError, match=r"expected a suffix among .msh, .vtu.*got '.stl'"):
        aio.write(ninegon(), tmp_path / "m.stl")
    with pytest.raises(FormatError, match="no such file"):
        aio.read(tmp_path / "missing.npz")


def test_failed_write_leaves_the_old_file_untouched(tmp_path):
    target = tmp_path / "m.msh"
    target.write_text("old")
    with pytest.raises(FormatError):
        aio.write(ninegon(), target, version="3.0")
    assert target.read_text() == "old"
    aio.write(ninegon(), target)
    assert target.read_text().startswith("$MeshFormat\n4.1")
    assert sorted(os.listdir(tmp_path)) == ["m.msh"]


def test_bad_files_are_format_errors(tmp_path):
    (tmp_path / "a.json").write_text("{not json")
    with pytest.raises(FormatError, match="line 1, column 2"):
        aio.read(tmp_path / "a.json")
    (tmp_path / "b.json").write_text('{"format": "other"}')
    with pytest.raises(FormatError, match="expected an autoquad mesh"):
        aio.read(tmp_path / "b.json")
    (tmp_path / "c.msh").write_text("hello")
    with pytest.raises(FormatError, match="MeshFormat"):
        aio.read(tmp_path / "c.msh")


@pytest.mark.parametrize("keyword, n", [("CPS4", 4), ("CPE4R", 4), ("CAX8", 8), ("CPE8RH", 8), ("M3D9R", 9), ("DC2D8", 8)])
def test_abaqus_keyword_node_counts(keyword, n):
    assert abaqus.nodes_of_keyword(keyword) == n


def test_abaqus_refuses_a_keyword_of_the_wrong_size(tmp_path):
    with pytest.raises(FormatError, match="CPS4 has 4 nodes, but quad8 cells have 8"):
        aio.write(ninegon("quad8"), tmp_path / "m.inp", element="CPS4")
    with pytest.raises(FormatError, match="C3D8"):
        aio.write(ninegon("quad8"), tmp_path / "m.inp", element="C3D8")  # a brick, not a quad


def test_abaqus_sets_and_surfaces_follow_the_tags(tmp_path):
    m = lshape("quad8", 2)
    text = aio.write(m, tmp_path / "m.inp", element="CPE8R").read_text()
    assert "*ELEMENT, TYPE=CPE8R, ELSET=domain" in text
    assert "** tag hole_0 = hole-0" in text and "** tag step_top = step-top" in text
    blocks = abaqus_blocks(text)
    nset = np.array(blocks["NSET, NSET=bottom"].replace(",", " ").split(), dtype=int) - 1
    assert np.array_equal(nset, m.boundary("bottom").nodes)
    b = m.boundary("hole-0")
    assert abaqus_surface(blocks, "hole_0") == set(zip(b.cells.tolist(), b.local_edges.tolist()))
    assert all(name in text for name in OUTER_EDGES if "-" not in name)


@pytest.mark.parametrize("kind, topology, line", [
    ("quad4", "Quadrilateral", "PolyLine"), ("quad9", "Quadrilateral_9", "Edge_3"),
    ("quad16", "Quadrilateral_16", "PolyLine"),
])
def test_xdmf_follows_the_dolfinx_layout(tmp_path, kind, topology, line):
    """What dolfinx's XDMFFile needs: grid "mesh" with XY geometry, int64 topology in VTK order,
    meshtags grids whose entities list all p+1 nodes of the facet, int32 values, tag names."""
    import xml.etree.ElementTree as ET

    import h5py

    m = lshape(kind, 2)
    path = aio.write(m, tmp_path / "m.xdmf")
    root = ET.parse(path).getroot()
    grids = {g.get("Name"): g for g in root.iter("Grid")}
    assert list(grids) == ["mesh", "facet_tags", "ring_tags", "cell_tags"]
    assert grids["mesh"].find("Topology").get("TopologyType") == topology
    assert grids["mesh"].find("Geometry").get("GeometryType") == "XY"
    assert grids["facet_tags"].find("Topology").get("TopologyType") == line
    assert grids["facet_tags"].find("Topology").get("NodesPerElement") == str(m.order + 1)
    info = {i.get("Name"): json.loads(i.get("Value")) for i in root.iter("Information")}
    assert info["tags"] == {**{n: i + 1 for i, n in enumerate(m.boundary_names)}, "domain": 9}
    with h5py.File(tmp_path / "m.h5", "r") as f:
        assert f["/Mesh/mesh/topology"].dtype == np.int64
        assert f["/Mesh/mesh/geometry"].shape == (m.n_points, 2)
        assert f["/MeshTags/facet_tags/Values"].dtype == np.int32
        assert f["/MeshTags/cell_tags/Values"].dtype == np.int32
        facets = f["/MeshTags/facet_tags/topology"][()]
        values = f["/MeshTags/facet_tags/Values"][()]
    hole = facets[values == info["tags"]["hole-0"]]
    assert sorted(map(tuple, hole.tolist())) == sorted(map(tuple, m.boundary("hole-0").edges.tolist()))


@pytest.mark.parametrize("suffix", [".msh", ".npz", ".xdmf"])
def test_written_files_get_the_usual_permissions(tmp_path, suffix):
    mask = os.umask(0o022)
    try:
        path = aio.write(ninegon(), tmp_path / f"m{suffix}")
    finally:
        os.umask(mask)
    assert path.stat().st_mode & 0o777 == 0o644


def test_npz_is_stored_when_small_and_deflated_when_large(tmp_path):
    import zipfile

    from autoquad.io.native import COMPRESS_FROM

    small, large = ninegon("quad4", 2), ninegon("quad9", 60)
    assert small.points.nbytes + small.cells.nbytes < COMPRESS_FROM < large.points.nbytes + large.cells.nbytes
    for m, method in ((small, zipfile.ZIP_STORED), (large, zipfile.ZIP_DEFLATED)):
        path = aio.write(m, tmp_path / f"{m.n_cells}.npz")
        with zipfile.ZipFile(path) as zf:
            assert {info.compress_type for info in zf.infolist()} == {method}
        same_mesh(m, aio.read(path))
    with zipfile.ZipFile(tmp_path / f"{large.n_cells}.npz") as zf:
        cells = zf.getinfo("cells.npy")
        assert cells.compress_size < cells.file_size / 3  # the connectivity compresses well


def test_small_npz_holds_the_npy_files_numpy_writes_and_the_same_mesh_the_same_bytes(tmp_path):
    import io
    import zipfile

    m = ninegon("quad9", 2)
    first, second = aio.write(m, tmp_path / "a.npz"), aio.write(m, tmp_path / "b.npz")
    assert first.read_bytes() == second.read_bytes()  # no time stamps: outputs depend on the mesh alone
    with zipfile.ZipFile(first) as zf, np.load(first) as data:
        assert zf.testzip() is None and sorted(zf.namelist()) == sorted(f"{k}.npy" for k in data.files)
        for name in data.files:  # every entry byte for byte what np.lib.format.write_array writes
            expected = io.BytesIO()
            np.lib.format.write_array(expected, data[name], allow_pickle=False)
            assert zf.read(f"{name}.npy") == expected.getvalue(), name
        assert data["cells"].dtype == m.cells.dtype and np.array_equal(data["cells"], m.cells)
        assert data["kind"].shape == () and str(data["kind"]) == "quad9"
    assert not list(tmp_path.glob(".*.tmp"))
