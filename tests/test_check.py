"""autoquad.check: passes on good meshes, names the failing elements on every kind of bad one."""

import json
import pathlib
import warnings

import numpy as np
import pytest
import shapely

import autoquad
from autoquad.check import element_areas
from autoquad.errors import AreaError, ConformityError, ElementError, MeshError

GRID = np.array([(x, y) for y in range(3) for x in range(3)], dtype=float)  # 3 x 3 nodes
GRID_QUADS = np.array([[0, 1, 4, 3], [1, 2, 5, 4], [3, 4, 7, 6], [4, 5, 8, 7]])


def grid(kind="quad4"):
    return autoquad.upgrade(autoquad.Mesh(GRID, GRID_QUADS), kind)


def test_good_grid_passes_every_kind():
    for kind in autoquad.KINDS:
        autoquad.check(grid(kind), domain=shapely.box(0, 0, 2, 2))


def test_clockwise_element_is_named():
    cells = GRID_QUADS.copy()
    cells[2] = cells[2][::-1]
    with pytest.raises(ElementError, match=r"clockwise.*2 at \(0\.5, 1\.5\)") as info:
        autoquad.check(autoquad.Mesh(GRID, cells))
    assert info.value.elements.tolist() == [2]


def test_nonconvex_dart_is_refused():
    dart = autoquad.Mesh([(0, 0), (2, 0), (0.5, 0.5), (0, 2)], [[0, 1, 2, 3]])
    with pytest.raises(ElementError, match="non-convex"):
        autoquad.check(dart)


def test_degenerate_edge_is_refused():
    m = autoquad.Mesh([(0, 0), (1, 0), (1, 1), (1, 1)], [[0, 1, 2, 3]])
    with pytest.raises(ElementError, match="zero length"):
        autoquad.check(m)


def test_hanging_node_is_found():
    # left: one big quad; right: two small quads meeting the big one at node 6 (mid-edge)
    points = [(0, 0), (1, 0), (1, 2), (0, 2), (2, 0), (2, 2), (1, 1), (2, 1)]
    cells = [[0, 1, 2, 3], [1, 4, 7, 6], [6, 7, 5, 2]]
    with pytest.raises(ConformityError, match="hanging"):
        autoquad.check(autoquad.Mesh(points, cells))


def test_edge_shared_by_three_elements():
    points = [(0, 0), (1, 0), (1, 1), (0, 1), (2, 0), (2, 1), (1, -1), (0, -1)]
    cells = [[0, 1, 2, 3], [1, 4, 5, 2], [0, 1, 2, 3]]
    with pytest.raises(ConformityError, match="at most two"):
        autoquad.check(autoquad.Mesh(points, cells))


def test_duplicate_node_is_found():
    points = np.vstack([GRID, GRID[4]])
    cells = GRID_QUADS.copy()
    cells[3, 0] = 9  # element 3 uses a copy of the centre node
    with pytest.raises(ConformityError):
        autoquad.check(autoquad.Mesh(points, cells))


def test_orphan_node_is_found():
    m = autoquad.Mesh(np.vstack([GRID, [5, 5]]), GRID_QUADS)
    with pytest.raises(ConformityError, match="unused nodes"):
        autoquad.check(m)


def test_unshared_higher_order_edge_node():
    m = grid("quad9")
    # give element 1 its own copy of the mid-edge node it shares with element 0
    el = autoquad.element("quad9")
    shared_local = 7  # edge 3 (corner 3 -> 0) of element 1 is element 0's edge 1
    node = m.cells[1, shared_local]
    points = np.vstack([m.points, m.points[node]])
    cells = m.cells.copy()
    cells[1, shared_local] = len(m.points)
    assert el.edge_nodes[3, 1] == shared_local
    with pytest.raises(ConformityError):
        autoquad.check(m.replace(points=points, cells=cells))


def test_curved_quad9_with_negative_interior_jacobian():
    # quality.md: top mid-edge node moved to (0.5, t): corner det J fine, minimum 0.75 t - 0.5
    square = autoquad.upgrade(autoquad.Mesh([(0, 0), (1, 0), (1, 1), (0, 1)], [[0, 1, 2, 3]]), "quad9")
    top_mid = square.cells[0, 6]
    points = square.points.copy()
    points[top_mid] = (0.5, 0.55)
    with pytest.raises(ElementError, match="det J"):
        autoquad.check(square.replace(points=points))
    points[top_mid] = (0.5, 0.9)  # curved but valid (0.75 t - 0.5 > 0)
    autoquad.check(square.replace(points=points))


