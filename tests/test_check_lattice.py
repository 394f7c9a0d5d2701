"""The check's lattice proof: it proves every mesh the pipeline makes, agrees with the full check,
and refuses every way of breaking a lattice mesh that it claims to catch (so does the full check)."""

import dataclasses
import functools
import importlib
import json
from pathlib import Path

import numpy as np
import pytest
import shapely

import autoquad
from autoquad.check import _position_tolerance, lattice_proof
from autoquad.errors import MeshError
from conftest import DOMAINS

ROOT = Path(__file__).resolve().parents[1]


def earcut(name):
    rings = json.loads((ROOT / "data" / "earcut" / name).read_text())
    return shapely.Polygon(rings[0], rings[1:])


def proved(mesh, domain=None):
    domain = mesh.domain if domain is None else domain
    return lattice_proof(mesh, domain, _position_tolerance(mesh), 1e-9)


REQUESTS = [
    dict(divisions=3),
    dict(size=0.06, front="pair"),
    dict(size=lambda xy: 0.03 + 0.1 * xy[:, 0] ** 2, front="pair"),
]


@pytest.fixture(scope="module")
def plans():
    names = ("ninegon", "l-shape-hole", "star40")
    return {(name, i): autoquad.plan(DOMAINS[name], **request) for i, request in enumerate(REQUESTS) for name in names
            if name == names[i] or (name, i) == ("ninegon", 2)}


@pytest.mark.parametrize("kind", sorted(autoquad.KINDS))
def test_pipeline_meshes_are_proved_and_pass_the_full_check(kind, plans):
    for where, plan in plans.items():
        mesh = dataclasses.replace(plan, kind=kind).build(check=False)
        assert mesh.lattice is not None
        assert proved(mesh), where
        autoquad.check(mesh, full=True)


def test_real_polygons_with_holes_touching_are_proved():
    for name in ("building.json", "hole-touching-outer.json", "water2.json"):
        polygon = earcut(name)
        if not polygon.is_valid:
            continue
        size = np.sqrt(polygon.area / 3000)
        mesh = autoquad.mesh(polygon, kind="quad9", size=size, front="pair", check=False)
        assert proved(mesh), name
        autoquad.check(mesh, full=True)


def test_manual_coarse_mesh_refined_with_a_domain_is_proved():
    from conftest import NINEGON_POINTS, NINEGON_QUADS, NINEGON_RING

    coarse = autoquad.manual(NINEGON_POINTS, NINEGON_QUADS, domain=NINEGON_RING)
    mesh = autoquad.refine(coarse, divisions=(4, 4), kind="quad16")
    assert proved(mesh)
    autoquad.check(mesh)
    assert not proved(autoquad.refine(autoquad.Mesh(NINEGON_POINTS, NINEGON_QUADS), 2))  # no domain


def test_replace_drops_the_record_when_the_arrays_change():
    mesh = autoquad.mesh(DOMAINS["ninegon"], divisions=2)
    assert mesh.replace(kind="quad4").lattice is mesh.lattice
    assert mesh.replace(points=mesh.points + 1.0).lattice is None
    assert mesh.replace(cells=mesh.cells).lattice is None


# --- breaking a lattice mesh ----------------------------------------------------------------


@functools.lru_cache(maxsize=None)
def lattice(kind="quad4"):
    return autoquad.mesh(DOMAINS["l-shape-hole"], kind=kind, divisions=3)


