"""Preparing input for validation: near-duplicates merged; repair and simplification on request.

    read -> prepare -> validate:   as_domain(obj) == validate(*prepare(*read_geometry(obj)))

``prepare(geometry, properties, tolerance=TOLERANCE, repair=False, simplify=None) -> Prepared``
runs these steps, each only when it has something to do, each with a warning (a subclass of
:class:`autoquad.errors.AutoquadWarning`) saying what changed and where, and a :class:`Change`
record (kept as ``Domain.changes``; batch summaries show them as columns):

1. repair (``repair=True``; only for input GEOS holds invalid): ``shapely.make_valid``, keeping its
   polygonal part; the lines and points it leaves (collapsed spikes, zero-area rings) are dropped.
   :class:`~autoquad.errors.RepairWarning`
2. simplify (``simplify=tol``, in the input's units): ``shapely.simplify(preserve_topology=True)``.
   :class:`~autoquad.errors.SimplifyWarning`
3. merge (by default; ``tolerance=0`` turns it off). With t = tolerance x the part's extent (the
   longest side of its bounding box), but at least ROUNDING = 1e-11 x its largest coordinate (so
   what validation would refuse as rounding is merged first; see :func:`merge_distance`), and for
   two parts the larger part's t:

   - vertices closer than t to each other move onto the first of them in ring order (a vertex
     t or more from that one keeps its place);
   - a vertex closer than t to an edge it is not on, and not touching it exactly, is inserted
     into that edge (the edge bends by less than t to pass through it);
   - the consecutive duplicates and zero-width spikes (a vertex whose two neighbours coincide)
     this leaves are removed, and a ring left with fewer than 3 vertices (a hole or part thinner
     than t) is dropped; a polygon left with nothing (thinner than t everywhere) is a
     ZeroAreaError.

   No boundary point moves by t or more, so the boundary stays within t of the input's, and
   ``check(mesh, domain=input)`` accepts exactly that. :class:`~autoquad.errors.MergeWarning`

After each step GEOS validates the result again. A merge that would make a valid input invalid
(e.g. a ring now touching itself) is a SliverError naming the place, or with ``repair=True`` goes
through the repair (then the merge runs again). Input that is not a non-empty Polygon /
MultiPolygon with finite coordinates passes through unchanged, and so does input GEOS holds
invalid without ``repair`` (unless merging alone makes it valid): validation refuses it with its
named error, to which :meth:`Prepared.explain` adds the hint to pass ``repair=True``.

TOLERANCE = 1e-8 as Gmsh's geometry tolerance (``Geometry.Tolerance``, relative to the model's
size); validation's own ``REL_TOL = 1e-12`` (autoquad.geometry) then refuses what stays closer.

Ring and edge names given in ``properties`` (``ring_names``, ``edge_names``) follow the changes:
every new edge takes the name of the input edge nearest to its midpoint, every ring the name of
the input ring most of its edges come from.
"""

from __future__ import annotations

import numbers
import warnings
from dataclasses import dataclass, field

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon

from .errors import (
    EmptyGeometryError,
    GeometryTypeError,
    InputError,
    MergeWarning,
    NonFiniteError,
    OptionError,
    ParseError,
    RepairWarning,
    SelfIntersectionError,
    SimplifyWarning,
    SliverError,
    ZeroAreaError,
)
from .graph import components
from .messages import pt as _pt
from .near import near_segments, segment_distance

__all__ = [
    "Change", "Prepared", "prepare", "merge_distance", "summary",
    "TOLERANCE", "MAX_TOLERANCE", "ROUNDING", "REPAIR_HINT", "SUMMARY_FIELDS",
]

TOLERANCE = 1e-8
MAX_TOLERANCE = 1e-2
ROUNDING = 1e-11  # 10 x validation's REL_TOL, of the largest coordinate
REPAIR_HINT = "pass repair=True (CLI: --repair) to repair it with shapely.make_valid"
SHOWN = 3  # places named in a warning
COLLINEAR = 1e-12  # validation's REL_TOL: rings it refuses as lying on one line are left to it
MAX_KEPT = 8  # places where merging would break validity, left as given, before giving up


