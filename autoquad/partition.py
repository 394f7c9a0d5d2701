r"""Polygon collections meshed as the regions of one conforming mesh.

    as_partition(collection, snap=None) -> Partition      read, validate, snap, one PSLG
    FRONTS[front](partition, ...) -> Mesh                 the coarse quads, with regions and interfaces

Reading: every member of the collection is a region (:func:`autoquad.readers.read_collection`:
the features of a FeatureCollection or vector layer, the members of a GeometryCollection or a
list, the regions of a ``.poly`` file). A region is named by its feature id, else its ``name``
property, else ``region-k`` (k its position); names must be distinct and hold no ``|``. Each
region is prepared and validated alone (:func:`autoquad.geometry.as_domain` with the input
options: near-duplicates merged, ``repair``, ``crs``; errors name the region), then all are
projected to one ``to_crs``. Its ``size`` property, if any, is its element size
(:meth:`Partition.size`); ring and edge names of a region are not used (the outer tags are the
rings of the union, ``outer``, ``hole-0``, ...).

Borders are made to match (:mod:`autoquad.snap`): vertices of different regions closer than the
join distance merge, and a vertex closer than it to another region's edge is inserted into that
edge (a T-junction becomes a node of both sides). The join distance is the smallest merge
distance of the regions (``tolerance`` x a region's extent, as each region's own near-duplicates
are merged: no detail a region keeps is joined away), or ``snap`` (input units) where larger. Regions changed by it are validated again;
what moved is ``Partition.snapped`` and a :class:`~autoquad.errors.SnapWarning`. Regions whose
interiors still overlap are refused (:class:`~autoquad.errors.OverlapError`, with the place and
size), and so is a union that validation refuses (a sliver gap between regions asks for
``snap``).

The PSLG (planar straight line graph) is one for all regions: the distinct vertices, and every
ring edge once, keyed by its two vertex ids. An edge one region runs is a boundary segment: it
lies on a ring of the union (the mesh's domain), whose ring and edge it carries, as the front's
boundary segments do. An edge two regions run in opposite directions is an interface segment,
carrying ring -1 and its interface id::

    +-------+-------+      segments of two squares: the middle one is run upwards by a, downwards
    |   a   |   b   |      by b: one interface segment (left a, right b); the other six are
    +-------+-------+      boundary segments on the union's ring "outer"

:func:`triangulate` gives Triangle this PSLG one part of the union at a time, with one region
point (Triangle's regional attribute) per part of every region and a hole point per hole of the
union, so every triangle knows its region. The fronts are those of :mod:`autoquad.front`:
``split`` (every triangle into three quads) and ``pair`` (a lattice-seeded triangulation, the
lattice kept clear of the borders; triangles of one region matched into quads, every quad into
four); every coarse edge on a border is an interface edge carrying its segment, so smoothing
slides border nodes along their border only.
"""

from __future__ import annotations

import copy
import numbers
import warnings
from dataclasses import dataclass, replace

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon

from .crs import project
from .errors import EmptyGeometryError, InputError, OptionError, OverlapError, SnapWarning
from .front import MARKER_OFFSET, _check_pslg, _subdivide, lattice_seeds, run_triangle
from .geometry import MAX_COORDINATE, REL_TOL, Domain, as_domain, validate
from .mesh import Mesh
from .messages import caller_level, pt
from .prepare import TOLERANCE, merge_distance
from .pairing import match_triangles
from .readers import Feature, read_collection, read_feature
from .sizing import size_at, size_function
from .snap import Snapped, snap_rings

__all__ = ["FRONTS", "Partition", "SnapWarning", "as_partition", "pair", "region_names", "split", "triangulate"]

CLEARANCE = 0.7
"""Lattice seeds closer than this many pitches to a border are dropped (as lattice_seeds does at the boundary)."""


