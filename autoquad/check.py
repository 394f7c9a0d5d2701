"""Checks that a mesh is fit for finite elements; each raises a MeshError naming the elements.

- conformity: every corner edge used by one or two elements; the edges used once are exactly the
  mesh's boundary edges, lie on the domain's boundary and cover it; no node of the boundary lies
  inside another boundary edge (hanging node); no orphan or duplicate nodes; higher-order edge
  nodes shared by both neighbours in opposite directions; interior nodes used by one element.
- elements: every corner cross product (L_{k-1} x L_k) . z > 0 (counter-clockwise and convex)
  and no degenerate edge; nodes on each element's bilinear map, where det J > 0 at the corners is
  necessary and sufficient; elsewhere det J of the element's own shape functions sampled at its
  nodes and Gauss points (a sample, not a bound).
- area: element areas add up to the domain's.
- regions: every element's region is one of ``region_names``; every interface edge is an interior
  edge with an element of its first region on its left and one of its second region on its
  right; every interior edge between two regions is an interface edge, once; and regions that
  share a border share its edges (a border meshed once, not twice side by side).

A large mesh made by the lattice is proved valid without sorting its edges or nodes (see
:func:`lattice_proof`: the coarse mesh checked in full, then exact index algebra and per-element
geometry on the fine one); ``check(mesh, full=True)`` runs every test above on any mesh.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import shapely

from .arrays import pair_groups, ranks, unique_ints
from .elements import element, sampled_det_j
from .errors import AreaError, AutoquadError, ConformityError, ElementError
from .geometry import Domain
from .graph import components
from .limits import POSITION_RTOL, position_tolerance
from .mesh import LOCAL_EDGES, Mesh
from .near import near_segments, segment_distance
from .prepare import TOLERANCE, merge_distance

__all__ = ["check", "corner_cross", "element_areas"]

SHOWN = 5  # failing elements named in a message
HANGING_SHARE = 1 / 16  # of the position tolerance: how close to an edge a node hangs on it


def _where(mesh: Mesh, ids: np.ndarray) -> str:
    ids = np.asarray(ids)[:SHOWN]
    centres = mesh.points[mesh.corners[ids]].mean(axis=1)
    return ", ".join(f"{i} at ({x:.6g}, {y:.6g})" for i, (x, y) in zip(ids.tolist(), centres))


NEXT, PREV = [1, 2, 3, 0], [3, 0, 1, 2]


def _edge_vectors(points: np.ndarray, corners: np.ndarray):
    """(dx, dy), each (4, M): edge k runs from corner k to corner k+1 (corner-major: fast rows)."""
    x, y = points[:, 0][corners.T], points[:, 1][corners.T]
    return x[NEXT] - x, y[NEXT] - y


def corner_cross(points: np.ndarray, corners: np.ndarray) -> np.ndarray:
    """(M, 4) z-component of L_{k-1} x L_k at each corner k of quads ``corners`` (M, 4)."""
    dx, dy = _edge_vectors(points, corners)
    return (dx[PREV] * dy - dy[PREV] * dx).T


def element_areas(points: np.ndarray, corners: np.ndarray) -> np.ndarray:
    """(M,) signed areas of straight-sided quads: half the cross product of the diagonals.

    Differences only, so far-off coordinates (e.g. projected GIS data) lose no digits.
    """
    x, y = points[:, 0][corners.T], points[:, 1][corners.T]
    return 0.5 * ((x[2] - x[0]) * (y[3] - y[1]) - (y[2] - y[0]) * (x[3] - x[1]))


def _bounds(points: np.ndarray, width: int = 256) -> tuple[np.ndarray, np.ndarray]:
    """(2,) lowest and (2,) highest coordinates of ``points`` (N, 2), reduced over rows of
    ``width`` interleaved values (fast, unlike a reduction over the long axis of (N, 2))."""
    flat = points.reshape(-1)
    body = flat[: len(flat) // width * width].reshape(-1, width)
    rest = points[body.size // 2 :]
    lo = np.minimum(body.min(axis=0, initial=np.inf).reshape(-1, 2).min(axis=0), rest.min(axis=0, initial=np.inf))
    hi = np.maximum(body.max(axis=0, initial=-np.inf).reshape(-1, 2).max(axis=0), rest.max(axis=0, initial=-np.inf))
    return lo, hi


def _position_tolerance(mesh: Mesh) -> float:
    """:func:`autoquad.limits.position_tolerance` of the mesh's points."""
    if not mesh.n_points:
        return POSITION_RTOL
    lo, hi = _bounds(mesh.points)
    return position_tolerance(float((hi - lo).max()), max(float(-lo.min()), float(hi.max())))


def _check_elements(mesh: Mesh, tol: float, rtol: float):
    dx, dy = _edge_vectors(mesh.points, mesh.corners)
    lengths = np.hypot(dx, dy)  # (4, M), edge k
    short = np.flatnonzero(lengths.min(axis=0) <= tol)
    if len(short):
        raise ElementError(f"degenerate elements (an edge of zero length): {len(short)}, e.g. {_where(mesh, short)}", short)
    cross = dx[PREV] * dy - dy[PREV] * dx
    bad = np.flatnonzero((cross <= rtol * lengths * lengths[PREV]).any(axis=0))
    if len(bad):
        clockwise = element_areas(mesh.points, mesh.corners[bad]) < 0
        what = "clockwise" if clockwise.all() else "non-convex or clockwise"
        raise ElementError(
            f"expected counter-clockwise convex elements (all corner cross products > 0 against +z), "
            f"got {len(bad)} {what}: {_where(mesh, bad)}",
            bad,
        )
    kind = element(mesh.kind)
    if kind.order == 1:
        return
    ref = (kind.nodes[4:] + 1.0) / 2.0  # (k-4, 2) extra nodes in the unit square
    u, v = ref[:, 0], ref[:, 1]
    weights = np.stack([(1 - u) * (1 - v), u * (1 - v), u * v, (1 - u) * v], axis=1)  # (k-4, 4)
    tol = rtol * lengths.max(axis=0)
    off = np.zeros(mesh.n_cells, dtype=bool)
    for axis in (0, 1):
        coord = mesh.points[:, axis]
        placed = weights @ coord[mesh.corners.T]  # (k-4, M) on the bilinear map
        off |= (np.abs(coord[mesh.cells[:, 4:].T] - placed) > tol).any(axis=0)
    curved = np.flatnonzero(off)
    if len(curved):
        _check_sampled_jacobian(mesh, kind, curved)