@dataclass(frozen=True)
class Change:
    """What one preparation step did.

    step           "repair", "simplify", "merge", or "unmerged" (near-duplicates left as given
                   because merging them would make the polygon invalid)
    area_before    area of the geometry before the step (shapely's, also for invalid input)
    area_after     area after it
    vertices       (before, after) vertex counts, closing repeats not counted
    parts, rings   (before, after) counts of polygons and of rings
    dropped        rings dropped (repair: input rings none of whose length is on the new
                   boundary; merge: rings thinner than the tolerance), and for repair the lines and
                   points make_valid left
    merged         merge: vertices moved onto another, inserted into an edge, spikes removed
    points         up to SHOWN places (x, y) where it acted
    message        the warning's text
    """

    step: str
    area_before: float
    area_after: float
    vertices: tuple[int, int]
    parts: tuple[int, int]
    rings: tuple[int, int]
    dropped: int = 0
    merged: int = 0
    points: tuple = ()
    message: str = ""


@dataclass(frozen=True)
class Prepared:
    """The geometry and properties to validate, with what preparing changed.

    invalid  GEOS's reason when the input is invalid and was not repaired (validation refuses
             it), else None
    """

    geometry: object
    properties: dict
    changes: tuple[Change, ...] = ()
    invalid: str | None = None

    def explain(self, exc: InputError) -> InputError:
        """``exc`` (raised validating this geometry) with the hint to repair, when repair helps:
        the input is invalid, or it has near-duplicates that merging alone would make invalid."""
        unmerged = [c for c in self.changes if c.step == "unmerged"]
        if isinstance(exc, SliverError) and unmerged:
            hint = f"near-duplicates were left as given: {unmerged[0].message.split(': ', 1)[1]}"
        elif self.invalid is not None and not isinstance(exc, (NonFiniteError, GeometryTypeError, ParseError, OptionError)):
            hint = REPAIR_HINT
        else:
            return exc
        exc.args = (f"{exc.args[0]}; {hint}", *exc.args[1:])
        return exc


# --------------------------------------------------------------------------------------------
# public API


def prepare(
    geometry,
    properties: dict | None = None,
    *,
    tolerance: float = TOLERANCE,
    repair: bool = False,
    simplify: float | None = None,
) -> Prepared:
    """Merge near-duplicates of ``geometry``, repair and simplify it on request (module docstring)."""
    tolerance, simplify = _check_options(tolerance, repair, simplify)
    properties = dict(properties or {})
    geom = _polygonal(geometry)
    if geom is None:
        return Prepared(geometry, properties)
    original, changes = geom, []
    valid = _valid(geom)
    if not valid and repair:
        geom = _repair(geom, changes, "")
        valid = True
    if simplify and valid:
        geom = _simplify(geom, simplify, changes)
        if not _valid(geom):
            if not repair:
                raise _broken(geom, f"simplifying with tolerance {simplify:g}", "repair=True or a smaller simplify tolerance",
                              SelfIntersectionError)
            geom = _repair(geom, changes, f" after simplifying with tolerance {simplify:g}")
    if tolerance:
        geom = _merge_valid(geom, tolerance, repair, valid, changes)
    invalid = None if valid or changes else _reason(original)
    for change in changes:
        warnings.warn(change.message, _WARNINGS[change.step], stacklevel=3)
    if all(c.step == "unmerged" for c in changes):
        return Prepared(geometry, properties, tuple(changes), invalid)
    return Prepared(geom, _transfer_names(original, geom, properties), tuple(changes))


SUMMARY_FIELDS = ("merged", "repaired", "simplified", "area_change")


def merge_distance(bounds, tolerance: float = TOLERANCE) -> np.ndarray:
    """The distance below which vertices merge, for bounding boxes ``bounds`` (..., 4):
    ``tolerance`` x the extent (longest side), but at least ROUNDING x the largest coordinate
    when ``tolerance`` > 0 (what validation would refuse as rounding is merged first)."""
    bounds = np.asarray(bounds, dtype=float)
    extent = np.max(bounds[..., 2:] - bounds[..., :2], axis=-1)
    floor = ROUNDING * np.abs(bounds).max(axis=-1) if tolerance > 0 else 0.0
    return np.maximum(tolerance * extent, floor)


