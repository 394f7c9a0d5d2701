"""Coarse-mesh smoothing: boundary nodes stay on their input edges, elements stay valid, quality rises."""

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import autoquad
from autoquad.api import coarse_mesh
from autoquad.check import check, corner_cross
from autoquad.errors import OptionError
from autoquad.geometry import as_domain
from autoquad.smooth import scaled_jacobian, smooth
from conftest import DOMAINS, NINEGON_RING


def input_vertices(poly):
    rings = as_domain(poly).rings()
    return np.concatenate([coords for _, coords in rings])


@pytest.mark.parametrize("front", ["split", "pair"])
@pytest.mark.parametrize("name", sorted(DOMAINS))
def test_smoothing_keeps_boundary_valid_and_min_quality(name, front):
    poly = DOMAINS[name]
    before = coarse_mesh(poly, front=front)
    after = smooth(before)
    assert np.array_equal(after.cells, before.cells)
    assert np.array_equal(after.boundary_edges, before.boundary_edges)
    # every boundary node on the boundary, input vertices exactly where they were
    nodes = np.unique(after.boundary_edges)
    dist = shapely.distance(poly.boundary, shapely.points(after.points[nodes]))
    assert dist.max() < 1e-12 * max(np.ptp(np.asarray(poly.exterior.coords), axis=0))
    vertices = input_vertices(poly)
    at_vertex = np.isclose(before.points[:, None, :], vertices[None], atol=1e-14).all(axis=2).any(axis=1)
    assert at_vertex.sum() >= len(vertices)
    assert np.array_equal(after.points[at_vertex], before.points[at_vertex])
    # valid, and no quad below the worst quad before
    assert (corner_cross(after.points, after.corners) > 0).all()
    check(after)
    sj_before = scaled_jacobian(before.points, before.corners)
    sj_after = scaled_jacobian(after.points, after.corners)
    assert sj_after.min() >= sj_before.min() - 1e-12
    # per quad: the scaled Jacobian stays above min(its own, max(worst, 0.2)), the edge ratio
    # above min(half its own, 0.1)
    assert (sj_after >= np.minimum(sj_before, max(sj_before.min(), 0.2)) - 1e-9).all()
    assert (edge_ratio(after) >= np.minimum(0.5 * edge_ratio(before), 0.1) - 1e-12).all()


def edge_ratio(mesh):
    p = mesh.points[mesh.corners]
    length = np.linalg.norm(np.roll(p, -1, axis=1) - p, axis=2)
    return length.min(axis=1) / length.max(axis=1)


def test_a_sliding_node_never_collapses_onto_an_input_vertex():
    """Quad (0, 1, 4, 5) becomes a rectangle as boundary node 1 slides to x = 0.001, 1e-3 from
    input vertex 0, and the max-min pass used to follow it there (to x = 0.018 in 20 rounds); the
    scaled Jacobian cannot see the edge shrink. Sliding nodes now keep 5 % of the way to either
    neighbour on their line, and every quad half its edge ratio (or a tenth)."""
    pts = np.array([(0, 0), (0.3, 0), (2, 0), (2, 1), (0.001, 1), (0, 1)], dtype=float)
    quads = np.array([[0, 1, 4, 5], [1, 2, 3, 4]])
    mesh = autoquad.Mesh(pts, quads)
    line = np.array([0 if set(e) <= {0, 1, 2} else -1 for e in mesh.boundary_edges.tolist()])
    tagged = mesh.replace(boundary_segment=line)  # nodes 0, 1, 2 on one input edge; the rest fixed
    after = smooth(tagged, sweeps=0, lift_rounds=20, lift_below=1.0)
    assert np.array_equal(after.points[[0, 2, 3, 4, 5]], pts[[0, 2, 3, 4, 5]])
    assert after.points[1, 1] == 0.0 and after.points[1, 0] < 0.2  # slid along its input edge
    assert after.points[1, 0] >= 0.05 * 2.0 - 1e-12
    assert (edge_ratio(after) >= np.minimum(0.5 * edge_ratio(mesh), 0.1) - 1e-12).all()
    assert scaled_jacobian(after.points, after.corners).min() > scaled_jacobian(pts, quads).min()
    check(after)