@dataclass(frozen=True, eq=False)
class Partition:
    """Regions that tile a domain, and the one PSLG a front meshes them from.

    domain        the union of the regions, validated (rings ``outer``, ``hole-0``, ...)
    regions       each region's Domain after snapping; region_names  their names
    vertices      (V, 2) the PSLG's distinct vertices
    segments      (S, 2) vertex ids, the region sides[:, 0] on the left
    sides         (S, 2) region on the left and on the right (-1: outside, a boundary segment)
    ring, edge    (S,)   a boundary segment's ring and ring edge in ``domain``; -1 and the
                         interface id (0..I-1) for an interface segment
    part          (S,)   the part of ``domain`` each segment lies in
    points        (P, 2) a point inside every part of every region; point_region, point_part (P,)
    snapped       what snapping moved (:class:`autoquad.snap.Snapped`)
    """

    domain: Domain
    regions: tuple
    region_names: tuple
    vertices: np.ndarray
    segments: np.ndarray
    sides: np.ndarray
    ring: np.ndarray
    edge: np.ndarray
    part: np.ndarray
    points: np.ndarray
    point_region: np.ndarray
    point_part: np.ndarray
    snapped: Snapped

    @property
    def length(self) -> float:
        """Total length of the segments (the union's boundary and every border once)."""
        ends = self.vertices[self.segments]
        return float(np.linalg.norm(ends[:, 1] - ends[:, 0], axis=1).sum())

    def size(self, default=None):
        """The element size: each region's ``size`` property where it has one, else ``default``.

        ``default``: None, a number or a callable of positions. Returns ``default`` when no region
        has a size; else a callable (P, 2) -> (P,) giving at each position the smallest size of
        the regions there (regions without a size take ``default``, or the largest size given).
        """
        own = [d.properties.get("size") for d in self.regions]
        if all(s is None for s in own):
            return default
        sizes = []
        for name, value in zip(self.region_names, own):
            try:
                sizes.append(None if value is None else size_function(value))
            except OptionError as exc:
                raise _reworded(exc, f"region {name!r}, property size") from None
        if default is None:
            numbers_given = [float(v) for v in own if isinstance(v, numbers.Real) and v is not None]
            if not numbers_given and any(s is None for s in sizes):
                missing = [n for n, s in zip(self.region_names, sizes) if s is None]
                raise OptionError(
                    f"size: expected a size for every region (property size, or size= for the others), "
                    f"got none for {missing[:5]}" + (f" and {len(missing) - 5} more" if len(missing) > 5 else "")
                )
            default = max(numbers_given) if numbers_given else None
        fallback = size_function(default) if default is not None else None
        return _RegionSize([d.polygon for d in self.regions], [s or fallback for s in sizes])


class _RegionSize:
    """Size at positions: the smallest size of the regions containing (or touching) each one;
    positions outside every region take the nearest region's."""

    def __init__(self, polygons, sizes):
        self.tree = shapely.STRtree(polygons)
        self.sizes = sizes

    def __call__(self, xy: np.ndarray) -> np.ndarray:
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        points = shapely.points(xy)
        point, region = self.tree.query(points, predicate="intersects")
        lost = np.setdiff1d(np.arange(len(xy)), point)
        if len(lost):
            near = self.tree.query_nearest(points[lost], all_matches=False)
            point, region = np.r_[point, lost[near[0]]], np.r_[region, near[1]]
        out = np.full(len(xy), np.inf)
        for r in np.unique(region):
            mine = point[region == r]
            np.minimum.at(out, mine, size_at(self.sizes[r], xy[mine]))
        return out


def region_names(features: list[Feature]) -> tuple[str, ...]:
    """Each feature's region name: its id, else its ``name`` property, else ``region-k``."""
    names = []
    for k, feature in enumerate(features):
        name = feature.id if feature.id is not None else feature.properties.get("name")
        name = f"region-{k}" if name is None or str(name) == "" else str(name)
        if "|" in name:
            raise InputError(
                f"{feature.where or feature.source}: expected a region name without '|' (it joins the two "
                f"region names of an interface tag), got {name!r}"
            )
        names.append(name)
    seen: dict[str, int] = {}
    for k, name in enumerate(names):
        if name in seen:
            first = features[seen[name]]
            raise InputError(
                f"region names: expected distinct names (feature id, else property name, else region-k), "
                f"got {name!r} for features {seen[name]} ({first.where or first.source}) and {k} "
                f"({features[k].where or features[k].source})"
            )
        seen[name] = k
    return tuple(names)


def _reworded(exc: Exception, prefix: str, suffix: str = "") -> Exception:
    """A copy of ``exc`` (same type and attributes) whose message is prefixed."""
    new = copy.copy(exc)
    new.args = (f"{prefix}: {exc}{suffix}",)
    return new