def summary(changes) -> dict:
    """Batch-summary columns of a Domain's ``changes``: vertices merged, repaired, simplified, and
    area_change (area after preparing minus area before, in the input's units squared)."""
    steps = [c.step for c in changes]
    return {
        "merged": sum(c.merged for c in changes),
        "repaired": "repair" in steps,
        "simplified": "simplify" in steps,
        "area_change": changes[-1].area_after - changes[0].area_before if changes else 0.0,
    }


def _check_options(tolerance, repair, simplify) -> tuple[float, float | None]:
    if not isinstance(tolerance, numbers.Real) or isinstance(tolerance, bool) or not 0 <= tolerance <= MAX_TOLERANCE:
        raise OptionError(
            f"tolerance: expected a number from 0 (no merging) to {MAX_TOLERANCE:g}, relative to the "
            f"part's extent (default {TOLERANCE:g}), got {tolerance!r}"
        )
    if not isinstance(repair, (bool, np.bool_)):
        raise OptionError(f"repair: expected True or False, got {repair!r}")
    if simplify is not None and (
        not isinstance(simplify, numbers.Real) or isinstance(simplify, bool) or not np.isfinite(simplify) or simplify < 0
    ):
        raise OptionError(f"simplify: expected a distance >= 0 in the input's units, or None, got {simplify!r}")
    return float(tolerance), (float(simplify) if simplify else None)


# --------------------------------------------------------------------------------------------
# steps


_WARNINGS = {"repair": RepairWarning, "simplify": SimplifyWarning, "merge": MergeWarning, "unmerged": MergeWarning}


def _polygonal(geometry) -> MultiPolygon | None:
    """The input as a MultiPolygon without empty parts and holes (GEOS predicates can fail on
    those); None for anything validation alone should judge (other types, empty, non-finite)."""
    if not isinstance(geometry, (Polygon, MultiPolygon)) or geometry.is_empty:
        return None
    if not np.isfinite(shapely.get_coordinates(geometry, include_z=shapely.has_z(geometry))).all():
        return None
    parts = [p for p in getattr(geometry, "geoms", [geometry]) if not p.is_empty]
    if any(r.is_empty for p in parts for r in p.interiors):
        parts = [Polygon(p.exterior, [r for r in p.interiors if not r.is_empty]) for p in parts]
    return MultiPolygon(parts)


def _valid(geom) -> bool:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return bool(shapely.is_valid(geom))


def _reason(geom) -> str:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return shapely.is_valid_reason(geom)


def _counts(geom) -> tuple[int, int, int]:
    """(vertices without closing repeats, parts, rings)."""
    rings = shapely.get_rings(shapely.get_parts(geom))
    return int(shapely.get_num_coordinates(rings).sum()) - len(rings), len(geom.geoms), len(rings)


def _change(step, before, after, **kw) -> Change:
    (v0, p0, r0), (v1, p1, r1) = _counts(before), _counts(after)
    return Change(step, float(before.area), float(after.area), (v0, v1), (p0, p1), (r0, r1), **kw)


def _area_text(change: Change) -> str:
    a, b = change.area_before, change.area_after
    rel = f" ({(b - a) / a:+.3g})" if a else ""
    return f"area {a:.12g} -> {b:.12g}{rel}"