def test_boundary_nodes_slide_only_along_their_input_edge():
    poly = DOMAINS["hexagon"]
    before = coarse_mesh(poly, front="pair")
    after = smooth(before)
    rings = as_domain(poly).rings()
    coords = rings[0][1]
    seg = after.boundary_segment
    a, b = coords[seg], coords[(seg + 1) % len(coords)]
    for end in range(2):
        p = after.points[after.boundary_edges[:, end]]
        cross = (b - a)[:, 0] * (p - a)[:, 1] - (b - a)[:, 1] * (p - a)[:, 0]
        assert np.abs(cross).max() < 1e-12
    moved = np.linalg.norm(after.points - before.points, axis=1) > 1e-9
    assert moved[np.unique(after.boundary_edges)].any()  # sliding happens


def test_smoothing_raises_the_median_on_the_split_ninegon():
    """Measured: median scaled Jacobian 0.69 -> 0.77, min 0.375 -> 0.447."""
    before = coarse_mesh(shapely.Polygon(NINEGON_RING), front="split")
    after = smooth(before)
    sj0, sj1 = scaled_jacobian(before.points, before.corners), scaled_jacobian(after.points, after.corners)
    assert np.median(sj1) >= np.median(sj0) + 0.05
    assert sj1.min() >= sj0.min() + 0.05


def test_unit_square_grid_is_a_fixed_point():
    i, j = np.meshgrid(np.arange(4), np.arange(4), indexing="ij")
    pts = np.column_stack([i.ravel(), j.ravel()]).astype(float)
    a, b = np.meshgrid(np.arange(3), np.arange(3), indexing="ij")
    v = lambda x, y: (x * 4 + y).ravel()  # noqa: E731
    quads = np.stack([v(a, b), v(a + 1, b), v(a + 1, b + 1), v(a, b + 1)], axis=1)
    m = autoquad.Mesh(pts, quads)
    assert np.allclose(smooth(m).points, pts)


def test_smoothing_a_distorted_interior_node_recovers_the_square():
    i, j = np.meshgrid(np.arange(3), np.arange(3), indexing="ij")
    pts = np.column_stack([i.ravel(), j.ravel()]).astype(float)
    pts[4] = (1.3, 0.8)  # the one interior node
    a, b = np.meshgrid(np.arange(2), np.arange(2), indexing="ij")
    v = lambda x, y: (x * 3 + y).ravel()  # noqa: E731
    quads = np.stack([v(a, b), v(a + 1, b), v(a + 1, b + 1), v(a, b + 1)], axis=1)
    mesh = autoquad.Mesh(pts, quads)
    # each sweep halves the error: 0.3 off -> under 1e-3 in 12 sweeps, under 5e-3 in the default 8
    assert np.allclose(smooth(mesh, sweeps=12, settled=0.0).points[4], (1.0, 1.0), atol=1e-3)
    assert np.allclose(smooth(mesh).points[4], (1.0, 1.0), atol=5e-3)
    relaxed = smooth(mesh, sweeps=30)  # stops moving a node once its quads score above 1 - 1e-5
    assert scaled_jacobian(relaxed.points, relaxed.corners).min() > 1 - 2e-5


def test_smooth_rejects_higher_order_meshes():
    m = autoquad.mesh(DOMAINS["triangle"], "quad9", 1)
    with pytest.raises(OptionError, match="quad4"):
        smooth(m)


@st.composite
def star_polygons(draw):
    n = draw(st.integers(5, 14))
    radii = draw(st.lists(st.floats(0.3, 1.0), min_size=n, max_size=n))
    jitter = draw(st.lists(st.floats(-0.3, 0.3), min_size=n, max_size=n))
    t = (np.arange(n) + np.array(jitter)) * 2 * np.pi / n
    r = np.array(radii)
    return shapely.Polygon(np.column_stack([r * np.cos(t), r * np.sin(t)]))


