"""The Mesh type: points, cells in Gmsh node order, the element kind, regions and edge tags.

A Mesh is immutable; stages return new meshes. Arrays:

    points             (N, 2) float64   node coordinates
    cells              (M, k) int64     node ids per element, Gmsh order of ``kind``
    boundary_edges     (B, 2) int64     corner node ids of each boundary edge, domain on the left
    boundary_ring      (B,)   int64     input ring each boundary edge lies on (index into ring_names)
    boundary_segment   (B,)   int64     input edge of that ring (edge s joins vertex s and s+1)
    coarse_cells       (M,)   int64     the coarse quad each element was made from
    regions            (M,)   int64     region of each element (index into region_names)
    interface_edges    (I, 2) int64     corner node ids of each interface edge, first region on the left
    interface_regions  (I, 2) int64     (first, second) region on either side, first < second
    interface_segment  (I,)   int64     input border segment it lies on, -1 where unknown

``crs`` is the coordinate reference system of ``points`` (``"EPSG:32632"``, WKT, ...; see
:mod:`autoquad.crs`) or None where unknown; every stage keeps it and the files that can hold it do.

``lattice`` (an :class:`autoquad.lattice.Lattice`, or None) records the coarse quads and division
counts a refined mesh was made from; :func:`autoquad.check` verifies the mesh against it instead
of sorting every edge. ``replace`` drops it when points or cells change.

``ring_names`` names each ring; ``edge_names`` optionally names each input edge: per ring, a tuple
of names (one per edge of that ring) or None. Rings are numbered part by part: part 0's shell, its holes, part 1's shell, and so on.
Where no boundary is given, it is derived from the cells (edges used by one element) and every
edge is tagged with one ring named ``"boundary"``.

Regions (materials, parcels, layers): ``region_names`` (R,) names them, ``"domain"`` for a mesh
given no regions (one region); regions may hold no element. An interface edge is an interior
corner edge (used by two elements) whose elements lie in two different regions. Its tag is named
after both regions, ``"a|b"`` with ``a`` the region of lower index (so region names hold no
``|``); it runs with region ``a`` on its left (as a boundary edge runs with the domain on its
left), so its right-hand normal points from ``a`` into ``b``. Where no interfaces are given they
are derived from the regions (every edge between two regions, segment -1); a front that knows the
input borders gives them with their ``interface_segment`` (an id shared by the interface edges
lying on one straight input segment, as ``boundary_segment`` is for boundary edges). Interface
tags come after the ring and edge-name tags in ``boundary_names`` and work in ``boundary(name)``
like them (see :mod:`autoquad.boundary`). Refining and upgrading give every element its coarse
quad's region and split every interface edge, keeping its regions and segment.

How a front makes a multi-region coarse mesh (the contract check and the writers rely on):
one PSLG for all regions, every shared border segment in it once; ``regions`` from the region each
triangle lies in (Triangle's regional attributes); ``boundary_edges`` from the segments used by one
region (rings of the union, ``domain`` the union); ``interface_edges`` from the sub-edges of the
shared segments, oriented with the lower region on the left, ``interface_regions`` its two
regions, ``interface_segment`` the PSLG segment's id. A smoother moves an interface node only along
its segment (its two interface edges of one pair and one segment >= 0), else keeps it fixed, as it
does for boundary nodes; nodes where three or more regions meet stay fixed.

``snapped`` is what snapping the regions' borders together moved (an
:class:`autoquad.snap.Snapped`) for a mesh made from a polygon collection, else None; stages keep it.
"""

from __future__ import annotations

import copy
import dataclasses
from dataclasses import KW_ONLY, dataclass, field
from functools import cached_property
from typing import Any

import numpy as np

from .arrays import unique_ints
from .boundary import Boundary, boundary, boundary_names, interface_names
from .crs import normalise
from .elements import element, kind_of_width
from .errors import OptionError

__all__ = ["Mesh", "EdgeTable", "edge_table", "directed_slots"]

LOCAL_EDGES = np.array([[0, 1], [1, 2], [2, 3], [3, 0]])
LIGHT_FIELDS = frozenset({"points", "lattice", "domain", "snapped", "crs"})
"""Fields :meth:`Mesh.replace` changes without validating the mesh again (points: same shape)."""
REPR_TAGS = 6
"""Boundary tags named in ``repr(mesh)``; more are counted."""


