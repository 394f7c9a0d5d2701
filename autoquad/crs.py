"""Coordinate reference systems: naming them, projecting polygons, and warning about sizes.

    normalise(crs)                  -> "EPSG:2263" | WKT | PROJ string | None   (no pyproj needed)
    project(geometry, source, target) -> geometry in ``target``            (needs pyproj)
    is_geographic(crs)              -> True | False | None (unknown)
    check_size(polygon, size, crs)  warns with a SizeWarning when ``size`` cannot be meant

A CRS is kept as a string: an authority code ``"EPSG:32632"`` where the input names one (GeoJSON's
``urn:ogc:def:crs:EPSG::2263`` becomes ``"EPSG:2263"``), else the WKT or PROJ text given; a
``pyproj.CRS`` becomes its ``to_string()``. So a Mesh carries its CRS without pyproj, and files hold
it as text. pyproj (``pip install autoquad[geo]``) is imported only to project (``to_crs``) and to
tell whether a CRS is geographic (missing, a DependencyError); without it the common geographic codes (EPSG:4326, OGC:CRS84,
...) are still known.

``target="utm"`` picks the WGS 84 / UTM zone (EPSG:326zz north, 327zz south) of the polygon's
centre, the usual choice for meshing longitude/latitude data in metres.
"""

from __future__ import annotations

import re
import warnings
from functools import lru_cache

import numpy as np
import shapely

from .errors import NonFiniteError, OptionError
from .extras import require
from .messages import caller_level

__all__ = ["SizeWarning", "normalise", "project", "is_geographic", "utm_zone", "check_size"]

_URN = re.compile(r"^urn:ogc:def:crs:([A-Za-z_0-9]+):[^:]*:([A-Za-z_0-9.]+)$")
_CODE = re.compile(r"^([A-Za-z]+(?:_\d+)?):([A-Za-z_0-9.]+)$")
_GEOGRAPHIC = {"EPSG:4326", "OGC:CRS84", "EPSG:4269", "OGC:CRS83", "EPSG:4267", "OGC:CRS27", "EPSG:4258",
               "EPSG:4283", "EPSG:4612", "EPSG:4674", "EPSG:4490", "EPSG:4979", "EPSG:4937"}


class SizeWarning(UserWarning):
    """A ``size`` that cannot be what the user meant: larger than the domain, or in degrees."""


def normalise(crs, where: str = "crs") -> str | None:
    """The CRS ``crs`` as autoquad keeps it: None, an ``"AUTHORITY:CODE"`` string, or WKT / PROJ text.

    Accepts None, an EPSG code (int), a string (authority code, OGC URN, WKT, PROJ) or a
    ``pyproj.CRS`` (anything with ``to_wkt``); OptionError naming ``where`` for anything else.
    """
    if crs is None:
        return None
    if isinstance(crs, (int, np.integer)) and not isinstance(crs, bool):
        return f"EPSG:{int(crs)}"
    if isinstance(crs, str):
        text = crs.strip()
        if not text:
            return None
        urn = _URN.match(text)
        if urn:
            return f"{urn.group(1).upper()}:{urn.group(2)}"
        code = _CODE.match(text)
        return f"{code.group(1).upper()}:{code.group(2)}" if code else text
    if hasattr(crs, "to_wkt"):
        text = crs.to_string() if hasattr(crs, "to_string") else crs.to_wkt()
        return normalise(text, where)
    raise OptionError(
        f"{where}: expected a CRS (e.g. 'EPSG:32632', an EPSG code, WKT or a pyproj.CRS), got {type(crs).__name__}"
    )


def _crs(pyproj, crs: str, where: str):
    try:
        return pyproj.CRS.from_user_input(crs)
    except pyproj.exceptions.CRSError as exc:
        raise OptionError(f"{where}: expected a CRS pyproj knows, got {crs!r} ({exc})") from None


def is_geographic(crs: str | None) -> bool | None:
    """Whether ``crs`` has longitude/latitude axes; None if unknown (no CRS, or pyproj cannot tell)."""
    if crs is None:
        return None
    if crs in _GEOGRAPHIC:
        return True
    try:
        import pyproj
    except ImportError:
        return None
    try:
        return bool(pyproj.CRS.from_user_input(crs).is_geographic)
    except pyproj.exceptions.CRSError:
        return None


def utm_zone(lon: float, lat: float) -> str:
    """The WGS 84 / UTM zone holding longitude ``lon``, latitude ``lat``: "EPSG:326zz" or "EPSG:327zz"."""
    zone = int(np.clip(np.floor((lon + 180.0) / 6.0) + 1, 1, 60))
    return f"EPSG:{(32600 if lat >= 0 else 32700) + zone}"