def _check_sampled_jacobian(mesh: Mesh, kind, ids: np.ndarray):
    low, _ = sampled_det_j(mesh.points, mesh.cells[ids], kind.name)
    bad = ids[low <= 0]
    if len(bad):
        raise ElementError(
            f"expected det J > 0 at nodes and Gauss points of every element, got {len(bad)} "
            f"elements with det J <= 0: {_where(mesh, bad)}",
            bad,
        )


def _check_edges(mesh: Mesh, tol: float):
    table = mesh.edge_table
    over = np.flatnonzero(table.counts > 2)
    if len(over):
        cells = np.flatnonzero(np.isin(table.cell_edges, over).any(axis=1))
        raise ConformityError(
            f"expected every edge shared by at most two elements, got {len(over)} edges shared by "
            f"more, e.g. nodes {table.edges[over[0]].tolist()}; elements {_where(mesh, cells)}",
            cells,
        )
    cell, local = np.nonzero(table.counts[table.cell_edges] == 1)
    topo = mesh.corners[cell[:, None], LOCAL_EDGES[local]]
    n = np.int64(mesh.n_points)
    topo_keys = np.sort(topo[:, 0] * n + topo[:, 1])
    given = mesh.boundary_edges
    given_keys = np.sort(given[:, 0] * n + given[:, 1])
    if len(topo_keys) != len(given_keys) or (topo_keys != given_keys).any():
        stray = np.setxor1d(topo_keys, given_keys)[:SHOWN]
        raise ConformityError(
            f"expected the edges used by one element to be the boundary edges (domain on the left), "
            f"got {len(topo_keys)} such edges against {len(given_keys)} boundary edges; differing "
            f"edges (node pairs): {[[int(k // n), int(k % n)] for k in stray]}",
            np.unique(cell),
        )
    _check_hanging(mesh, topo, tol)
    _check_edge_nodes(mesh, table)


def _check_hanging(mesh: Mesh, boundary: np.ndarray, tol: float):
    """No boundary node may lie inside a boundary edge (at an end is fine: parts may touch there).

    Inside means within HANGING_SHARE x ``tol`` of it: a T-junction's node lies on the edge up to
    a few units in the last place, while the two sides of a thin crack or spike may come closer
    than ``tol`` near its tip and are still apart."""
    if not len(boundary):
        return
    # each edge less tol at either end (where a node is at the end, not inside): a node's own
    # edges then lie outside its reach, so near_segments measures only edges it may hang on
    ends = mesh.points[boundary]  # (B, 2, 2)
    along = ends[:, 1] - ends[:, 0]
    length = np.linalg.norm(along, axis=1)
    long = np.flatnonzero(length > 2 * tol)
    step = along[long] * (tol / length[long])[:, None]
    nodes = unique_ints(boundary)
    pi, li = near_segments(mesh.points[nodes], ends[long, 0] + step, ends[long, 1] - step, HANGING_SHARE * tol)
    li = long[li]
    node = nodes[pi]
    xy, ends = mesh.points[node], mesh.points[boundary[li]]
    inside = (np.linalg.norm(ends[:, 0] - xy, axis=1) > tol) & (np.linalg.norm(ends[:, 1] - xy, axis=1) > tol)
    if inside.any():  # a node of another piece may touch an edge (parts touching at a point)
        piece = _pieces(mesh)
        inside[inside] = piece[node[inside]] == piece[boundary[li[inside], 0]]
    if inside.any():
        hit = node[inside][:SHOWN]
        cells = np.flatnonzero(np.isin(mesh.corners, hit).any(axis=1))
        raise ConformityError(
            f"expected no hanging nodes, got node(s) {hit.tolist()} lying inside edges of other "
            f"elements; elements {_where(mesh, cells)}",
            cells,
        )


def _check_edge_nodes(mesh: Mesh, table):
    kind = element(mesh.kind)
    p = kind.order
    used = np.bincount(mesh.cells.ravel(), minlength=mesh.n_points)
    orphans = np.flatnonzero(used == 0)
    if len(orphans):
        raise ConformityError(
            f"expected every node used by an element, got {len(orphans)} unused nodes, e.g. "
            f"{orphans[:SHOWN].tolist()} at {mesh.points[orphans[:SHOWN]].tolist()}"
        )
    if p == 1:
        return
    seqs = mesh.cells[:, kind.edge_nodes[:, 1:-1]]  # (M, 4, p-1), in each element's direction
    canon = np.where(table.forward[..., None], seqs, seqs[..., ::-1]).reshape(-1, p - 1)
    edge_of = table.cell_edges.ravel()
    last = np.empty(len(table.edges), dtype=np.int64)
    last[edge_of] = np.arange(len(edge_of))
    partner = last[edge_of]
    mismatch = (canon != canon[partner]).any(axis=1)
    interior = mesh.cells[:, 4 + 4 * (p - 1):]
    role = np.zeros(mesh.n_points, dtype=np.int64)
    for bit, ids in ((1, mesh.corners), (2, seqs), (4, interior)):
        role[ids.ravel()] |= bit
    mixed = np.isin(role, (1, 2, 4), invert=True)
    bad = mismatch.reshape(-1, 4).any(axis=1) | mixed[mesh.cells].any(axis=1)
    if len(interior):
        bad |= (used[interior] != 1).any(axis=1)
    if bad.any():
        cells = np.flatnonzero(bad)
        raise ConformityError(
            "expected higher-order edge nodes shared by both neighbours (in opposite directions), "
            "interior nodes used by one element, and corner, edge and interior nodes distinct; got "
            f"{len(cells)} inconsistent elements: {_where(mesh, cells)}",
            cells,
        )


