"""Proof by VTK: each cell's own geometric map, evaluated inside it, is the bilinear map of its corners.

A wrong node order (e.g. Gmsh order written as VTK Lagrange order) moves interior points of the map
by up to half an element; evaluating the map at interior parametric points shows it, a round trip
does not.
"""

import numpy as np
import pytest

import autoquad.io as aio
from autoquad.boundary import edge_chains, tag_table
from autoquad.io import vtu
from autoquad.io._common import VTK_PERM
from io_meshes import lshape, ninegon

vtk = pytest.importorskip("vtk")
from vtk.util.numpy_support import vtk_to_numpy  # noqa: E402

KINDS = sorted(VTK_PERM)
PCOORDS = np.array([[0.1, 0.2], [0.5, 0.5], [0.8, 0.3], [0.3, 0.9], [2 / 3, 1 / 3], [0.25, 0.75]])


def read(path):
    reader = vtk.vtkXMLUnstructuredGridReader()
    reader.SetFileName(str(path))
    reader.Update()
    return reader.GetOutput()


def bilinear(corners, r, s):
    """Map of [0,1]^2 onto the quad with corners (4, 2), corner 0 at (0,0), counter-clockwise."""
    w = np.array([(1 - r) * (1 - s), r * (1 - s), r * s, (1 - r) * s])
    return w @ corners


def worst_deviation(path, m, grid=None):
    """Largest distance between VTK's cell maps and the corners' bilinear maps at PCOORDS."""
    grid = read(path) if grid is None else grid
    assert grid.GetNumberOfPoints() == m.n_points
    assert grid.GetNumberOfCells() == m.n_cells
    points = vtk_to_numpy(grid.GetPoints().GetData())[:, :2]
    assert np.allclose(points, m.points)
    sub_id = vtk.reference(0)
    x = [0.0, 0.0, 0.0]
    worst = 0.0
    for c in range(m.n_cells):  # a test-only loop over the cells VTK gives us
        cell = grid.GetCell(c)
        ids = [cell.GetPointId(i) for i in range(cell.GetNumberOfPoints())]
        corners = points[ids[:4]]
        weights = [0.0] * len(ids)
        for r, s in PCOORDS:
            cell.EvaluateLocation(sub_id, [r, s, 0.0], x, weights)
            worst = max(worst, np.abs(np.array(x[:2]) - bilinear(corners, r, s)).max())
    return worst


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("mesh", [lshape, ninegon])
def test_cell_maps_reproduce_the_bilinear_map(tmp_path, kind, mesh):
    m = mesh(kind, 2)
    assert worst_deviation(aio.write(m, tmp_path / "m.vtu"), m) < 1e-12


@pytest.mark.parametrize("kind", ["quad16", "quad25"])
def test_gmsh_order_written_as_vtk_order_would_be_caught(tmp_path, monkeypatch, kind):
    """The check above is sharp: the same cells written without the permutation fail it."""
    m = ninegon(kind, 1)
    monkeypatch.setitem(vtu.VTK_PERM, kind, np.arange(m.cells.shape[1]))
    assert worst_deviation(aio.write(m, tmp_path / "m.vtu"), m) > 1e-2