@lru_cache(maxsize=64)
def _transformer(source: str, target: str, where: str = "to_crs"):
    """The pyproj Transformer from ``source`` to ``target`` (x = easting / longitude first), or
    None where they are the same CRS; cached, as building one costs milliseconds."""
    pyproj = require("pyproj", f"{where}={target!r}")
    src, dst = _crs(pyproj, source, "crs"), _crs(pyproj, target, where)
    return None if src == dst else pyproj.Transformer.from_crs(src, dst, always_xy=True)


def _lonlat_centre(geometry, source: str) -> tuple[float, float]:
    point = shapely.centroid(shapely.envelope(geometry))
    to_lonlat = _transformer(source, "EPSG:4326", "crs")
    if to_lonlat is None:
        return point.x, point.y
    lon, lat = to_lonlat.transform(point.x, point.y)
    return float(lon), float(lat)


def project(geometry, source: str | None, target, where: str = "to_crs"):
    """``geometry`` (shapely) projected from CRS ``source`` to ``target``, and the target as kept.

    Returns (geometry, target string). ``target`` may be any form :func:`normalise` takes, or
    "utm". DependencyError without pyproj; OptionError for an unknown CRS or a missing ``source``;
    NonFiniteError naming the first vertex the projection cannot map.
    """
    require("pyproj", f"{where}={target!r}")  # missing pyproj first, before any other complaint
    if source is None:
        raise OptionError(
            f"{where}: expected the input's CRS, got none: the input declares no CRS; pass crs= as well, "
            "e.g. crs='EPSG:4326' for longitude/latitude"
        )
    if isinstance(target, str) and target.strip().lower() == "utm":
        target = utm_zone(*_lonlat_centre(geometry, source))
    target = normalise(target, where)
    if target is None:
        return geometry, source
    transformer = _transformer(source, target, where)
    if transformer is None:
        return geometry, target
    bad: list[np.ndarray] = []

    def forward(xy: np.ndarray) -> np.ndarray:
        x, y = transformer.transform(xy[:, 0], xy[:, 1], errcheck=False)
        out = np.column_stack([x, y])
        failed = ~np.isfinite(out).all(axis=1)
        if failed.any():
            bad.append(xy[np.flatnonzero(failed)[0]])
        return out

    projected = shapely.transform(geometry, forward)
    if bad:
        x, y = bad[0]
        raise NonFiniteError(
            f"{where}: projecting from {source} to {target}, expected finite coordinates, got none for the "
            f"vertex ({x:.12g}, {y:.12g}) (outside the area {target} covers?)"
        )
    return projected, target


def fits_lonlat(bounds) -> bool:
    """Whether bounds (xmin, ymin, xmax, ymax) lie within longitude [-180, 180] and latitude [-90, 90]."""
    xmin, ymin, xmax, ymax = bounds
    return -180.0 <= xmin and xmax <= 180.0 and -90.0 <= ymin and ymax <= 90.0


def check_size(polygon, size, crs: str | None) -> None:
    """Warn (SizeWarning) when ``size`` cannot be meant for ``polygon`` in CRS ``crs``.

    - a geographic CRS with any size: elements would be sized in degrees;
    - a number larger than the domain's extent (the longer side of its bounding box): one element
      across; where the CRS is unknown and the coordinates fit longitude/latitude ranges, the
      message names degrees and ``to_crs`` as the likely cause.
    Callable sizes are checked only against a geographic CRS.
    """
    if size is None:
        return
    xmin, ymin, xmax, ymax = polygon.bounds
    extent = max(xmax - xmin, ymax - ymin)
    hint = (
        f"project it first: to_crs='utm' (here {utm_zone((xmin + xmax) / 2, (ymin + ymax) / 2)}) or another "
        "projected CRS, with size in its units (metres for UTM)"
    )
    geographic = is_geographic(crs)
    number = isinstance(size, (int, float, np.number)) and not isinstance(size, bool)
    if geographic:
        what = f"size={size!r}" if number else "a size function"
        warnings.warn(
            f"{what} is in degrees: the domain's CRS {crs} is geographic (longitude/latitude), and a degree "
            f"is no fixed length (one of longitude shrinks towards the poles); {hint}",
            SizeWarning, stacklevel=caller_level(),
        )
        return
    if not number or size <= extent:
        return
    message = (
        f"size={size!r} is larger than the domain itself ({xmax - xmin:.6g} x {ymax - ymin:.6g} across): "
        "every element would span the whole domain"
    )
    if crs is None and fits_lonlat(polygon.bounds):
        message += (
            "; its coordinates fit longitude/latitude ranges, so they are probably degrees while size is "
            f"in metres: pass crs='EPSG:4326' and {hint}"
        )
    else:
        message += f" (CRS {crs})" if crs is not None else "; check the units of size and coordinates"
    warnings.warn(message, SizeWarning, stacklevel=caller_level())
