"""Validating polygons: every accepted input becomes a normalised :class:`Domain`.

    as_domain(obj)  ==  validate(*prepare(*read_geometry(obj)))          (plus the CRS, see below)

``read_geometry(obj) -> (geometry, properties)`` (from :mod:`autoquad.readers`, which documents
every accepted form: shapely, WKT, GeoJSON, ``__geo_interface__``, paths, vertex arrays, ring
lists, ...) only parses. A collection of several features is an InputError pointing to the batch
API. :func:`autoquad.prepare.prepare` merges near-duplicate vertices (``tolerance``) and, on
request, repairs (``repair``) and simplifies (``simplify``); ``Domain.changes`` says what it did.

``validate(geometry, properties) -> Domain`` checks and normalises:

- shells counter-clockwise, holes clockwise (a reversed ring keeps its first vertex); the repeated
  closing vertex and consecutive duplicate vertices removed; collinear vertices kept (they are boundary nodes the user gave); z (and m)
  dropped, with a warning when z varies; empty holes and empty parts dropped; subnormal
  coordinates (below 2.2e-308 in magnitude, rounding noise around 0) set to 0, since Triangle's
  exact predicates lose their exactness on them and it may crash;
- refused, each with its error from :mod:`autoquad.errors` saying what was expected, what was
  found and where (ring r = r-th ring in ring order, vertices and edges numbered from 0 as given):

  NonFiniteError         a NaN or infinite coordinate (refused while reading coordinate lists, WKT
                         and JSON already), or one beyond +-MAX_COORDINATE = 1e75
  TooFewVerticesError    a ring with fewer than 3 distinct vertices
  ZeroAreaError          a ring whose vertices lie on one line: the area of their convex hull is
                         at most REL_TOL * L**2 (L = longest side of the ring's bounding box);
                         a ring less than MIN_EXTENT = 1e-75 across
  SelfIntersectionError  a ring crossing or touching itself; parts that overlap or share a
                         boundary segment (parts meeting at isolated points are fine)
  HoleError              a hole outside its shell or crossing it, overlapping or containing
                         another hole of its part, touching the shell or another hole along a
                         line, or holes that touch the shell or each other so that they cut the
                         interior apart (GEOS: "Interior is disconnected"). A hole may touch its
                         shell or another hole at isolated points when the polygon stays
                         GEOS-valid: the domain pinches there (one mesh node, see front.py)
  SliverError            a vertex closer than REL_TOL * L to another vertex or to an edge it is
                         not on (L = longest bounding-box side of its part, or its largest
                         coordinate when that is larger: rounding grows with it) without touching it,
                         or two parts closer than that without touching: near-duplicate vertices
                         and slivers thinner than rounding, which the triangulator downstream
                         cannot resolve. Exact touches (GEOS's exact predicates say the vertex is
                         on the other vertex or edge) are not slivers. Also a corner whose
                         interior angle is under MIN_CORNER = 1e-9 rad (its elements would have
                         that angle, below what the check tells from non-convex)
  GeometryTypeError      not a Polygon / MultiPolygon;  EmptyGeometryError  nothing left
  ParseError             malformed WKT / JSON / coordinates (with line and column, or JSON path;
                         raised while reading)

  with REL_TOL = 1e-12: well above float64 rounding (2.2e-16), well below any drawn detail. The
  size limits keep fourth powers of coordinate differences (Triangle's in-circle test) in range.

Names (for boundary tags): ``ring_names`` defaults to "outer" for each shell and "hole-0", "hole-1",
... for the holes numbered over all parts. ``properties["ring_names"]`` (one per non-empty ring) and
``properties["edge_names"]`` (per ring: None or one name per edge as given; edge s joins vertex s
and s+1) override; edge names follow the normalisation, so ``Domain.edge_names[r][s]`` names the
edge from vertex s to s+1 of ``Domain.rings()[r]``. Names of zero-length edges are dropped.

Coordinates: ``Domain.crs`` is the CRS the input declares (see :mod:`autoquad.crs`), or ``crs=``
given to :func:`as_domain`; ``to_crs=`` projects the polygon (pyproj) after reading and before
validating, so the checks see the coordinates the mesh will have.
"""