def _repair(geom: MultiPolygon, changes: list, why: str, method: str = "linework") -> MultiPolygon:
    """shapely.make_valid's polygonal part; EmptyGeometryError when it leaves no area.

    ``method``: "linework" (make_valid's default: overlaps alternate, as the input's rings say)
    for the input; "structure" (overlapping parts united) for what merging made invalid, where
    parts that moved onto each other by less than the tolerance belong together, and where
    GEOS cannot run "linework"."""
    try:
        fixed = shapely.make_valid(geom) if method == "linework" else None
    except shapely.errors.GEOSException:  # e.g. "Overlay input is mixed-dimension": a shell collapsed to a point
        method = "structure"
    if method == "structure":
        fixed = shapely.make_valid(geom, method="structure", keep_collapsed=False)
    pieces = shapely.get_parts(shapely.get_parts(fixed))
    polygonal = (shapely.get_type_id(pieces) == 3) & ~shapely.is_empty(pieces)
    if not polygonal.any():
        raise EmptyGeometryError(
            f"expected a polygon with an area, got one that repair{why} (shapely.make_valid) turns "
            f"into {fixed.geom_type} {_where_text(fixed)}: it encloses no area (GEOS: {_reason(geom)})"
        )
    out = MultiPolygon(list(pieces[polygonal]))
    old_rings = shapely.get_rings(shapely.get_parts(geom))
    kept = shapely.length(shapely.intersection(old_rings, out.boundary)) > 0
    lost = int((~kept).sum()) + int((~polygonal).sum())
    change = _change("repair", geom, out, dropped=lost, points=(_first_point(geom),))
    parts, rings = change.parts, change.rings
    message = (
        f"repaired an invalid polygon{why} (GEOS: {_reason(geom)}) with shapely.make_valid: "
        f"{_area_text(change)}, parts {parts[0]} -> {parts[1]}, rings {rings[0]} -> {rings[1]}, "
        f"{int((~kept).sum())} rings dropped, {int((~polygonal).sum())} lines or points dropped"
    )
    changes.append(_with_message(change, message))
    return out


def _simplify(geom: MultiPolygon, tol: float, changes: list) -> MultiPolygon:
    out = shapely.simplify(geom, tol, preserve_topology=True)
    out = out if isinstance(out, MultiPolygon) else MultiPolygon([out])
    change = _change("simplify", geom, out)
    if change.vertices[0] == change.vertices[1]:
        return geom
    message = (
        f"simplified the outline with tolerance {tol:g} (shapely.simplify, topology preserved): "
        f"vertices {change.vertices[0]} -> {change.vertices[1]}, {_area_text(change)}"
    )
    changes.append(_with_message(change, message))
    return out


def _merge_valid(geom: MultiPolygon, tolerance: float, repair: bool, valid: bool, changes: list) -> MultiPolygon:
    """``geom`` merged (module docstring) so that it stays valid.

    Where merging makes a valid input invalid, ``repair`` repairs the merged geometry (and merges
    again); without it, the vertices within the tolerance of the place GEOS names are left as
    given and the rest is merged again, up to MAX_KEPT places. An input GEOS holds invalid stays
    as it is unless merging makes it valid.
    """
    kept: list[tuple[tuple[float, float], str]] = []  # (place, GEOS reason) left as given
    for _ in range(MAX_KEPT + 3):
        merged = _merge(geom, tolerance, [p for p, _ in kept])
        if merged is None:
            break
        out, change = merged
        if _valid(out):
            changes.append(change)
            geom = out
            break
        if repair:
            changes.append(change)
            geom = _repair(out, changes, " after merging near-duplicates", "structure")
            continue
        if not valid:
            return geom
        reason = _reason(out)
        kept.append((_reason_point(reason) or change.points[0], reason.split("[")[0]))
        if len(kept) > MAX_KEPT:
            raise _broken(out, f"merging near-duplicates closer than {tolerance:g} x the part's extent",
                          "repair=True or a smaller tolerance (tolerance=0 keeps every vertex as given)")
    if kept:
        places = ", ".join(f"{_pt(p)} ({why})" for p, why in kept[:SHOWN])
        message = (
            f"left near-duplicates closer than the tolerance ({tolerance:g} x the part's extent) as given "
            f"at {places}: merging them would make the polygon invalid; pass repair=True to merge "
            f"and repair them"
        )
        area = float(geom.area)
        counts = _counts(geom)
        changes.append(Change("unmerged", area, area, (counts[0],) * 2, (counts[1],) * 2, (counts[2],) * 2,
                              points=tuple(p for p, _ in kept[:SHOWN]), message=message))
    return geom


def _broken(geom, what: str, fix: str, cls=SliverError) -> InputError:
    reason = _reason(geom)
    at = _reason_point(reason) or _first_point(geom)
    return cls(f"expected {what} to leave a valid polygon, got one GEOS holds invalid ({reason}) near {_pt(at)}; pass {fix}", at)


