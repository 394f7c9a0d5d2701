"""The Mesh type: replace() validates what it must, and keeps what stays true."""

import numpy as np
import pytest

import autoquad
from autoquad.errors import OptionError
from conftest import DOMAINS


@pytest.fixture(scope="module")
def mesh():
    return autoquad.mesh(DOMAINS["l-shape-hole"], divisions=2)


def test_moving_points_keeps_the_edge_table_and_every_other_array(mesh):
    table = mesh.edge_table
    moved = mesh.replace(points=mesh.points * 2.0)
    assert moved.edge_table is table
    np.testing.assert_array_equal(moved.points, mesh.points * 2.0)
    for name in ("cells", "boundary_edges", "boundary_ring", "regions", "interface_edges", "coarse_cells"):
        assert getattr(moved, name) is getattr(mesh, name), name
    assert moved.lattice is None and mesh.lattice is not None  # the record names positions
    assert mesh.points is not moved.points


@pytest.mark.parametrize("points", [lambda p: p[:-1], lambda p: p[:, :1], lambda p: np.full(p.shape, "x")])
def test_points_of_another_shape_or_type_are_refused(mesh, points):
    with pytest.raises(OptionError, match="Mesh"):
        mesh.replace(points=points(mesh.points))


def test_a_new_crs_is_normalised_and_a_bad_one_refused(mesh):
    with pytest.raises(OptionError, match="Mesh.crs"):
        mesh.replace(crs=12.5)
    assert mesh.replace(crs=None).crs is None


def test_cells_changed_are_validated_again(mesh):
    cells = mesh.cells.copy()
    cells[0, 0] = mesh.n_points
    with pytest.raises(OptionError, match="Mesh.cells"):
        mesh.replace(cells=cells)