from __future__ import annotations

import re
import warnings
from dataclasses import dataclass, field, replace

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon
from shapely.geometry.base import BaseGeometry

from .crs import normalise, project
from .errors import (
    EmptyGeometryError,
    GeometryTypeError,
    HoleError,
    InputError,
    NonFiniteError,
    OptionError,
    SelfIntersectionError,
    SliverError,
    TooFewVerticesError,
    ZeroAreaError,
)
from .messages import pt as _pt
from .messages import short as _short
from .near import near_segments
from .prepare import TOLERANCE, Prepared, prepare
from .readers import Feature, read_feature, read_geometry

__all__ = ["Domain", "as_domain", "read_geometry", "validate", "REL_TOL", "MIN_CORNER", "MAX_COORDINATE", "MIN_EXTENT"]

REL_TOL = 1e-12
MIN_CORNER = 1e-9  # radians; autoquad.check's default convexity tolerance (rtol) on a corner's sine
MAX_COORDINATE = 1e75
MIN_EXTENT = 1e-75


@dataclass(frozen=True)
class Domain:
    """A validated polygonal domain.

    polygon     shapely MultiPolygon: shells counter-clockwise, holes clockwise, no repeated
                closing or consecutive duplicate vertices (collinear vertices kept)
    ring_names  one name per ring, part by part: part 0's shell, its holes, part 1's shell, ...
    edge_names  per ring, a tuple naming each of its edges, or None (optional, may be empty)
    properties  the input's properties (GeoJSON Feature properties), else {}
    crs         the CRS of the coordinates ("EPSG:32632", WKT, ...) or None where unknown
    changes     what preparing the input changed (:class:`autoquad.prepare.Change`: merge,
                repair, simplify), else ()
    """

    polygon: MultiPolygon
    ring_names: tuple[str, ...]
    edge_names: tuple = ()
    properties: dict = field(default_factory=dict)
    crs: str | None = None
    changes: tuple = ()

    def rings(self) -> list[tuple[int, np.ndarray]]:
        """(part index, (n, 2) vertices without the closing repeat) for every ring, in ring order."""
        out = []
        for part, poly in enumerate(self.polygon.geoms):
            for ring in [poly.exterior, *poly.interiors]:
                out.append((part, np.asarray(ring.coords)[:-1, :2]))
        return out


# --------------------------------------------------------------------------------------------
# public API


def as_domain(
    obj,
    *,
    properties: dict | None = None,
    check: bool = True,
    crs=None,
    to_crs=None,
    layer: str | None = None,
    tolerance: float = TOLERANCE,
    repair: bool = False,
    simplify: float | None = None,
) -> Domain:
    """A normalised Domain from any accepted input (see :mod:`autoquad.readers`).

    ``properties`` update those read from the input (e.g. ``{"ring_names": [...]}`` for WKT).
    ``tolerance``, ``repair``, ``simplify``: how the input is prepared (:mod:`autoquad.prepare`,
    before projecting to ``to_crs``): near-duplicates closer than ``tolerance`` x the part's
    extent merged; invalid input repaired with shapely.make_valid; the outline simplified to
    ``simplify``, in the input's units.
    ``check=False`` skips preparing and the validity checks (only for input known to be valid).
    ``crs`` the CRS of the input's coordinates (default: the one the input declares, else None);
    ``to_crs`` project to this CRS first ("EPSG:32632", a pyproj.CRS, or "utm"; needs pyproj).
    ``layer`` the drawing layer to read (DXF), see :func:`autoquad.readers.read_feature`.
    A Domain, or a Feature holding one (as mesh_many makes), is returned as it is, with its CRS
    replaced by ``crs`` and projected to ``to_crs`` if given.
    """
    if isinstance(obj, Feature) and isinstance(obj.geometry, Domain):
        obj = obj.geometry
    if isinstance(obj, Domain):
        return _reprojected(obj, crs, to_crs)
    feature = read_feature(obj, layer=layer)
    geom, source = feature.geometry, normalise(crs) if crs is not None else feature.crs
    props = {**feature.properties, **(properties or {})}
    if check:
        prepared = prepare(geom, props, tolerance=tolerance, repair=repair, simplify=simplify)
    else:
        prepared = Prepared(geom, props)
    geom, target = prepared.geometry, source
    if to_crs is not None:
        geom, target = project(geom, source, to_crs)
    try:
        domain = _validate_projected(geom, prepared.properties, source, target, check)
    except InputError as exc:
        raise prepared.explain(exc)
    return replace(domain, crs=target, changes=prepared.changes)