def _reason_point(reason: str):
    import re

    m = re.search(r"\[([^ \]]+) ([^ \]]+)", reason)
    return (float(m.group(1)), float(m.group(2))) if m else None


def _first_point(geom) -> tuple[float, float]:
    return tuple(shapely.get_coordinates(geom)[0])


def _where_text(geom) -> str:
    xy = shapely.get_coordinates(geom)
    return f"near {_pt(xy[0])}" if len(xy) else "(empty)"


def _with_message(change: Change, message: str) -> Change:
    from dataclasses import replace

    return replace(change, message=message)


# --------------------------------------------------------------------------------------------
# merging


@dataclass
class _Rings:
    """Rings as flat arrays: ``xy`` (V, d) vertices (no closing repeat; d = 2 or 3), ``ring`` (V,)
    ring of each vertex (sorted), ``part`` (R,) part of each ring, ``shell`` (R,) True for shells."""

    xy: np.ndarray
    ring: np.ndarray
    part: np.ndarray
    shell: np.ndarray
    bounds: np.ndarray = field(default=None)  # (P, 4) bounding box of each part

    @classmethod
    def of(cls, geom: MultiPolygon) -> "_Rings":
        parts = np.asarray(geom.geoms)
        rings, ring_part = shapely.get_rings(parts, return_index=True)
        shell = np.r_[True, ring_part[1:] != ring_part[:-1]]
        xy, ring = shapely.get_coordinates(rings, include_z=shapely.has_z(geom), return_index=True)
        last = np.r_[ring[1:] != ring[:-1], True]  # closing repeats
        return cls(xy[~last], ring[~last], ring_part, shell, shapely.bounds(parts))

    def cyclic(self) -> tuple[np.ndarray, np.ndarray]:
        """(V,) index of the previous and of the next vertex of each vertex's ring."""
        v = len(self.ring)
        first = np.r_[True, self.ring[1:] != self.ring[:-1]]
        last = np.r_[first[1:], True]
        start = np.maximum.accumulate(np.where(first, np.arange(v), 0))
        end = np.minimum.accumulate(np.where(last, np.arange(v), v)[::-1])[::-1]
        nxt = np.where(last, start, np.arange(v) + 1)
        prev = np.where(first, end, np.arange(v) - 1)
        return prev, nxt

    def keep(self, mask: np.ndarray) -> None:
        self.xy, self.ring = self.xy[mask], self.ring[mask]

    def geometry(self) -> MultiPolygon:
        sizes = np.bincount(self.ring, minlength=len(self.part))
        alive = sizes >= 3
        alive &= alive[np.flatnonzero(self.shell)[np.cumsum(self.shell) - 1]]  # a dropped shell drops its holes
        use = alive[self.ring]
        rings = shapely.linearrings(self.xy[use], indices=np.cumsum(alive)[self.ring[use]] - 1)
        polys = shapely.polygons(rings, indices=np.cumsum(self.shell[alive]) - 1)
        return MultiPolygon(list(polys))


