"""Proof by scikit-fem of Mesh.to_skfem(): its own mapping reproduces each element's map, its
named boundaries are autoquad's tags, and Poisson converges at each element's rate on them."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

import autoquad
from autoquad.elements import element
from autoquad.errors import FormatError
from io_meshes import lshape
from region_meshes import layers

skfem = pytest.importorskip("skfem")

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "poisson_scikit_fem.py"
spec = importlib.util.spec_from_file_location("poisson_scikit_fem_memory", EXAMPLE)
poisson = importlib.util.module_from_spec(spec)
spec.loader.exec_module(poisson)

KINDS = ["quad4", "quad8", "quad9"]
REFERENCE = np.array([[0.1, 0.2], [0.5, 0.5], [0.8, 0.3], [0.3, 0.9], [2 / 3, 1 / 3], [0.95, 0.05]])  # [0, 1]^2


def curved(kind: str):
    """lshape(kind, 2) with its higher-order nodes moved off the bilinear map (curved elements)."""
    m = lshape(kind, 2)
    extra = np.setdiff1d(np.arange(m.n_points), m.corners)
    points = m.points.copy()
    points[extra] += np.random.default_rng(7).uniform(-0.01, 0.01, (len(extra), 2))
    return m.replace(points=points)


def our_map(m, reference: np.ndarray) -> np.ndarray:
    """(M, P, 2) each element's own map (its shape functions) at points of [0, 1]^2."""
    weights = element(m.kind).shape(2.0 * reference - 1.0)  # (P, k)
    return np.einsum("pk,mkd->mpd", weights, m.points[m.cells])


def skfem_map(skmesh, reference: np.ndarray) -> np.ndarray:
    return skmesh.mapping().F(reference.T).transpose(1, 2, 0)  # (2, M, P) -> (M, P, 2)


@pytest.mark.parametrize("kind", KINDS)
def test_skfem_mapping_is_the_elements_own_map(kind):
    m = curved(kind)
    skmesh = m.to_skfem()
    assert type(skmesh).__name__ == ("MeshQuad1" if kind == "quad4" else "MeshQuad2")
    assert skmesh.t.shape == (4, m.n_cells)
    np.testing.assert_allclose(skfem_map(skmesh, REFERENCE), our_map(m, REFERENCE), atol=1e-12)


def test_a_wrong_node_order_would_be_caught():
    m = curved("quad9")
    wrong = m.cells[:, [0, 1, 2, 3, 7, 4, 5, 6, 8]]  # edge nodes rotated by one edge
    skmesh = skfem.MeshQuad2(np.ascontiguousarray(m.points.T), np.ascontiguousarray(wrong.T))
    assert np.abs(skfem_map(skmesh, REFERENCE) - our_map(m, REFERENCE)).max() > 1e-3


def test_quad4_keeps_the_node_ids_and_quad9_nodes_are_found_through_element_dofs():
    m4 = lshape("quad4", 2)
    sk4 = m4.to_skfem()
    assert np.array_equal(sk4.p.T, m4.points) and np.array_equal(sk4.t.T, m4.cells)
    for kind, name in [("quad9", "ElementQuad2"), ("quad8", "ElementQuadS2")]:
        m = curved(kind)
        basis = skfem.Basis(m.to_skfem(), getattr(skfem, name)())
        assert basis.element_dofs.shape == (m.cells.shape[1], m.n_cells)
        np.testing.assert_allclose(basis.doflocs[:, basis.element_dofs].transpose(2, 1, 0), m.points[m.cells], atol=1e-14)


@pytest.mark.parametrize("kind", KINDS)
def test_boundaries_are_the_tags(kind):
    m = lshape(kind, 2)
    skmesh = m.to_skfem()
    assert list(skmesh.boundaries) == list(m.boundary_names)
    for name in m.boundary_names:
        facets = skmesh.boundaries[name]
        ours = m.points[m.boundary_edges[m.boundary(name).index]]  # (B', 2, 2) ends, in tag order
        theirs = skmesh.p[:, skmesh.facets[:, facets]].transpose(2, 1, 0)
        np.testing.assert_array_equal(np.sort(theirs, axis=1), np.sort(ours, axis=1))
    both = np.concatenate([skmesh.boundaries["outer"], skmesh.boundaries["hole-0"]])
    assert np.array_equal(np.sort(both), skmesh.boundary_facets())


@pytest.mark.parametrize("kind, rate", [("quad4", 2), ("quad8", 3), ("quad9", 3)])
def test_poisson_on_to_skfem_converges_at_the_element_rate(kind, rate):
    assert poisson.ELEMENTS[kind][1] == rate
    results, slope = poisson.convergence(kind, divisions=(1, 2, 4))
    errors = [e for _, e in results]
    assert errors[0] > errors[1] > errors[2]
    assert rate - 0.25 < slope < rate + 0.4, (results, slope)


@pytest.mark.parametrize("kind", ["quad12", "quad16", "quad17", "quad25"])
def test_kinds_without_a_skfem_geometry_are_refused(kind):
    with pytest.raises(FormatError, match=rf"scikit-fem has no {kind} geometry: .*MeshQuad1 and MeshQuad2.*quad4, quad8, quad9"):
        lshape(kind, 1).to_skfem()


@pytest.mark.parametrize("kind", KINDS)
def test_regions_are_subdomains_and_interfaces_interior_facets(kind):
    m = autoquad.upgrade(autoquad.refine(layers(), divisions=2), kind)
    skmesh = m.to_skfem()
    assert list(skmesh.subdomains) == list(m.region_names)
    for r, name in enumerate(m.region_names):
        assert np.array_equal(skmesh.subdomains[name], np.flatnonzero(m.regions == r))
    for name in m.interface_names:
        facets = skmesh.boundaries[name]
        left, right = skmesh.f2t[:, facets]
        assert (right >= 0).all()  # interior facets
        first, second = (m.region_names.index(n) for n in name.split("|"))
        assert set(map(tuple, np.sort(np.stack([m.regions[left], m.regions[right]], axis=1), axis=1))) == {(first, second)}
        ours = m.points[m.interface_edges[m.boundary(name).index - len(m.boundary_edges)]]
        theirs = skmesh.p[:, skmesh.facets[:, facets]].transpose(2, 1, 0)
        np.testing.assert_array_equal(np.sort(theirs, axis=1), np.sort(ours, axis=1))