def _validate_projected(geom, props: dict, source, target, check: bool = True) -> Domain:
    """validate(geom, props) for a polygon projected from ``source`` to ``target``; an error says so
    (a polygon valid in one CRS may not be in another, e.g. parts meeting across the antimeridian)."""
    try:
        return validate(geom, props) if check else _build(geom, props, check=False)
    except InputError as exc:
        if source != target:
            exc.args = (f"{exc.args[0]} (after projecting from {source} to {target})", *exc.args[1:])
        raise


def _reprojected(domain: Domain, crs, to_crs) -> Domain:
    """``domain`` with CRS ``crs`` (default its own), projected to ``to_crs`` and validated again."""
    source = normalise(crs) if crs is not None else domain.crs
    if to_crs is None:
        return domain if source == domain.crs else replace(domain, crs=source)
    geom, target = project(domain.polygon, source, to_crs)
    if geom is domain.polygon:
        return replace(domain, crs=target)
    names: dict = {"ring_names": list(domain.ring_names)}
    if domain.edge_names:
        names["edge_names"] = [None if e is None else list(e) for e in domain.edge_names]
    return replace(_validate_projected(geom, {**domain.properties, **names}, source, target), crs=target,
                   changes=domain.changes)


def validate(geom: BaseGeometry, properties: dict | None = None) -> Domain:
    """Check ``geom`` and normalise it into a Domain; raise the specific InputError if it is bad."""
    return _build(geom, dict(properties or {}), check=True)


# --------------------------------------------------------------------------------------------
# validation and normalisation


@dataclass
class _Ring:
    """One ring during validation. ``xy`` (k, 2) its current vertices; ``vertex_src`` / ``edge_src``
    (k,) the index of each vertex / edge in the ring as given (``n_given`` edges)."""

    index: int
    part: int
    hole: bool
    xy: np.ndarray
    n_given: int
    vertex_src: np.ndarray
    edge_src: np.ndarray
    name: str = ""

    @property
    def label(self) -> str:
        return f"ring {self.index} {self.name!r} ({'hole' if self.hole else 'shell'} of part {self.part})"

    def edge(self, k: int, word: str = "edge ") -> str:
        """Edge k of ``xy`` in the user's numbering, e.g. 'edge 3 (vertex 3 -> 4)'."""
        s = int(self.edge_src[k])
        return f"{word}{s} (vertex {s} -> {(s + 1) % self.n_given})"


def _extent(xy: np.ndarray) -> float:
    return float(np.max(xy.max(0) - xy.min(0)))


def _scale(xy: np.ndarray) -> float:
    """The length slivers are measured against: the extent, or the largest coordinate when that
    is larger (rounding grows with the coordinates: a part far smaller than its distance from the
    origin has fewer digits to resolve it)."""
    return max(_extent(xy), float(np.abs(xy).max()))