@dataclass(frozen=True)
class EdgeTable:
    """Unique corner edges of a quad mesh, built by sort + unique.

    edges        (E, 2) int64  node ids, edges[:, 0] < edges[:, 1]
    cell_edges   (M, 4) int64  edge id of local edge k (corner k to corner k+1) of each cell
    forward      (M, 4) bool   True where the cell runs its edge from edges[:, 0] to edges[:, 1]
    counts       (E,)   int64  number of cells using each edge
    """

    edges: np.ndarray
    cell_edges: np.ndarray
    forward: np.ndarray
    counts: np.ndarray

    def shared_sides(self) -> tuple[np.ndarray, np.ndarray]:
        """The two sides of every edge used by two cells, as slots 4 * cell + local edge: (S,), (S,).

        In edge order, the lower slot first (no sort: the lowest and highest slot of each edge).
        """
        edge = self.cell_edges.ravel()
        slots = np.arange(len(edge))
        low = np.full(len(self.edges), len(edge), dtype=np.int64)
        high = np.full(len(self.edges), -1, dtype=np.int64)
        np.minimum.at(low, edge, slots)
        np.maximum.at(high, edge, slots)
        two = self.counts == 2
        return low[two], high[two]


def edge_table(corners: np.ndarray, n_points: int | None = None) -> EdgeTable:
    """Edge table of quads given by their corner ids ``corners`` (M, 4).

    Edges are numbered in the order of their keys lo * n + hi (:func:`autoquad.arrays.unique_ints`).
    """
    start = np.ascontiguousarray(np.asarray(corners, dtype=np.int64).T)  # (4, M): corner k of every cell
    m = start.shape[1]
    end = start[[1, 2, 3, 0]]
    forward = start < end
    lo, hi = np.minimum(start, end), np.maximum(start, end)
    base = np.int64(n_points if n_points is not None else (int(start.max()) + 1 if m else 1))
    keys, inverse = unique_ints(lo * base + hi, inverse=True)  # slot k * M + cell
    return EdgeTable(
        edges=np.stack([keys // base, keys % base], axis=1),
        cell_edges=np.ascontiguousarray(inverse.reshape(4, m).T),
        forward=np.ascontiguousarray(forward.T),
        counts=np.bincount(inverse, minlength=len(keys)),
    )


def directed_slots(corners: np.ndarray, ends: np.ndarray, n_points: int) -> tuple[np.ndarray, np.ndarray]:
    """The cell edge running ``ends[i, 0] -> ends[i, 1]`` of quads ``corners`` (M, 4), for ends (E, 2).

    Returns slots (E,) = 4 * cell + local edge (meaningless where not found) and found (E,) bool.
    A boundary edge has one such slot (its cell lies on its left); an interior edge has one in
    each direction.
    """
    corners = np.asarray(corners, dtype=np.int64)
    ends = np.asarray(ends, dtype=np.int64).reshape(-1, 2)
    if not len(corners) or not len(ends):
        return np.zeros(len(ends), dtype=np.int64), np.zeros(len(ends), dtype=bool)
    base = np.int64(max(n_points, 1))
    keys = (corners * base + np.roll(corners, -1, axis=1)).ravel()  # slot 4 * cell + k: k -> k+1
    order = np.argsort(keys, kind="stable")
    wanted = ends[:, 0] * base + ends[:, 1]
    pos = np.minimum(np.searchsorted(keys[order], wanted), len(keys) - 1)
    return order[pos], keys[order[pos]] == wanted


def _as_array(value, dtype, ndim, name, width=None) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=dtype)
    except (TypeError, ValueError) as exc:
        raise OptionError(f"Mesh.{name}: expected a numeric array, got {type(value).__name__} ({exc})") from None
    if arr.ndim != ndim or (width is not None and arr.shape[1] != width):
        shape = "(n,)" if ndim == 1 else f"(n, {width if width is not None else 'k'})"
        raise OptionError(f"Mesh.{name}: expected shape {shape}, got {arr.shape}")
    return arr


def _check_region_names(names: tuple) -> None:
    for k, name in enumerate(names):
        if not isinstance(name, str) or not name or "|" in name:
            raise OptionError(
                f"Mesh.region_names[{k}]: expected a non-empty string without '|' (it joins the two "
                f"region names of an interface tag), got {name!r}"
            )
    if len(set(names)) != len(names):
        twice = sorted({n for n in names if names.count(n) > 1})
        raise OptionError(f"Mesh.region_names: expected distinct names, got {twice} more than once")


def _canonical_interfaces(edges, pair, n_regions: int, n_points: int) -> tuple[np.ndarray, np.ndarray]:
    """Interface edges and region pairs with the lower region first (edges reversed to keep it left)."""
    if len(edges) and (edges.min() < 0 or edges.max() >= n_points):
        raise OptionError(f"Mesh.interface_edges: expected node ids in [0, {n_points - 1}], got {edges.min()}..{edges.max()}")
    if len(pair) and (pair.min() < 0 or pair.max() >= n_regions):
        bad = int(np.flatnonzero(((pair < 0) | (pair >= n_regions)).any(axis=1))[0])
        raise OptionError(
            f"Mesh.interface_regions: expected region ids in [0, {n_regions - 1}], got {pair[bad].tolist()} "
            f"at interface edge {bad}"
        )
    same = np.flatnonzero(pair[:, 0] == pair[:, 1])
    if len(same):
        raise OptionError(
            f"Mesh.interface_regions: expected two different regions per interface edge, got "
            f"{pair[same[0]].tolist()} at interface edge {same[0]} ({len(same)} such edges)"
        )
    swap = pair[:, 0] > pair[:, 1]
    return np.where(swap[:, None], edges[:, ::-1], edges), np.sort(pair, axis=1)


@dataclass(frozen=True, eq=False)
class Mesh:
    """A conforming quadrilateral mesh; see the module docstring for the arrays."""

    points: np.ndarray
    cells: np.ndarray
    kind: str | None = None
    boundary_edges: np.ndarray | None = None
    boundary_ring: np.ndarray | None = None
    boundary_segment: np.ndarray | None = None
    ring_names: tuple[str, ...] = ()
    edge_names: tuple = ()
    coarse_cells: np.ndarray | None = None
    domain: Any = field(default=None, repr=False)
    _: KW_ONLY
    regions: np.ndarray | None = None
    region_names: tuple[str, ...] = ()
    interface_edges: np.ndarray | None = None
    interface_regions: np.ndarray | None = None
    interface_segment: np.ndarray | None = None
    snapped: Any = field(default=None, repr=False)
    crs: str | None = None
    lattice: Any = field(default=None, repr=False)

    def __post_init__(self):
        points = _as_array(self.points, np.float64, 2, "points", 2)
        if np.issubdtype(np.asarray(self.cells).dtype, np.floating):
            raise OptionError(f"Mesh.cells: expected integer node ids, got {np.asarray(self.cells).dtype}")
        cells = _as_array(self.cells, np.int64, 2, "cells")
        kind = element(self.kind if self.kind is not None else kind_of_width(cells.shape[1])).name
        if cells.shape[1] != element(kind).n_nodes:
            raise OptionError(
                f"Mesh.cells: kind {kind} expects {element(kind).n_nodes} nodes per cell, "
                f"got {cells.shape[1]}"
            )
        if cells.size and (cells.min() < 0 or cells.max() >= len(points)):
            bad = np.flatnonzero((cells < 0).any(1) | (cells >= len(points)).any(1))
            raise OptionError(
                f"Mesh.cells: expected node ids in [0, {len(points) - 1}], "
                f"got {cells[bad[0]].tolist()} in cell {bad[0]} ({len(bad)} such cells)"
            )
        set_ = lambda name, value: object.__setattr__(self, name, value)  # noqa: E731
        set_("points", points)
        set_("cells", cells)
        set_("kind", kind)
        set_("crs", normalise(self.crs, "Mesh.crs"))
        if self.boundary_edges is None:
            edges, ring, segment = self._topological_boundary(cells)
            set_("ring_names", self.ring_names or ("boundary",))
        else:
            edges = _as_array(self.boundary_edges, np.int64, 2, "boundary_edges", 2)
            ring = _as_array(
                np.zeros(len(edges)) if self.boundary_ring is None else self.boundary_ring,
                np.int64, 1, "boundary_ring",
            )
            segment = _as_array(
                np.full(len(edges), -1) if self.boundary_segment is None else self.boundary_segment,
                np.int64, 1, "boundary_segment",
            )
            if not (len(ring) == len(segment) == len(edges)):
                raise OptionError(
                    "Mesh boundary arrays: expected equal lengths, got "
                    f"{len(edges)} edges, {len(ring)} rings, {len(segment)} segments"
                )
            names = tuple(self.ring_names) or ("boundary",)
            if len(ring) and ring.max() >= len(names):
                raise OptionError(
                    f"Mesh.boundary_ring: expected ring ids below {len(names)} (ring_names), got {ring.max()}"
                )
            set_("ring_names", names)
        set_("boundary_edges", edges)
        set_("boundary_ring", ring)
        set_("boundary_segment", segment)
        if self.coarse_cells is None:
            set_("coarse_cells", np.arange(len(cells), dtype=np.int64))
        else:
            coarse = _as_array(self.coarse_cells, np.int64, 1, "coarse_cells")
            if len(coarse) != len(cells):
                raise OptionError(f"Mesh.coarse_cells: expected {len(cells)} entries, got {len(coarse)}")
            set_("coarse_cells", coarse)
        self._set_regions()

    def _set_regions(self):
        """Validate and normalise regions, region_names and the interface arrays."""
        set_ = lambda name, value: object.__setattr__(self, name, value)  # noqa: E731
        m = len(self.cells)
        if self.regions is None:
            regions = np.zeros(m, dtype=np.int64)
        else:
            regions = _as_array(self.regions, np.int64, 1, "regions")
            if len(regions) != m:
                raise OptionError(f"Mesh.regions: expected {m} entries (one per cell), got {len(regions)}")
        names = tuple(self.region_names)
        if not names:
            count = int(regions.max()) + 1 if m and self.regions is not None else 1
            names = ("domain",) if self.regions is None else tuple(f"region-{k}" for k in range(count))
        _check_region_names(names)
        if m and (regions.min() < 0 or regions.max() >= len(names)):
            bad = np.flatnonzero((regions < 0) | (regions >= len(names)))
            raise OptionError(
                f"Mesh.regions: expected region ids in [0, {len(names) - 1}] (region_names), got "
                f"{regions[bad[0]]} at cell {bad[0]} ({len(bad)} such cells)"
            )
        set_("regions", regions)
        set_("region_names", names)
        if self.interface_edges is None:
            edges, pair = self._derived_interfaces(regions)
            segment = np.full(len(edges), -1, dtype=np.int64)
        else:
            edges = _as_array(self.interface_edges, np.int64, 2, "interface_edges", 2)
            if self.interface_regions is None:
                raise OptionError("Mesh.interface_edges: expected interface_regions (I, 2) with them, got None")
            pair = _as_array(self.interface_regions, np.int64, 2, "interface_regions", 2)
            segment = _as_array(
                np.full(len(edges), -1) if self.interface_segment is None else self.interface_segment,
                np.int64, 1, "interface_segment",
            )
            if not (len(pair) == len(segment) == len(edges)):
                raise OptionError(
                    "Mesh interface arrays: expected equal lengths, got "
                    f"{len(edges)} edges, {len(pair)} region pairs, {len(segment)} segments"
                )
            edges, pair = _canonical_interfaces(edges, pair, len(names), len(self.points))
        set_("interface_edges", edges)
        set_("interface_regions", pair)
        set_("interface_segment", segment)
        clash = set(interface_names(self)) & {*self.ring_names, *(n for e in self.edge_names if e for n in e)}
        if clash:
            raise OptionError(
                f"interface tags {sorted(clash)}: expected names distinct from the ring and edge names"
            )

    def _derived_interfaces(self, regions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Every interior corner edge between two regions, lower region on the left: (I, 2), (I, 2)."""
        if not len(regions) or regions.min() == regions.max():
            return np.zeros((0, 2), dtype=np.int64), np.zeros((0, 2), dtype=np.int64)
        side_a, side_b = self.edge_table.shared_sides()
        ra, rb = regions[side_a // 4], regions[side_b // 4]
        differ = ra != rb
        left = np.where(ra < rb, side_a, side_b)[differ]
        cell, local = left // 4, left % 4
        edges = self.corners[cell[:, None], LOCAL_EDGES[local]]
        pair = np.stack([np.minimum(ra, rb), np.maximum(ra, rb)], axis=1)[differ]
        return edges, pair

    @staticmethod
    def _topological_boundary(cells: np.ndarray):
        table = edge_table(cells[:, :4])
        once = table.counts[table.cell_edges] == 1  # (M, 4)
        cell, local = np.nonzero(once)
        edges = cells[:, :4][cell[:, None], LOCAL_EDGES[local]]
        zeros = np.zeros(len(edges), dtype=np.int64)
        return edges, zeros, np.full(len(edges), -1, dtype=np.int64)

    @property
    def n_points(self) -> int:
        return len(self.points)

    @property
    def n_cells(self) -> int:
        return len(self.cells)

    @property
    def order(self) -> int:
        return element(self.kind).order

    @property
    def corners(self) -> np.ndarray:
        """(M, 4) corner node ids of every cell."""
        return self.cells[:, :4]

    @cached_property
    def edge_table(self) -> EdgeTable:
        """Unique corner edges with the cell-to-edge map (see EdgeTable)."""
        return edge_table(self.corners, self.n_points)

    @property
    def edges(self) -> np.ndarray:
        """(E, 2) unique corner edges, lower node id first."""
        return self.edge_table.edges

    @property
    def boundary_names(self) -> tuple[str, ...]:
        """Every tag: ring names, input-edge names, then interface names (see autoquad.boundary)."""
        return boundary_names(self)

    @property
    def interface_names(self) -> tuple[str, ...]:
        """The interface tags, ``"a|b"`` for each pair of touching regions (a of lower index)."""
        return interface_names(self)

    def boundary(self, name: str) -> Boundary:
        """Edges (B', p+1) in Gmsh line order and sorted unique nodes of boundary tag ``name``."""
        return boundary(self, name)

    def replace(self, **changes) -> "Mesh":
        """A new Mesh with some fields changed; new ``regions`` without ``interface_edges`` derive
        the interfaces afresh, new ``interface_edges`` without segments have segments -1; changed
        points or cells drop ``lattice``."""
        if "regions" in changes and "interface_edges" not in changes:
            changes.update(interface_edges=None, interface_regions=None, interface_segment=None)
        if "interface_edges" in changes:
            changes.setdefault("interface_segment", None)
        if "lattice" not in changes and ({"points", "cells"} & set(changes)):
            changes["lattice"] = None
        if set(changes) <= LIGHT_FIELDS and np.shape(changes.get("points", self.points)) == self.points.shape:
            return self._light_replace(changes)
        return dataclasses.replace(self, **changes)

    def _light_replace(self, changes: dict) -> "Mesh":
        """:meth:`replace` of fields that no other field is checked against (LIGHT_FIELDS; points
        of the same shape): the rest is not validated again and the edge table is kept."""
        new = copy.copy(self)
        for name, value in changes.items():
            if name == "points":
                value = _as_array(value, np.float64, 2, "points", 2)
            elif name == "crs":
                value = normalise(value, "Mesh.crs")
            object.__setattr__(new, name, value)
        return new

    def __repr__(self) -> str:
        names = self.boundary_names
        shown = ", ".join(names[:REPR_TAGS]) + (f", ... ({len(names)} tags)" if len(names) > REPR_TAGS else "")
        regions = self.region_names
        listed = ", ".join(regions[:REPR_TAGS]) + (f", ... ({len(regions)} regions)" if len(regions) > REPR_TAGS else "")
        return (
            f"Mesh({self.kind}: {self.n_cells} elements, {self.n_points} nodes, boundary tags: {shown}"
            + (f"; regions: {listed}" if len(regions) > 1 else "")
            + (f"; crs: {self.crs}" if self.crs is not None else "")
            + ")"
        )

    def _repr_svg_(self) -> str:
        """A small SVG picture for notebooks (:func:`autoquad.svg.svg`; no matplotlib)."""
        from .svg import svg

        return svg(self)

    def to_meshio(self):
        """This mesh as a ``meshio.Mesh``, edge tags and regions as cell sets and Gmsh physical tags
        (:mod:`autoquad.io.to_meshio`; needs ``autoquad[meshio]``)."""
        from .io.to_meshio import to_meshio

        return to_meshio(self)

    def to_skfem(self):
        """This mesh as a scikit-fem ``MeshQuad1`` (quad4) or ``MeshQuad2`` (quad8, quad9), edge tags
        as its ``boundaries``, regions as its ``subdomains`` (:mod:`autoquad.io.to_skfem`; needs
        ``autoquad[fem]``)."""
        from .io.to_skfem import to_skfem

        return to_skfem(self)

    def to_pyvista(self, *, boundary: bool = False, quality=None):
        """This mesh as a ``pyvista.UnstructuredGrid`` with quality, regions and tags as data; ``boundary``
        adds the tagged edges as line cells (:mod:`autoquad.io.to_pyvista`; needs ``autoquad[viz]``)."""
        from .io.to_pyvista import to_pyvista

        return to_pyvista(self, boundary=boundary, quality=quality)
