"""The one-call pipeline: polygon -> validated domain -> coarse quads -> refined, upgraded, checked mesh."""

from __future__ import annotations

import numbers
from dataclasses import dataclass

import numpy as np
import shapely

from .check import check as check_mesh
from .crs import check_size
from .errors import ElementLimitError, OptionError
from .front import FRONTS
from .geometry import as_domain
from .prepare import TOLERANCE
from .elements import element
from .lattice import lattice_mesh, lattice_size
from .limits import default_max_elements, mesh_bytes, refuse_pieces
from .mesh import Mesh
from .partition import FRONTS as REGION_FRONTS
from .partition import Partition, as_partition
from .refine import align, division_counts
from .sizing import chord_counts, coarse_spacing
from .smooth import smooth as smooth_mesh

__all__ = ["DEFAULT_FRONT", "Plan", "coarse_mesh", "mesh", "plan"]

DEFAULT_FRONT = "pair"
"""The front a call without ``front=`` uses: the best meshes autoquad makes (see front.py)."""


def coarse_mesh(
    geometry,
    front: str = DEFAULT_FRONT,
    min_angle: float = 30.0,
    max_area: float | None = None,
    *,
    spacing=None,
    smooth: bool = False,
    regions: bool = False,
    snap: float | None = None,
) -> Mesh:
    """The coarse all-quad decomposition of ``geometry`` made by the front stage ``front``.

    spacing  the front's triangle edge length (number or callable of positions (P, 2)), or None
    smooth   move the coarse nodes towards square quads (:func:`autoquad.smooth.smooth`)
    regions  mesh a polygon collection as the regions of one mesh (see :func:`mesh`); snap, too
    """
    try:
        make = (REGION_FRONTS if regions or isinstance(geometry, Partition) else FRONTS)[front]
    except KeyError:
        raise OptionError(f"front: expected one of {', '.join(FRONTS)}, got {front!r}") from None
    coarse = make(_source(geometry, regions, snap), min_angle=min_angle, max_area=max_area, spacing=spacing)
    return smooth_mesh(coarse) if smooth else coarse


def _source(geometry, regions: bool, snap, **inputs):
    """The Partition (regions) or Domain that ``geometry`` is read and validated into."""
    if regions or isinstance(geometry, Partition):
        return as_partition(geometry, snap=snap, **inputs)
    if snap is not None:
        raise OptionError(
            f"snap: expected it with regions=True (it joins the borders of several regions), got snap={snap!r} "
            f"for one polygon"
        )
    return as_domain(geometry, **inputs)


@dataclass(frozen=True)
class Plan:
    """What :func:`mesh` will build, before it builds it: coarse quads, counts and kind.

    coarse  the coarse quad4 mesh (C quads); m, n  (C,) divisions of each coarse quad
    max_elements  the element limit :meth:`build` enforces (None: what fits in a quarter of
                  this machine's memory, :func:`autoquad.limits.default_max_elements`)
    request       how the counts were asked for, for messages (e.g. "size 0.002")
    """

    coarse: Mesh
    m: np.ndarray
    n: np.ndarray
    kind: str
    max_elements: int | None = None
    request: str = ""

    @property
    def size(self) -> tuple[int, int]:
        """(elements, nodes) of the mesh this plan builds, exactly, without building it."""
        return lattice_size(self.coarse, self.m, self.n, self.kind)

    def build(self, check: bool = True, *, max_elements: int | None = None) -> Mesh:
        """The mesh: every coarse quad divided m x n into elements of ``kind``, then checked.

        Refused with an ElementLimitError, before any of it is allocated, when it has more than
        ``max_elements`` elements (default: the plan's limit).
        """
        limit = _max_elements(self.max_elements if max_elements is None else max_elements)
        how = f"{self.coarse.n_cells:,} coarse quads" + (f", {self.request}" if self.request else "")
        try:
            result = lattice_mesh(self.coarse, self.m, self.n, self.kind, max_elements=limit, how=how, resolved=check)
            if check:
                check_mesh(result)
        except MemoryError:
            elements, nodes = self.size
            peak = mesh_bytes(elements, nodes, self.kind)[1]
            raise ElementLimitError(
                f"expected the memory to build and check {elements:,} {self.kind} elements and "
                f"{nodes:,} nodes (about {peak / 2**30:.3g} GiB), got a MemoryError: free memory or "
                f"lower max_elements", elements, nodes, peak,
            ) from None
        return result