def _parts(geom: BaseGeometry) -> list[Polygon]:
    if isinstance(geom, Polygon):
        return [] if geom.is_empty else [geom]
    if isinstance(geom, MultiPolygon):
        return [p for p in geom.geoms if not p.is_empty]
    hint = ""
    if geom.geom_type == "LinearRing":
        hint = "; wrap a closed ring in shapely.Polygon(ring)"
    elif geom.geom_type == "GeometryCollection":
        hint = "; take the polygons out of the collection"
    raise GeometryTypeError(f"expected a Polygon or MultiPolygon, got a {geom.geom_type}{hint}")


def _extract_rings(parts: list[Polygon]) -> list[_Ring]:
    rings = []
    for p, poly in enumerate(parts):
        for hole, ring in [(False, poly.exterior)] + [(True, r) for r in poly.interiors if not r.is_empty]:
            coords = shapely.get_coordinates(ring, include_z=shapely.has_z(ring))[:-1]
            if coords.shape[1] == 3 and np.ptp(coords[:, 2]) > 0:
                warnings.warn(
                    f"ring {len(rings)} has varying z ({coords[:, 2].min():g} to {coords[:, 2].max():g}); "
                    f"z dropped, the polygon is meshed in its x-y projection",
                    UserWarning,
                    stacklevel=4,
                )
            n = len(coords)
            xy = coords[:, :2].copy()
            xy[np.abs(xy) < np.finfo(float).tiny] = 0.0
            rings.append(_Ring(len(rings), p, hole, xy, n, np.arange(n), np.arange(n)))
    return rings


def _build(geom: BaseGeometry, properties: dict, check: bool) -> Domain:
    if not isinstance(geom, BaseGeometry):
        raise GeometryTypeError(f"expected a shapely Polygon or MultiPolygon, got {type(geom).__name__}")
    parts = _parts(geom)
    if not parts:
        raise EmptyGeometryError(f"expected a polygon with at least one ring, got an empty {geom.geom_type}")
    rings = _extract_rings(parts)
    _name_rings(rings, properties.get("ring_names"))
    for ring in rings:
        if check:
            _check_coordinates(ring)
        _drop_duplicates(ring)
        if check:
            _check_ring_shape(ring)
    if check:
        _check_simple(rings)
    for ring in rings:
        _orient(ring)
    edge_names = _edge_names(rings, properties.get("edge_names"))
    by_part = [[] for _ in parts]
    for ring in rings:
        by_part[ring.part].append(ring)
    polys = [Polygon(mine[0].xy, [r.xy for r in mine[1:]]) for mine in by_part]
    if check:
        for poly, mine in zip(polys, by_part):
            _check_holes(poly, mine)
        _check_parts(polys)
        _check_clearance(polys, by_part)
        for ring in rings:
            _check_corners(ring)
    return Domain(MultiPolygon(polys), tuple(r.name for r in rings), edge_names, properties)


def _name_rings(rings: list[_Ring], names) -> None:
    if names is None:
        holes = 0
        for ring in rings:
            ring.name = f"hole-{holes}" if ring.hole else "outer"
            holes += ring.hole
        return
    if not isinstance(names, (list, tuple)) or len(names) != len(rings):
        got = f"{len(names)} names" if isinstance(names, (list, tuple)) else _short(names)
        raise OptionError(f"properties.ring_names: expected a list of {len(rings)} names (one per ring), got {got}")
    for ring, name in zip(rings, names):
        if not isinstance(name, str):
            raise OptionError(f"properties.ring_names[{ring.index}]: expected a string, got {_short(name)}")
        ring.name = name


def _edge_names(rings: list[_Ring], names) -> tuple:
    """Per ring, the given edge names in normalised edge order (or None); () if none given."""
    if names is None:
        return ()
    if not isinstance(names, (list, tuple)) or len(names) != len(rings):
        got = f"{len(names)} entries" if isinstance(names, (list, tuple)) else _short(names)
        raise OptionError(
            f"properties.edge_names: expected a list of {len(rings)} entries (one per ring: a list "
            f"of edge names or null), got {got}"
        )
    out = []
    for ring, given in zip(rings, names):
        where = f"properties.edge_names[{ring.index}] ({ring.label})"
        if given is None:
            out.append(None)
            continue
        if not isinstance(given, (list, tuple)) or len(given) != ring.n_given:
            got = f"{len(given)} names" if isinstance(given, (list, tuple)) else _short(given)
            raise OptionError(f"{where}: expected {ring.n_given} names, one per edge as given, got {got}")
        bad = [i for i, s in enumerate(given) if not isinstance(s, str)]
        if bad:
            raise OptionError(f"{where}[{bad[0]}]: expected a string, got {_short(given[bad[0]])}")
        out.append(tuple(given[s] for s in ring.edge_src))
    return tuple(out)


