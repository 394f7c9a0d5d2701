"""Boundary tags: which boundary edges (with all their higher-order nodes) carry which name.

A tag is a ring name (``"outer"``, ``"hole-0"``, ...) or an input edge name (GeoJSON
``edge_names``). Every boundary edge carries the tag of its ring and, where its ring has edge names,
the name of its input edge; so tags may overlap (an edge named ``"inlet"`` on ring ``"outer"``).

An edge chain lists the p+1 nodes of a boundary edge in Gmsh line order: the two ends (in the
direction of ``mesh.boundary_edges``, domain on the left), then the interior nodes from the first end
to the second:

    cell edge k of an order-3 cell:   k --- a --- b --- k+1      (ElementKind.edge_nodes[k])
    its chain:                        [k, k+1, a, b]

Only arrays of the mesh are used (points, cells, kind, boundary_*, ring_names, edge_names), so this
module sits below :mod:`autoquad.mesh` and is called from ``Mesh.boundary``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .elements import element
from .errors import ConformityError, OptionError

__all__ = ["Boundary", "TagTable", "boundary", "boundary_names", "edge_chains", "tag_table"]


@dataclass(frozen=True)
class Boundary:
    """The boundary edges carrying one tag.

    name         the tag
    index        (B',)      rows of ``mesh.boundary_edges`` carrying it
    edges        (B', p+1)  node ids of each edge in Gmsh line order (two ends, then interior)
    nodes        (n,)       unique sorted node ids on these edges
    cells        (B',)      the cell each edge belongs to
    local_edges  (B',)      local edge k (corner k to corner k+1) of that cell
    """

    name: str
    index: np.ndarray
    edges: np.ndarray
    nodes: np.ndarray
    cells: np.ndarray
    local_edges: np.ndarray

    def __len__(self) -> int:
        return len(self.index)


@dataclass(frozen=True)
class TagTable:
    """Every tag of a mesh and which boundary edges carry it.

    names      (T,) tag names: ring names first, then edge names not already among them
    ring_tag   (B,) tag index of each edge's ring
    edge_tag   (B,) tag index of each edge's input-edge name, -1 where it has none
    """

    names: tuple[str, ...]
    ring_tag: np.ndarray
    edge_tag: np.ndarray

    @property
    def finest(self) -> np.ndarray:
        """(B,) the most specific tag of each edge: its edge name, else its ring."""
        return np.where(self.edge_tag >= 0, self.edge_tag, self.ring_tag)

    def member(self) -> np.ndarray:
        """(B, T) bool: edge b carries tag t."""
        out = np.zeros((len(self.ring_tag), len(self.names)), dtype=bool)
        rows = np.arange(len(self.ring_tag))
        out[rows, self.ring_tag] = True
        named = self.edge_tag >= 0
        out[rows[named], self.edge_tag[named]] = True
        return out


def tag_table(mesh) -> TagTable:
    """The TagTable of ``mesh`` (ring names, then edge names in order of first appearance)."""
    names: list[str] = []
    for name in [*mesh.ring_names, *_flat_edge_names(mesh)[0]]:
        if name not in names:
            names.append(name)
    lookup = {name: i for i, name in enumerate(names)}
    ring_ids = np.array([lookup[n] for n in mesh.ring_names], dtype=np.int64)
    ring = np.asarray(mesh.boundary_ring, dtype=np.int64)
    segment = np.asarray(mesh.boundary_segment, dtype=np.int64)
    flat, offset, count = _flat_edge_names(mesh)
    flat_ids = np.array([lookup[n] for n in flat] + [-1], dtype=np.int64)
    valid = (segment >= 0) & (segment < count[ring])
    pos = np.where(valid, offset[ring] + np.where(valid, segment, 0), len(flat))
    return TagTable(tuple(names), ring_ids[ring], flat_ids[pos])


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
    """Every tag name of ``mesh``: its ring names, then its input-edge names."""
    return tag_table(mesh).names


def edge_chains(mesh) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Node chains of all boundary edges: (chains (B, p+1), cells (B,), local edges (B,)).

    Each boundary edge (a, b) is matched to the cell edge running a -> b (or b -> a, then the chain
    is reversed so that it still starts at a). Raises ConformityError for an edge no cell has.
    """
    kind = element(mesh.kind)
    cells = np.asarray(mesh.cells, dtype=np.int64)
    ends = np.asarray(mesh.boundary_edges, dtype=np.int64)
    if len(ends) == 0 or len(cells) == 0:
        empty = np.zeros(0, dtype=np.int64)
        return np.zeros((0, kind.order + 1), dtype=np.int64), empty, empty
    base = np.int64(max(len(mesh.points), 1))
    corners = cells[:, :4]
    starts, stops = corners, np.roll(corners, -1, axis=1)  # (M, 4) local edge k: corner k -> k+1
    keys = (starts * base + stops).ravel()
    order = np.argsort(keys, kind="stable")
    sorted_keys = keys[order]

    def find(a, b):
        wanted = a * base + b
        pos = np.minimum(np.searchsorted(sorted_keys, wanted), len(keys) - 1)
        return order[pos], sorted_keys[pos] == wanted

    flat, forward = find(ends[:, 0], ends[:, 1])
    flat_rev, backward = find(ends[:, 1], ends[:, 0])
    missing = ~(forward | backward)
    if missing.any():
        b = int(np.flatnonzero(missing)[0])
        raise ConformityError(
            f"boundary edge {b} {ends[b].tolist()}: expected it to be an edge of some cell, "
            f"found none ({int(missing.sum())} such edges)"
        )
    flat = np.where(forward, flat, flat_rev)
    cell, local = flat // 4, flat % 4
    along = cells[cell[:, None], kind.edge_nodes[local]]  # (B, p+1) corner k ... corner k+1
    along = np.where(forward[:, None], along, along[:, ::-1])
    chains = np.concatenate([along[:, :1], along[:, -1:], along[:, 1:-1]], axis=1)
    return chains, cell, local


def boundary(mesh, name: str) -> Boundary:
    """The edges and nodes of ``mesh`` carrying tag ``name``; OptionError for unknown names."""
    table = tag_table(mesh)
    if name not in table.names:
        raise OptionError(
            f"unknown boundary tag: expected one of {', '.join(map(repr, table.names))}, got {name!r}"
        )
    t = table.names.index(name)
    index = np.flatnonzero((table.ring_tag == t) | (table.edge_tag == t))
    chains, cell, local = edge_chains(mesh)
    edges = chains[index]
    return Boundary(name, index, edges, np.unique(edges), cell[index], local[index])