def _max_elements(value):
    """``value`` as an element limit: None or a positive integer."""
    if value is None:
        return None
    if isinstance(value, numbers.Integral) and not isinstance(value, bool) and value > 0:
        return int(value)
    raise OptionError(f"max_elements: expected a positive integer or None, got {value!r}")


def _refuse_boundary(domain, spacing, max_elements) -> None:
    """ElementLimitError if cutting the boundary at the number ``spacing`` alone makes more than
    ``max_elements`` pieces, each the edge of an element. Every edge of length L gives at least
    L / spacing - 1/2 pieces, and splitting it where another ring touches loses at most one
    more: at least (boundary length) / spacing - (vertices)."""
    if spacing is None or callable(spacing):
        return  # a graded spacing is guarded where the front evaluates it
    if not np.isfinite(spacing):  # coarse_spacing found more elements than a float can count
        raise ElementLimitError(
            f"size: expected a mesh of at most {max_elements or default_max_elements():,} elements, "
            f"got a size asking for more than 1e308 (the domain's area over the size squared)"
        )
    polygon = domain.polygon
    vertices = int(shapely.get_num_coordinates(polygon))
    refuse_pieces(polygon.boundary.length / spacing - vertices, f"the front's spacing {spacing:.6g}", max_elements)


def plan(
    geometry,
    kind: str = "quad4",
    divisions=None,
    *,
    size=None,
    front: str = DEFAULT_FRONT,
    min_angle: float = 30.0,
    max_area: float | None = None,
    smooth: bool | None = None,
    crs=None,
    to_crs=None,
    layer: str | None = None,
    tolerance: float = TOLERANCE,
    repair: bool = False,
    simplify: float | None = None,
    regions: bool = False,
    snap: float | None = None,
    max_elements: int | None = None,
) -> Plan:
    """The coarse mesh and division counts :func:`mesh` uses (same arguments, no check).

    The plan's own size is not limited (see ``Plan.size``); a front that would cut the boundary
    into more than ``max_elements`` pieces is refused before it runs.
    """
    source = _source(
        geometry, regions, snap, crs=crs, to_crs=to_crs, layer=layer, tolerance=tolerance, repair=repair,
        simplify=simplify,
    )
    element(kind)
    max_elements = _max_elements(max_elements)
    if size is not None and divisions is not None:
        raise OptionError(f"expected divisions or size, not both; got divisions={divisions!r}, size={size!r}")
    if isinstance(source, Partition):
        domain = source.domain
        size = source.size(size) if divisions is None else size
    else:
        domain = source
        if size is None and divisions is None:
            size = domain.properties.get("size")
    check_size(domain.polygon, size, domain.crs)
    spacing = None if size is None or max_area is not None else coarse_spacing(domain, size)
    smooth = front == "pair" if smooth is None else bool(smooth)
    _refuse_boundary(domain, spacing, max_elements)
    coarse = coarse_mesh(source, front=front, min_angle=min_angle, max_area=max_area, spacing=spacing, smooth=smooth)
    if size is not None:
        m, n = chord_counts(coarse, size)
    else:
        divisions = 1 if divisions is None else divisions
        m, n = division_counts(divisions, coarse.n_cells)
        if not isinstance(divisions, numbers.Integral) and (m != n).any():
            coarse = align(coarse)
    request = f"size {size!r}" if size is not None else f"divisions {divisions!r}"
    return Plan(coarse, m, n, kind, max_elements, request)