def _check_coordinates(ring: _Ring) -> None:
    bad = ~np.isfinite(ring.xy).all(1)
    kind = "finite coordinates"
    if not bad.any():
        bad = (np.abs(ring.xy) > MAX_COORDINATE).any(1)
        kind = f"coordinates within +-{MAX_COORDINATE:g}"
    if bad.any():
        v = int(np.flatnonzero(bad)[0])
        raise NonFiniteError(
            f"{ring.label}, vertex {v}: expected {kind}, got {_pt(ring.xy[v])} "
            f"({int(bad.sum())} of the ring's {len(bad)} vertices are so)"
        )


def _drop_duplicates(ring: _Ring) -> None:
    """Remove consecutive duplicate vertices (cyclically); edge s survives iff it has length > 0."""
    keep = (ring.xy != np.roll(ring.xy, -1, axis=0)).any(1)
    if keep.any():
        ring.xy, ring.vertex_src, ring.edge_src = ring.xy[keep], ring.vertex_src[keep], ring.edge_src[keep]
    else:
        ring.xy, ring.vertex_src, ring.edge_src = ring.xy[:1], ring.vertex_src[:1], ring.edge_src[:0]


def _check_ring_shape(ring: _Ring) -> None:
    xy = ring.xy
    other = xy[(xy != xy[0]).any(axis=1)]  # vertices unlike the first; a third distinct one among them?
    if not len(other) or not (other != other[0]).any():
        distinct = np.unique(xy, axis=0)
        shown = ", ".join(_pt(p) for p in distinct)
        raise TooFewVerticesError(
            f"{ring.label}: expected at least 3 distinct vertices, got {len(distinct)}: {shown}"
        )
    size = _extent(xy)
    if size < MIN_EXTENT:
        raise ZeroAreaError(
            f"{ring.label}: expected a ring at least {MIN_EXTENT:g} across, got one {size:.3g} across; "
            f"scale the coordinates"
        )
    # the convex hull's area is at least |signed area| / (n / 2), n / 2 bounding the winding number
    if abs(_signed_area(xy)) > 0.5 * len(xy) * REL_TOL * size**2:
        return
    hull = shapely.convex_hull(shapely.multipoints(xy)).area
    if hull <= REL_TOL * size**2:
        distinct = np.unique(xy, axis=0)
        raise ZeroAreaError(
            f"{ring.label}: expected a ring enclosing an area, got {len(ring.xy)} vertices on one line "
            f"from {_pt(distinct[0])} to {_pt(distinct[-1])} (convex hull area {hull:.3g})"
        )


def _check_simple(rings: list[_Ring]) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        reasons = shapely.is_valid_reason([Polygon(r.xy) for r in rings])
    for ring, reason in zip(rings, reasons):
        if reason == "Valid Geometry":
            continue
        point = _reason_point(reason, ring.xy[0])
        verb = "touches" if reason.startswith("Ring Self") else "crosses"
        raise SelfIntersectionError(
            f"{ring.label}: expected a simple ring, got one that {verb} itself at {_pt(point)}, "
            f"on {_features_at(ring, np.array(point))}",
            point,
        )


def _reason_point(reason: str, default) -> tuple[float, float]:
    """The (x, y) in a GEOS validity reason such as 'Self-intersection[3 4]', else ``default``."""
    m = re.search(r"\[([^ \]]+) ([^ \]]+)", reason)
    return (float(m.group(1)), float(m.group(2))) if m else tuple(default)


