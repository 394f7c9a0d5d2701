"""Edge tags: which boundary and interface edges (with all their higher-order nodes) carry which name.

A tag is a ring name (``"outer"``, ``"hole-0"``, ...), an input edge name (GeoJSON
``edge_names``) or an interface name (``"a|b"``, the edges between regions a and b, a the region of
lower index; see :mod:`autoquad.mesh`). Every boundary edge carries the tag of its ring and, where
its ring has edge names, the name of its input edge; so tags may overlap (an edge named
``"inlet"`` on ring ``"outer"``). An interface edge carries its interface's tag only.

Tagged edges are numbered boundary edges first, then interface edges: row b < B is
``mesh.boundary_edges[b]``, row B + i is ``mesh.interface_edges[i]``. For the writers an interface
is a ring of its own: :func:`tagged_edges` numbers rings ``ring_names`` first, then one per
interface (in the order of ``mesh.interface_names``), so (ring, segment) groups edges into curves
for every tag alike.

An edge chain lists the p+1 nodes of a tagged edge in Gmsh line order: the two ends (in the
direction of the edge: domain, or the interface's first region, on the left), then the interior
nodes from the first end to the second:

    cell edge k of an order-3 cell:   k --- a --- b --- k+1      (ElementKind.edge_nodes[k])
    its chain:                        [k, k+1, a, b]

Only arrays of the mesh are used (points, cells, kind, boundary_*, interface_*, ring_names,
edge_names, region_names), so this module sits below :mod:`autoquad.mesh` and is called from
``Mesh.boundary``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .arrays import unique_ints
from .elements import element
from .errors import ConformityError, OptionError

__all__ = [
    "Boundary", "TagTable", "boundary", "boundary_names", "edge_chains", "interface_names", "interface_pairs",
    "tag_table", "tagged_edges",
]


@dataclass(frozen=True)
class Boundary:
    """The boundary edges carrying one tag.

    name         the tag
    index        (B',)      tagged-edge rows carrying it (boundary edges, then interface edges)
    edges        (B', p+1)  node ids of each edge in Gmsh line order (two ends, then interior)
    nodes        (n,)       unique sorted node ids on these edges
    cells        (B',)      the cell on the edge's left (its only cell on the boundary)
    local_edges  (B',)      local edge k (corner k to corner k+1) of that cell
    other_cells  (B',)      the cell on its right (an interface's second region), -1 on the boundary
    other_local_edges (B',) local edge of that cell, -1 on the boundary
    """

    name: str
    index: np.ndarray
    edges: np.ndarray
    nodes: np.ndarray
    cells: np.ndarray
    local_edges: np.ndarray
    other_cells: np.ndarray
    other_local_edges: np.ndarray

    def __len__(self) -> int:
        return len(self.index)


@dataclass(frozen=True)
class TagTable:
    """Every tag of a mesh and which boundary edges carry it.

    names      (T,) tag names: ring names first, then edge names not already among them, then
                    interface names
    ring_tag   (B+I,) tag index of each tagged edge's ring (an interface edge's: its interface)
    edge_tag   (B+I,) tag index of each edge's input-edge name, -1 where it has none
    """

    names: tuple[str, ...]
    ring_tag: np.ndarray
    edge_tag: np.ndarray

    @property
    def finest(self) -> np.ndarray:
        """(B+I,) the most specific tag of each edge: its edge name, else its ring."""
        return np.where(self.edge_tag >= 0, self.edge_tag, self.ring_tag)

    def member(self) -> np.ndarray:
        """(B+I, T) bool: tagged edge b carries tag t."""
        out = np.zeros((len(self.ring_tag), len(self.names)), dtype=bool)
        rows = np.arange(len(self.ring_tag))
        out[rows, self.ring_tag] = True
        named = self.edge_tag >= 0
        out[rows[named], self.edge_tag[named]] = True
        return out


def tag_table(mesh) -> TagTable:
    """The TagTable of ``mesh`` (ring names, edge names in order of first appearance, interfaces)."""
    names: list[str] = []
    for name in [*mesh.ring_names, *_flat_edge_names(mesh)[0]]:
        if name not in names:
            names.append(name)
    names += interface_names(mesh)
    lookup = {name: i for i, name in enumerate(names)}
    ring_ids = np.array([lookup[n] for n in (*mesh.ring_names, *interface_names(mesh))], dtype=np.int64)
    _, ring, segment = tagged_edges(mesh)
    flat, offset, count = _flat_edge_names(mesh)
    flat_ids = np.array([lookup[n] for n in flat] + [-1], dtype=np.int64)
    on_ring = ring < len(mesh.ring_names)
    r = np.where(on_ring, ring, 0)
    valid = on_ring & (segment >= 0) & (segment < count[r])
    pos = np.where(valid, offset[r] + np.where(valid, segment, 0), len(flat))
    return TagTable(tuple(names), ring_ids[ring], flat_ids[pos])


def interface_pairs(mesh) -> tuple[np.ndarray, np.ndarray]:
    """The region pairs (T, 2) that touch, sorted, and the pair of each interface edge (I,)."""
    pair = np.asarray(mesh.interface_regions, dtype=np.int64).reshape(-1, 2)
    r = np.int64(max(len(mesh.region_names), 1))
    keys, index = unique_ints(pair[:, 0] * r + pair[:, 1], inverse=True)
    return np.stack([keys // r, keys % r], axis=1), index


def interface_names(mesh) -> tuple[str, ...]:
    """The interface tag names ``"a|b"``, one per pair of touching regions, pairs in sorted order."""
    pairs, _ = interface_pairs(mesh)
    names = mesh.region_names
    return tuple(f"{names[a]}|{names[b]}" for a, b in pairs.tolist())


def tagged_edges(mesh) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Boundary then interface edges (B+I, 2), their ring (B+I,) and segment (B+I,).

    Rings are numbered ``ring_names`` first, then one per interface (len(ring_names) + pair index).
    """
    _, pair = interface_pairs(mesh)
    edges = np.concatenate([np.asarray(mesh.boundary_edges, dtype=np.int64).reshape(-1, 2),
                            np.asarray(mesh.interface_edges, dtype=np.int64).reshape(-1, 2)])
    ring = np.concatenate([np.asarray(mesh.boundary_ring, dtype=np.int64), len(mesh.ring_names) + pair])
    segment = np.concatenate([np.asarray(mesh.boundary_segment, dtype=np.int64),
                              np.asarray(mesh.interface_segment, dtype=np.int64)])
    return edges, ring, segment


def _flat_edge_names(mesh):
    """All edge names in one list with per-ring (offset, count) arrays of shape (R,)."""
    per_ring = list(mesh.edge_names) + [None] * (len(mesh.ring_names) - len(mesh.edge_names))
    flat, offset, count = [], [], []
    for names in per_ring[: len(mesh.ring_names)]:
        offset.append(len(flat))
        count.append(0 if names is None else len(names))
        flat.extend(names or ())
    return flat, np.array(offset, dtype=np.int64), np.array(count, dtype=np.int64)


def boundary_names(mesh) -> tuple[str, ...]:
    """Every tag name of ``mesh``: its ring names, its input-edge names, then its interface names."""
    return tag_table(mesh).names


def _sides(mesh) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per tagged edge: slot (4 * cell + local edge) on its left, on its right (-1 for none), and
    whether the left one runs along the edge (False: only a cell running it backwards was found)."""
    from .mesh import directed_slots

    ends, _, _ = tagged_edges(mesh)
    corners = np.asarray(mesh.cells, dtype=np.int64)[:, :4]
    fwd, forward = directed_slots(corners, ends, len(mesh.points))
    rev, backward = directed_slots(corners, ends[:, ::-1], len(mesh.points))
    missing = ~(forward | backward)
    if missing.any():
        b = int(np.flatnonzero(missing)[0])
        n_b = len(mesh.boundary_edges)
        what = f"boundary edge {b}" if b < n_b else f"interface edge {b - n_b}"
        raise ConformityError(
            f"{what} {ends[b].tolist()}: expected it to be an edge of some cell, "
            f"found none ({int(missing.sum())} such edges)"
        )
    left = np.where(forward, fwd, rev)
    right = np.where(forward & backward, rev, -1)
    return left, right, forward


def edge_chains(mesh) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Node chains of all tagged edges: (chains (B+I, p+1), cells (B+I,), local edges (B+I,)).

    Each edge (a, b) is matched to the cell edge running a -> b (or b -> a, then the chain is
    reversed so that it still starts at a). Raises ConformityError for an edge no cell has.
    """
    kind = element(mesh.kind)
    cells = np.asarray(mesh.cells, dtype=np.int64)
    if not len(cells) or not (len(mesh.boundary_edges) + len(mesh.interface_edges)):
        empty = np.zeros(0, dtype=np.int64)
        return np.zeros((0, kind.order + 1), dtype=np.int64), empty, empty
    left, _, forward = _sides(mesh)
    return _chains(cells, kind, left, forward), left // 4, left % 4


def _chains(cells, kind, slots, forward) -> np.ndarray:
    cell, local = slots // 4, slots % 4
    along = cells[cell[:, None], kind.edge_nodes[local]]  # (B, p+1) corner k ... corner k+1
    along = np.where(forward[:, None], along, along[:, ::-1])
    return np.concatenate([along[:, :1], along[:, -1:], along[:, 1:-1]], axis=1)


def boundary(mesh, name: str) -> Boundary:
    """The edges and nodes of ``mesh`` carrying tag ``name``; OptionError for unknown names."""
    table = tag_table(mesh)
    if name not in table.names:
        raise OptionError(
            f"unknown boundary tag: expected one of {', '.join(map(repr, table.names))}, got {name!r}"
        )
    t = table.names.index(name)
    index = np.flatnonzero((table.ring_tag == t) | (table.edge_tag == t))
    kind = element(mesh.kind)
    if len(index):
        left, right, forward = (side[index] for side in _sides(mesh))
        edges = _chains(np.asarray(mesh.cells, dtype=np.int64), kind, left, forward)
    else:
        left = right = np.zeros(0, dtype=np.int64)
        edges = np.zeros((0, kind.order + 1), dtype=np.int64)
    inner = right >= 0
    return Boundary(
        name, index, edges, unique_ints(edges), left // 4, left % 4,
        np.where(inner, right // 4, -1), np.where(inner, right % 4, -1),
    )