def mesh(
    geometry,
    kind: str = "quad4",
    divisions=None,
    *,
    size=None,
    front: str = DEFAULT_FRONT,
    min_angle: float = 30.0,
    max_area: float | None = None,
    smooth: bool | None = None,
    check: bool = True,
    crs=None,
    to_crs=None,
    layer: str | None = None,
    tolerance: float = TOLERANCE,
    repair: bool = False,
    simplify: float | None = None,
    regions: bool = False,
    snap: float | None = None,
    max_elements: int | None = None,
) -> Mesh:
    """Mesh ``geometry`` with conforming, convex, counter-clockwise quadrilaterals of ``kind``.

    geometry   shapely (Multi)Polygon, WKT, GeoJSON (str or dict), a path to .wkt/.geojson/.json
               (or .gpkg/.shp/..., .dxf/.svg with the optional readers), or an (n, 2) array of vertices
    kind       quad4, quad8, quad9, quad12, quad16, quad17 or quad25
    divisions  N (every coarse quad N x N) or (m, n) where the coarse mesh allows it; default 1
    size       target element edge length instead of divisions: a number, or a callable of
               positions (P, 2) -> (P,) for a graded mesh; default the input's ``size`` property.
               Counts are chosen per chord of the coarse mesh, so the mesh stays conforming
    front      "pair" (the default: a lattice-seeded triangulation whose triangles are matched
               into near-square quads, then every quad into four) or "split" (the paper's
               decomposition: every triangle into three quads)
    min_angle  minimum triangle angle of the constrained triangulation, degrees
    max_area   maximum triangle area of the triangulation (finer coarse mesh)
    smooth     smooth the coarse mesh first (boundary nodes stay on their input edges); default
               on for "pair", off for "split" (whose meshes stay as the paper's method makes them)
    check      run :func:`autoquad.check` on the result (on by default)

    Input options (read, prepared by :mod:`autoquad.prepare` with an
    :class:`~autoquad.errors.AutoquadWarning` for each change, then projected):

    crs        CRS of the input's coordinates ("EPSG:4326", a pyproj.CRS, ...); default the one the
               input declares (a GeoJSON crs member, a vector file's CRS), else unknown (None)
    to_crs     project the polygon to this CRS before meshing ("EPSG:32632", a pyproj.CRS, or
               "utm" for the UTM zone of its centre; needs pyproj: pip install autoquad[geo]).
               The mesh keeps its CRS (``Mesh.crs``). A size in degrees, or larger than the
               domain, warns (``autoquad.crs.SizeWarning``)
    layer      the layer of a DXF drawing holding several (matched ignoring case)
    tolerance  vertices closer than tolerance x the part's extent to another vertex or to an edge
               are merged (default 1e-8, as Gmsh; 0: none); the boundary stays within it of the
               input's, so ``check(mesh, domain=input, tolerance=tolerance)`` passes
    repair     repair invalid input (bow-ties, self-touching rings, holes crossing shells, ...)
               with shapely.make_valid and mesh its polygonal part (default off: refused)
    simplify   simplify the outline to this distance, in the input's units (before to_crs;
               topology kept)
    max_elements  refuse (ElementLimitError, before allocating) a mesh of more elements; default
               what fits in a quarter of this machine's memory

    Regions (:mod:`autoquad.partition`):

    regions    mesh a collection of polygons (FeatureCollection, GeometryCollection, list of
               polygons, vector layer, .poly file) as the regions of one conforming mesh: shared
               borders meshed once, ``mesh.regions`` and ``region_names`` (feature id, else
               ``name`` property, else ``region-k``), interface tags ``"a|b"``; each region's
               ``size`` property is its element size (``size=`` for the others). The input
               options apply to every region (``to_crs="utm"``: the zone of their union's centre)
    snap       with ``regions``: join borders that nearly match, within this distance (input
               units; default tolerance x the extent of the smallest region); what moved is a
               ``SnapWarning`` and ``mesh.snapped``
    """
    return plan(
        geometry, kind, divisions, size=size, front=front, min_angle=min_angle, max_area=max_area, smooth=smooth,
        crs=crs, to_crs=to_crs, layer=layer, tolerance=tolerance, repair=repair, simplify=simplify,
        regions=regions, snap=snap, max_elements=max_elements,
    ).build(check)
