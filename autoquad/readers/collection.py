"""Collections read member by member: the regions of one mesh (``autoquad.mesh(..., regions=True)``).

    read_collection(obj) -> [Feature]      one feature per member, numbered from 0

Like :func:`autoquad.readers.read` (a FeatureCollection, a vector file's layer, a ``.poly``
file, ... give their features), and besides:

- a list or tuple of inputs of their own (shapely geometries, GeoJSON dicts, WKT or JSON text,
  paths, Features): the features of every item in turn (``where``: ``list[k]``);
- polygons given as coordinates (a list of polygons of rings, the 4-level form that reads as one
  MultiPolygon alone): one feature per polygon;
- a GeometryCollection (shapely, GeoJSON, WKT; in memory, as text or as a file's whole content):
  one feature per member, without properties. A Feature with properties whose geometry is a
  GeometryCollection stays one feature (and is refused as not a polygon when read).

Nothing is validated here; a member that cannot be parsed raises its ParseError when read.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
from shapely.geometry.base import BaseGeometry

from ..errors import ParseError
from ..messages import short
from . import coordinates, geojson, registry, wkt
from .feature import Feature

__all__ = ["read_collection"]


def read_collection(obj, where: str | None = None) -> list[Feature]:
    """Every member of ``obj`` as a feature, numbered from 0 (see the module doc)."""
    if isinstance(obj, (list, tuple)) and obj and not _is_coordinates(obj[0]):
        name = where or "list"
        features = [f for k, item in enumerate(obj) for f in _members(item, f"{name}[{k}]")]
    elif isinstance(obj, (list, tuple, np.ndarray)) and len(obj) and coordinates.depth(obj) == 4:
        name = where or "coordinates"
        features = [
            Feature(k, None, f"{name}[{k}]", coordinates.parse(poly, f"{name}[{k}]", 3), where=f"{name}[{k}]")
            for k, poly in enumerate(obj)
        ]
    else:
        features = _members(obj, where)
    return [replace(f, index=k) for k, f in enumerate(features)]


def _is_coordinates(item) -> bool:
    """Whether a list's item is part of a coordinate list (a number, a vertex, a ring, ...)."""
    if isinstance(item, np.ndarray):
        return True
    if isinstance(item, (list, tuple)):
        return not item or _is_coordinates(item[0])
    return isinstance(item, (int, float, np.number)) and not isinstance(item, bool)


def _members(obj, where: str | None) -> list[Feature]:
    """The features of one input, a GeometryCollection split into its members."""
    if isinstance(obj, str) and not _is_path(obj):
        text = obj.strip()
        if text.startswith("{"):
            return _members(geojson.load(text, where or "JSON text"), where or "JSON text")
        if wkt.is_collection(text):
            return _wkt_members(text, where or "WKT")
    if isinstance(obj, dict) and obj.get("type") == "GeometryCollection":
        return _geojson_members(obj, where or "GeoJSON")
    if isinstance(obj, BaseGeometry) and obj.geom_type == "GeometryCollection":
        name = where or "GeometryCollection"
        return [Feature(k, None, f"{name}.geoms[{k}]", g, where=f"{name}.geoms[{k}]") for k, g in enumerate(obj.geoms)]
    out = []
    for feature in registry.read(obj, where):
        out += [feature] if feature.properties else _split(feature)
    return out


def _split(feature: Feature) -> list[Feature]:
    """A feature without properties holding a GeometryCollection (a file's whole content) as its members."""
    raw, name = feature.geometry, feature.where or feature.source
    if isinstance(raw, dict) and raw.get("type") == "GeometryCollection":
        return _geojson_members(raw, name)
    if isinstance(raw, str) and wkt.is_collection(raw):
        return _wkt_members(raw, name)
    if isinstance(raw, BaseGeometry) and raw.geom_type == "GeometryCollection":
        return _members(raw, name)
    return [feature]


def _geojson_members(data: dict, where: str) -> list[Feature]:
    members = data.get("geometries")
    if not isinstance(members, list):
        raise ParseError(f"{where}.geometries: expected a list of geometries, got {short(members)}")
    return [Feature(k, None, f"{where}.geometries[{k}]", g, where=f"{where}.geometries[{k}]") for k, g in enumerate(members)]


def _wkt_members(text: str, where: str) -> list[Feature]:
    return [Feature(k, None, f"{where}.geoms[{k}]", g, where=f"{where}.geoms[{k}]")
            for k, g in enumerate(wkt.parse_members(text, where))]


def _is_path(text: str) -> bool:
    """Whether ``text`` names an existing file or folder (then its suffix's reader reads it)."""
    if len(text) >= 4096 or any(c in text for c in "\n({"):
        return False
    try:
        return Path(text).exists()
    except (OSError, ValueError):
        return False