def _merge(geom: MultiPolygon, tolerance: float, avoid=()) -> tuple[MultiPolygon, Change] | None:
    """Near-duplicates of ``geom`` merged at ``tolerance`` x each part's extent (module docstring),
    except the vertices within it of the places ``avoid``; None when there is nothing to merge.
    A ZeroAreaError when merging leaves nothing (a polygon thinner than the tolerance everywhere)."""
    r = _Rings.of(geom)
    tol = merge_distance(r.bounds, tolerance)[r.part[r.ring]]  # (V,)
    frozen = np.zeros(len(r.ring), dtype=bool)
    for p in avoid:
        frozen |= np.hypot(*(r.xy[:, :2] - p).T) < tol
    pairs = _near_pairs(r, tol)
    if not len(pairs[0]):
        return None
    moved = _snap(r, tol, frozen, pairs)
    inserted = _insert(r, tol, frozen, _near_pairs(r, tol) if len(moved) else pairs)
    if not len(moved) and not len(inserted):
        return None
    spikes = _remove_degenerate(r)
    out = r.geometry()
    if out.is_empty:
        width = np.max(r.bounds[:, 2:] - r.bounds[:, :2])
        if shapely.convex_hull(geom).area <= COLLINEAR * width * width:
            return None  # on one line up to rounding: validation names its vertices
        at = _first_point(geom)
        raise ZeroAreaError(
            f"expected a polygon wider than the merge distance somewhere ({tolerance:g} x its extent, "
            f"{float(tol.max()):.3g}), got one that merging near-duplicates leaves empty near {_pt(at)}: "
            f"a needle or sliver thinner than that everywhere, no area at that tolerance "
            f"(tolerance=0 keeps it as given)"
        )
    where = [*_places(moved), *_places(inserted), *_places(spikes)][:SHOWN]
    change = _change("merge", geom, out, merged=len(moved) + len(inserted) + len(spikes), points=tuple(where))
    dropped = change.rings[0] - change.rings[1]
    items = [f"{len(moved)} vertices moved onto a vertex closer than that"] if len(moved) else []
    items += [f"{len(inserted)} vertices inserted into an edge closer than that"] if len(inserted) else []
    items += [f"{len(spikes)} zero-width spikes removed"] if len(spikes) else []
    items += [f"{dropped} rings thinner than that dropped"] if dropped else []
    message = (
        f"merged near-duplicates closer than the tolerance ({tolerance:g} x the part's extent): "
        f"{', '.join(items)}, at {', '.join(_pt(p) for p in where)}"
        f"{' and elsewhere' if change.merged > len(where) else ''}; {_area_text(change)}"
    )
    return out, _with_message(change, message)


def _places(xy: np.ndarray) -> list[tuple[float, float]]:
    return [tuple(p[:2]) for p in xy[:SHOWN]]


def _near_pairs(r: _Rings, tol: np.ndarray):
    """(vertex, edge) pairs closer than max(tol) with the edge not the vertex's own; edge k runs
    from vertex k to ``nxt[k]``. Returns vertex, edge, nxt, and each pair's tolerance (the
    larger of its two parts')."""
    _, nxt = r.cyclic()
    xy = r.xy[:, :2]
    v, e = near_segments(xy, xy, xy[nxt], float(tol.max()))
    other = (v != e) & (v != nxt[e])
    v, e = v[other], e[other]
    return v, e, nxt, np.maximum(tol[v], tol[e])


def _snap(r: _Rings, tol: np.ndarray, frozen: np.ndarray, pairs) -> np.ndarray:
    """Vertices closer than tol to another move onto the first of their cluster (``frozen`` ones
    stay out); returns the moved vertices' old positions (K, d). ``pairs``: from _near_pairs."""
    v, e, nxt, pair_tol = pairs
    xy = r.xy[:, :2]
    a = np.r_[v, v]
    b = np.r_[e, nxt[e]]
    close = (np.hypot(*(xy[a] - xy[b]).T) < np.r_[pair_tol, pair_tol]) & ~frozen[a] & ~frozen[b]
    a, b = a[close], b[close]
    if not len(a):
        return r.xy[:0]
    n = len(xy)
    _, label = components(n, a, b)
    rep = np.full(label.max() + 1, n)
    np.minimum.at(rep, label, np.arange(n))
    rep = rep[label]
    dist = np.hypot(*(xy - xy[rep]).T)
    move = (dist > 0) & (dist < np.maximum(tol, tol[rep]))
    old = r.xy[move].copy()
    r.xy[move] = r.xy[rep[move]]
    return old


