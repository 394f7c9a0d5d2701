"""Coordinate lists and arrays: vertices (n, 2), rings ``[shell, hole, ...]`` each a list of
[x, y] (the earcut fixture format), or a list of such polygons (a MultiPolygon); also the
(Multi)Polygon assembly the WKT and GeoJSON readers share. A vertex has 2 to 4 numbers: z is
kept, m dropped."""

from __future__ import annotations

import warnings

import numpy as np
from shapely.geometry import MultiPolygon, Polygon
from shapely.geometry.base import BaseGeometry

from ..errors import NonFiniteError, ParseError
from ..messages import pt as _pt
from ..messages import short as _short
from .feature import Feature

__all__ = ["read", "parse", "depth", "polygon", "multipolygon"]


def depth(obj) -> int:
    """Nesting depth of a coordinate list (2 for a vertex list), following first elements."""
    levels = 0
    while isinstance(obj, (list, tuple, np.ndarray)) and len(obj):
        levels, obj = levels + 1, obj[0]
    return levels


def read(coords, where: str | None = None) -> list[Feature]:
    """The one feature of a vertex list or array, rings or polygons of rings, parsed."""
    where = where or "coordinates"
    return [Feature(0, None, where, parse(coords, where), where=where)]


def parse(coords, where: str, levels: int | None = None) -> BaseGeometry:
    """A (Multi)Polygon from a vertex list (2 levels), rings (3) or polygons of rings (4)."""
    levels = depth(coords) if levels is None else levels
    if len(coords) == 0:
        return Polygon()
    if levels == 2:
        return polygon([_ring_array(coords, where)])
    if levels == 3:
        return polygon([_ring_array(r, f"{where}[{i}]") for i, r in enumerate(coords)])
    if levels == 4:
        polys = [[_ring_array(r, f"{where}[{p}][{i}]") for i, r in enumerate(poly)] for p, poly in enumerate(coords)]
        return multipolygon([polygon(rings) for rings in polys])
    raise ParseError(
        f"{where}: expected vertices [[x, y], ...], rings [[[x, y], ...], ...] or polygons of rings, "
        f"got nesting depth {levels}"
    )


def _ring_array(ring, where: str) -> np.ndarray:
    """(m, 2 or 3) float array of one ring's vertices; ParseError / NonFiniteError naming the vertex.

    Non-finite values are refused here already: shapely cannot even hold a ring starting with NaN.
    """
    try:
        arr = np.asarray(ring)
        ok = arr.dtype.kind in "iuf" and arr.ndim == 2 and 2 <= arr.shape[1] <= 4
    except ValueError:  # ragged
        ok = False
    if not ok:
        for i, v in enumerate(ring if isinstance(ring, (list, tuple, np.ndarray)) else [ring]):
            if not _is_vertex(v):
                raise ParseError(f"{where}[{i}]: expected a vertex [x, y] of 2 to 4 numbers, got {_short(v)}")
        raise ParseError(f"{where}: expected a list of vertices [x, y], got {_short(ring)}")
    arr = arr.astype(float)[:, :3]
    finite = np.isfinite(arr).all(1)
    if not finite.all():
        i = int(np.flatnonzero(~finite)[0])
        raise NonFiniteError(f"{where}[{i}]: expected finite coordinates, got {_pt(arr[i])}")
    return arr


def _is_vertex(v) -> bool:
    numbers = (int, float, np.integer, np.floating)
    return (
        isinstance(v, (list, tuple, np.ndarray))
        and 2 <= len(v) <= 4
        and all(isinstance(x, numbers) and not isinstance(x, bool) for x in v)
    )


def polygon(rings: list[np.ndarray]) -> Polygon:
    """Polygon from rings, dropping empty ones; rings of 1-2 vertices are padded so that
    validation (not shapely) reports them."""
    rings = [r if len(r) >= 3 else np.concatenate([r, r[-1:].repeat(3 - len(r), 0)]) for r in rings if len(r)]
    if not rings:
        return Polygon()
    with np.errstate(invalid="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return Polygon(rings[0], rings[1:])


def multipolygon(polys: list[Polygon]) -> MultiPolygon:
    return MultiPolygon([p for p in polys if not p.is_empty])