def _tolerance(snap) -> float | None:
    if snap is None:
        return None
    if isinstance(snap, numbers.Real) and not isinstance(snap, bool) and np.isfinite(snap) and snap >= 0:
        return float(snap)
    raise OptionError(f"snap: expected a distance >= 0 in input units (or None), got {snap!r}")


def as_partition(
    obj, *, snap=None, crs=None, to_crs=None, layer=None, tolerance: float = TOLERANCE, repair: bool = False,
    simplify=None,
) -> Partition:
    """The Partition of a polygon collection (see the module doc); a Partition is returned as it is.

    The input options are :func:`autoquad.geometry.as_domain`'s, applied to every region;
    ``to_crs="utm"`` takes the zone of the centre of all regions. ``layer`` and ``simplify``
    are refused (a drawing's layers are its regions; simplifying each region alone would pull
    shared borders apart).
    """
    if isinstance(obj, Partition):
        return obj
    if layer is not None or simplify is not None:
        what = "layer" if layer is not None else "simplify"
        raise OptionError(
            f"{what}: expected None with regions=True (a drawing's layers are its regions; simplifying each "
            f"region alone would pull shared borders apart), got {what}={layer if layer is not None else simplify!r}"
        )
    snap = _tolerance(snap)
    features = read_collection(obj)
    if not features:
        raise EmptyGeometryError("expected a collection of polygons (the regions), got an empty collection")
    names = region_names(features)
    domains = _projected(_domains(features, names, crs, tolerance, repair), names, to_crs)
    bounds = shapely.bounds([d.polygon for d in domains])  # (R, 4)
    rounding = REL_TOL * max(float((bounds[:, 2:] - bounds[:, :2]).max()), float(np.abs(bounds).max()))
    join = max(snap or 0.0, float(merge_distance(bounds, tolerance).min()), rounding)
    partition = assemble(domains, names, join)
    if partition.snapped.moved:
        warnings.warn(f"{len(names)} regions {partition.snapped}", SnapWarning, stacklevel=caller_level())
    return partition


def _domains(features, names, crs, tolerance: float, repair: bool) -> list[Domain]:
    """Every region prepared and validated by :func:`autoquad.geometry.as_domain`, errors naming it.

    A vectorised screen first finds the regions that preparing leaves as they are and validation
    accepts (GEOS-valid Polygons and MultiPolygons, 2D, finite coordinates below MAX_COORDINATE,
    no ring or edge names, and a minimum clearance at least their merge distance and validation's
    sliver distance, so no vertex is near another vertex or edge); those are built without the
    per-region checks (``check=False``), which cost about a millisecond each. The others go
    through ``as_domain`` with the input options.
    """
    parsed = []
    for feature, name in zip(features, names):
        try:
            parsed.append(read_feature(feature))
        except InputError as exc:
            raise _reworded(exc, f"region {name!r} ({feature.where or feature.source})") from None
    geoms = np.empty(len(parsed), dtype=object)
    geoms[:] = [f.geometry for f in parsed]
    bounds = shapely.bounds(geoms)
    with np.errstate(invalid="ignore"):
        sized = np.isfinite(bounds).all(axis=1) & (np.abs(bounds) <= MAX_COORDINATE).all(axis=1)
        sliver = REL_TOL * np.maximum((bounds[:, 2:] - bounds[:, :2]).max(axis=1), np.abs(bounds).max(axis=1))
        clean = sized & np.isin(shapely.get_type_id(geoms), (3, 6)) & ~shapely.has_z(geoms)
        clean &= np.array([not ({"ring_names", "edge_names"} & set(f.properties)) for f in parsed])
        clean[clean] &= shapely.is_valid(geoms[clean])
        clean[clean] &= shapely.minimum_clearance(geoms[clean]) >= np.maximum(
            merge_distance(bounds[clean], tolerance), sliver[clean])
    out = []
    for feature, name, quick in zip(parsed, names, clean):
        try:
            out.append(as_domain(feature, crs=crs, check=False) if quick else
                       as_domain(feature, crs=crs, tolerance=tolerance, repair=repair))
        except InputError as exc:
            raise _reworded(exc, f"region {name!r} ({feature.where or feature.source})") from None
    return out