def interior_cell(mesh):
    """An element none of whose corners is on the boundary."""
    on_boundary = np.zeros(mesh.n_points, dtype=bool)
    on_boundary[mesh.boundary_edges] = True
    inside = np.flatnonzero(~on_boundary[mesh.corners].any(axis=1))
    return int(inside[len(inside) // 2])


def with_arrays(mesh, points=None, cells=None, **fields):
    """``mesh`` with changed arrays but the lattice record kept, as if changed in place."""
    return mesh.replace(
        points=mesh.points if points is None else points,
        cells=mesh.cells if cells is None else cells,
        lattice=mesh.lattice,
        **fields,
    )


def swapped_corners(mesh):
    cells = mesh.cells.copy()
    e = interior_cell(mesh)
    cells[e, [1, 3]] = cells[e, [3, 1]]
    return with_arrays(mesh, cells=cells)


def swapped_positions(mesh):
    points = mesh.points.copy()
    a, b = mesh.cells[interior_cell(mesh), 0], mesh.cells[len(mesh.cells) // 2, 2]
    points[[a, b]] = points[[b, a]]
    return with_arrays(mesh, points=points)


def moved_across(mesh):
    points = mesh.points.copy()
    e = interior_cell(mesh)
    a, c = mesh.cells[e, 0], mesh.cells[e, 2]
    points[a] = points[c] + 0.5 * (points[c] - points[a])  # beyond the opposite corner
    return with_arrays(mesh, points=points)


def moved_off_boundary(mesh):
    points = mesh.points.copy()
    edge = mesh.boundary_edges[len(mesh.boundary_edges) // 3]
    a, b = points[edge[0]], points[edge[1]]
    normal = np.array([b[1] - a[1], a[0] - b[0]])  # outwards (domain on the left)
    points[edge[0]] += 0.2 * normal  # convex elements still, but off the domain
    return with_arrays(mesh, points=points)


def slid_along_boundary(mesh):
    """A boundary node slid along the boundary past the next one (still on the boundary)."""
    points = mesh.points.copy()
    edges = mesh.boundary_edges
    k = int(np.flatnonzero(edges[:, 1] == edges[np.roll(np.arange(len(edges)), -1), 0])[len(edges) // 2])
    a, b = edges[k]
    points[a] = points[b] + 0.5 * (points[b] - points[a])
    return with_arrays(mesh, points=points)


def moved_coarse_corner(mesh):
    """A corner of the coarse mesh (a node below V, read back from the fine points) pushed past
    the opposite corner of its coarse quad."""
    quads = mesh.lattice.quads
    inner = ~np.isin(quads, mesh.lattice.boundary_edges).any(axis=1)
    q = quads[np.flatnonzero(inner)[0]]
    points = mesh.points.copy()
    points[q[0]] = points[q[2]] + 0.5 * (points[q[2]] - points[q[0]])
    return with_arrays(mesh, points=points)


def flipped(mesh):
    cells = mesh.cells.copy()
    e = interior_cell(mesh)
    cells[e, :4] = cells[e, [0, 3, 2, 1]]
    if mesh.kind != "quad4":  # reverse the edge nodes too: a consistent clockwise element
        spec = autoquad.element(mesh.kind)
        edges = spec.edge_nodes
        order = np.concatenate([[0, 3, 2, 1], edges[[3, 2, 1, 0], 1:-1][:, ::-1].ravel(), np.arange(4 + 4 * (spec.order - 1), spec.n_nodes)])
        cells[e] = mesh.cells[e, order]
    return with_arrays(mesh, cells=cells)


def duplicated_node(mesh):
    e = interior_cell(mesh)
    node = mesh.cells[e, 0]
    cells = mesh.cells.copy()
    cells[e, 0] = mesh.n_points  # element e uses a copy of its corner; its neighbours the original
    return with_arrays(mesh, points=np.vstack([mesh.points, mesh.points[node]]), cells=cells)


def merged_nodes(mesh):
    e = interior_cell(mesh)
    cells = mesh.cells.copy()
    cells[cells == mesh.cells[e, 2]] = mesh.cells[e, 0]  # two corners become one node
    return with_arrays(mesh, cells=cells)


def hole_in_cover(mesh):
    keep = np.ones(mesh.n_cells, dtype=bool)
    keep[interior_cell(mesh)] = False
    return autoquad.Mesh(
        mesh.points, mesh.cells[keep], mesh.kind, boundary_edges=mesh.boundary_edges,
        boundary_ring=mesh.boundary_ring, boundary_segment=mesh.boundary_segment,
        ring_names=mesh.ring_names, domain=mesh.domain, lattice=mesh.lattice,
    )


def lost_boundary_edge(mesh):
    return with_arrays(
        mesh, boundary_edges=mesh.boundary_edges[1:], boundary_ring=mesh.boundary_ring[1:],
        boundary_segment=mesh.boundary_segment[1:],
    )


def unshared_edge_node(mesh):
    spec = autoquad.element(mesh.kind)
    e = interior_cell(mesh)
    local = spec.edge_nodes[1, 1]  # an edge node of edge 1, shared with the right neighbour
    cells = mesh.cells.copy()
    cells[e, local] = mesh.n_points
    return with_arrays(mesh, points=np.vstack([mesh.points, mesh.points[mesh.cells[e, local]]]), cells=cells)


def curved_inside_out(mesh):
    spec = autoquad.element(mesh.kind)
    e = interior_cell(mesh)
    node = mesh.cells[e, spec.edge_nodes[0, 1]]  # an edge node of edge 0, pushed across the element
    points = mesh.points.copy()
    corners = mesh.points[mesh.cells[e, :4]]
    points[node] = corners[2] + (corners[2] - corners[0])
    return with_arrays(mesh, points=points)


BREAKS = [swapped_corners, swapped_positions, moved_across, moved_off_boundary, slid_along_boundary, moved_coarse_corner,
          flipped, duplicated_node, merged_nodes, hole_in_cover, lost_boundary_edge]
HIGHER_ORDER_BREAKS = [unshared_edge_node, curved_inside_out]


CASES = [(kind, brk) for kind in ("quad4", "quad9", "quad17") for brk in BREAKS + HIGHER_ORDER_BREAKS
         if kind != "quad4" or brk not in HIGHER_ORDER_BREAKS]  # quad4 has no edge nodes


@pytest.mark.parametrize("kind, brk", CASES, ids=[f"{k}-{b.__name__}" for k, b in CASES])
def test_every_break_is_refused_by_the_proof_and_by_the_full_check(kind, brk):
    mesh = lattice(kind)
    assert proved(mesh)
    broken = brk(mesh)
    assert not proved(broken)
    with pytest.raises(MeshError):
        autoquad.check(broken, full=True)
    with pytest.raises(MeshError):
        autoquad.check(broken)


def test_a_translated_domain_is_refused():
    mesh = lattice()
    moved = shapely.affinity.translate(mesh.domain, 0.01, 0.0)
    assert not proved(mesh, moved)
    with pytest.raises(MeshError):
        autoquad.check(mesh, domain=moved)


def test_a_stale_record_costs_only_the_full_check():
    """A record that does not describe the arrays proves nothing; a valid mesh still passes."""
    mesh = lattice("quad9")
    other = autoquad.mesh(DOMAINS["l-shape-hole"], kind="quad9", divisions=2)
    stale = other.replace(lattice=mesh.lattice)
    assert not proved(stale)
    autoquad.check(stale)


def test_check_proves_large_lattice_meshes_without_the_full_check(monkeypatch):
    check_module = importlib.import_module("autoquad.check")  # the module (autoquad.check is the function)
    ninegon = DOMAINS["ninegon"]
    big = autoquad.mesh(ninegon, divisions=11, check=False)  # 121 elements a coarse quad
    few = autoquad.mesh(ninegon, divisions=2, check=False)
    fine_coarse = autoquad.mesh(ninegon, size=np.sqrt(shapely.Polygon(ninegon).area / 1e4), check=False)
    per_quad = fine_coarse.n_cells / len(fine_coarse.lattice.quads)
    assert big.n_cells >= check_module.PROOF_MIN_ELEMENTS > few.n_cells
    assert fine_coarse.n_cells >= check_module.PROOF_MIN_ELEMENTS and per_quad < check_module.PROOF_MIN_DIVISION
    calls = []
    monkeypatch.setattr(check_module, "_full_check", lambda mesh, *args: calls.append(mesh.n_cells))
    autoquad.check(big)
    assert calls == [big.lattice.quads.shape[0]]  # only the coarse quads went through the full check
    autoquad.check(few)
    autoquad.check(fine_coarse)
    autoquad.check(big, full=True)
    assert calls[1:] == [few.n_cells, fine_coarse.n_cells, big.n_cells]
