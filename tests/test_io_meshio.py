"""Proof by meshio: it reads every file it can of ours and gets the same arrays and tags back."""

import numpy as np
import pytest

import autoquad.io as aio
from autoquad.io._common import VTK_PERM
from io_meshes import lshape, ninegon

meshio = pytest.importorskip("meshio")

MESHIO_NAME = {"quad4": "quad", "quad8": "quad8", "quad9": "quad9", "quad16": "quad16", "quad25": "quad25"}
LINE = {1: "line", 2: "line3", 3: "line4", 4: "line5"}


def cells_of(data, name):
    return np.concatenate([b.data for b in data.cells if b.type == name])


@pytest.mark.parametrize("kind", sorted(MESHIO_NAME))  # meshio cannot read Gmsh type 39 (quad12)
@pytest.mark.parametrize("version", ["4.1", "2.2"])
def test_meshio_reads_gmsh(tmp_path, kind, version):
    m = lshape(kind, 2)
    data = meshio.read(aio.write(m, tmp_path / "m.msh", version=version))
    assert np.allclose(data.points[:, :2], m.points) and np.allclose(data.points[:, 2], 0)
    assert np.array_equal(cells_of(data, MESHIO_NAME[kind]), m.cells)
    assert {k: int(v[0]) for k, v in data.field_data.items()} == {
        **{n: i + 1 for i, n in enumerate(m.boundary_names)}, "domain": len(m.boundary_names) + 1
    }
    lines = [b.data for b in data.cells if b.type == LINE[m.order]]
    if version == "4.1":  # meshio turns the physical groups of MSH 4.1 into cell sets
        for name in m.boundary_names:
            picked = np.concatenate([block[idx] for block, idx in zip(
                [b.data for b in data.cells], data.cell_sets[name]) if len(idx)])
            assert sorted(map(tuple, picked.tolist())) == sorted(map(tuple, m.boundary(name).edges.tolist()))
    else:
        tags = np.concatenate([t for b, t in zip(data.cells, data.cell_data["gmsh:physical"]) if b.type == LINE[m.order]])
        lines = np.concatenate(lines)
        for i, name in enumerate(m.boundary_names):
            got = lines[tags == i + 1]
            assert sorted(map(tuple, got.tolist())) == sorted(map(tuple, m.boundary(name).edges.tolist()))


@pytest.mark.parametrize("kind", sorted(VTK_PERM))
def test_meshio_reads_vtu(tmp_path, kind):
    m = ninegon(kind, 2)
    data = meshio.read(aio.write(m, tmp_path / "m.vtu"))
    assert np.allclose(data.points[:, :2], m.points)
    (block,) = data.cells
    assert np.array_equal(block.data, m.cells[:, VTK_PERM[kind]])
    assert np.array_equal(data.cell_data["coarse_cell"][0], m.coarse_cells)
    assert np.array_equal(data.field_data["boundary_edges"], m.boundary_edges)


@pytest.mark.parametrize("kind", ["quad4", "quad8", "quad9"])  # meshio has no Quadrilateral_16
def test_meshio_reads_xdmf_mesh(tmp_path, kind):
    m = lshape(kind, 2)
    data = meshio.read(aio.write(m, tmp_path / "m.xdmf", tags=False))  # meshio reads one grid only
    assert np.allclose(data.points[:, :2], m.points)
    assert np.array_equal(data.cells[0].data, m.cells)


@pytest.mark.parametrize("kind, keyword", [("quad4", "CPS4"), ("quad8", "S8R"), ("quad9", "S9R5")])
def test_meshio_reads_abaqus(tmp_path, kind, keyword):
    m = lshape(kind, 2)
    data = meshio.read(aio.write(m, tmp_path / "m.inp", element=keyword))
    assert np.allclose(data.points[:, :2], m.points)
    assert np.array_equal(data.cells[0].data, m.cells)
    assert np.array_equal(np.sort(data.point_sets["hole_0"]), m.boundary("hole-0").nodes)
    assert np.array_equal(np.sort(data.point_sets["step_side"]), m.boundary("step-side").nodes)
    assert len(data.cell_sets["domain"][0]) == m.n_cells