def _check_duplicates(mesh: Mesh, tol: float):
    """No two nodes of one connected piece within ``tol`` (parts touching at a point may).

    Sorted by x, nodes whose x lies within ``tol`` of a neighbour's form groups; only those
    nodes are sorted again by (group, y), and neighbours within ``tol`` in y are measured exactly,
    so a mesh whose x are distinct costs one sort.
    """
    if mesh.n_points < 2:
        return
    x, y = mesh.points[:, 0], mesh.points[:, 1]
    order = np.argsort(x, kind="stable")
    near = np.diff(x[order]) <= tol  # (N-1,) neighbours in x
    if not near.any():
        return
    group = np.concatenate([[0], np.cumsum(~near)])  # chains of near x share a group
    member = np.zeros(len(order), dtype=bool)
    member[:-1] |= near
    member[1:] |= near
    ids, group = order[member], group[member]
    again = np.lexsort((y[ids], group))
    ids, group = ids[again], group[again]
    same = (group[1:] == group[:-1]) & (np.abs(np.diff(y[ids])) <= tol)
    if not same.any():
        return
    # neighbours in y within a chain may still be far apart in x; both nodes of every pair within
    # tol are among them, so the exact distance test needs only these suspects
    suspects = unique_ints(np.concatenate([ids[:-1][same], ids[1:][same]]))
    points = shapely.points(mesh.points[suspects])
    i, j = shapely.STRtree(points).query(points, predicate="dwithin", distance=tol)
    a, b = suspects[i[i < j]], suspects[j[i < j]]
    piece = _pieces(mesh)
    clash = piece[a] == piece[b]
    if clash.any():
        raise ConformityError(
            f"expected distinct nodes, got {int(clash.sum())} pairs of nodes sharing a position, "
            f"e.g. nodes {a[clash][0]} and {b[clash][0]} at {mesh.points[a[clash][0]].tolist()}"
        )


def _pieces(mesh: Mesh) -> np.ndarray:
    """(N,) connected piece of every node (elements joined through shared nodes)."""
    cells = mesh.cells
    return components(mesh.n_points, np.repeat(cells[:, 0], cells.shape[1]), cells.ravel())[1]


def _input_segments(domain):
    """Start and end points (S, 2) of every edge of every ring, and each ring's first index (R+1,)."""
    polys = getattr(domain, "geoms", [domain])
    rings = [np.asarray(r.coords)[:, :2] for poly in polys for r in [poly.exterior, *poly.interiors]]
    offsets = np.cumsum([0] + [len(r) - 1 for r in rings])
    return np.concatenate([r[:-1] for r in rings]), np.concatenate([r[1:] for r in rings]), offsets


def _off_boundary(mesh: Mesh, domain, probes: np.ndarray, tol: float) -> np.ndarray:
    """(3, B) True where a probe (ends and midpoint of each boundary edge) is off the boundary.

    Edges tagged with their input edge (the mesh's own domain) are measured against that edge
    alone; the others against the whole boundary.
    """
    n = len(mesh.boundary_edges)
    off = np.zeros((3, n), dtype=bool)
    tagged = np.zeros(n, dtype=bool)
    if domain is mesh.domain:
        starts, ends, offsets = _input_segments(domain)
        ring, seg = mesh.boundary_ring, mesh.boundary_segment
        tagged = (seg >= 0) & (ring < len(offsets) - 1)
        if tagged.any():
            ring_len = np.diff(offsets)[ring[tagged]]
            tagged[tagged] = seg[tagged] < ring_len
        flat = offsets[ring[tagged]] + seg[tagged]
        for k in range(3):
            off[k, tagged] = segment_distance(probes[k][tagged], starts[flat], ends[flat]) > tol
    rest = np.flatnonzero(~tagged)
    if len(rest):  # against the input edges near it (near_segments), not the whole boundary
        starts, ends, _ = _input_segments(domain)
        near, _ = near_segments(probes[:, rest].reshape(-1, 2), starts, ends, tol)
        on = np.zeros(3 * len(rest), dtype=bool)
        on[near] = True
        off[:, rest] = ~on.reshape(3, -1)
    return off


def _check_area(total: float, domain, tol: float, rtol: float, slack: float = 0.0):
    """Element areas ``total`` add up to the domain's, to ``rtol`` or to what boundary nodes off
    by the position tolerance ``tol`` give (tol x the perimeter: it counts on thin domains);
    ``slack`` (absolute) how far the boundary may lie off the domain's (a merged input): then the
    area may differ by slack x the perimeter too."""
    want = float(domain.area)
    if abs(total - want) > rtol * want + (tol + slack) * domain.boundary.length:
        raise AreaError(f"expected element areas to add up to the domain's {want:.12g}, got {total:.12g}")