def _features_at(ring: _Ring, point: np.ndarray) -> str:
    """The vertices and edges of ``ring`` through ``point``, in the user's numbering."""
    xy = ring.xy
    tol = 1e-9 * max(_extent(xy), 1e-300)
    a, b = xy, np.roll(xy, -1, axis=0)
    d = b - a
    t = np.clip(((point - a) * d).sum(1) / np.maximum((d * d).sum(1), 1e-300), 0, 1)
    edge_dist = np.hypot(*(a + t[:, None] * d - point).T)
    vertex_near = np.hypot(*(xy - point).T) <= tol
    edge_near = (edge_dist <= tol) & ~vertex_near & ~np.roll(vertex_near, -1)
    if not vertex_near.any() and not edge_near.any():
        edge_near[np.argsort(edge_dist)[:2]] = True
    vertices = [str(int(ring.vertex_src[k])) for k in np.flatnonzero(vertex_near)]
    edges = [ring.edge(k, word="") for k in np.flatnonzero(edge_near)]
    items = [f"vert{'ices' if len(vertices) > 1 else 'ex'} {' and '.join(vertices)}"] if vertices else []
    items += [f"edge{'s' if len(edges) > 1 else ''} {' and '.join(edges)}"] if edges else []
    return " and ".join(items)


def _signed_area(xy: np.ndarray) -> float:
    rel = xy - xy[0]
    return 0.5 * float(np.sum(rel[:, 0] * np.roll(rel[:, 1], -1) - np.roll(rel[:, 0], -1) * rel[:, 1]))


def _orient(ring: _Ring) -> None:
    """Shells counter-clockwise, holes clockwise; a reversed ring keeps its first vertex."""
    if len(ring.xy) < 3 or (_signed_area(ring.xy) > 0) != ring.hole:
        return
    k = len(ring.xy)
    vertex = (-np.arange(k)) % k
    edge = (-np.arange(k) - 1) % k
    ring.xy, ring.vertex_src, ring.edge_src = ring.xy[vertex], ring.vertex_src[vertex], ring.edge_src[edge]


def _check_corners(ring: _Ring) -> None:
    """SliverError for the sharpest corner with an interior angle under MIN_CORNER (the elements
    there have that angle, which the check cannot tell from a non-convex corner). ``ring`` is
    oriented: the domain is on its left."""
    xy = ring.xy
    out, back = np.roll(xy, -1, axis=0) - xy, np.roll(xy, 1, axis=0) - xy  # to the next, previous vertex
    cross = out[:, 0] * back[:, 1] - out[:, 1] * back[:, 0]  # |out| |back| sin(interior angle)
    lengths = np.hypot(*out.T) * np.hypot(*back.T)
    sharp = np.flatnonzero(((out * back).sum(axis=1) > 0) & (cross >= 0) & (cross < MIN_CORNER * lengths))
    if not len(sharp):
        return
    k = int(sharp[np.argmin(cross[sharp] / lengths[sharp])])
    angle = float(np.arctan2(cross[k], float((out[k] * back[k]).sum())))
    raise SliverError(
        f"{ring.label}: expected corners of at least {MIN_CORNER:g} rad (no mesh of a sharper one "
        f"passes the check: its elements have that angle), got {angle:.3g} rad at vertex "
        f"{int(ring.vertex_src[k])} {_pt(xy[k])}: a needle or spike; a larger tolerance= merges it",
        tuple(xy[k]),
    )


def _contact(a: BaseGeometry, b: BaseGeometry) -> str:
    """Where the boundaries of a and b meet, in words."""
    touch = shapely.intersection(a.boundary, b.boundary)
    if touch.is_empty:
        return ""
    if touch.geom_type in ("Point", "MultiPoint"):
        pts = shapely.get_coordinates(touch)
        more = f" and {len(pts) - 1} more points" if len(pts) > 1 else ""
        return f"at {_pt(pts[0])}{more}"
    pts = shapely.get_coordinates(touch)
    return f"along a boundary line from {_pt(pts[0])} to {_pt(pts[-1])}"