@pytest.mark.parametrize("kind", ["quad4", "quad9", "quad25"])
def test_cell_and_point_data(tmp_path, kind):
    m = lshape(kind, 2)
    grid = read(aio.write(m, tmp_path / "m.vtu"))
    corners = vtk.vtkUnstructuredGrid()  # vtkMeshQuality measures linear quads: the cells' corners
    corners.SetPoints(grid.GetPoints())
    for c in range(grid.GetNumberOfCells()):
        cell = grid.GetCell(c)
        corners.InsertNextCell(vtk.VTK_QUAD, 4, [cell.GetPointId(i) for i in range(4)])
    quality = vtk.vtkMeshQuality()
    quality.SetInputData(corners)
    quality.SetQuadQualityMeasureToScaledJacobian()
    quality.Update()
    theirs = vtk_to_numpy(quality.GetOutput().GetCellData().GetArray("Quality"))
    ours = vtk_to_numpy(grid.GetCellData().GetArray("scaled_jacobian"))
    assert np.allclose(ours, theirs, atol=1e-12)
    assert np.array_equal(vtk_to_numpy(grid.GetCellData().GetArray("coarse_cell")), m.coarse_cells)
    tag = vtk_to_numpy(grid.GetPointData().GetArray("boundary_tag"))
    chains, _, _ = edge_chains(m)
    on_boundary = np.zeros(m.n_points, bool)
    on_boundary[chains.ravel()] = True
    assert np.array_equal(tag > 0, on_boundary)
    names = tag_table(m).names
    hole = m.boundary("hole-0").nodes
    assert (tag[hole] == names.index("hole-0") + 1).all()
    bottom_inner = np.setdiff1d(m.boundary("bottom").nodes, m.boundary("left").nodes)
    bottom_inner = np.setdiff1d(bottom_inner, m.boundary("right").nodes)
    assert (tag[bottom_inner] == names.index("bottom") + 1).all()


def read_xdmf(path):
    """{grid name: dataset} as VTK's own XDMF reader sees the file."""
    reader = vtk.vtkXdmfReader()
    reader.SetFileName(str(path))
    reader.Update()
    out = reader.GetOutputDataObject(0)
    names = [out.GetMetaData(i).Get(vtk.vtkCompositeDataSet.NAME()) for i in range(out.GetNumberOfBlocks())]
    return {name: out.GetBlock(i) for i, name in enumerate(names)}


@pytest.mark.parametrize("kind", ["quad4", "quad8", "quad9"])  # VTK's XDMF 2 reader has no Quadrilateral_16
def test_vtk_reads_xdmf_cells_and_facet_tags(tmp_path, kind):
    m = lshape(kind, 2)
    grids = read_xdmf(aio.write(m, tmp_path / "m.xdmf"))
    assert set(grids) == {"mesh", "facet_tags", "ring_tags", "cell_tags"}
    assert worst_deviation(None, m, grids["mesh"]) < 1e-12
    facets = grids["facet_tags"]
    assert facets.GetNumberOfCells() == len(m.boundary_edges)
    values = vtk_to_numpy(facets.GetCellData().GetArray("facet_tags"))
    names = tag_table(m).names
    for name in ("hole-0", "bottom", "step-side"):
        picked = np.flatnonzero(values == names.index(name) + 1)
        got = [[facets.GetCell(int(c)).GetPointId(i) for i in range(m.order + 1)] for c in picked]
        assert sorted(map(tuple, got)) == sorted(map(tuple, m.boundary(name).edges.tolist()))
    rings = vtk_to_numpy(grids["ring_tags"].GetCellData().GetArray("ring_tags"))
    assert np.array_equal(rings, m.boundary_ring + 1)


def test_vtu_cell_quality_equals_vtk_mesh_quality(tmp_path):
    m = lshape("quad9", 2)
    grid = read(aio.write(m, tmp_path / "m.vtu"))
    corners = vtk.vtkUnstructuredGrid()
    corners.SetPoints(grid.GetPoints())
    for c in range(grid.GetNumberOfCells()):
        cell = grid.GetCell(c)
        corners.InsertNextCell(vtk.VTK_QUAD, 4, [cell.GetPointId(i) for i in range(4)])
    measures = {"min_angle": "MinAngle", "max_angle": "MaxAngle", "aspect_ratio": "AspectRatio", "skew": "Skew", "area": "Area"}
    for ours_name, measure in measures.items():
        quality = vtk.vtkMeshQuality()
        quality.SetInputData(corners)
        getattr(quality, f"SetQuadQualityMeasureTo{measure}")()
        quality.Update()
        theirs = vtk_to_numpy(quality.GetOutput().GetCellData().GetArray("Quality"))
        ours = vtk_to_numpy(grid.GetCellData().GetArray(ours_name))
        np.testing.assert_allclose(ours, theirs, rtol=1e-9, atol=1e-12, err_msg=ours_name)
    assert vtk_to_numpy(grid.GetCellData().GetArray("valid")).all()