def _check_cover(mesh: Mesh, domain, tol: float, rtol: float, slack: float = 0.0):
    """Every boundary edge on the domain's boundary, together as long as it; within ``slack``
    (absolute) of it for a merged input, where pieces of the domain's boundary thinner than slack
    (spikes, cracks) may be left out."""
    tol = max(tol, slack)
    edges = mesh.boundary_edges
    if not len(edges):
        return
    ends = mesh.points[edges]
    probes = np.stack([ends[:, 0], ends[:, 1], ends.mean(axis=1)])  # (3, B, 2)
    off = _off_boundary(mesh, domain, probes, tol).any(axis=0)
    if off.any():
        bad = np.flatnonzero(off)[:SHOWN]
        raise ConformityError(
            f"expected every boundary edge on the domain's boundary (on the input edge it is tagged "
            f"with), got {int(off.sum())} edges off it, e.g. nodes {edges[bad].tolist()} "
            f"at {mesh.points[edges[bad[0]]].tolist()}"
        )
    length = float(np.linalg.norm(ends[:, 1] - ends[:, 0], axis=1).sum())
    excess = length - domain.boundary.length
    if slack:  # each of the domain's V vertices moved by less than slack lengthens it by < 2 slack
        excess -= 2 * slack * shapely.get_num_coordinates(domain)
    if (excess if slack else abs(excess)) > rtol * domain.boundary.length * 10:
        raise ConformityError(
            f"expected boundary edges covering the domain's boundary of length "
            f"{domain.boundary.length:.12g}, got a total length of {length:.12g}"
        )


def _check_regions(mesh: Mesh, tol: float):
    """Region ids valid, interface edges exactly the edges between regions, borders meshed once."""
    regions, n_regions = mesh.regions, len(mesh.region_names)
    bad = np.flatnonzero((regions < 0) | (regions >= n_regions))
    if len(bad):
        raise ConformityError(
            f"expected every element's region in [0, {n_regions - 1}] (region_names), got "
            f"{len(bad)} elements outside: {_where(mesh, bad)}",
            bad,
        )
    if mesh.n_cells == 0 or (regions.min() == regions.max() and not len(mesh.interface_edges)):
        return
    _check_interfaces(mesh)
    _check_borders_shared(mesh, tol)


