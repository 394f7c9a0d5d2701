"""Vector files GDAL reads (GeoPackage, Shapefile, FlatGeobuf, ...) through the optional pyogrio.

pyogrio is imported when such a file is read; without it the reader says which pip install adds
it. Each feature keeps its geometry as WKB (parsed when used) and its attribute columns as
properties; its id is the ``id`` column, else the layer's fid; its ``crs`` the layer's CRS
(pyogrio gives "EPSG:n" where GDAL knows the code, else WKT), None if the layer has none.
"""

from __future__ import annotations

from ..crs import normalise
from ..errors import FormatError, InputError, ParseError
from .feature import Feature
from .files import resolved

__all__ = ["SUFFIXES", "REQUIRES", "read"]

SUFFIXES = (".gpkg", ".shp", ".fgb", ".gml", ".kml", ".gpx", ".sqlite", ".gdb", ".tab", ".mif", ".geojsonl")
REQUIRES = "pyogrio (pip install autoquad[gis])"


def read(path, where: str | None = None) -> list[Feature]:
    """The features of the first layer of the vector file ``path``, numbered ``path#n``."""
    where = where or str(path)
    if not path.exists():
        raise FormatError(f"file not found: {str(path)!r} (looked for {resolved(path)})")
    try:
        from pyogrio.raw import read as read_layer
    except ImportError:
        raise InputError(
            f"{path}: expected a .geojson, .json or .wkt file or a folder of them; {path.suffix} files "
            "need the optional pyogrio package (pip install autoquad[gis])"
        ) from None
    try:
        meta, fids, wkb, columns = read_layer(str(path), return_fids=True)
    except Exception as exc:  # pyogrio raises its own DataSourceError, DataLayerError, ...
        raise ParseError(f"{where}: cannot read as a vector file: {type(exc).__name__}: {exc}") from None
    names = list(meta["fields"])
    crs = normalise(meta.get("crs"), f"{where}: layer CRS")
    out = []
    for k in range(len(wkb)):
        props = {name: _plain(col[k]) for name, col in zip(names, columns)}
        fid = props.get("id", fids[k])
        geometry = None if wkb[k] is None else bytes(wkb[k])
        out.append(Feature(k, str(fid), f"{where}#{k}", geometry, props, where=f"{where}#{k}", crs=crs))
    return out


def _plain(value):
    """A JSON-friendly Python value from a numpy scalar."""
    return value.item() if hasattr(value, "item") else value
