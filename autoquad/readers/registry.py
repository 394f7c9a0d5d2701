"""The reader registry: which reader reads which Python type or file suffix, and the entry points.

A reader is ``read(obj, where) -> list[Feature]``: it splits ``obj`` into features and may leave
their geometry unparsed (a GeoJSON mapping, WKT text, WKB bytes) for :func:`read_geometry` to
parse when the feature is used; a reader of one in-memory geometry returns it parsed (shapely).
``where`` names ``obj`` in messages (None: the reader's default, e.g. "GeoJSON"). A reader of a
suffix gets a ``pathlib.Path``. Readers never validate (that is :mod:`autoquad.geometry`).
"""

from __future__ import annotations

import os
from dataclasses import replace
from typing import Any, Callable

from shapely.geometry.base import BaseGeometry

from ..errors import EmptyGeometryError, FormatError, GeometryTypeError, InputError, OptionError
from .feature import Feature

__all__ = ["Reader", "register", "read", "read_feature", "read_geometry", "reader_for_suffix", "select_layer", "suffixes"]

Reader = Callable[[Any, "str | None"], "list[Feature]"]

_TYPES: dict[type | str, Reader] = {}
_SUFFIXES: dict[str, tuple[Reader, str | None]] = {}


def register(read: Reader, *, types=(), suffixes=(), requires: str | None = None) -> Reader:
    """Use ``read`` for objects of ``types`` and for paths ending in ``suffixes``; returns ``read``.

    types     classes (the most derived registered class of an object wins), ABCs or
              runtime-checkable protocols (tried after the classes, in registration order), or
              'module.QualName' strings naming a class of a package that is not imported yet
    suffixes  file suffixes such as ".poly" (matched in lower case); a folder with a registered
              suffix (a FileGDB .gdb) goes to its reader too
    requires  the optional package the reader needs, as its pip install, e.g. "pyogrio (pip
              install autoquad[gis])": messages list such suffixes apart
    A later registration for the same type or suffix replaces the earlier one.
    """
    for key in types:
        _TYPES[key] = read
    for suffix in suffixes:
        _SUFFIXES[suffix.lower()] = (read, requires)
    return read


def suffixes() -> tuple[str, ...]:
    """Every registered file suffix, in registration order."""
    return tuple(_SUFFIXES)


def describe_suffixes() -> tuple[str, str]:
    """('.wkt, .geojson, .json', '; with pyogrio (pip install autoquad[gis]) also .gpkg, ...'):
    the suffixes readable as installed, and those that need an optional package."""
    core = [s for s, (_, requires) in _SUFFIXES.items() if requires is None]
    optional: dict[str, list[str]] = {}
    for s, (_, requires) in _SUFFIXES.items():
        if requires is not None:
            optional.setdefault(requires, []).append(s)
    extra = "".join(f"; with {requires} also {', '.join(group)}" for requires, group in optional.items())
    return ", ".join(core), extra


def reader_for_suffix(path) -> Reader:
    """The reader of ``path``'s suffix; FormatError naming the known suffixes if none."""
    suffix = path.suffix.lower()
    if suffix in _SUFFIXES:
        return _SUFFIXES[suffix][0]
    core, extra = describe_suffixes()
    raise FormatError(f"{path}: expected a {core} file, got suffix {suffix or 'none'!r}{extra}")


def _reader_for(obj) -> Reader | None:
    named = any(isinstance(key, str) for key in _TYPES)
    for cls in type(obj).__mro__:
        if cls in _TYPES:
            return _TYPES[cls]
        if named and f"{cls.__module__}.{cls.__qualname__}" in _TYPES:
            return _TYPES[f"{cls.__module__}.{cls.__qualname__}"]
    for key, read in _TYPES.items():
        if isinstance(key, type) and isinstance(obj, key):  # ABCs (os.PathLike), protocols
            return read
    return None


def read(obj, where: str | None = None) -> list[Feature]:
    """Every feature of ``obj``, any accepted input, numbered from 0; nothing validated."""
    reader = _reader_for(obj)
    if reader is None:
        raise GeometryTypeError(
            f"expected a polygon (shapely geometry, WKT, GeoJSON, file path or vertex array), "
            f"got {type(obj).__name__}"
        )
    return reader(obj, where)


def read_feature(obj, where: str | None = None, *, layer: str | None = None) -> Feature:
    """The one feature of ``obj``, its geometry parsed (shapely), not validated.

    layer  keep only the features of this drawing layer (``properties["layer"]``, matched
           ignoring case) first; OptionError naming the layers there are if none matches
    EmptyGeometryError for an empty collection; InputError for several features (the batch API
    meshes those); a feature's read error is raised. A geometry left unparsed is parsed now, its
    properties and CRS merged under the feature's own.
    """
    features = read(obj, where)
    name = where or _name(obj)
    if layer is not None:
        features = select_layer(features, layer, name)
    if len(features) != 1:
        if not features:
            raise EmptyGeometryError(f"{name}: expected one feature, got an empty collection")
        layers = [f.properties["layer"] for f in features if "layer" in f.properties]
        pick = f" (layers {', '.join(map(repr, layers))}): pick one with layer=, or" if layers else ";"
        raise InputError(
            f"{name}: expected exactly one feature, got {len(features)} features{pick} mesh several "
            f"features with the batch API (autoquad.batch), or as the regions of one mesh "
            f"(autoquad.mesh(..., regions=True), autoquad mesh --regions)"
        )
    feature = features[0]
    if feature.error is not None:
        raise feature.error
    if feature.geometry is None:
        raise EmptyGeometryError(f"{feature.where or feature.source}: expected a Polygon or MultiPolygon, got null")
    if isinstance(feature.geometry, BaseGeometry):
        return feature
    inner = read_feature(feature.geometry, feature.where)
    return replace(
        feature, geometry=inner.geometry, properties={**inner.properties, **feature.properties},
        crs=feature.crs if feature.crs is not None else inner.crs,
    )


def read_geometry(obj, where: str | None = None) -> tuple[BaseGeometry, dict]:
    """(shapely geometry, properties) of an input holding exactly one feature (:func:`read_feature`)."""
    feature = read_feature(obj, where)
    return feature.geometry, dict(feature.properties)


def select_layer(features: list[Feature], layer: str, name: str) -> list[Feature]:
    """The features on drawing layer ``layer`` (``properties["layer"]``, any case); OptionError if none."""
    wanted = str(layer).casefold()
    kept = [f for f in features if str(f.properties.get("layer", "")).casefold() == wanted]
    if kept:
        return kept
    layers = sorted({str(f.properties["layer"]) for f in features if "layer" in f.properties})
    if not layers:
        raise OptionError(f"{name}: layer={layer!r}: expected an input with layers (a DXF drawing), got one without")
    raise OptionError(f"{name}: layer={layer!r}: expected one of its layers with closed outlines, got none such; "
                      f"layers: {', '.join(map(repr, layers))}")


def _name(obj) -> str:
    """How a collection ``obj`` is named in messages when no ``where`` is given."""
    if isinstance(obj, (str, os.PathLike)):
        text = str(obj).strip()
        return "JSON text" if text[:1] in "{[" else text
    return "GeoJSON" if isinstance(obj, dict) else type(obj).__name__