def _projected(domains: list[Domain], names, to_crs) -> list[Domain]:
    """The regions in one CRS: ``to_crs`` if given (``"utm"``: the zone of their centre)."""
    crss = {d.crs for d in domains}
    if len(crss) > 1:
        first = {c: n for n, c in zip(names, (d.crs for d in domains))}
        raise OptionError(
            f"regions: expected one CRS for all regions, got {len(crss)}: "
            + ", ".join(f"{c} (region {n!r})" for c, n in first.items())
        )
    if to_crs is None:
        return domains
    source = crss.pop()
    envelope = shapely.box(*shapely.total_bounds([d.polygon for d in domains]))
    _, target = project(envelope, source, to_crs)
    out = []
    for domain, name in zip(domains, names):
        try:
            out.append(as_domain(domain, to_crs=target))
        except InputError as exc:
            raise _reworded(exc, f"region {name!r}") from None
    return out


def assemble(domains: list[Domain], names: tuple[str, ...], tolerance: float) -> Partition:
    """Snap validated regions together within ``tolerance`` and build their PSLG (see the module doc)."""
    rings = [(r, part, coords) for r, d in enumerate(domains) for part, coords in d.rings()]
    xy = np.concatenate([c for _, _, c in rings])
    ring = np.repeat(np.arange(len(rings)), [len(c) for _, _, c in rings])
    owner = np.array([r for r, _, _ in rings])
    snapped_rings, snapped = snap_rings(xy, ring, owner, tolerance)
    domains = _revalidated(domains, names, rings, snapped_rings, tolerance)
    polygons = [d.polygon for d in domains]
    _check_overlaps(polygons, names, tolerance)
    union = _union(domains, tolerance)

    vertices, segments, sides = _segments(domains, names)
    boundary = sides[:, 1] < 0
    ring_of, edge_of = np.full(len(segments), -1), np.full(len(segments), -1)
    ring_of[boundary], edge_of[boundary] = _on_rings(union, vertices[segments[boundary]], tolerance)
    edge_of[~boundary] = np.arange(int((~boundary).sum()))
    parts = np.array(union.polygon.geoms)
    part = _part_of(parts, vertices[segments].mean(axis=1), tolerance)
    region_parts = [shapely.get_parts(p) for p in polygons]
    points = shapely.get_coordinates(shapely.point_on_surface(np.concatenate(region_parts)))
    point_region = np.repeat(np.arange(len(domains)), [len(p) for p in region_parts])
    return Partition(
        union, tuple(domains), tuple(names), vertices, segments, sides, ring_of, edge_of, part,
        points, point_region, _part_of(parts, points, tolerance), snapped,
    )


def _revalidated(domains, names, rings, snapped_rings, tolerance) -> list[Domain]:
    """The regions rebuilt from their snapped rings and validated again, where snapping changed them."""
    changed = np.zeros(len(domains), dtype=bool)
    for (r, _, old), new in zip(rings, snapped_rings):
        changed[r] |= old.shape != new.shape or not np.array_equal(old, new)
    out = list(domains)
    for r in np.flatnonzero(changed):
        mine = [(part, new) for (owner, part, _), new in zip(rings, snapped_rings) if owner == r]
        polys = []
        for part in sorted({p for p, _ in mine}):
            shell, *holes = [new for p, new in mine if p == part]
            polys.append(Polygon(shell, holes))
        properties = {k: v for k, v in domains[r].properties.items() if k not in ("ring_names", "edge_names")}
        try:
            out[r] = replace(validate(MultiPolygon(polys), properties), crs=domains[r].crs, changes=domains[r].changes)
        except InputError as exc:
            raise _reworded(
                exc, f"region {names[r]!r} after snapping its borders within {tolerance:.3g}",
                "; borders closer than the tolerance and details of a region finer than it do not go together: "
                "a snap tolerance between the two keeps it valid",
            ) from None
    return out


def _check_overlaps(polygons, names, tolerance: float) -> None:
    """OverlapError for the first pair of regions whose interiors intersect."""
    arr = np.array(polygons)
    i, j = shapely.STRtree(arr).query(arr, predicate="intersects")
    i, j = i[i < j], j[i < j]
    inner = shapely.relate_pattern(arr[i], arr[j], "T********")
    if not inner.any():
        return
    a, b = int(i[inner][0]), int(j[inner][0])
    overlap = shapely.intersection(arr[a], arr[b])
    area = float(overlap.area)
    width = 2.0 * area / max(float(overlap.length), np.finfo(float).tiny)
    where = overlap.representative_point() if area > 0 else overlap.centroid
    point = (float(where.x), float(where.y))
    more = f"; {int(inner.sum())} overlapping pairs of regions in all" if inner.sum() > 1 else ""
    raise OverlapError(
        f"regions {names[a]!r} and {names[b]!r}: expected regions that meet along their borders only, "
        f"got them overlapping over an area of {area:.3g} (about {width:.3g} wide) around {pt(point)}; "
        f"borders closer than the snapping tolerance ({tolerance:.3g}) are snapped together, a larger "
        f"snap= joins borders farther apart{more}",
        point,
    )