def test_area_mismatch_against_domain():
    with pytest.raises(AreaError, match="add up"):
        autoquad.check(grid(), domain=shapely.box(0, 0, 2, 3))


def test_boundary_off_the_domain():
    domain = shapely.affinity.translate(shapely.box(0, 0, 2, 2), 0.5, 0)  # same area, elsewhere
    with pytest.raises(ConformityError, match="on the domain's boundary"):
        autoquad.check(grid(), domain=domain)


def test_given_boundary_must_match_topology():
    m = grid()
    with pytest.raises(ConformityError, match="boundary edges"):
        autoquad.check(m.replace(boundary_edges=m.boundary_edges[1:], boundary_ring=m.boundary_ring[1:],
                                 boundary_segment=m.boundary_segment[1:]))


def test_all_mesh_errors_are_value_errors():
    assert issubclass(MeshError, ValueError)
    assert issubclass(MeshError, autoquad.AutoquadError)


def test_near_duplicate_node_is_found():
    # a copy of the centre node moved by far less than the position tolerance (1e-12 of the size)
    points = np.vstack([GRID, GRID[4] + [3e-14, -2e-14]])
    cells = GRID_QUADS.copy()
    cells[3, 0] = 9
    with pytest.raises(ConformityError, match="sharing a position"):
        autoquad.check(autoquad.Mesh(points, cells))


def test_small_elements_of_a_long_thin_domain_are_not_degenerate():
    # 1e6 long, elements 1e-3 tall: far above the position tolerance of 1e-6
    x = np.linspace(0, 1e6, 11)
    points = np.concatenate([np.column_stack([x, np.zeros(11)]), np.column_stack([x, np.full(11, 1e-3)])])
    cells = np.column_stack([np.arange(10), np.arange(1, 11), np.arange(12, 22), np.arange(11, 21)])
    autoquad.check(autoquad.Mesh(points, cells), domain=shapely.box(0, 0, 1e6, 1e-3))


FUZZED = json.loads((pathlib.Path(__file__).parent / "data" / "fuzzed_polygons.json").read_text())["cases"]


@pytest.mark.parametrize("case", FUZZED, ids=[f"{c['kind']}-{c['front']}-{i}" for i, c in enumerate(FUZZED)])
def test_fuzzed_polygons_mesh_and_pass_the_check(case):
    """Polygons 1e-11 to 1e-7 of their coordinates across, and holes with thin spikes: the check
    measures positions against the domain's own extent (or rounding), nodes close in x but not in
    y are not duplicates, and the two sides of a thin crack are not hanging nodes."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", autoquad.errors.AutoquadWarning)
        mesh = autoquad.mesh(shapely.from_wkt(case["wkt"]), kind=case["kind"], front=case["front"], **case["options"])
    autoquad.check(mesh, full=True)
    assert element_areas(mesh.points, mesh.corners).sum() == pytest.approx(mesh.domain.area, rel=1e-6)


def test_a_mesh_finer_than_its_coordinates_resolve_is_refused_before_building():
    """A 20 cm square 1e10 from the origin: positions there count as one within 5.7e-4 (256
    units in the last place), so elements of 1e-3 are refused before building, 4e-3 mesh, and
    the same square near the origin meshes at 1e-3."""
    far = shapely.box(1e10, 1e10, 1e10 + 0.2, 1e10 + 0.2)
    with pytest.raises(autoquad.errors.ResolutionError, match=r"move the polygon near the origin") as caught:
        autoquad.mesh(far, size=1e-3)
    assert abs(caught.value.point[0] - 1e10) < 0.2
    autoquad.check(autoquad.mesh(far, size=4e-3), full=True)
    autoquad.check(autoquad.mesh(shapely.box(0, 0, 0.2, 0.2), size=1e-3), full=True)


def test_a_long_real_outline_checked_against_its_input_polygon():
    """The Bronx (5,804 vertices) against the polygon it came from: every boundary probe is
    measured against the input edges near it; the same outline moved by 2 ft is refused."""
    path = pathlib.Path(__file__).resolve().parent.parent / "data" / "bronx-main.wkt"
    given = shapely.from_wkt(path.read_text())
    mesh = autoquad.mesh(given)
    autoquad.check(mesh, domain=given)
    with pytest.raises(ConformityError, match="on the domain's boundary"):
        autoquad.check(mesh, domain=shapely.affinity.translate(given, 2.0, 0.0))