def _insert(r: _Rings, tol: np.ndarray, frozen: np.ndarray, pairs) -> np.ndarray:
    """Vertices closer than tol to an edge they are not on (and farther than tol from its ends)
    are inserted into it, except ``frozen`` ones; returns their positions (K, d). ``pairs``:
    from _near_pairs on the current positions."""
    v, e, nxt, pair_tol = pairs
    keep = ~frozen[v]
    v, e, pair_tol = v[keep], e[keep], pair_tol[keep]
    xy = r.xy[:, :2]
    a, b = xy[e], xy[nxt[e]]
    far = (np.hypot(*(xy[v] - a).T) >= pair_tol) & (np.hypot(*(xy[v] - b).T) >= pair_tol)
    v, e, a, b = v[far], e[far], a[far], b[far]
    near = segment_distance(xy[v], a, b) < pair_tol[far]
    touching = shapely.intersects(shapely.points(xy[v[near]]), shapely.linestrings(np.stack([a[near], b[near]], axis=1)))
    near[near] = ~touching
    v, e, a, b = v[near], e[near], a[near], b[near]
    if not len(v):
        return r.xy[:0]
    d = b - a
    t = np.clip(((xy[v] - a) * d).sum(1) / (d * d).sum(1), 0.0, 1.0)
    n = len(xy)
    edge_of = np.r_[np.arange(n), e]  # each entry after vertex k (or inserted on edge k)
    sub = np.r_[np.zeros(n), np.maximum(t, np.finfo(float).tiny)]
    order = np.lexsort((sub, edge_of))  # vertices are sorted by ring, so edge order is ring order
    added = r.xy[v]
    r.xy = np.concatenate([r.xy, added])[order]
    r.ring = np.r_[r.ring, r.ring[e]][order]
    return added


def _remove_degenerate(r: _Rings) -> np.ndarray:
    """Remove consecutive duplicates and zero-width spikes (the vertex and its twin before it)
    round by round until none is left; returns the spike tips' positions (K, d)."""
    tips = []
    while len(r.ring):
        _, nxt = r.cyclic()
        dup = (r.xy[:, :2] == r.xy[nxt, :2]).all(1)
        if dup.any():
            r.keep(~dup)
            continue
        prev, nxt = r.cyclic()
        size = np.bincount(r.ring)[r.ring]
        spike = (size >= 3) & (r.xy[prev, :2] == r.xy[nxt, :2]).all(1)
        if not spike.any():
            return np.concatenate([r.xy[:0], *tips])
        pick = spike & ~spike[prev] & ~spike[prev[prev]]
        if not pick.any():  # every vertex of some ring a spike: take the first of each such ring
            first = np.r_[True, r.ring[1:] != r.ring[:-1]]
            pick = first & np.isin(r.ring, r.ring[spike])
        tips.append(r.xy[pick])
        drop = pick.copy()
        drop[prev[pick]] = True
        r.keep(~drop)
    return np.concatenate([r.xy[:0], *tips])


# --------------------------------------------------------------------------------------------
# names


def _transfer_names(before: MultiPolygon, after: MultiPolygon, properties: dict) -> dict:
    """``properties`` with ring_names / edge_names (if given) carried from ``before``'s rings and
    edges to ``after``'s: each new edge named as the old edge nearest to its midpoint."""
    ring_names, edge_names = properties.get("ring_names"), properties.get("edge_names")
    if ring_names is None and edge_names is None:
        return properties
    old, new = _Rings.of(before), _Rings.of(after)
    n_old = len(old.part)
    if ring_names is not None and (not isinstance(ring_names, (list, tuple)) or len(ring_names) != n_old):
        return properties  # validation refuses them with its own message
    if edge_names is not None and (not isinstance(edge_names, (list, tuple)) or len(edge_names) != n_old):
        return properties
    _, old_next = old.cyclic()
    _, new_next = new.cyclic()
    old_edges = shapely.linestrings(np.stack([old.xy[:, :2], old.xy[old_next, :2]], axis=1))
    mid = shapely.points((new.xy[:, :2] + new.xy[new_next, :2]) / 2)
    _, src = shapely.STRtree(old_edges).query_nearest(mid, all_matches=False)
    src_ring = old.ring[src]
    src_local = src - np.searchsorted(old.ring, src_ring)
    out = dict(properties)
    rings = range(len(new.part))
    from_ring = [int(np.bincount(src_ring[new.ring == k]).argmax()) for k in rings]
    if ring_names is not None:
        out["ring_names"] = [ring_names[k] for k in from_ring]
    if edge_names is not None:
        names = []
        for k in rings:
            mine = new.ring == k
            if any(edge_names[j] is None for j in np.unique(src_ring[mine]).tolist()):
                names.append(None)
                continue
            names.append([edge_names[j][s] for j, s in zip(src_ring[mine].tolist(), src_local[mine].tolist())])
        out["edge_names"] = names
    return out