def _union(domains: list[Domain], tolerance: float) -> Domain:
    union = shapely.coverage_union_all([d.polygon for d in domains])  # borders match exactly by now
    try:
        return replace(validate(union), crs=domains[0].crs)
    except InputError as exc:
        raise _reworded(
            exc, "the union of the regions",
            f"; borders that nearly match (gaps or overlaps above the snapping tolerance {tolerance:.3g}) leave "
            f"slivers between regions: snap them with snap= a distance above the gap (input units)",
        ) from None


def _segments(domains: list[Domain], region_names):
    """The PSLG: distinct vertices (V, 2), every ring edge once (S, 2) and its sides (S, 2)."""
    coords, owner, after = [], [], []
    offset = 0
    for r, domain in enumerate(domains):
        for _, c in domain.rings():
            k = len(c)
            coords.append(c)
            owner.append(np.full(k, r))
            after.append(offset + (np.arange(k) + 1) % k)
            offset += k
    owner, after = np.concatenate(owner), np.concatenate(after)
    vertices, inverse = np.unique(np.concatenate(coords), axis=0, return_inverse=True)
    u = inverse.ravel()
    v = u[after]
    n = np.int64(len(vertices))
    key = np.minimum(u, v) * n + np.maximum(u, v)
    order = np.argsort(key, kind="stable")
    start = np.flatnonzero(np.r_[True, key[order][1:] != key[order][:-1]])
    count = np.diff(np.r_[start, len(key)])
    first = order[start]
    two = count == 2
    second = np.full(len(first), -1)
    second[two] = order[start[two] + 1]
    s = second[two]
    bad = np.flatnonzero(count > 2)
    if not len(bad):
        wrong = (u[first[two]] != v[s]) | (owner[first[two]] == owner[s])
        bad = np.flatnonzero(two)[wrong]
    if len(bad):
        e = first[bad[0]]
        where = 0.5 * (vertices[u[e]] + vertices[v[e]])
        users = sorted({int(owner[k]) for k in order[start[bad[0]]: start[bad[0]] + count[bad[0]]]})
        raise OverlapError(
            f"regions {[region_names[r] for r in users]}: expected every border edge run by two regions at most, in "
            f"opposite directions, got an edge at {pt(where)} run by {int(count[bad[0]])} region sides",
            (float(where[0]), float(where[1])),
        )
    segments = np.stack([u[first], v[first]], axis=1)
    sides = np.stack([owner[first], np.where(two, owner[np.maximum(second, 0)], -1)], axis=1)
    return vertices, segments, sides


def _on_rings(union: Domain, ends: np.ndarray, tolerance: float):
    """The ring (B,) and ring edge (B,) of the union each boundary segment ``ends`` (B, 2, 2) lies on."""
    rings = union.rings()
    starts = np.concatenate([c for _, c in rings])
    stops = np.concatenate([np.roll(c, -1, axis=0) for _, c in rings])
    ring = np.repeat(np.arange(len(rings)), [len(c) for _, c in rings])
    edge = np.concatenate([np.arange(len(c)) for _, c in rings])
    tree = shapely.STRtree(shapely.linestrings(np.stack([starts, stops], axis=1)))
    (index, nearest), distance = tree.query_nearest(shapely.points(ends.mean(axis=1)), return_distance=True, all_matches=False)
    off = distance > 10 * tolerance
    if off.any():
        k = int(index[np.argmax(off)])
        where = ends[k].mean(axis=0)
        raise InputError(
            f"regions: expected every border edge of one region on the boundary of their union, got one at "
            f"{pt(where)} {distance.max():.3g} inside it; snap the regions together with snap=",
        )
    out_ring, out_edge = np.empty(len(ends), dtype=np.int64), np.empty(len(ends), dtype=np.int64)
    out_ring[index], out_edge[index] = ring[nearest], edge[nearest]
    return out_ring, out_edge


