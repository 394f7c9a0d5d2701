"""Reading polygon input: every accepted form split into features and parsed, never validated.

    read(obj)              -> [Feature]              any accepted input, every feature in it
    read_feature(obj)      -> Feature                an input of exactly one feature, parsed
    read_geometry(obj)     -> (geometry, properties)  the same, as a pair
    read_features(inputs)  -> [Feature]              files and folders (batches), numbered over all
    read_collection(obj)   -> [Feature]              the members of a collection (regions): read(obj),
                                                     GeometryCollections and lists split too

A :class:`Feature` holds one geometry with its id, properties, source (``path#n``) and the name
messages give it (``x.geojson.features[3].geometry``). Collection readers leave each geometry
unparsed until it is used (batches parse in their workers; one bad feature fails alone);
:func:`read_geometry` parses it. Validation is :func:`autoquad.geometry.validate`.

Accepted, one module per source, chosen by the Python type or the file suffix:

    module       reads                                                     registered for
    shapes       shapely geometries as they are (validation judges the     BaseGeometry,
                 type); WKB bytes                                          bytes
    coordinates  an (n, 2) vertex array or list; rings [shell, hole, ...]  list, tuple,
                 each a list of [x, y] (earcut format); a list of polygons ndarray
    geojson      GeoJSON Polygon, MultiPolygon, Feature, FeatureCollection dict, __geo_interface__,
                 as dicts, ``__geo_interface__`` or .geojson / .json files .geojson, .json
    wkt          WKT text (line and column in messages); .wkt files        WKT (a str), .wkt
    text         a string: an existing file's or folder's path, else JSON  str
                 or WKT
    files        a path: its suffix's reader; a folder: its entries with   os.PathLike
                 a registered suffix
    vector       GeoPackage, Shapefile, FlatGeobuf, ... (optional pyogrio) .gpkg, .shp, .fgb, ...
    poly         Triangle's .poly PSLG: one feature per regional attribute .poly
    drawings     DXF and SVG outlines through trimesh: a feature per DXF   .dxf, .svg
                 layer, arcs to a chordal tolerance (optional networkx, ...)
    feature      a Feature reads as itself                                 Feature
    frames       GeoDataFrame / GeoSeries rows: index label as id, the     geopandas types
                 frame's CRS (geopandas imported only if one is passed)    (by name)

A new reader is one module with ``read(obj, where) -> list[Feature]`` and one line below, e.g.
``register(poly.read, suffixes=(".poly",))`` (below) or ``register(frames.read,
types=("geopandas.geodataframe.GeoDataFrame",))`` (see :func:`registry.register`). An unknown
suffix is a FormatError naming the known ones.
"""

from __future__ import annotations

import os

import numpy as np
from shapely.geometry.base import BaseGeometry

from . import coordinates, drawings, feature, files, frames, geojson, poly, shapes, text, vector, wkt
from .collection import read_collection
from .feature import Feature
from .files import read_features
from .registry import read, read_feature, read_geometry, register, suffixes

__all__ = ["Feature", "read", "read_collection", "read_feature", "read_geometry", "read_features", "register", "suffixes"]

register(shapes.read, types=(BaseGeometry,))
register(shapes.read_wkb, types=(bytes, bytearray, memoryview))
register(coordinates.read, types=(list, tuple, np.ndarray))
register(geojson.read, types=(dict,))
register(geojson.read_interface, types=(geojson.GeoInterface,))
register(text.read, types=(str,))
register(wkt.read, types=(wkt.WKT,))
register(feature.read, types=(Feature,))
register(frames.read, types=frames.TYPES)
register(files.read, types=(os.PathLike,))
register(wkt.read_file, suffixes=(".wkt",))
register(geojson.read_file, suffixes=(".geojson", ".json"))
register(vector.read, suffixes=vector.SUFFIXES, requires=vector.REQUIRES)
register(poly.read, suffixes=(".poly",))
register(drawings.read, suffixes=drawings.SUFFIXES, requires=drawings.REQUIRES)
