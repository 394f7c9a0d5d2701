"""The pairing front: triangles matched into convex quads, then every quad into four."""

import numpy as np
import pytest
import shapely

import autoquad
from autoquad.api import coarse_mesh
from autoquad.check import check, corner_cross, element_areas
from autoquad.front import FRONTS, lattice_seeds, pair
from autoquad.geometry import as_domain
from autoquad.pairing import candidate_pairs, match_triangles
from autoquad.smooth import scaled_jacobian
from conftest import DOMAINS, NINEGON_RING


def grid_triangles(n: int):
    """A unit-spaced n x n grid of squares, each cut along one diagonal into two CCW triangles."""
    i, j = np.meshgrid(np.arange(n + 1), np.arange(n + 1), indexing="ij")
    points = np.column_stack([i.ravel(), j.ravel()]).astype(float)
    vid = lambda a, b: a * (n + 1) + b  # noqa: E731
    a, b = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    a, b = a.ravel(), b.ravel()
    p0, p1, p2, p3 = vid(a, b), vid(a + 1, b), vid(a + 1, b + 1), vid(a, b + 1)
    tris = np.concatenate([np.stack([p0, p1, p2], 1), np.stack([p0, p2, p3], 1)])
    return points, tris


def test_grid_triangles_pair_into_unit_squares():
    points, tris = grid_triangles(6)
    quads, left = match_triangles(points, tris)
    assert len(left) == 0 and len(quads) == 36
    assert np.allclose(scaled_jacobian(points, quads), 1.0)
    assert np.allclose(element_areas(points, quads), 1.0)


def test_candidates_are_the_interior_edges():
    points, tris = grid_triangles(3)
    pairs, quads, weight = candidate_pairs(points, tris)
    # 3 x 3 grid: 9 diagonals, 2 * 3 * 2 interior grid lines
    assert len(pairs) == 9 + 12
    diagonal = np.isclose(weight, 1.0)
    assert diagonal.sum() == 9  # only the diagonals give squares; the others give 45-degree darts or worse
    assert (corner_cross(points, quads[diagonal]) > 0).all()


def test_matching_is_a_matching_and_keeps_every_triangle():
    d = as_domain(shapely.Polygon(NINEGON_RING))
    from autoquad.front import triangulate

    points, tris, *_ = triangulate(d, 30.0, 0.002)
    quads, left = match_triangles(points, tris)
    assert 2 * len(quads) + len(left) == len(tris)
    assert (corner_cross(points, quads) > 0).all()
    e1, e2 = points[left[:, 1]] - points[left[:, 0]], points[left[:, 2]] - points[left[:, 0]]
    tri_area = 0.5 * (e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])
    assert (tri_area > 0).all()
    assert np.isclose(element_areas(points, quads).sum() + tri_area.sum(), d.polygon.area)
    used = np.concatenate([quads.ravel(), left.ravel()])
    assert set(np.unique(used)) <= set(np.unique(tris))


@pytest.mark.parametrize("name", sorted(DOMAINS))
def test_pair_front_gives_convex_ccw_quads_covering_the_domain(name):
    coarse = coarse_mesh(DOMAINS[name], front="pair")
    assert coarse.kind == "quad4"
    assert (corner_cross(coarse.points, coarse.corners) > 0).all()
    assert np.isclose(element_areas(coarse.points, coarse.corners).sum(), DOMAINS[name].area)
    check(coarse)


def test_boundary_edges_lie_on_their_tagged_input_edge():
    poly = DOMAINS["l-shape-hole"]
    d = as_domain(poly)
    coarse = pair(d)
    rings = d.rings()
    for ring in range(len(rings)):
        coords = rings[ring][1]
        sel = coarse.boundary_ring == ring
        seg = coarse.boundary_segment[sel]
        a, b = coords[seg], coords[(seg + 1) % len(coords)]
        for end in range(2):
            p = coarse.points[coarse.boundary_edges[sel, end]]
            cross = (b - a)[:, 0] * (p - a)[:, 1] - (b - a)[:, 1] * (p - a)[:, 0]
            assert np.abs(cross).max() < 1e-12


