"""Interpolation with autoquad's own shape functions converges at the rate each kind's space promises.

The isoparametric interpolant of a smooth f on refined meshes of the L-shape with a hole and of
the paper's nonconvex 9-gon has L2 error O(h^(q+1)), q the largest complete polynomial degree in
the kind's span (quad4 1, quad8 and quad9 2, quad12 and quad16 3, quad17 and quad25 4). Refinement subdivides the same coarse quads,
so cells tend to parallelograms and serendipity kinds keep their rate.
"""

import numpy as np
import pytest

import autoquad
from autoquad.elements import element
from io_meshes import KINDS, lshape, ninegon


def complete_degree(kind: str) -> int:
    """Largest q with every monomial x^a y^b, a + b <= q, in the kind's span."""
    span = set(element(kind).monomials)
    q = 0
    while all((a, q + 1 - a) in span for a in range(q + 2)):
        q += 1
    return q


def gauss_square(n: int):
    """Tensor Gauss rule on [-1, 1]^2: points (n^2, 2), weights (n^2,)."""
    x, w = np.polynomial.legendre.leggauss(n)
    xi = np.stack(np.meshgrid(x, x, indexing="ij"), -1).reshape(-1, 2)
    return xi, np.outer(w, w).ravel()


def interpolation_error(mesh, f) -> float:
    """L2 norm over the mesh of f minus its nodal interpolant, isoparametric map, 8x8 Gauss."""
    el = element(mesh.kind)
    xi, w = gauss_square(8)
    n, dn = el.shape(xi), el.shape_grad(xi)  # (S, k), (S, k, 2)
    nodes = mesh.points[mesh.cells]  # (M, k, 2)
    x = np.einsum("sk,mkd->msd", n, nodes)
    jac = np.einsum("skr,mkd->msdr", dn, nodes)
    det = jac[..., 0, 0] * jac[..., 1, 1] - jac[..., 0, 1] * jac[..., 1, 0]
    assert (det > 0).all()
    uh = np.einsum("sk,mk->ms", n, f(mesh.points)[mesh.cells])
    return float(np.sqrt(((f(x) - uh) ** 2 * det * w).sum()))


def smooth(p):
    x, y = p[..., 0], p[..., 1]
    return np.sin(3 * x) * np.cos(2 * y) + np.exp(0.5 * x * y)


def test_complete_degrees_of_the_kinds():
    assert [complete_degree(k) for k in KINDS] == [1, 2, 2, 3, 3, 4, 4]


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("domain", [lshape, ninegon])
def test_interpolation_rate(kind, domain):
    divisions = [2, 4, 8] if element(kind).order <= 2 else [1, 2, 4]
    errors = [interpolation_error(domain(kind, d), smooth) for d in divisions]
    slope = np.polyfit(np.log(1.0 / np.array(divisions)), np.log(errors), 1)[0]
    last = np.log(errors[-2] / errors[-1]) / np.log(2)
    expected = complete_degree(kind) + 1
    assert slope > expected - 0.3, (kind, errors, slope)
    assert last > expected - 0.3 and last < expected + 0.7, (kind, errors, last)


@pytest.mark.parametrize("kind", KINDS)
def test_affine_cells_reproduce_the_complete_degree_exactly(kind):
    parallelogram = autoquad.Mesh([[0, 0], [2, 0.5], [2.5, 2], [0.5, 1.5]], [[0, 1, 2, 3]])
    mesh = autoquad.upgrade(autoquad.refine(parallelogram, divisions=2), kind)
    q = complete_degree(kind)
    for a in range(q + 1):
        assert interpolation_error(mesh, lambda p: p[..., 0] ** a * p[..., 1] ** (q - a)) < 1e-11
    assert interpolation_error(mesh, lambda p: p[..., 0] ** (q + 1)) > 1e-4
