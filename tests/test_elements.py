"""Shape functions of every kind: node layout, Kronecker delta, partition of unity, exactness."""

import numpy as np
import pytest

from autoquad.elements import KINDS, element, kind_of_width
from autoquad.errors import OptionError

T, H = 1 / 3, 1 / 2
# elements.md, Gmsh order: the nodes after the 4 corners
GMSH_AFTER_CORNERS = {
    "quad4": [],
    "quad8": [(0, -1), (1, 0), (0, 1), (-1, 0)],
    "quad9": [(0, -1), (1, 0), (0, 1), (-1, 0), (0, 0)],
    "quad12": [(-T, -1), (T, -1), (1, -T), (1, T), (T, 1), (-T, 1), (-1, T), (-1, -T)],
    "quad16": [(-T, -1), (T, -1), (1, -T), (1, T), (T, 1), (-T, 1), (-1, T), (-1, -T),
               (-T, -T), (T, -T), (T, T), (-T, T)],
    "quad17": [(-H, -1), (0, -1), (H, -1), (1, -H), (1, 0), (1, H), (H, 1), (0, 1), (-H, 1), (-1, H),
               (-1, 0), (-1, -H), (0, 0)],
    "quad25": [(-H, -1), (0, -1), (H, -1), (1, -H), (1, 0), (1, H), (H, 1), (0, 1), (-H, 1), (-1, H),
               (-1, 0), (-1, -H), (-H, -H), (H, -H), (H, H), (-H, H), (0, -H), (H, 0), (0, H), (-H, 0),
               (0, 0)],
}
CORNERS = [(-1, -1), (1, -1), (1, 1), (-1, 1)]
RNG = np.random.default_rng(7)
SAMPLES = RNG.uniform(-1, 1, size=(40, 2))


@pytest.fixture(params=list(KINDS))
def kind(request):
    return KINDS[request.param]


def test_node_order_is_gmsh(kind):
    np.testing.assert_allclose(kind.nodes, CORNERS + GMSH_AFTER_CORNERS[kind.name], atol=1e-15)


def test_kronecker_delta(kind):
    np.testing.assert_allclose(kind.shape(kind.nodes), np.eye(kind.n_nodes), atol=1e-12)


def test_partition_of_unity(kind):
    np.testing.assert_allclose(kind.shape(SAMPLES).sum(axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(kind.shape_grad(SAMPLES).sum(axis=1), 0.0, atol=1e-10)


def test_reproduces_its_polynomial_space(kind):
    coeffs = RNG.normal(size=len(kind.monomials))

    def poly(xy):
        return sum(c * xy[:, 0] ** a * xy[:, 1] ** b for c, (a, b) in zip(coeffs, kind.monomials))

    np.testing.assert_allclose(kind.shape(SAMPLES) @ poly(kind.nodes), poly(SAMPLES), atol=1e-10)


@pytest.mark.parametrize(
    "name, degree", [("quad4", 1), ("quad8", 2), ("quad9", 2), ("quad12", 3), ("quad16", 3), ("quad17", 4), ("quad25", 4)]
)
def test_contains_complete_polynomials(name, degree):
    kind = KINDS[name]
    exps = {(a, b) for a in range(degree + 1) for b in range(degree + 1 - a)}
    assert exps <= set(kind.monomials)
    assert not {(a, degree + 1 - a) for a in range(degree + 2)} <= set(kind.monomials)


def test_gradient_matches_finite_differences(kind):
    h = 1e-6
    dx = (kind.shape(SAMPLES + [h, 0]) - kind.shape(SAMPLES - [h, 0])) / (2 * h)
    dy = (kind.shape(SAMPLES + [0, h]) - kind.shape(SAMPLES - [0, h])) / (2 * h)
    np.testing.assert_allclose(kind.shape_grad(SAMPLES), np.stack([dx, dy], axis=-1), atol=1e-6)


def test_quad17_centre_function_is_bubble():
    q17 = KINDS["quad17"]
    x, y = SAMPLES.T
    np.testing.assert_allclose(q17.shape(SAMPLES)[:, 16], (1 - x**2) * (1 - y**2), atol=1e-12)


def test_edge_nodes_run_corner_to_corner(kind):
    p = kind.order
    for k, row in enumerate(kind.edge_nodes):
        pts = kind.nodes[row]
        start, end = np.array(CORNERS[k]), np.array(CORNERS[(k + 1) % 4])
        np.testing.assert_allclose(pts, start + np.linspace(0, 1, p + 1)[:, None] * (end - start), atol=1e-15)


def test_unknown_kind_and_width():
    with pytest.raises(OptionError, match="expected one of quad4"):
        element("quad7")
    with pytest.raises(OptionError, match="got 5"):
        kind_of_width(5)
    assert kind_of_width(17) == "quad17"
