"""shapely geometries, taken as they are, and WKB bytes (what pyogrio reads)."""

from __future__ import annotations

import shapely
from shapely.geometry.base import BaseGeometry

from ..errors import ParseError
from .feature import Feature

__all__ = ["read", "read_wkb"]


def read(geometry: BaseGeometry, where: str | None = None) -> list[Feature]:
    """A shapely geometry is one feature, unchanged (validation judges its type)."""
    return [Feature(0, None, where or geometry.geom_type, geometry, where=where)]


def read_wkb(data: bytes, where: str | None = None) -> list[Feature]:
    """The one feature of WKB bytes, parsed."""
    where = where or "WKB"
    try:
        geometry = shapely.from_wkb(bytes(data))
    except shapely.errors.ShapelyError as exc:
        raise ParseError(f"{where}: expected a WKB geometry, got bytes that do not parse: {exc}") from None
    return [Feature(0, None, where, geometry, where=where)]