def _point_of(a: BaseGeometry, b: BaseGeometry) -> tuple[float, float] | None:
    touch = shapely.intersection(a.boundary, b.boundary)
    if touch.is_empty:
        touch = shapely.intersection(a, b)
    return None if touch.is_empty else tuple(shapely.get_coordinates(touch)[0])


def _check_holes(poly: Polygon, rings: list[_Ring]) -> None:
    """Every hole inside its shell, holes pairwise without overlap; a hole may touch the shell or
    another hole at isolated points only, and only where the interior stays connected."""
    shell, holes = rings[0], rings[1:]
    if not holes:
        return
    outer = Polygon(poly.exterior)
    hole_polys = np.array([Polygon(r.xy) for r in holes])
    for ring, hp, rel in zip(holes, hole_polys, shapely.relate(hole_polys, outer)):
        if rel[0] == "F":
            where = _contact(hp, outer)
            raise HoleError(
                f"{ring.label}: expected a hole inside its shell ({shell.label}), got one lying "
                f"outside it" + (f", touching it {where}" if where else "")
            )
        if rel[2] != "F":
            where = _contact(hp, outer) or "everywhere: the hole encloses the shell"
            raise HoleError(
                f"{ring.label}: expected a hole inside its shell ({shell.label}), got one crossing "
                f"the shell {where}"
            )
        if rel[4] == "1":
            raise HoleError(
                f"{ring.label}: expected a hole inside its shell ({shell.label}) touching it at "
                f"isolated points at most, got one touching the shell {_contact(hp, outer)}; "
                f"cut the shell along it"
            )
    i, j = shapely.STRtree(hole_polys).query(hole_polys, predicate="intersects")
    for a, b in sorted((a, b) for a, b in zip(i.tolist(), j.tolist()) if a < b):
        ha, hb, rel = hole_polys[a], hole_polys[b], shapely.relate(hole_polys[a], hole_polys[b])
        if rel[0] != "F":
            inside = " (one lies inside the other)" if ha.contains(hb) or hb.contains(ha) else ""
            got = f"overlapping{inside}" + (f", boundaries meeting {_contact(ha, hb)}" if _contact(ha, hb) else "")
        elif rel[4] == "1":
            got = f"touching {_contact(ha, hb)}; merge them into one hole"
        else:
            continue
        raise HoleError(
            f"{holes[a].label} and {holes[b].label}: expected holes without overlap, meeting at "
            f"isolated points at most, got them {got}"
        )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        reason = shapely.is_valid_reason(poly)
    if reason != "Valid Geometry":
        point = _reason_point(reason, shell.xy[0])
        raise HoleError(
            f"part {shell.part}: expected holes touching the shell or each other at points that "
            f"leave the interior connected, got holes cutting it apart near {_pt(point)} "
            f"(GEOS: {reason.split('[')[0]})"
        )


def _check_parts(polys: list[Polygon]) -> None:
    """Parts may meet at isolated points only: no overlap, no shared boundary segment."""
    if len(polys) < 2:
        return
    arr = np.array(polys)
    i, j = shapely.STRtree(arr).query(arr, predicate="intersects")
    for a, b in sorted((a, b) for a, b in zip(i.tolist(), j.tolist()) if a < b):
        rel = shapely.relate(arr[a], arr[b])
        if rel[0] != "F":
            nested = arr[a].covers(arr[b]) or arr[b].covers(arr[a])
            got = "overlapping" + (" (one inside the other)" if nested else "")
        elif rel[4] == "1":
            got = f"sharing a boundary segment {_contact(arr[a], arr[b])}; merge them into one polygon"
        else:
            continue
        raise SelfIntersectionError(
            f"parts {a} and {b}: expected parts meeting at isolated points at most, got them {got}",
            _point_of(arr[a], arr[b]),
        )


