"""Bilinear refiner and element upgrader: node counts, node placement, sharing, paper's figures."""

import numpy as np
import pytest
import shapely

import autoquad
from autoquad.check import element_areas
from autoquad.errors import OptionError
from conftest import DOMAINS, NINEGON_POINTS, NINEGON_QUADS, NINEGON_RING, PAPER_MANUAL, QUADRILATERAL_RING

KINDS = list(autoquad.KINDS)


def paper_map(corners, u, v):
    """Eq. 5a/5b of the paper: x = x1 + u(x2-x1) + v(x4-x1) + uv(x1-x2+x3-x4)."""
    x1, x2, x3, x4 = corners
    return x1 + u * (x2 - x1) + v * (x4 - x1) + u * v * (x1 - x2 + x3 - x4)


def formula_nodes(kind, v, e, f):
    return {
        "quad4": v, "quad8": v + e, "quad9": v + e + f, "quad12": v + 2 * e,
        "quad16": v + 2 * e + 4 * f, "quad17": v + 3 * e + f, "quad25": v + 3 * e + 9 * f,
    }[kind]


def one_quad():
    return autoquad.Mesh(QUADRILATERAL_RING, [[0, 1, 2, 3]])


@pytest.mark.parametrize(
    "divisions, kind, nodes",
    [((4, 4), "quad8", 65), ((4, 4), "quad17", 161), ((4, 4), "quad25", 289),
     ((8, 9), "quad4", 90), ((8, 9), "quad8", 251), ((8, 9), "quad9", 323)],
)
def test_paper_figure_node_counts(divisions, kind, nodes):
    m = autoquad.upgrade(autoquad.refine(one_quad(), divisions=divisions), kind)
    assert m.n_points == nodes
    assert m.n_cells == divisions[0] * divisions[1]
    autoquad.check(m, domain=shapely.Polygon(QUADRILATERAL_RING))


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("name", sorted(PAPER_MANUAL))
def test_paper_manual_mode_every_kind(name, kind):
    points, quads, ring = PAPER_MANUAL[name]
    coarse = autoquad.Mesh(points, quads)
    m = autoquad.upgrade(autoquad.refine(coarse, divisions=3), kind)
    autoquad.check(m, domain=shapely.Polygon(ring))
    table = autoquad.refine(coarse, divisions=3).edge_table
    v, e, f = len(np.unique(table.edges)), len(table.edges), m.n_cells
    assert m.n_points == formula_nodes(kind, v, e, f)
    assert v - e + f == 1  # Euler, one simply connected domain


@pytest.mark.parametrize("kind", KINDS)
def test_fused_refine_upgrade_equals_two_steps(kind):
    coarse = autoquad.Mesh(NINEGON_POINTS, NINEGON_QUADS)
    a = autoquad.refine(coarse, 2, kind)
    b = autoquad.upgrade(autoquad.refine(coarse, 2), kind)
    np.testing.assert_allclose(a.points[a.cells], b.points[b.cells], atol=1e-15)


@pytest.mark.parametrize("kind", KINDS)
def test_nodes_lie_on_the_paper_bilinear_map(kind):
    coarse = autoquad.Mesh(NINEGON_POINTS, NINEGON_QUADS)
    m, n = 3, 2
    fine = autoquad.refine(coarse, (m, n), kind)
    ref = (autoquad.element(kind).nodes + 1) / 2  # local (s, t) in the unit square
    cells = fine.cells.reshape(len(NINEGON_QUADS), n, m, -1)
    b, a = np.mgrid[0:n, 0:m]
    u = (a[..., None] + ref[:, 0]) / m
    v = (b[..., None] + ref[:, 1]) / n
    for q, quad in enumerate(NINEGON_QUADS):
        want = paper_map(NINEGON_POINTS[quad][:, None, None, None, :], u[..., None], v[..., None])
        np.testing.assert_allclose(fine.points[cells[q]], want, atol=1e-14)