@settings(max_examples=50, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(star_polygons(), st.sampled_from(["quad4", "quad9"]))
def test_random_polygons_stay_valid_with_pair_and_smoothing(poly, kind):
    m = autoquad.mesh(poly, kind, size=0.08, front="pair", smooth=True)  # mesh() runs check()
    assert np.isclose(m.domain.area, poly.area)
    assert (corner_cross(m.points, m.corners) > 0).all()


def test_max_min_pass_lifts_the_worst_quads():
    """Measured: hexagon (pair) min 0.775 -> 0.785; ninegon (split) second-worst 0.507 -> 0.653
    (its worst, 0.447, sits at the domain's 26.6-degree corner and cannot move)."""
    hexagon = coarse_mesh(DOMAINS["hexagon"], front="pair")
    plain, lifted = smooth(hexagon, lift_rounds=0), smooth(hexagon)
    assert scaled_jacobian(lifted.points, lifted.corners).min() >= scaled_jacobian(plain.points, plain.corners).min() + 0.005
    ninegon = coarse_mesh(shapely.Polygon(NINEGON_RING), front="split")
    plain, lifted = smooth(ninegon, lift_rounds=0), smooth(ninegon)
    worst_plain = np.sort(scaled_jacobian(plain.points, plain.corners))[:2]
    worst_lifted = np.sort(scaled_jacobian(lifted.points, lifted.corners))[:2]
    assert np.isclose(worst_lifted[0], worst_plain[0]) and worst_lifted[1] >= worst_plain[1] + 0.1
    check(lifted)


def _smoothing_state(mesh):
    """The smoothing's set-up for ``mesh``, as :func:`smooth` makes it (unit frame, roles, guard)."""
    from autoquad import smooth as S

    s = S._setup(mesh)
    return S, s.quads, s.sliding, s.movable, s.xy, s.guard


@pytest.mark.parametrize("name", ["hexagon", "ninegon", "star40"])
def test_the_kept_scores_are_the_scores_of_the_smoothed_positions(name):
    """The sweeps and the max-min pass keep every quad's scaled Jacobian instead of scoring all
    quads again (the lift keeps the score it computed for the chosen trial): bit for bit the
    score of the final positions."""
    mesh = coarse_mesh(DOMAINS[name], front="split")
    S, quads, sliding, movable, xy, guard = _smoothing_state(mesh)
    xy = S._sweep(xy, quads, movable, sliding, guard, 8, 1e-5)
    np.testing.assert_array_equal(guard.sj, S._quality_of(xy.ravel()[quads.ct8])[0])
    lifted = S._lift_worst(xy, quads, movable, S._setup(mesh).line_ends, guard, 4, 0.8)
    assert (lifted != xy).any()  # the max-min pass moved nodes
    np.testing.assert_array_equal(guard.sj, S._quality_of(lifted.ravel()[quads.ct8])[0])


def test_all_quads_and_the_same_quads_as_a_subset_give_the_same_sweep():
    """A sweep works on every quad (``ALL``) where most are active: the same proposals and the
    same accepted positions as for the subset of all their indices."""
    mesh = coarse_mesh(DOMAINS["ninegon"], front="split")
    S, quads, sliding, movable, xy, guard = _smoothing_state(mesh)
    every = np.arange(mesh.n_cells)
    assert quads.subset(every) is S.ALL and quads.subset(every[:10]) is not S.ALL
    np.testing.assert_array_equal(quads.ideal_square(xy, S.ALL), quads.ideal_square(xy, every))
    proposed = np.where(movable, quads.ideal_square(xy, S.ALL), xy)
    other = S._Guard(xy.ravel()[quads.ct8])
    np.testing.assert_array_equal(S._accept(xy, proposed, quads, S.ALL, guard),
                                  S._accept(xy, proposed, quads, every, other))
    np.testing.assert_array_equal(guard.sj, other.sj)


def test_the_ideal_square_of_a_quad_is_its_best_fit_square():
    """On a mesh of one quad the proposals are the corners of the least-squares square c + a r_k:
    a rotated, scaled, moved square is its own fit, and the fit of any quad is the one numpy's
    least squares finds."""
    from autoquad import smooth as S

    one = S._Quads(np.array([[0, 1, 2, 3]]), 4)
    square = (2.0 - 1.5j) + (0.7 + 0.4j) * S.SQUARE
    np.testing.assert_allclose(one.ideal_square(np.stack([square.real, square.imag]), S.ALL),
                               np.stack([square.real, square.imag]), atol=1e-14)
    z = np.array([0.1 + 0.0j, 1.3 + 0.2j, 0.9 + 1.1j, -0.2 + 0.8j])
    (c, a), *_ = np.linalg.lstsq(np.stack([np.ones(4), S.SQUARE], axis=1), z, rcond=None)
    fit = one.ideal_square(np.stack([z.real, z.imag]), np.array([0]))
    np.testing.assert_allclose(fit[0] + 1j * fit[1], c + a * S.SQUARE, atol=1e-14)