def _check_clearance(polys: list[Polygon], by_part: list[list[_Ring]]) -> None:
    """No vertex within REL_TOL * L of another vertex or of an edge it is not on, per part, unless
    it touches it exactly; no two parts closer than that unless they touch."""
    arr = np.array(polys)
    sizes = np.array([_scale(shapely.get_coordinates(p)) for p in polys])
    for p, rings in enumerate(by_part):
        _check_near_misses(p, rings, REL_TOL * sizes[p])
    if len(polys) > 1:
        tol = REL_TOL * float(sizes.max())
        i, j = shapely.STRtree(arr).query(arr, predicate="dwithin", distance=tol)
        near = [(a, b) for a, b in zip(i.tolist(), j.tolist()) if a < b and not arr[a].intersects(arr[b])]
        if near:
            a, b = sorted(near)[0]
            pa, pb = shapely.get_coordinates(shapely.shortest_line(arr[a], arr[b]))
            raise SliverError(
                f"parts {a} and {b}: expected parts that touch or stay at least {tol:.3g} apart, got "
                f"them {shapely.distance(arr[a], arr[b]):.3g} apart near {_pt(pa)}",
                tuple(pa),
            )


def _check_near_misses(p: int, rings: list[_Ring], tol: float) -> None:
    """SliverError for the closest vertex within ``tol`` of an edge (V vertices, E edges of part
    ``p``) that is not its own and that it does not touch exactly (GEOS's exact point-on-segment
    test); an edge shorter than ``tol`` counts as its end vertex near its start vertex."""
    xy = np.concatenate([r.xy for r in rings])
    ring_of = np.repeat(np.arange(len(rings)), [len(r.xy) for r in rings])
    local = np.concatenate([np.arange(len(r.xy)) for r in rings])
    after = np.concatenate([np.roll(np.arange(len(r.xy)), -1) for r in rings]) + np.repeat(
        np.cumsum([0] + [len(r.xy) for r in rings[:-1]]), [len(r.xy) for r in rings]
    )
    vertex, edge = near_segments(xy, xy, xy[after], tol)
    own = (vertex == edge) | (vertex == after[edge])
    vertex, edge = vertex[~own], edge[~own]
    short = np.flatnonzero(np.hypot(*(xy[after] - xy).T) < tol)
    if not len(vertex) and not len(short):
        return
    points = shapely.points(xy[vertex])
    edges = shapely.linestrings(np.stack([xy[edge], xy[after[edge]]], axis=1))
    miss = ~shapely.intersects(points, edges)
    vertex, edge = vertex[miss], edge[miss]
    dist = shapely.distance(points[miss], edges[miss])
    vertex, edge = np.r_[vertex, after[short]], np.r_[edge, short]
    dist = np.r_[dist, np.hypot(*(xy[after[short]] - xy[short]).T)]
    if not len(dist):
        return
    k = int(np.argmin(dist))
    v, e = int(vertex[k]), int(edge[k])
    ring, at = rings[ring_of[v]], xy[v]
    ends = [e] if v == after[e] else [e, int(after[e])]
    end = min(ends, key=lambda u: float(np.hypot(*(xy[u] - at))))
    if np.hypot(*(xy[end] - at)) < tol:
        other = f"vertex {int(rings[ring_of[end]].vertex_src[local[end]])} of {rings[ring_of[end]].label}"
    else:
        other = f"{rings[ring_of[e]].edge(local[e])} of {rings[ring_of[e]].label}"
    raise SliverError(
        f"part {p}: expected vertices at least {REL_TOL:g} x the part's scale ({tol:.3g}; its extent, or its "
        f"largest coordinate if larger) from "
        f"other vertices and edges unless they touch them, got vertex {int(ring.vertex_src[local[v]])} "
        f"of {ring.label} at {_pt(at)} only {dist[k]:.3g} from {other} "
        f"(a sliver or near-duplicate vertex the triangulator cannot resolve)",
        tuple(at),
    )