def _part_of(parts: np.ndarray, xy: np.ndarray, tolerance: float) -> np.ndarray:
    """(P,) the part of the union holding each position (P, 2)."""
    part, index = shapely.STRtree(shapely.points(xy)).query(parts, predicate="dwithin", distance=tolerance)
    out = np.full(len(xy), -1, dtype=np.int64)
    out[index] = part
    return out


def _pieces(start: np.ndarray, vec: np.ndarray, spacing) -> np.ndarray:
    """Pieces (S,) to cut each segment start -> start + vec (S, 2) into for ``spacing`` (see front)."""
    if spacing is None:
        return np.ones(len(start), dtype=np.int64)
    length = np.linalg.norm(vec, axis=1)
    if callable(spacing):
        probe = np.linspace(0.0, 1.0, 5)
        along = start[:, None, :] + probe[None, :, None] * vec[:, None, :]
        local = size_at(spacing, along.reshape(-1, 2)).reshape(len(start), -1).min(axis=1)
        return np.maximum(1, np.ceil(length / local - 0.25)).astype(np.int64)
    return np.maximum(1, np.rint(length / spacing)).astype(np.int64)


def _cut(vertices: np.ndarray, segments: np.ndarray, spacing):
    """Vertices (V', 2) and sub-segments (S', 2) of ``segments`` (S, 2) cut to ``spacing``, with the
    segment (index into ``segments``) of every sub-segment (S',); vertices used first, then the cuts."""
    used, local = np.unique(segments, return_inverse=True)
    local = local.reshape(-1, 2)
    a, b = vertices[segments[:, 0]], vertices[segments[:, 1]]
    k = _pieces(a, b - a, spacing)
    of = np.repeat(np.arange(len(segments)), k)
    j = np.arange(len(of)) - np.repeat(np.cumsum(k) - k, k)
    first_new = len(used) + np.cumsum(k - 1) - (k - 1)
    start = np.where(j == 0, local[of, 0], first_new[of] + j - 1)
    end = np.where(j == k[of] - 1, local[of, 1], first_new[of] + j)
    cut = j > 0
    t = (j[cut] / k[of[cut]])[:, None]
    new = a[of[cut]] + t * (b - a)[of[cut]]
    return np.concatenate([vertices[used], new]), np.stack([start, end], axis=1), of


def triangulate(partition: Partition, min_angle: float = 30.0, max_area: float | None = None, spacing=None, seeds: bool = False):
    """Constrained quality triangulation of the PSLG, one part of the union at a time.

    ``spacing`` and ``seeds`` as in :func:`autoquad.front.triangulate`; lattice seeds are kept
    clear of the borders too. Returns points (N, 2), triangles (T, 3) CCW, the region of each
    triangle (T,), and the constrained triangle edges seg_edges (S', 2) with the ring (S',) and
    edge (S',) of their segment (see :class:`Partition`).
    """
    if not 0.0 < min_angle <= 33.0:
        raise OptionError(f"min_angle: expected a value in (0, 33] degrees (Triangle may not terminate above), got {min_angle}")
    domain = partition.domain
    points, tris, labels, seg_edges, seg_ids = [], [], [], [], []
    offset = 0
    for p, poly in enumerate(domain.polygon.geoms):
        mine = np.flatnonzero(partition.part == p)
        inner, step = np.empty((0, 2)), spacing
        if seeds and spacing is not None and not callable(spacing):
            inner, step = lattice_seeds(domain, p, float(spacing))
            borders = mine[partition.sides[mine, 1] >= 0]
            if len(inner) and len(borders):
                lines = shapely.linestrings(partition.vertices[partition.segments[borders]])
                near, _ = shapely.STRtree(lines).query(shapely.points(inner), predicate="dwithin", distance=CLEARANCE * step)
                inner = np.delete(inner, np.unique(near), axis=0)
        verts, segs, of = _cut(partition.vertices, partition.segments[mine], step)
        steiner_cap = (20 * len(verts) + 2000 if seeds else 50 * len(verts) + 20000) + len(inner)
        verts = np.concatenate([verts, inner])
        _check_pslg(verts, segs, p, len(verts) - len(inner))
        here = partition.point_part == p
        regions = np.column_stack([partition.points[here], partition.point_region[here] + 1, np.zeros(here.sum())])
        pslg = dict(vertices=verts, segments=segs, segment_markers=mine[of] + MARKER_OFFSET, regions=regions)
        holes = [np.asarray(Polygon(h).representative_point().coords[0]) for h in poly.interiors]
        if holes:
            pslg["holes"] = np.array(holes)
        opts = f"pq{min_angle:g}AS{steiner_cap}Q" + (f"a{max_area:.17g}" if max_area is not None else "")
        out = run_triangle(pslg, opts, spacing, min_angle, steiner_cap)
        points.append(out["vertices"])
        tris.append(out["triangles"] + offset)
        labels.append(np.rint(out["triangle_attributes"][:, 0]).astype(np.int64) - 1)
        seg_edges.append(out["segments"] + offset)
        seg_ids.append(out["segment_markers"].ravel() - MARKER_OFFSET)
        offset += len(out["vertices"])
    points, tris, labels = np.concatenate(points), np.concatenate(tris).astype(np.int64), np.concatenate(labels)
    if (labels < 0).any():
        where = points[tris[np.argmax(labels < 0)]].mean(axis=0)
        raise InputError(f"regions: expected every triangle inside a region, got one outside all near {pt(where)}")
    a, b, c = (points[tris[:, k]] for k in range(3))
    clockwise = (b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0] < 0
    tris[clockwise] = tris[clockwise][:, ::-1]
    seg = np.concatenate(seg_ids)
    return points, tris, labels, np.concatenate(seg_edges).astype(np.int64), partition.ring[seg], partition.edge[seg]