def test_pair_beats_split_on_the_ninegon():
    """Measured: split median scaled Jacobian 0.69, 46 % of quads with all corners in [45, 135];
    pair 0.98 and 92 %. Asserted with margins well inside those."""
    poly = shapely.Polygon(NINEGON_RING)
    scores = {}
    for front in ("split", "pair"):
        c = coarse_mesh(poly, front=front)
        sj = scaled_jacobian(c.points, c.corners)
        p = c.points[c.corners]
        v_next, v_prev = np.roll(p, -1, axis=1) - p, np.roll(p, 1, axis=1) - p
        ang = np.degrees(np.arccos(np.clip((v_next * v_prev).sum(2) / (
            np.linalg.norm(v_next, axis=2) * np.linalg.norm(v_prev, axis=2)), -1, 1)))
        scores[front] = (np.median(sj), ((ang >= 45) & (ang <= 135)).all(1).mean())
    assert scores["pair"][0] >= scores["split"][0] + 0.2
    assert scores["pair"][1] >= scores["split"][1] + 0.3


def test_lattice_seeds_keep_clear_of_the_boundary():
    d = as_domain(DOMAINS["hexagon"])
    seeds, pitch = lattice_seeds(d, 0, 0.05)
    assert len(seeds) > 100
    assert shapely.contains_xy(d.polygon, seeds[:, 0], seeds[:, 1]).all()
    # neighbours one pitch apart: the seeds are a square lattice, its pitch near 0.05 and a whole
    # fraction of the longest edge
    gaps = np.linalg.norm(seeds[:, None] - seeds[None], axis=2)
    nearest = np.sort(gaps, axis=1)[:, 1]
    assert np.allclose(nearest, pitch) and 0.8 * 0.05 <= pitch <= 1.25 * 0.05
    ring = np.asarray(d.polygon.geoms[0].exterior.coords)
    longest = np.linalg.norm(np.diff(ring, axis=0), axis=1).max()
    assert np.isclose(longest / nearest[0], np.rint(longest / nearest[0]))
    dist = shapely.distance(d.polygon.boundary, shapely.points(seeds))
    assert dist.min() > 0.7 * nearest[0]


@pytest.mark.parametrize("width", [1.0, 1.3, 1.45, 2.0, 3.0])
def test_narrow_parts_get_the_seeds_farther_than_the_clearance_from_the_boundary(width):
    """A rectangle ``width`` pitches across, turned 30 degrees: under 1.4 pitches wide no point is
    0.7 pitch from its boundary, so it gets no seeds (without being searched); wider, it gets
    exactly the lattice points farther than that, as a brute-force distance finds them."""
    box = shapely.affinity.rotate(shapely.box(0.0, 0.0, 20.0, width), 30.0, origin=(0, 0))
    d = as_domain(box)
    seeds, pitch = lattice_seeds(d, 0, 1.0)
    assert pitch == 1.0  # 20 pitches along the longest edge
    # the whole lattice of the box, by brute force
    u = np.array([np.cos(np.pi / 6), np.sin(np.pi / 6)])
    v = np.array([-u[1], u[0]])
    i, j = np.meshgrid(np.arange(-2, 23), np.arange(-2, 6), indexing="ij")
    grid = i.reshape(-1, 1) * u + j.reshape(-1, 1) * v
    inside = shapely.contains_xy(box, grid[:, 0], grid[:, 1])
    far = shapely.distance(box.boundary, shapely.points(grid)) > 0.7
    expected = grid[inside & far]
    assert len(seeds) == len(expected) and (len(seeds) > 0 or width < 2.0)
    if len(seeds):
        assert np.abs(np.sort(seeds, axis=0) - np.sort(expected, axis=0)).max() < 1e-9


def test_pair_is_registered_and_meshes_every_kind():
    assert FRONTS["pair"] is pair
    for kind in ("quad4", "quad9", "quad17"):
        m = autoquad.mesh(DOMAINS["ninegon"], kind, 2, front="pair")
        assert m.kind == kind


def test_triangles_of_different_labels_never_pair():
    points, tris = grid_triangles(4)
    centre = points[tris].mean(axis=1)
    labels = (centre[:, 1] > centre[:, 0]).astype(int)  # two regions either side of y = x
    quads, left = match_triangles(points, tris, labels=labels)
    assert 2 * len(quads) + len(left) == len(tris)
    # each quad is two triangles of one label, on one side of y = x
    corners = points[quads]
    above = (corners[:, :, 1] >= corners[:, :, 0]).all(axis=1)
    below = (corners[:, :, 1] <= corners[:, :, 0]).all(axis=1)
    assert (above | below).all()
    # the four grid squares cut by y = x do not form; without labels every square does
    squares = np.isclose(scaled_jacobian(points, quads), 1.0).sum()
    assert squares == 12
    unlabelled, _ = match_triangles(points, tris)
    assert np.isclose(scaled_jacobian(points, unlabelled), 1.0).sum() == 16
