"""Proof by PyVista / VTK of Mesh.to_pyvista(): VTK evaluates each cell's own map, line cells
included, and measures the same quality; tags arrive as cell, point and field data."""

import numpy as np
import pytest

import autoquad
from autoquad.boundary import edge_chains, tag_table
from autoquad.errors import FormatError
from autoquad.io import _common
from autoquad.io.to_pyvista import VTK_LINE_TYPE
from autoquad.io.vtu import VTK_TYPE
from autoquad.quality import quality
from io_meshes import lshape, ninegon
from region_meshes import layers

pv = pytest.importorskip("pyvista")
vtk = pytest.importorskip("vtk")
from test_io_vtk import worst_deviation  # noqa: E402  (VTK's cell maps against the bilinear map)

KINDS = sorted(VTK_TYPE)


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("mesh", [lshape, ninegon])
def test_vtk_cell_maps_reproduce_the_bilinear_map(kind, mesh):
    m = mesh(kind, 2)
    grid = m.to_pyvista()
    assert isinstance(grid, pv.UnstructuredGrid)
    assert set(np.unique(grid.celltypes)) == {VTK_TYPE[kind]}
    assert worst_deviation(None, m, grid) < 1e-12


@pytest.mark.parametrize("kind", ["quad16", "quad25"])
def test_the_permutation_is_the_vtu_writers(monkeypatch, kind):
    """Without the .vtu writer's permutation the same check fails: to_pyvista uses that very table."""
    m = ninegon(kind, 1)
    monkeypatch.setitem(_common.VTK_PERM, kind, np.arange(m.cells.shape[1]))
    assert worst_deviation(None, m, m.to_pyvista()) > 1e-2


@pytest.mark.parametrize("kind", KINDS)
def test_boundary_lines_are_vtk_cells_on_the_edges(kind):
    m = lshape(kind, 2)
    grid = m.to_pyvista(boundary=True)
    chains, _, _ = edge_chains(m)
    lines = np.flatnonzero(grid.celltypes == VTK_LINE_TYPE[m.order])
    assert len(lines) == len(chains) and grid.n_cells == m.n_cells + len(chains)
    x, sub_id = [0.0, 0.0, 0.0], vtk.reference(0)
    worst = 0.0
    for c, chain in zip(lines, chains):  # a test-only loop over the line cells VTK gives us
        cell = grid.GetCell(int(c))
        assert [cell.GetPointId(i) for i in range(cell.GetNumberOfPoints())] == chain.tolist()
        ends = m.points[chain[:2]]
        for t in (0.2, 0.5, 0.9):
            cell.EvaluateLocation(sub_id, [t, 0.0, 0.0], x, [0.0] * len(chain))
            worst = max(worst, np.abs(np.array(x[:2]) - ((1 - t) * ends[0] + t * ends[1])).max())
    assert worst < 1e-12
    finest = tag_table(m).finest + 1
    np.testing.assert_array_equal(grid.cell_data["boundary_tag"][lines], finest)
    assert (grid.cell_data["boundary_tag"][: m.n_cells] == 0).all()
    assert np.isnan(grid.cell_data["scaled_jacobian"][lines]).all()
    np.testing.assert_array_equal(grid.cell_data["coarse_cell"][lines], m.coarse_cells[edge_chains(m)[1]])


def test_quality_and_tags_as_data():
    m = lshape("quad4", 3)
    grid = m.to_pyvista()
    q = quality(m)
    for name in q.metric_names():
        np.testing.assert_array_equal(grid.cell_data[name], q[name].astype(float if name != "valid" else np.uint8))
    np.testing.assert_array_equal(grid.cell_data["coarse_cell"], m.coarse_cells)
    # VTK's own quality filter on the grid agrees with the cell data autoquad put there
    theirs = grid.cell_quality("scaled_jacobian").cell_data["scaled_jacobian"]
    np.testing.assert_allclose(theirs, q.scaled_jacobian, atol=1e-12)
    names = list(grid.field_data["boundary_names"])
    assert names == list(m.boundary_names) and grid.field_data["kind"][0] == "quad4"
    tag = grid.point_data["boundary_tag"]
    assert (tag[m.boundary("hole-0").nodes] == names.index("hole-0") + 1).all()
    inside = np.setdiff1d(np.arange(m.n_points), edge_chains(m)[0])
    assert (tag[inside] == 0).all()


@pytest.mark.parametrize("kind", ["quad12", "quad17"])
def test_kinds_vtk_cannot_hold_are_refused(kind):
    with pytest.raises(FormatError, match=rf"VTK has no {kind} cell: it holds quad16, quad25, quad4, quad8, quad9"):
        lshape(kind, 1).to_pyvista()


def test_regions_and_interfaces_as_data():
    m = autoquad.upgrade(autoquad.refine(layers(), divisions=2), "quad9")
    grid = m.to_pyvista(boundary=True)
    np.testing.assert_array_equal(grid.cell_data["region"][: m.n_cells], m.regions)
    assert list(grid.field_data["region_names"]) == list(m.region_names)
    names = list(grid.field_data["boundary_names"])
    assert names == list(m.boundary_names) and "rock|clay" in names
    lines = grid.cell_data["boundary_tag"][m.n_cells:]
    assert len(lines) == len(m.boundary_edges) + len(m.interface_edges)
    assert (lines == names.index("rock|clay") + 1).sum() == len(m.boundary("rock|clay"))
    # a line carries the region of the element on its left: an interface's first region
    first = grid.cell_data["region"][m.n_cells:][lines == names.index("rock|clay") + 1]
    assert (first == m.region_names.index("rock")).all()