@pytest.mark.parametrize("kind", KINDS[1:])
def test_neighbours_share_edge_nodes_in_opposite_order(kind):
    fine = autoquad.refine(autoquad.Mesh(NINEGON_POINTS, NINEGON_QUADS), 2, kind)
    el = autoquad.element(kind)
    seq = fine.cells[:, el.edge_nodes]  # (M, 4, p+1) corner, inner..., corner
    table = fine.edge_table
    flat_edges = table.cell_edges.ravel()
    flat = seq.reshape(-1, el.order + 1)
    shared = np.flatnonzero(table.counts == 2)
    for edge in shared[:50]:
        a, b = np.flatnonzero(flat_edges == edge)
        np.testing.assert_array_equal(flat[a], flat[b][::-1])


def test_coarse_cells_track_origin_and_area():
    coarse = autoquad.Mesh(NINEGON_POINTS, NINEGON_QUADS)
    fine = autoquad.refine(coarse, (3, 2))
    assert np.bincount(fine.coarse_cells).tolist() == [6] * 5
    fine_area = element_areas(fine.points, fine.corners)
    coarse_area = element_areas(coarse.points, coarse.corners)
    np.testing.assert_allclose(np.bincount(fine.coarse_cells, weights=fine_area), coarse_area, rtol=1e-13)


def test_refine_twice_equals_refine_by_product():
    coarse = autoquad.Mesh(NINEGON_POINTS, NINEGON_QUADS)
    twice = autoquad.refine(autoquad.refine(coarse, 2), 3)
    once = autoquad.refine(coarse, 6)
    assert twice.n_points == once.n_points and twice.n_cells == once.n_cells
    np.testing.assert_allclose(np.sort(twice.points, axis=0), np.sort(once.points, axis=0), atol=1e-14)
    assert np.array_equal(np.unique(twice.coarse_cells), np.arange(5))


def test_nonconforming_divisions_name_the_edge():
    coarse = autoquad.Mesh(NINEGON_POINTS, NINEGON_QUADS[[0, 1]])
    per_quad = np.array([[2, 2], [3, 3]])
    with pytest.raises(OptionError, match="not conforming.*coarse quads \\[0, 1\\]"):
        autoquad.refine(coarse, per_quad)


@pytest.mark.parametrize("bad", [0, -1, (2, 0), 1.5, "4", (1, 2, 3)])
def test_bad_divisions(bad):
    with pytest.raises(OptionError, match="divisions"):
        autoquad.refine(one_quad(), bad)


def test_align_makes_unequal_divisions_conforming():
    rotated = NINEGON_QUADS.copy()
    rotated[2] = np.roll(rotated[2], 1)
    coarse = autoquad.Mesh(NINEGON_POINTS, rotated)
    with pytest.raises(OptionError, match="not conforming"):
        autoquad.refine(coarse, (2, 3))
    fine = autoquad.refine(autoquad.align(coarse), (2, 3), "quad9")
    autoquad.check(fine, domain=shapely.Polygon(NINEGON_RING))


def test_align_refuses_turning_chords():
    coarse = autoquad.coarse_mesh(shapely.box(0, 0, 1, 1), front="split")
    with pytest.raises(OptionError, match="turns back"):
        autoquad.align(coarse)


def test_upgrade_keeps_boundary_tags():
    coarse = autoquad.coarse_mesh(shapely.Polygon([(0, 0), (2, 0), (2, 1), (0, 1)], [[(0.5, 0.25), (1, 0.25), (1, 0.75)]]))
    fine = autoquad.upgrade(autoquad.refine(coarse, 3), "quad16")
    assert len(fine.boundary_edges) == 3 * len(coarse.boundary_edges)
    assert np.bincount(fine.boundary_ring).tolist() == (3 * np.bincount(coarse.boundary_ring)).tolist()
    assert fine.ring_names == ("outer", "hole-0")


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("divisions", [1, 3, (2, 3)])
def test_plan_size_equals_the_mesh_built(kind, divisions):
    coarse = autoquad.Mesh(NINEGON_POINTS, NINEGON_QUADS)
    from autoquad.lattice import lattice_size
    from autoquad.refine import division_counts

    m, n = division_counts(divisions, coarse.n_cells)
    made = autoquad.refine(coarse, divisions, kind)
    assert lattice_size(coarse, m, n, kind) == (made.n_cells, made.n_points)


