"""The bilinear lattice: refining and upgrading in one vectorised step.

Each coarse quad (corners P0..P3, CCW) is the image of the unit square under the paper's bilinear
map (eq. 5a/5b)::

    x(u, v) = P0 + u (P1 - P0) + v (P3 - P0) + u v (P0 - P1 + P2 - P3)

Divided m x n into elements of order p, its nodes sit on the (p m + 1) x (p n + 1) lattice
u = I / (p m), v = J / (p n). A lattice position is a node when the kind has a node at its place
in the element, (I mod p, J mod p); edge positions always are. Numbering:

    [ coarse corners | nodes inside coarse edges | nodes inside coarse quads ]

Nodes inside a coarse edge exist once and are listed from its lower to its higher corner id; each
quad reads them in its own direction, so neighbours share them. Nodes inside a coarse quad are
listed layer by layer (v, then u), as in the paper's matrix ``rr``.

         J
    PV   3 ---- edge 2 (I decreasing) ---- 2
         |                                 |
      edge 3 (J decreasing)         edge 1 (J increasing)
         |                                 |
     0   0 ---- edge 0 (I increasing) ---- 1
         0                                PU   I
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .arrays import pair_groups, ranks, unique_ints
from .elements import element
from .errors import OptionError
from .limits import refuse_size, refuse_unresolved
from .mesh import Mesh, directed_slots, edge_table

__all__ = ["Lattice", "lattice_mesh", "lattice_size"]


@dataclass(frozen=True, eq=False)
class Lattice:
    """What :func:`lattice_mesh` made a mesh from, kept on it (``Mesh.lattice``) for the check.

    quads             (C, 4) int64  the coarse quads' corners: node ids of the mesh, all below V
    m, n              (C,)   int64  divisions of each coarse quad (m along its edges 0 and 2)
    boundary_edges    (Bc, 2) int64 the coarse boundary edges (node ids), with their
    boundary_ring, boundary_segment (Bc,) input ring and input edge

    The elements of coarse quad q are rows s_q .. s_q + m_q n_q - 1 of the cells
    (s = cumsum(m n) - m n), layer by layer: element (a, b) is row s_q + b m_q + a. Nothing here
    is trusted by the check: it only says which structure to verify in the arrays.
    """

    quads: np.ndarray
    m: np.ndarray
    n: np.ndarray
    boundary_edges: np.ndarray
    boundary_ring: np.ndarray
    boundary_segment: np.ndarray


def _compact_corners(mesh: Mesh):
    """Corner points and quads renumbered 0..V-1 (drops higher-order nodes), the old->new map,
    and whether that is the identity (a quad4 mesh using every node: the mesh's own numbering)."""
    corners = mesh.corners
    if _own_numbering(mesh):
        return mesh.points, corners.astype(np.int64, copy=False), np.arange(mesh.n_points), True
    used, quads = unique_ints(corners, inverse=True)
    remap = np.full(mesh.n_points, -1, dtype=np.int64)
    remap[used] = np.arange(len(used))
    return mesh.points[used], quads.reshape(-1, 4).astype(np.int64), remap, False


def _own_numbering(mesh: Mesh) -> bool:
    """True if ``mesh`` is a quad4 mesh using every node: its corners are numbered 0..V-1."""
    return mesh.kind == "quad4" and bool(np.bincount(mesh.cells.ravel(), minlength=mesh.n_points).all())


def _node_table(kind) -> np.ndarray:
    """(p, p) bool: True where lattice offset (i mod p, j mod p) holds a node of ``kind``."""
    p = kind.order
    table = np.zeros((p, p), dtype=bool)
    lat = np.asarray(kind.lattice) % p
    table[lat[:, 0], lat[:, 1]] = True
    table[0, :] = table[:, 0] = True
    return table


@dataclass(frozen=True, eq=False)
class _Template:
    """The index arrays shared by every coarse quad divided mu x nv into elements of one kind
    (p: order; lattice I along u, 0..p mu, J along v, 0..p nv):

    sides     per local edge k, the offsets (L - 1,) of its inner lattice positions from the
              edge's first node when the quad runs the edge forwards, and backwards
    ju, iu    (U,) lattice positions inside the quad that hold nodes, layer by layer (J, then I)
    weights   (U, 4) their bilinear weights of the quad's corners
    rows, cols  (mu nv, k) lattice position (J, I) of every element's nodes, elements layer by layer
    elements  (mu nv,) the elements' ranks in the quad
    """

    sides: tuple
    ju: np.ndarray
    iu: np.ndarray
    weights: np.ndarray
    rows: np.ndarray
    cols: np.ndarray
    elements: np.ndarray


@lru_cache(maxsize=1024)
def _template(mu: int, nv: int, name: str) -> _Template:
    """The :class:`_Template` of (mu, nv) and kind ``name`` (made once per shape)."""
    kind = element(name)
    p = kind.order
    pu, pv = p * mu, p * nv
    sides = tuple((np.arange(length - 1), length - 2 - np.arange(length - 1)) for length in (pu, pv, pu, pv))
    jj, ii = np.mgrid[1:pv, 1:pu]
    used = _node_table(kind)[ii % p, jj % p]
    ju, iu = jj[used], ii[used]
    u, v = iu / pu, ju / pv
    weights = np.stack([(1 - u) * (1 - v), u * (1 - v), u * v, (1 - u) * v], axis=1)
    b, a = np.mgrid[0:nv, 0:mu]
    lat = np.asarray(kind.lattice)
    rows, cols = b[..., None] * p + lat[:, 1], a[..., None] * p + lat[:, 0]
    template = _Template(sides, ju, iu, weights, rows, cols, np.arange(mu * nv))
    for array in (*(offsets for side in sides for offsets in side), ju, iu, weights, rows, cols, template.elements):
        array.flags.writeable = False
    return template


def _edge_counts(table, quads, cu, cv):
    """Lattice steps along every coarse edge; raises OptionError where neighbours disagree."""
    per_side = np.stack([cu, cv, cu, cv], axis=1)  # (C, 4)
    counts = np.zeros(len(table.edges), dtype=np.int64)
    counts[table.cell_edges] = per_side
    bad = np.flatnonzero((counts[table.cell_edges] != per_side).any(axis=1))
    if len(bad):
        edge = table.cell_edges[bad[0]][counts[table.cell_edges[bad[0]]] != per_side[bad[0]]][0]
        owners = np.flatnonzero((table.cell_edges == edge).any(axis=1))
        raise OptionError(
            "divisions are not conforming: expected equal division counts on both sides of every "
            f"shared coarse edge, got {sorted(set(per_side[table.cell_edges == edge].tolist()))} "
            f"on the edge between coarse quads {owners.tolist()} (corners {table.edges[edge].tolist()})"
        )
    return counts


def _prepare(mesh: Mesh, m, n):
    """Corner points and quads (see :func:`_compact_corners`), counts m, n (C,), the quads' edge
    table and the divisions of every coarse edge (raises OptionError where neighbours disagree)."""
    corners_xy, quads, remap, same = _compact_corners(mesh)
    m = np.broadcast_to(np.asarray(m, dtype=np.int64), (len(quads),))
    n = np.broadcast_to(np.asarray(n, dtype=np.int64), (len(quads),))
    if len(quads) and (m.min() < 1 or n.min() < 1):
        raise OptionError(f"divisions: expected positive integers, got {min(m.min(), n.min())}")
    table = mesh.edge_table if same else edge_table(quads, len(corners_xy))  # the mesh's own is cached
    return corners_xy, quads, remap, m, n, table, _edge_counts(table, quads, m, n)


def _count(n_corners: int, m: np.ndarray, n: np.ndarray, steps: np.ndarray, kind) -> tuple[int, int]:
    """Exact (elements, nodes) of the lattice (see :func:`lattice_size`), as Python integers."""
    if len(m) and int(m.max()) * int(n.max()) * 4 * len(m) * kind.n_nodes >= 1 << 62:
        m, n, steps = m.astype(object), n.astype(object), steps.astype(object)  # beyond int64
    faces = int((m * n).sum())
    vertices = n_corners + int((steps - 1).sum()) + int(((m - 1) * (n - 1)).sum())
    edges = int(steps.sum()) + int(((m - 1) * n + (n - 1) * m).sum())
    p = kind.order
    return faces, vertices + (p - 1) * edges + (kind.n_nodes - 4 * p) * faces


def lattice_mesh(
    mesh: Mesh, m, n, kind: str, *, max_elements: int | None = None, how: str = "", resolved: bool = False
) -> Mesh:
    """Divide every corner quad of ``mesh`` into m x n elements of ``kind``.

    m, n: ints or (C,) int arrays, one per coarse quad (m along edges 0 and 2, n along 1 and 3).
    A mesh of more than ``max_elements`` elements (default: what fits in a quarter of the
    machine's memory) is refused before it is made (ElementLimitError; ``how`` says what the
    counts came from, for its message); with ``resolved``, so is one whose nodes float64 cannot
    tell apart at its coordinates (ResolutionError, :func:`autoquad.limits.refuse_unresolved`).
    """
    kind = element(kind)
    p = kind.order
    if p == 1 and _undivided(mesh, m, n):
        return _as_lattice(mesh, max_elements, how, resolved)
    corners_xy, quads, remap, m, n, table, corner_steps = _prepare(mesh, m, n)
    n_quads, n_corners = len(quads), len(corners_xy)
    refuse_size(*_count(n_corners, m, n, corner_steps, kind), kind.name, max_elements, how)
    if resolved:
        refuse_unresolved(mesh, m, n, kind.name)
    steps = p * corner_steps

    # nodes inside coarse edges, lower corner id to higher
    inner = steps - 1
    edge_start = n_corners + np.cumsum(inner) - inner
    e, k = ranks(inner)
    t = ((k + 1) / steps[e])[:, None]
    lo, hi = table.edges[e, 0], table.edges[e, 1]
    edge_xy = corners_xy[lo] * (1.0 - t) + corners_xy[hi] * t

    n_elem = m * n
    elem_start = np.cumsum(n_elem) - n_elem
    cells = np.empty((int(n_elem.sum()), kind.n_nodes), dtype=np.int64)
    next_id = n_corners + int(inner.sum())
    interior_xy = []

    for mu, nv, qs in pair_groups(m, n):
        pu, pv = p * mu, p * nv
        shape = _template(mu, nv, kind.name)
        grid = np.full((len(qs), pv + 1, pu + 1), -1, dtype=np.int64)
        q4 = quads[qs]
        grid[:, 0, 0], grid[:, 0, pu], grid[:, pv, pu], grid[:, pv, 0] = q4.T
        start, forward = edge_start[table.cell_edges[qs]], table.forward[qs]  # (Q, 4)
        seq = [start[:, k, None] + np.where(forward[:, k, None], up, down) for k, (up, down) in enumerate(shape.sides)]
        grid[:, 0, 1:pu], grid[:, 1:pv, pu] = seq[0], seq[1]
        grid[:, pv, 1:pu], grid[:, 1:pv, 0] = seq[2][:, ::-1], seq[3][:, ::-1]
        n_used = len(shape.ju)
        grid[:, shape.ju, shape.iu] = next_id + np.arange(len(qs) * n_used).reshape(len(qs), n_used)
        next_id += len(qs) * n_used
        interior_xy.append(np.einsum("sk,qkd->qsd", shape.weights, corners_xy[q4]).reshape(-1, 2))
        cells[(elem_start[qs][:, None] + shape.elements).ravel()] = grid[:, shape.rows, shape.cols].reshape(
            -1, kind.n_nodes
        )

    points = np.concatenate([corners_xy, edge_xy, *interior_xy]) if n_quads else corners_xy
    sides = _Sides(quads, table, edge_start, steps, m, n, p)
    boundary = _fine_boundary(mesh, remap, table, n_corners, sides)
    interface = _fine_interfaces(mesh, remap, quads, n_corners, sides)
    return Mesh(
        points,
        cells,
        kind.name,
        boundary_edges=boundary[0],
        boundary_ring=boundary[1],
        boundary_segment=boundary[2],
        ring_names=mesh.ring_names,
        edge_names=mesh.edge_names,
        coarse_cells=np.repeat(mesh.coarse_cells, n_elem),
        domain=mesh.domain,
        regions=np.repeat(mesh.regions, n_elem),
        region_names=mesh.region_names,
        interface_edges=interface[0],
        interface_regions=interface[1],
        interface_segment=interface[2],
        snapped=mesh.snapped,
        crs=mesh.crs,
        lattice=Lattice(quads, m.copy(), n.copy(), remap[mesh.boundary_edges], mesh.boundary_ring, mesh.boundary_segment),
    )


def _undivided(mesh: Mesh, m, n) -> bool:
    """True if ``mesh`` is a quad4 mesh using every node and m = n = 1 everywhere: the lattice of
    quad4 elements is then the mesh itself."""
    return bool((np.asarray(m) == 1).all() and (np.asarray(n) == 1).all()) and _own_numbering(mesh)


def _as_lattice(mesh: Mesh, max_elements, how: str, resolved: bool) -> Mesh:
    """``mesh`` (see :func:`_undivided`) as its own lattice mesh: the same arrays, with the record."""
    ones = np.ones(mesh.n_cells, dtype=np.int64)
    refuse_size(mesh.n_cells, mesh.n_points, "quad4", max_elements, how)
    if resolved:
        refuse_unresolved(mesh, ones, ones, "quad4")
    record = Lattice(mesh.cells, ones, ones.copy(), mesh.boundary_edges, mesh.boundary_ring, mesh.boundary_segment)
    return mesh.replace(lattice=record)


@dataclass(frozen=True)
class _Sides:
    """What splitting a coarse quad's side into its fine corner edges needs: quads (C, 4), their
    edge table, the first node inside every coarse edge (E,) and its lattice steps (E,), m, n (C,)
    and the order p."""

    quads: np.ndarray
    table: object
    edge_start: np.ndarray
    steps: np.ndarray
    m: np.ndarray
    n: np.ndarray
    p: int

    def split(self, cell: np.ndarray, local: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Fine corner edges (F, 2) along local edge ``local`` (E,) of coarse quads ``cell`` (E,), in
        the quad's direction, side after side, and the number of pieces of each side (E,).

        Corner j of c pieces (0 < j < c) is the node j p steps from the side's start: inside the
        coarse edge e, at index j p - 1 from its lower corner where the quad runs e forwards, at
        steps[e] - 1 - j p where it runs it backwards."""
        pieces = np.where(local % 2 == 0, self.m[cell], self.n[cell])
        side, j = ranks(pieces + 1)  # chain position j = 0..c of every side
        edge = self.table.cell_edges[cell, local][side]
        forward = self.table.forward[cell, local][side]
        inner = self.edge_start[edge] + np.where(forward, j * self.p - 1, self.steps[edge] - 1 - j * self.p)
        start, end = self.quads[cell, local][side], self.quads[cell, (local + 1) % 4][side]
        chain = np.where(j == 0, start, np.where(j == pieces[side], end, inner))
        last = np.cumsum(pieces + 1) - 1  # every chain's end: no edge leaves it
        leaves = np.ones(len(chain), dtype=bool)
        leaves[last] = False
        first = np.flatnonzero(leaves)
        return np.stack([chain[first], chain[first + 1]], axis=1), pieces


def _fine_interfaces(mesh, remap, quads, n_corners, sides: _Sides):
    """Split every coarse interface edge into its fine corner edges (first region still on the
    left), keeping its regions and segment."""
    ends = remap[mesh.interface_edges]
    slot, found = directed_slots(quads, ends, n_corners)
    if len(ends) and ((ends < 0).any() or not found.all()):
        bad = int(np.flatnonzero((ends < 0).any(axis=1) | ~found)[0])
        raise OptionError(
            f"interface_edges: expected corner edges of the coarse quads with the first region on "
            f"their left, got interface edge {bad} {mesh.interface_edges[bad].tolist()}"
        )
    edges, pieces = sides.split(slot // 4, slot % 4)
    return edges, np.repeat(mesh.interface_regions, pieces, axis=0), np.repeat(mesh.interface_segment, pieces)


def _fine_boundary(mesh, remap, table, n_corners, sides: _Sides):
    """Split every coarse boundary edge into its fine corner edges, keeping ring and segment."""
    b = remap[mesh.boundary_edges]
    keys_all = table.edges[:, 0] * n_corners + table.edges[:, 1]
    b_keys = b.min(axis=1) * n_corners + b.max(axis=1)
    pos = np.searchsorted(keys_all, b_keys)
    pos = np.minimum(pos, len(keys_all) - 1)
    if len(b) and ((b < 0).any() or (keys_all[pos] != b_keys).any() or (table.counts[pos] != 1).any()):
        raise OptionError("boundary_edges: expected edges used by exactly one coarse quad")
    owner_cell, owner_local = np.nonzero(table.counts[table.cell_edges] == 1)
    owner = np.full((len(table.edges), 2), -1, dtype=np.int64)
    owner[table.cell_edges[owner_cell, owner_local]] = np.stack([owner_cell, owner_local], axis=1)
    edges, pieces = sides.split(owner[pos, 0], owner[pos, 1])
    return edges, np.repeat(mesh.boundary_ring, pieces), np.repeat(mesh.boundary_segment, pieces)


def lattice_size(mesh: Mesh, m, n, kind: str) -> tuple[int, int]:
    """(elements, nodes) that :func:`lattice_mesh` makes, counted exactly without making them.

    Elements F = sum of m * n. The divided corner mesh has V vertices and E edges; a kind of
    order p with k nodes has V + (p - 1) E + (k - 4 p) F nodes (e.g. V + E + F for quad9).
    Counts too large for int64 are summed as Python integers.
    """
    corners_xy, _, _, m, n, _, steps = _prepare(mesh, m, n)
    return _count(len(corners_xy), m, n, steps, element(kind))
