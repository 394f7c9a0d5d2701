"""Reading and validating polygons: every input form becomes a normalised :class:`Domain`.

(Minimal version: shapely polygons and coordinate arrays. The full readers and validation
follow in their own change.)
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon

from .errors import GeometryTypeError, InputError

__all__ = ["Domain", "as_domain"]


@dataclass(frozen=True)
class Domain:
    """A validated polygonal domain.

    polygon     shapely MultiPolygon: shells counter-clockwise, holes clockwise, no repeated
                closing or consecutive duplicate vertices (collinear vertices kept)
    ring_names  one name per ring, part by part: part 0's shell, its holes, part 1's shell, ...
    edge_names  per ring, a tuple naming each of its edges, or None (optional, may be empty)
    properties  the input's properties (GeoJSON Feature properties), else {}
    """

    polygon: MultiPolygon
    ring_names: tuple[str, ...]
    edge_names: tuple = ()
    properties: dict = field(default_factory=dict)

    def rings(self) -> list[tuple[int, np.ndarray]]:
        """(part index, (n, 2) vertices without the closing repeat) for every ring, in ring order."""
        out = []
        for part, poly in enumerate(self.polygon.geoms):
            for ring in [poly.exterior, *poly.interiors]:
                out.append((part, np.asarray(ring.coords)[:-1, :2]))
        return out


def _normalise(poly: Polygon) -> Polygon:
    return shapely.geometry.polygon.orient(poly, 1.0)


def as_domain(geometry) -> Domain:
    """A validated Domain from a shapely (Multi)Polygon or an (n, 2) vertex array."""
    if isinstance(geometry, Domain):
        return geometry
    if isinstance(geometry, (Polygon, MultiPolygon)):
        geom = geometry
    else:
        try:
            geom = Polygon(np.asarray(geometry, dtype=float))
        except (TypeError, ValueError) as exc:
            raise GeometryTypeError(f"expected a polygon, got {type(geometry).__name__}: {exc}") from None
    if not geom.is_valid:
        raise InputError(f"invalid polygon: {shapely.is_valid_reason(geom)}")
    parts = [_normalise(p) for p in (geom.geoms if isinstance(geom, MultiPolygon) else [geom])]
    names, holes = [], 0
    for p in parts:
        names.append("outer")
        for _ in p.interiors:
            names.append(f"hole-{holes}")
            holes += 1
    return Domain(MultiPolygon(parts), tuple(names))
