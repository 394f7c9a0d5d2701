"""Boundary tags: names, edge chains with their higher-order nodes, Mesh.boundary(name)."""

import numpy as np
import pytest
import shapely

import autoquad
from autoquad.boundary import edge_chains, tag_table
from autoquad.errors import ConformityError, OptionError
from io_meshes import EDGE_LINES, KINDS, OUTER_EDGES, lshape, ninegon


def test_names_are_rings_then_edge_names():
    assert lshape("quad4").boundary_names == ("outer", "hole-0", *OUTER_EDGES)
    assert ninegon("quad4").boundary_names == ("outer",)


def test_mesh_without_boundary_has_one_tag():
    m = autoquad.Mesh([[0, 0], [1, 0], [1, 1], [0, 1]], [[0, 1, 2, 3]])
    assert m.boundary_names == ("boundary",)
    assert m.boundary("boundary").nodes.tolist() == [0, 1, 2, 3]


def test_unknown_name_lists_the_known_ones():
    with pytest.raises(OptionError, match=r"'outer', 'hole-0', 'bottom'.*got 'inlet'"):
        lshape("quad4").boundary("inlet")


@pytest.mark.parametrize("kind", KINDS)
def test_chain_nodes_are_evenly_spaced_on_the_edge(kind):
    m = lshape(kind, 2)
    p = m.order
    chains, _, _ = edge_chains(m)
    assert chains.shape == (len(m.boundary_edges), p + 1)
    assert np.array_equal(chains[:, :2], m.boundary_edges)
    a, b = m.points[chains[:, 0]], m.points[chains[:, 1]]
    t = np.arange(1, p) / p
    expected = a[:, None] + t[None, :, None] * (b - a)[:, None]
    assert np.allclose(m.points[chains[:, 2:]], expected, atol=1e-12)


@pytest.mark.parametrize("kind", ["quad4", "quad9", "quad17"])
def test_cells_and_local_edges_hold_the_chain_with_the_domain_on_the_left(kind):
    m = lshape(kind, 2)
    b = m.boundary("outer")
    local_nodes = autoquad.element(kind).edge_nodes[b.local_edges]  # (B', p+1)
    along = m.cells[b.cells[:, None], local_nodes]
    assert np.array_equal(np.sort(along, 1), np.sort(b.edges, 1))
    centre = m.points[m.corners[b.cells]].mean(1)
    a, c = m.points[b.edges[:, 0]], m.points[b.edges[:, 1]]
    cross = (c - a)[:, 0] * (centre - a)[:, 1] - (c - a)[:, 1] * (centre - a)[:, 0]
    assert (cross > 0).all()


@pytest.mark.parametrize("kind", ["quad4", "quad8", "quad16", "quad25"])
def test_each_tag_lies_on_its_input_edges(kind):
    m = lshape(kind, 2)
    for name, (axis, value) in EDGE_LINES.items():
        b = m.boundary(name)
        assert len(b) > 0
        assert np.allclose(m.points[b.nodes, axis], value)
    hole = shapely.LinearRing([(0.25, 0.25), (0.75, 0.25), (0.75, 0.75), (0.25, 0.75)])
    nodes = m.boundary("hole-0").nodes
    assert np.allclose(shapely.distance(shapely.points(m.points[nodes]), hole), 0, atol=1e-12)


@pytest.mark.parametrize("kind", ["quad4", "quad12", "quad17"])
def test_node_counts_of_closed_rings_and_open_edges(kind):
    m = lshape(kind, 2)
    p = m.order
    for name in ("outer", "hole-0"):  # a closed ring of B edges has B p nodes
        b = m.boundary(name)
        assert len(b.nodes) == len(b) * p
    for name in OUTER_EDGES:  # an open chain of B edges has B p + 1
        b = m.boundary(name)
        assert len(b.nodes) == len(b) * p + 1


def test_named_edges_partition_their_ring():
    m = lshape("quad9", 2)
    table = tag_table(m)
    member = table.member()
    outer = member[:, table.names.index("outer")]
    named = member[:, [table.names.index(n) for n in OUTER_EDGES]]
    assert np.array_equal(named.sum(1), outer.astype(int))
    assert sum(len(m.boundary(n)) for n in OUTER_EDGES) == len(m.boundary("outer"))


def test_reversed_boundary_edge_still_finds_its_chain():
    m = lshape("quad9", 1)
    flipped = m.boundary_edges.copy()
    flipped[0] = flipped[0, ::-1]
    chains, cells, _ = edge_chains(m.replace(boundary_edges=flipped))
    original, cells0, _ = edge_chains(m)
    assert chains[0].tolist() == [original[0, 1], original[0, 0], original[0, 2]]
    assert cells[0] == cells0[0]


def test_edge_no_cell_has_is_a_conformity_error():
    m = lshape("quad4", 1)
    bad = m.boundary_edges.copy()
    far = np.argmax(np.linalg.norm(m.points - m.points[bad[3, 0]], axis=1))  # no cell spans that far
    bad[3, 1] = far
    with pytest.raises(ConformityError, match="boundary edge 3"):
        edge_chains(m.replace(boundary_edges=bad))