def _check_interfaces(mesh: Mesh):
    ends, pair, regions = mesh.interface_edges, mesh.interface_regions, mesh.regions
    table = mesh.edge_table
    side_a, side_b = table.shared_sides()  # (S,) slots of the interior edges, in edge order
    interior = table.cell_edges.ravel()[side_a]  # (S,) their edge ids, ascending
    n = np.int64(mesh.n_points)
    keys = table.edges[:, 0] * n + table.edges[:, 1]  # ascending (edge_table sorts them)
    wanted = np.minimum(ends[:, 0], ends[:, 1]) * n + np.maximum(ends[:, 0], ends[:, 1])
    edge = np.minimum(np.searchsorted(keys, wanted), len(keys) - 1)
    if not len(interior):  # no interior edge at all: a sentinel side that matches no edge
        side_a, side_b, interior = np.zeros(1, np.int64), np.zeros(1, np.int64), np.full(1, -1)
    pos = np.minimum(np.searchsorted(interior, edge), len(interior) - 1)
    inner = (keys[edge] == wanted) & (interior[pos] == edge)
    a, b = side_a[pos], side_b[pos]
    a_left = table.forward.ravel()[a] == (ends[:, 0] < ends[:, 1])  # a runs the edge's way
    left, right = np.where(a_left, a, b), np.where(a_left, b, a)
    wrong = ~inner
    wrong[inner] = (regions[left[inner] // 4] != pair[inner, 0]) | (regions[right[inner] // 4] != pair[inner, 1])
    if wrong.any():
        i = np.flatnonzero(wrong)
        cells = np.flatnonzero(np.isin(table.cell_edges, edge[i]).any(axis=1))
        names = mesh.region_names
        raise ConformityError(
            f"expected every interface edge between elements of its two regions (the first on its "
            f"left), got {len(i)} edges that are not, e.g. interface edge {i[0]} {ends[i[0]].tolist()} "
            f"tagged {names[pair[i[0], 0]]}|{names[pair[i[0], 1]]}; elements {_where(mesh, cells)}",
            cells,
        )
    tagged = np.bincount(edge, minlength=len(table.edges))
    between = regions[side_a // 4] != regions[side_b // 4]
    untagged = interior[between & (tagged[interior] == 0)]
    if len(untagged) or (len(tagged) and tagged.max() > 1):
        what = (
            f"{len(untagged)} edges between two regions without an interface tag, e.g. nodes "
            f"{table.edges[untagged[0]].tolist()}" if len(untagged)
            else f"edge {table.edges[int(tagged.argmax())].tolist()} tagged {int(tagged.max())} times"
        )
        cells = np.flatnonzero(np.isin(table.cell_edges, untagged if len(untagged) else tagged.argmax()).any(axis=1))
        raise ConformityError(
            f"expected every edge between two regions tagged as an interface once, got {what}; "
            f"elements {_where(mesh, cells)}",
            cells,
        )


def _check_borders_shared(mesh: Mesh, tol: float):
    """No boundary edge of one region along a boundary edge of another (its midpoint on it): regions
    that share a border must share its edges, else the border is meshed twice. Touching at a
    point stays allowed, as for the parts of a MultiPolygon."""
    table = mesh.edge_table
    cell, local = np.nonzero(table.counts[table.cell_edges] == 1)
    if not len(cell):
        return
    edges = mesh.corners[cell[:, None], LOCAL_EDGES[local]]
    region = mesh.regions[cell]
    ends = mesh.points[edges]  # (B, 2, 2)
    mid = ends.mean(axis=1)
    ei, li = near_segments(mid, ends[:, 0], ends[:, 1], tol)
    apart = region[ei] != region[li]
    if apart.any():
        e, other = ei[apart][0], li[apart][0]
        cells = np.unique(np.concatenate([cell[ei[apart]], cell[li[apart]]]))
        names = mesh.region_names
        raise ConformityError(
            f"expected regions that touch to share their nodes (a border meshed once), got "
            f"{len(np.unique(ei[apart]))} boundary edges of one region along boundary edges of another, "
            f"e.g. nodes {edges[e].tolist()} of region {names[region[e]]!r} at {mid[e].tolist()} on "
            f"an edge of region {names[region[other]]!r}; elements {_where(mesh, cells)}",
            cells,
        )


def _full_check(mesh: Mesh, domain, tol: float, rtol: float, slack: float = 0.0):
    _check_elements(mesh, tol, rtol)
    _check_edges(mesh, tol)
    _check_duplicates(mesh, tol)
    _check_regions(mesh, tol)
    if domain is not None:
        _check_area(float(element_areas(mesh.points, mesh.corners).sum()), domain, tol, rtol, slack)
        _check_cover(mesh, domain, tol, rtol, slack)


def check(mesh: Mesh, domain=None, rtol: float = 1e-9, *, full: bool = False, tolerance: float | None = None) -> None:
    """Raise a MeshError subclass unless ``mesh`` is conforming, valid and covers its domain.

    ``domain``: a shapely polygon or a :class:`~autoquad.geometry.Domain` to check against
    (default ``mesh.domain``); without one the
    area and boundary-coverage checks are skipped. ``rtol``: relative tolerance of the area sum,
    of the convexity test (against the corner's edge lengths) and of node placement (against the
    element's size). Positions (zero-length edges, duplicate and hanging nodes, boundary nodes
    off the domain's boundary) are compared at 1e-12 of the extent, or 256 units in
    the last place of the largest coordinate where that is larger (see :func:`_position_tolerance`).
    ``tolerance``: how far the mesh's boundary may lie off the domain's, relative to the domain's
    extent (longest side of its bounding box; :func:`autoquad.prepare.merge_distance`); default 0
    for the mesh's own domain and the merge tolerance (:data:`autoquad.prepare.TOLERANCE`, 1e-8)
    for any other, such as the input before its near-duplicates were merged: a mesh made with
    ``tolerance=t`` passes against its input with ``tolerance=t``, and a boundary farther off is
    refused.

    A large mesh made by the lattice (``mesh.lattice``, at least PROOF_MIN_ELEMENTS elements and
    PROOF_MIN_DIVISION per coarse quad) with a domain is proved valid by :func:`lattice_proof`
    without sorting its edges; ``full=True``, a smaller mesh, or one the proof does not cover runs
    every test on the mesh as given (and names what fails).
    """
    tol = _position_tolerance(mesh)
    if isinstance(domain, Domain):
        domain = domain.polygon
    own = domain is None or domain is mesh.domain
    domain = mesh.domain if domain is None else domain
    slack = 0.0
    if domain is not None:
        slack = float(merge_distance(domain.bounds, (0.0 if own else TOLERANCE) if tolerance is None else tolerance))
    record = mesh.lattice
    pays = record is not None and mesh.n_cells >= max(PROOF_MIN_ELEMENTS, PROOF_MIN_DIVISION * len(record.quads))
    if full or not pays or not lattice_proof(mesh, domain, tol, rtol, slack):
        _full_check(mesh, domain, tol, rtol, slack)


# --------------------------------------------------------------------------------------------
# the lattice proof

PROOF_MIN_ELEMENTS = 1 << 12  # below this (or PROOF_MIN_DIVISION elements per coarse quad) the
PROOF_MIN_DIVISION = 8  # full check is as fast: the proof's fixed cost is the coarse mesh's check
# (measured: countries at divisions 2, 4 per quad: proof 6.5 ms, full 2.9; divisions 3: 6.3 and
# 7.1; a 1e5 water2 at 12.5 per quad: 85 and 133 ms)


def lattice_proof(mesh: Mesh, domain, tol: float, rtol: float, slack: float = 0.0) -> bool:
    """True if ``mesh`` is proved conforming, valid and covering ``domain`` through the lattice
    it claims (``mesh.lattice``); False if it is not proved (then the full check decides).

    1. The coarse quads (nodes 0..V-1 of the mesh, with the coarse boundary) pass the full check.
    2. Index algebra, exactly, per coarse quad q divided m x n (order p): neighbouring elements
       name the same nodes along their common edge, so every lattice position (I, J),
       0 <= I <= p m, 0 <= J <= p n, holds one node; the grid's sides start at q's corners and a
       shared coarse edge holds the same nodes seen from both quads. Every node id is used, and
       the mesh has exactly as many nodes as there are such positions (V corners, the inner
       positions of every coarse edge, those inside every coarse quad): the map from positions
       to nodes is one-to-one, so elements share exactly their edges' nodes (no duplicate, orphan,
       hanging or unshared node), and the boundary edges are the sides of coarse boundary edges.
    3. Geometry, per element: every corner cross product > rtol x the edges' lengths (CCW,
       convex), no edge shorter than ``tol``, higher-order nodes on the element's bilinear map
       (each edge node on its straight edge, interior nodes at their bilinear image).
    4. The areas add up to the domain's; the boundary edges lie on it, as long as it; along each
       coarse boundary edge the nodes advance strictly (so no node lies inside another boundary
       edge: the coarse mesh has none, and its boundary edges meet only at their corners).
    5. Regions: each element has its coarse quad's region (the coarse quads, with those regions,
       passed the region checks in 1) and the interface edges are the element edges along the
       coarse interface edges (:func:`_interfaces_follow`).

    Conforming elements, all counter-clockwise, whose boundary edges trace the domain's
    boundary once, cover every point of the domain exactly once (the winding-number argument),
    so no two nodes of a piece share a position: the sort of all nodes is not needed.
    """
    record = mesh.lattice
    if record is None or domain is None or not mesh.n_cells:
        return False
    kind = element(mesh.kind)
    quads, m, n = record.quads, record.m, record.n
    if quads.ndim != 2 or quads.shape[1] != 4 or not len(quads) or not m.shape == n.shape == (len(quads),):
        return False
    if int((m * n).sum()) != mesh.n_cells or quads.min() < 0 or min(m.min(), n.min()) < 1:
        return False
    n_corners = int(quads.max()) + 1
    starts = np.cumsum(m * n) - m * n
    try:
        coarse = Mesh(
            mesh.points[:n_corners], quads, "quad4", boundary_edges=record.boundary_edges,
            boundary_ring=record.boundary_ring, boundary_segment=record.boundary_segment,
            ring_names=mesh.ring_names, domain=mesh.domain,
            regions=mesh.regions[starts], region_names=mesh.region_names,
        )
        _full_check(coarse, domain, tol, rtol, slack)
    except AutoquadError:
        return False
    table = coarse.edge_table
    p = kind.order
    per_side = np.stack([m, n, m, n], axis=1) * p  # lattice steps along each quad's sides
    steps = np.zeros(len(table.edges), dtype=np.int64)
    steps[table.cell_edges] = per_side
    if (steps[table.cell_edges] != per_side).any():
        return False
    places = kind_places(kind.name)
    first = np.arange(p)[None, :] == 0  # (1, p): offset 0 along a side
    along_u, along_v = m[:, None] - first, n[:, None] - first  # (C, p) inner positions per offset
    inside = np.einsum("qi,ij,qj->q", along_u, places.table, along_v)
    if mesh.n_points != n_corners + int((steps - 1).sum()) + int(inside.sum()):
        return False
    sides = _SideStore(table, steps)
    used = np.zeros(mesh.n_points, dtype=bool)
    total_area = 0.0
    groups = pair_groups(m, n)
    for mu, nv, qs in groups:
        if len(groups) == 1:
            c = mesh.cells.reshape(len(qs), nv, mu, kind.n_nodes)
        else:
            rows = (starts[qs][:, None] + np.arange(mu * nv)).ravel()
            c = mesh.cells[rows].reshape(len(qs), nv, mu, kind.n_nodes)
        grid_sides = _grid_sides(c, places)
        if any((side[:, 0] != quads[qs, k]).any() for k, side in enumerate(grid_sides)):
            return False
        sides.add(qs, grid_sides)
        for block, below in _blocks(c):
            if not _grid_consistent(block, below, places):
                return False
            for local in places.owned:
                used[block[..., local]] = True
            area = _grid_geometry(mesh.points, block, places, tol, rtol)
            if area is None:
                return False
            total_area += area
    used[sides.place()] = True
    if not used.all() or not sides.shared_agree():
        return False
    boundary = sides.boundary_edges(table, p)
    n_nodes = np.int64(mesh.n_points)
    given = mesh.boundary_edges
    if len(boundary) != len(given) or not np.array_equal(
        np.sort(boundary[:, 0] * n_nodes + boundary[:, 1]), np.sort(given[:, 0] * n_nodes + given[:, 1])
    ):
        return False
    if not sides.boundary_advances(mesh.points) or not _interfaces_follow(mesh, coarse, sides, m * n, p):
        return False
    try:
        _check_area(total_area, domain, tol, rtol, slack)
        _check_cover(mesh, domain, tol, rtol, slack)
    except AutoquadError:
        return False
    return True


def _interfaces_follow(mesh: Mesh, coarse: Mesh, sides, per_quad: np.ndarray, p: int) -> bool:
    """Every element has its coarse quad's region (the coarse quads passed the region checks),
    and the interface edges are exactly the element edges along the coarse interface edges, each
    with its coarse edge's regions and direction: so the fine regions pass them too."""
    if not np.array_equal(mesh.regions, np.repeat(coarse.regions, per_quad)):
        return False
    table, ends = coarse.edge_table, coarse.interface_edges
    n = np.int64(coarse.n_points)
    edge = np.searchsorted(table.edges[:, 0] * n + table.edges[:, 1], ends.min(axis=1) * n + ends.max(axis=1))
    pieces = sides.steps[edge] // p
    want = np.concatenate([sides.along(edge, ends[:, 0] < ends[:, 1], p), np.repeat(coarse.interface_regions, pieces, axis=0)], axis=1)
    given = np.concatenate([mesh.interface_edges, mesh.interface_regions], axis=1)
    if len(want) != len(given):
        return False
    return bool(np.array_equal(want[np.lexsort(want.T[::-1])], given[np.lexsort(given.T[::-1])]))


class Places:
    """Where an element's nodes sit on its (p+1) x (p+1) lattice, as local node indices.

    at      (p+1, p+1) int: local node at (i, j), -1 where the kind has none
    table   (p, p) bool: offsets (i mod p, j mod p) that hold a node inside a coarse quad
    left, right, bottom, top   (p+1,) local nodes of each element edge, i or j increasing
    owned   local nodes with i < p and j < p: every lattice position of a divided quad is
            owned by one element, except the last column and row (its sides)
    inner   (local, i, j) of the nodes strictly inside the element
    """

    def __init__(self, kind):
        p = kind.order
        lat = np.asarray(kind.lattice)
        self.p = p
        self.at = np.full((p + 1, p + 1), -1, dtype=np.int64)
        self.at[lat[:, 0], lat[:, 1]] = np.arange(len(lat))
        self.table = self.at[:p, :p] >= 0
        self.table[0, :] = self.table[:, 0] = True
        self.left, self.right = self.at[0, :], self.at[p, :]
        self.bottom, self.top = self.at[:, 0], self.at[:, p]
        self.owned = [int(l) for l in self.at[:p, :p].ravel() if l >= 0]
        self.inner = [(int(self.at[i, j]), i, j) for i in range(1, p) for j in range(1, p) if self.at[i, j] >= 0]


@lru_cache(maxsize=None)
def kind_places(name: str) -> Places:
    """The :class:`Places` of element kind ``name`` (made once per kind)."""
    return Places(element(name))


def _grid_consistent(c: np.ndarray, rows: np.ndarray, places: Places) -> bool:
    """Neighbours in divided quads name the same nodes on their common edge: side by side in
    ``c`` (Q, n', m, k), and one above the other in ``rows`` (``c`` and the next row, if any)."""
    for a, b in zip(places.right, places.left):
        if c.shape[2] > 1 and not np.array_equal(c[:, :, :-1, a], c[:, :, 1:, b]):
            return False
    for a, b in zip(places.top, places.bottom):
        if rows.shape[1] > 1 and not np.array_equal(rows[:, :-1, :, a], rows[:, 1:, :, b]):
            return False
    return True


def _grid_sides(c: np.ndarray, places: Places) -> list[np.ndarray]:
    """The four sides of every divided quad, (Q, p m + 1) or (Q, p n + 1) nodes, each running
    from corner k to corner k+1 of the quad (side 2 and 3 backwards along the lattice)."""
    q, n, m, _ = c.shape
    p = places.p

    def run(line, last):  # line (Q, L, k), its elements' nodes at offsets 0..p-1, then the end
        return np.concatenate([line.reshape(q, -1), last[:, None]], axis=1)

    bottom = run(c[:, 0][:, :, places.bottom[:p]], c[:, 0, -1, places.bottom[p]])
    right = run(c[:, :, -1][:, :, places.right[:p]], c[:, -1, -1, places.right[p]])
    top = run(c[:, -1][:, :, places.top[:p]], c[:, -1, -1, places.top[p]])
    left = run(c[:, :, 0][:, :, places.left[:p]], c[:, -1, 0, places.left[p]])
    return [bottom, right, top[:, ::-1], left[:, ::-1]]


class _SideStore:
    """The nodes along every coarse edge as seen from each of its (one or two) quads, lower
    corner first: ``first`` from the quad with the lower slot 4 q + k, ``second`` from the other.
    Sides are added group by group and placed all at once (:meth:`place`)."""

    def __init__(self, table, steps: np.ndarray):
        self.table, self.steps = table, steps
        self.offset = np.cumsum(steps + 1) - (steps + 1)
        size = int((steps + 1).sum())
        self.first = np.full(size, -1, dtype=np.int64)
        self.second = np.full(size, -2, dtype=np.int64)
        slots = np.arange(table.cell_edges.size)
        lowest = np.full(len(table.edges), slots.size, dtype=np.int64)
        np.minimum.at(lowest, table.cell_edges.ravel(), slots)
        self.is_first = (lowest[table.cell_edges] == slots.reshape(-1, 4))
        self.added = []

    def add(self, qs: np.ndarray, sides: list[np.ndarray]):
        """Keep the four sides (Q, L_k + 1) of quads ``qs`` (Q,) (:func:`_grid_sides`)."""
        self.added.append((qs, sides))

    def place(self) -> np.ndarray:
        """Put every added side's nodes in place; returns them all (N,)."""
        placed = []
        qs = np.concatenate([q for q, _ in self.added])
        for k in range(4):
            nodes = np.concatenate([s[k].ravel() for _, s in self.added])
            length = np.repeat([s[k].shape[1] for _, s in self.added], [len(q) for q, _ in self.added])
            row, step = ranks(length)
            quad = qs[row]
            end = length[row] - 1
            at = self.offset[self.table.cell_edges[quad, k]] + np.where(self.table.forward[quad, k], step, end - step)
            mine = self.is_first[quad, k]
            self.first[at[mine]] = nodes[mine]
            self.second[at[~mine]] = nodes[~mine]
            placed.append(nodes)
        return np.concatenate(placed)

    def shared_agree(self) -> bool:
        shared = np.repeat(self.table.counts == 2, self.steps + 1)
        return bool(np.array_equal(self.first[shared], self.second[shared]))

    def boundary_advances(self, points: np.ndarray) -> bool:
        """Along every coarse boundary edge, its nodes advance strictly from its lower corner to
        its higher one (projected on the edge): no node lies inside another edge along it."""
        edge = np.flatnonzero(self.table.counts == 1)
        length = self.steps[edge] + 1
        which = np.repeat(np.arange(len(edge)), length)
        at = np.arange(len(which)) - np.repeat(np.cumsum(length) - length, length) + self.offset[edge][which]
        xy = points[self.first[at]]
        start, end = xy[np.cumsum(length) - length], xy[np.cumsum(length) - 1]
        along = ((xy - start[which]) * (end - start)[which]).sum(axis=1)
        same = which[1:] == which[:-1]
        return bool((np.diff(along)[same] > 0).all())

    def boundary_edges(self, table, p: int) -> np.ndarray:
        """(B, 2) element corner edges along the coarse boundary edges, domain on the left."""
        edge = np.flatnonzero(table.counts == 1)
        owner_cell, owner_local = np.nonzero(table.counts[table.cell_edges] == 1)
        forward = np.zeros(len(table.edges), dtype=bool)
        forward[table.cell_edges[owner_cell, owner_local]] = table.forward[owner_cell, owner_local]
        return self.along(edge, forward[edge], p)

    def along(self, edge: np.ndarray, forward: np.ndarray, p: int) -> np.ndarray:
        """(F, 2) element corner edges along the coarse edges ``edge`` (E,), each run from its lower
        corner to its higher one where ``forward`` (E,), else backwards."""
        pieces = self.steps[edge] // p
        which = np.repeat(np.arange(len(edge)), pieces)
        rank = np.arange(len(which)) - np.repeat(np.cumsum(pieces) - pieces, pieces)
        start = self.offset[edge][which] + rank * p
        lo, hi = self.first[start], self.first[start + p]
        fwd = forward[which]
        return np.stack([np.where(fwd, lo, hi), np.where(fwd, hi, lo)], axis=1)


BLOCK = 1 << 15  # elements per block of the geometry tests: their temporaries stay in cache


def _blocks(c: np.ndarray):
    """Views of about BLOCK elements of the divided quads ``c`` (Q, n, m, k), whole quads or
    rows of one quad when a quad has more; each with the same view and the next row."""
    q, n, m, _ = c.shape
    per_quad = max(1, BLOCK // (n * m))
    rows = n if per_quad > 1 else max(1, BLOCK // m)
    for q0 in range(0, q, per_quad):
        for b0 in range(0, n, rows):
            yield c[q0 : q0 + per_quad, b0 : b0 + rows], c[q0 : q0 + per_quad, b0 : b0 + rows + 1]


def _grid_geometry(points: np.ndarray, c: np.ndarray, places: Places, tol: float, rtol: float):
    """The summed area of the elements ``c`` (Q, n, m, k) of divided quads, or None unless every
    element is convex and counter-clockwise (corner cross products > rtol x the edges' lengths),
    has no edge of length <= tol, and has its higher-order nodes on its bilinear map."""
    q, n, m, _ = c.shape
    corner = np.empty((q, n + 1, m + 1), dtype=np.int64)
    corner[:, :n, :m] = c[..., 0]
    corner[:, :n, m] = c[:, :, -1, 1]
    corner[:, n, :m] = c[:, -1, :, 3]
    corner[:, n, m] = c[:, -1, -1, 2]
    x, y = points[:, 0][corner], points[:, 1][corner]  # (Q, n+1, m+1)
    hx, hy = x[:, :, 1:] - x[:, :, :-1], y[:, :, 1:] - y[:, :, :-1]  # edges along u, (Q, n+1, m)
    vx, vy = x[:, 1:] - x[:, :-1], y[:, 1:] - y[:, :-1]  # edges along v, (Q, n, m+1)
    h_len, v_len = np.sqrt(hx * hx + hy * hy), np.sqrt(vx * vx + vy * vy)
    if h_len.min() <= tol or v_len.min() <= tol:
        return None
    h_tol, v_tol = rtol * h_len, rtol * v_len  # convexity and placement tolerances per edge
    area = 0.0
    for k, (hs, vs) in enumerate(((slice(None, -1), slice(None, -1)), (slice(None, -1), slice(1, None)),
                                  (slice(1, None), slice(1, None)), (slice(1, None), slice(None, -1)))):
        # corner 0: bottom x left, 1: bottom x right, 2: top x right, 3: top x left
        cross = hx[:, hs] * vy[:, :, vs] - hy[:, hs] * vx[:, :, vs]
        if not (cross > h_tol[:, hs] * v_len[:, :, vs]).all():
            return None
        if k % 2:
            area += 0.5 * float(cross.sum())  # corners 1 and 3 cut the quad into two triangles
    p = places.p
    for i in range(1, p):  # edge nodes at i / p along their straight edge
        t = i / p
        rows = _row_nodes(c, places.bottom[i], places.top[i])
        columns = _column_nodes(c, places.left[i], places.right[i])
        if not (_on(points, rows, x[:, :, :-1] + t * hx, y[:, :, :-1] + t * hy, h_tol)
                and _on(points, columns, x[:, :-1] + t * vx, y[:, :-1] + t * vy, v_tol)):
            return None
    for local, i, j in places.inner:  # interior nodes at their bilinear image
        u, v = i / p, j / p
        px = (1 - v) * ((1 - u) * x[:, :-1, :-1] + u * x[:, :-1, 1:]) + v * ((1 - u) * x[:, 1:, :-1] + u * x[:, 1:, 1:])
        py = (1 - v) * ((1 - u) * y[:, :-1, :-1] + u * y[:, :-1, 1:]) + v * ((1 - u) * y[:, 1:, :-1] + u * y[:, 1:, 1:])
        if not _on(points, c[..., local], px, py, h_tol[:, :-1]):
            return None
    return area


def _row_nodes(c: np.ndarray, bottom: int, top: int) -> np.ndarray:
    """(Q, n+1, m) ids of the node ``bottom`` of every element, then ``top`` of the last row."""
    return np.concatenate([c[..., bottom], c[:, -1:, :, top]], axis=1)


def _column_nodes(c: np.ndarray, left: int, right: int) -> np.ndarray:
    """(Q, n, m+1) ids of the node ``left`` of every element, then ``right`` of the last column."""
    return np.concatenate([c[..., left], c[:, :, -1:, right]], axis=2)


def _on(points: np.ndarray, ids: np.ndarray, px: np.ndarray, py: np.ndarray, tol: np.ndarray) -> bool:
    """Nodes ``ids`` lie within ``tol`` (each) of positions (px, py)."""
    dx, dy = points[:, 0][ids] - px, points[:, 1][ids] - py
    return bool((dx * dx + dy * dy <= tol * tol).all())