def _rows(table: np.ndarray, queries: np.ndarray) -> np.ndarray:
    """Index (Q,) of each row of ``queries`` (Q, 3) in ``table`` (T, 3), as sets of node ids."""
    both = np.sort(np.concatenate([table, queries]), axis=1)
    n = np.int64(both.max() + 1 if both.size else 1)
    if n < 2**21:  # n**3 fits in int64: one key per row
        _, inverse = np.unique((both[:, 0] * n + both[:, 1]) * n + both[:, 2], return_inverse=True)
    else:
        _, inverse = np.unique(both, axis=0, return_inverse=True)
    inverse = inverse.ravel()
    position = np.empty(int(inverse.max()) + 1 if len(inverse) else 0, dtype=np.int64)
    position[inverse[: len(table)]] = np.arange(len(table))
    return position[inverse[len(table):]]


def _coarse(partition: Partition, points, tris, labels, quads, left, segments) -> Mesh:
    """The subdivided coarse mesh: quads (from two triangles of one region) and triangles ``left``."""
    quad_regions = labels[_rows(tris, quads[:, [0, 2, 3]])]  # quad (a, o2, b, o1) holds triangle (a, b, o1)
    mesh = _subdivide(partition.domain, points, quads, left, *segments, regions=(quad_regions, labels[_rows(tris, left)]),
                      region_names=partition.region_names)
    return mesh.replace(snapped=partition.snapped)


def split(partition, min_angle: float = 30.0, max_area: float | None = None, spacing=None) -> Mesh:
    """Coarse all-quad mesh of a partition: triangulate, every triangle into three quads."""
    partition = as_partition(partition)
    points, tris, labels, *segments = triangulate(partition, min_angle, max_area, spacing)
    return _coarse(partition, points, tris, labels, np.empty((0, 4), dtype=np.int64), tris, segments)


def pair(partition, min_angle: float = 30.0, max_area: float | None = None, spacing=None) -> Mesh:
    """Coarse all-quad mesh of a partition: lattice-seeded triangulation, triangles of one region
    paired into quads, subdivided. The default pitch is the front's (:func:`autoquad.front.pair`)
    with the borders counted in the length (about 400 pieces over boundary and borders)."""
    partition = as_partition(partition)
    if spacing is None and max_area is None:
        spacing = max(float(np.sqrt(partition.domain.polygon.area / 100.0)), partition.length / 400.0)
    elif spacing is None:
        spacing = float(np.sqrt(2.0 * max_area))
    points, tris, labels, *segments = triangulate(partition, min_angle, max_area, spacing, seeds=True)
    quads, left = match_triangles(points, tris, labels=labels)
    return _coarse(partition, points, tris, labels, quads, left, segments)


FRONTS = {"split": split, "pair": pair}
