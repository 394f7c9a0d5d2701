"""GeoJSON: dicts, JSON text and .geojson / .json files; objects with ``__geo_interface__``.

A Polygon or MultiPolygon read alone is parsed; a Feature or FeatureCollection becomes its
features, each geometry left as its mapping and parsed when used, so that a batch parses in its
workers and one bad feature fails alone. Members of a collection that are bare geometries are
features without properties. Messages give the JSON path: ``x.geojson.features[3].geometry
.coordinates[0][2]: expected a vertex [x, y] of 2 to 4 numbers, got [1, "a"]``. JSON text or a
.json file holding a list is a coordinate list (see :mod:`.coordinates`).

A ``crs`` member (GeoJSON 2008; RFC 7946 dropped it, but GDAL still writes it for projected data:
``{"type": "name", "properties": {"name": "urn:ogc:def:crs:EPSG::2263"}}``) becomes the features'
``crs`` ("EPSG:2263"); a Feature's own member overrides its collection's. Without one the CRS is
unknown (None): many users keep engineering coordinates in GeoJSON.
"""

from __future__ import annotations

import json
from typing import Protocol, runtime_checkable

from shapely.geometry.base import BaseGeometry

from ..crs import normalise
from ..errors import GeometryTypeError, ParseError
from ..messages import short as _short
from . import coordinates
from .feature import Feature
from .files import read_text

__all__ = ["GeoInterface", "read", "read_interface", "read_text_json", "read_file", "features", "parse", "crs_of", "load"]

_OTHER_GEOMETRIES = {"Point", "MultiPoint", "LineString", "MultiLineString", "GeometryCollection"}


@runtime_checkable
class GeoInterface(Protocol):
    """Any object exposing ``__geo_interface__`` (a GeoJSON mapping)."""

    __geo_interface__: dict


def read(data, where: str | None = None) -> list[Feature]:
    """The features of a GeoJSON object (a dict); a lone geometry parsed."""
    where = where or "GeoJSON"
    if _type(data, where) in ("Feature", "FeatureCollection"):
        return features(data, where)
    return [Feature(0, None, where, parse(data, where), where=where, crs=crs_of(data, where))]


def read_interface(obj, where: str | None = None) -> list[Feature]:
    """The features of ``obj.__geo_interface__``, named after the object's type."""
    return read(obj.__geo_interface__, where or type(obj).__name__)


def read_text_json(text: str, where: str | None = None) -> list[Feature]:
    """The features of JSON text: a GeoJSON object, or a coordinate list (parsed)."""
    where = where or "JSON text"
    data = load(text, where)
    if isinstance(data, list):
        return coordinates.read(data, f"{where}: coordinates")
    return read(data, where)


def read_file(path, where: str | None = None) -> list[Feature]:
    """The features of a .geojson / .json file, numbered ``path#n``; a coordinate list is one
    feature named by the file's stem."""
    where = where or str(path)
    data = load(read_text(path), where)
    if isinstance(data, list):
        return [Feature(0, path.stem, str(path), coordinates.parse(data, f"{where}: coordinates"), where=where)]
    return features(data, where)


def features(data, where: str) -> list[Feature]:
    """The features of a FeatureCollection, Feature or geometry object, geometries unparsed."""
    if _type(data, where) != "FeatureCollection":
        return [_feature(data, where, 0, f"{where}#0", None)]
    crs = crs_of(data, where)
    members = data.get("features")
    if not isinstance(members, list):
        raise ParseError(f"{where}.features: expected a list of features, got {_short(members)}")
    return [_feature(item, f"{where}.features[{k}]", k, f"{where}#{k}", crs) for k, item in enumerate(members)]


def _feature(item, where: str, index: int, source: str, crs: str | None) -> Feature:
    """One Feature from a collection member (``crs``: its collection's); a malformed member
    becomes a Feature with its error."""
    if not isinstance(item, dict) or not isinstance(item.get("type"), str):
        return Feature(index, None, source, None, {}, ParseError(f"{where}: expected a GeoJSON Feature, got {_short(item)}"))
    try:
        crs = crs_of(item, where) or crs
    except ParseError as exc:
        return Feature(index, None, source, None, {}, exc)
    if item["type"] != "Feature":
        return Feature(index, None, source, item, {}, where=where, crs=crs)
    props = item.get("properties") or {}
    if not isinstance(props, dict):
        error = ParseError(f"{where}.properties: expected an object or null, got {_short(props)}")
        return Feature(index, None, source, None, {}, error)
    fid = item.get("id")
    fid = props.get("id") if fid is None else fid
    return Feature(
        index, None if fid is None else str(fid), source, item.get("geometry"), dict(props),
        where=f"{where}.geometry", crs=crs,
    )


def crs_of(data: dict, where: str) -> str | None:
    """The CRS a GeoJSON object's ``crs`` member names, or None without one; ParseError if malformed.

    Named CRSs (``{"type": "name", "properties": {"name": ...}}``) and the older
    ``{"type": "EPSG", "properties": {"code": n}}``; linked ones cannot be resolved offline.
    """
    member = data.get("crs")
    if member is None:
        return None
    props = member.get("properties") if isinstance(member, dict) else None
    if isinstance(props, dict) and member.get("type") == "name" and isinstance(props.get("name"), str):
        return normalise(props["name"], f"{where}.crs")
    if isinstance(props, dict) and member.get("type") == "EPSG" and isinstance(props.get("code"), int):
        return normalise(props["code"], f"{where}.crs")
    raise ParseError(
        f"{where}.crs: expected a named CRS {{\"type\": \"name\", \"properties\": {{\"name\": \"EPSG:4326\"}}}}, "
        f"got {_short(member)}"
    )


def parse(data: dict, where: str) -> BaseGeometry:
    """The shapely (Multi)Polygon of a GeoJSON geometry object."""
    kind = data["type"]
    if kind in _OTHER_GEOMETRIES:
        raise GeometryTypeError(f"{where}: expected a Polygon or MultiPolygon, got a {kind}")
    if kind not in ("Polygon", "MultiPolygon"):
        raise ParseError(f"{where}.type: expected a GeoJSON type such as 'Polygon', got {kind!r}")
    coords = data.get("coordinates")
    levels = 3 if kind == "Polygon" else 4
    if not isinstance(coords, (list, tuple)):
        raise ParseError(f"{where}.coordinates: expected a list, got {_short(coords)}")
    if coords and coordinates.depth(coords) != levels:
        raise ParseError(
            f"{where}.coordinates: expected a {kind}'s {levels}-level nested list "
            f"({'rings' if levels == 3 else 'polygons of rings'} of [x, y]), got {coordinates.depth(coords)} levels"
        )
    return coordinates.parse(coords, f"{where}.coordinates", levels)


def _type(data, where: str) -> str:
    if not isinstance(data, dict) or not isinstance(data.get("type"), str):
        raise ParseError(f"{where}: expected a GeoJSON object with a 'type' member, got {_short(data)}")
    return data["type"]


def load(text: str, where: str):
    """The JSON value of ``text``; a ParseError with line and column if it is malformed."""
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise ParseError(f"{where}: malformed JSON at line {exc.lineno}, column {exc.colno}: {exc.msg}") from None