def test_plan_size_matches_the_paper_node_counts():
    from autoquad.lattice import lattice_size

    quad = one_quad()
    assert [lattice_size(quad, 4, 4, k)[1] for k in ("quad8", "quad17", "quad25")] == [65, 161, 289]
    assert [lattice_size(quad, 8, 9, k) for k in ("quad4", "quad8", "quad9")] == [(72, 90), (72, 251), (72, 323)]


@pytest.mark.parametrize("options", [dict(divisions=3), dict(size=0.05, front="pair"), dict(size=0.1)])
def test_api_plan_size_equals_the_mesh_built(options):
    plan = autoquad.api.plan(NINEGON_RING, "quad17", **options)
    made = plan.build()
    assert plan.size == (made.n_cells, made.n_points)


def _fields(mesh):
    return {f: getattr(mesh, f) for f in ("points", "cells", "boundary_edges", "boundary_ring", "boundary_segment",
                                         "coarse_cells", "regions", "interface_edges", "interface_regions",
                                         "interface_segment")}


@pytest.mark.parametrize("source", ["polygon", "regions"])
def test_undivided_quad4_is_the_coarse_mesh_itself_as_the_general_lattice_makes_it(source, monkeypatch):
    from autoquad import lattice

    geometry = DOMAINS["l-shape-hole"] if source == "polygon" else [
        shapely.box(0, 0, 1, 1), shapely.box(1, 0, 2, 1), shapely.box(0, 1, 2, 1.5)]
    coarse = autoquad.coarse_mesh(geometry, smooth=True, regions=source == "regions")
    assert lattice._undivided(coarse, 1, np.ones(coarse.n_cells, dtype=int))
    fast = lattice.lattice_mesh(coarse, 1, 1, "quad4", resolved=True)
    monkeypatch.setattr(lattice, "_undivided", lambda *args: False)
    general = lattice.lattice_mesh(coarse, 1, 1, "quad4", resolved=True)
    for name, value in _fields(general).items():
        np.testing.assert_array_equal(getattr(fast, name), value, err_msg=name)
    for name in ("quads", "m", "n", "boundary_edges", "boundary_ring", "boundary_segment"):
        np.testing.assert_array_equal(getattr(fast.lattice, name), getattr(general.lattice, name), err_msg=name)
    assert fast.region_names == general.region_names and fast.boundary_names == general.boundary_names
    autoquad.check(fast, full=True)


def test_edge_table_packed_sort_numbers_edges_as_the_stable_argsort_does():
    from autoquad.mesh import edge_table

    coarse = autoquad.coarse_mesh(DOMAINS["star40"], smooth=False)
    fine = autoquad.refine(coarse, 3)
    packed = edge_table(fine.corners, fine.n_points)
    wide = edge_table(fine.corners, 1 << 40)  # keys of 2^80 do not fit: the argsort path
    for name in ("edges", "cell_edges", "forward", "counts"):
        np.testing.assert_array_equal(getattr(packed, name), getattr(wide, name), err_msg=name)
    pairs = np.sort(fine.corners[:, [[0, 1], [1, 2], [2, 3], [3, 0]]], axis=2).reshape(-1, 2)
    unique, counts = np.unique(pairs, axis=0, return_counts=True)
    np.testing.assert_array_equal(packed.edges, unique)
    np.testing.assert_array_equal(packed.counts, counts)
    np.testing.assert_array_equal(packed.edges[packed.cell_edges].reshape(-1, 2), pairs)
    np.testing.assert_array_equal(packed.forward, fine.corners < np.roll(fine.corners, -1, axis=1))

