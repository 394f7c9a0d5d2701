"""WKT text: a small recursive-descent reader for POLYGON / MULTIPOLYGON with line and column.

    POLYGON ((0 0, 4 0, 4 3, 0 3, 0 0), (1 1, 1 2, 2 2, 2 1, 1 1))
    MULTIPOLYGON Z (((0 0 1, ...)))      SRID=4326;POLYGON (...)      POLYGON EMPTY

Keywords in any case; Z, M and ZM (m dropped); other geometry types are a GeometryTypeError;
a GEOMETRYCOLLECTION of polygons is read member by member by :func:`parse_members` (regions);
malformed text a ParseError "malformed WKT at line l, column c: expected ..., got ...".
"""

from __future__ import annotations

import re

import numpy as np
import shapely
import shapely.errors
from shapely.geometry.base import BaseGeometry

from ..errors import GeometryTypeError, NonFiniteError, ParseError
from ..messages import pt as _pt
from .coordinates import multipolygon, polygon
from .feature import Feature
from .files import read_text

__all__ = ["WKT", "read", "read_file", "parse", "parse_members", "is_wkt", "is_collection"]


class WKT(str):
    """Text known to be WKT (a .wkt file's content): read as WKT, never as a path or JSON."""


def read(text: str, where: str | None = None) -> list[Feature]:
    """The one feature of a WKT text, parsed."""
    where = where or "WKT"
    return [Feature(0, None, where, parse(text, where), where=where)]


def read_file(path, where: str | None = None) -> list[Feature]:
    """A .wkt file: one feature named by the file's stem, its text parsed when used."""
    where = where or str(path)
    return [Feature(0, path.stem, str(path), WKT(read_text(path).rstrip()), where=where)]


def is_wkt(text: str) -> bool:
    """Whether ``text`` starts like WKT (a geometry keyword, perhaps after SRID=n;)."""
    word = re.match(r"(?:SRID\s*=\s*\d+\s*;)?\s*([A-Za-z]+)", text)
    return bool(word and _wkt_type(word.group(1)))


def parse(text: str, where: str) -> BaseGeometry:
    """The Polygon or MultiPolygon of WKT ``text``; messages start with ``where``.

    Well-formed polygonal text with finite coordinates is read by GEOS (20x faster on long
    coastlines); everything else by the reader below, which says what is wrong and where.
    """
    return _geos_polygonal(text) or _WKTReader(text, where).geometry()


def _geos_polygonal(text: str) -> BaseGeometry | None:
    """GEOS's reading of ``text`` when it is a non-empty Polygon or MultiPolygon with finite
    coordinates and no SRID prefix, else None (the reader below decides and explains)."""
    head = text[:20].upper()
    if not (head.lstrip().startswith("POLYGON") or head.lstrip().startswith("MULTIPOLYGON")) or "EMPTY" in text.upper():
        return None
    try:
        geom = shapely.from_wkt(text)
    except shapely.errors.GEOSException:
        return None
    if geom.geom_type not in ("Polygon", "MultiPolygon") or not np.isfinite(shapely.get_coordinates(geom, include_z=True)).all():
        return None
    return geom


def is_collection(text: str) -> bool:
    """Whether ``text`` starts like a WKT GEOMETRYCOLLECTION (perhaps after SRID=n;)."""
    word = re.match(r"(?:SRID\s*=\s*\d+\s*;)?\s*([A-Za-z]+)", text)
    return bool(word and (_wkt_type(word.group(1)) or ("",))[0] == "GEOMETRYCOLLECTION")


def parse_members(text: str, where: str) -> list[BaseGeometry]:
    """The members of a WKT GEOMETRYCOLLECTION of Polygons and MultiPolygons, in order."""
    return _WKTReader(text, where).members()


_WKT_TYPES = {
    "POINT", "LINESTRING", "LINEARRING", "POLYGON", "MULTIPOINT", "MULTILINESTRING",
    "MULTIPOLYGON", "GEOMETRYCOLLECTION", "TRIANGLE", "TIN", "POLYHEDRALSURFACE",
    "CIRCULARSTRING", "COMPOUNDCURVE", "CURVEPOLYGON", "MULTICURVE", "MULTISURFACE",
}


def _wkt_type(word: str) -> tuple[str, str] | None:
    """(type, dims) of a WKT keyword such as 'POLYGON' or 'POLYGONZ', else None."""
    name = word.upper()
    for dims in ("", "ZM", "Z", "M"):
        base = name[: len(name) - len(dims)]
        if name.endswith(dims) and base in _WKT_TYPES:
            return base, dims
    return None


_TOKEN = re.compile(r"\s*(?:([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)|([A-Za-z]+)|([(),;=])|(\S))")


class _WKTReader:
    def __init__(self, text: str, source: str):
        self.text, self.source = text, source
        self.tokens = []  # (kind, value, offset): kind in num / word / punct
        pos = 0
        while True:
            m = _TOKEN.match(text, pos)
            if not m or m.end() == pos:
                break
            pos = m.end()
            if m.group(4):
                self._fail(f"unexpected character {m.group(4)!r}", m.start(4))
            kind = "num" if m.group(1) else "word" if m.group(2) else "punct"
            value = m.group(1) or m.group(2) or m.group(3)
            if kind == "word" and value.lower() in ("nan", "inf", "infinity"):
                kind = "num"
            self.tokens.append((kind, value, m.start(1) if m.group(1) else m.start(2) if m.group(2) else m.start(3)))
        self.i = 0

    def _fail(self, what: str, offset: int | None = None, error: type = ParseError):
        offset = len(self.text) if offset is None else offset
        line = self.text.count("\n", 0, offset) + 1
        column = offset - (self.text.rfind("\n", 0, offset) + 1) + 1
        prefix = "malformed WKT at " if error is ParseError else ""
        raise error(f"{self.source}: {prefix}line {line}, column {column}: {what}")

    def peek(self):
        return self.tokens[self.i] if self.i < len(self.tokens) else ("end", "end of input", None)

    def take(self, expected: str):
        kind, value, offset = self.peek()
        if value.upper() != expected:
            self._fail(f"expected {expected!r}, got {value!r}", offset)
        self.i += 1

    def geometry(self) -> BaseGeometry:
        self._srid()
        geom = self._polygonal(self.source)
        self._end()
        return geom

    def members(self) -> list[BaseGeometry]:
        """GEOMETRYCOLLECTION [Z|M|ZM] (member, ...) or EMPTY, every member a (Multi)Polygon."""
        self._srid()
        kind, value, offset = self.peek()
        if kind != "word" or (_wkt_type(value) or ("",))[0] != "GEOMETRYCOLLECTION":
            self._fail(f"expected GEOMETRYCOLLECTION, got {value!r}", offset)
        self.i += 1
        if self.peek()[1].upper() in ("Z", "M", "ZM"):
            self.i += 1
        found: list[BaseGeometry] = []
        self.nested(lambda: found.append(self._polygonal(f"{self.source}.geoms[{len(found)}]")))
        self._end()
        return found

    def _srid(self) -> None:
        if self.peek()[1].upper() == "SRID":
            self.i += 1
            self.take("=")
            if self.peek()[0] != "num":
                self._fail(f"expected an SRID number, got {self.peek()[1]!r}", self.peek()[2])
            self.i += 1
            self.take(";")

    def _end(self) -> None:
        if self.peek()[0] != "end":
            self._fail(f"expected end of input after the geometry, got {self.peek()[1]!r}", self.peek()[2])

    def _polygonal(self, where: str) -> BaseGeometry:
        """One POLYGON or MULTIPOLYGON; ``where`` names it in a GeometryTypeError."""
        kind, value, offset = self.peek()
        if kind != "word" or not _wkt_type(value):
            self._fail(f"expected a geometry type such as POLYGON or MULTIPOLYGON, got {value!r}", offset)
        name, dims = _wkt_type(value)
        if name not in ("POLYGON", "MULTIPOLYGON"):
            raise GeometryTypeError(f"{where}: expected a Polygon or MultiPolygon, got a {name} (WKT)")
        self.i += 1
        if not dims and self.peek()[1].upper() in ("Z", "M", "ZM"):
            dims = self.peek()[1].upper()
            self.i += 1
        width = {"": (2, 3), "Z": (3,), "M": (3,), "ZM": (4,)}[dims]
        ring = lambda: self.nested(lambda: self.coordinate(width, dims))  # noqa: E731
        if name == "POLYGON":
            return polygon(self.nested(ring))
        return multipolygon([polygon(rings) for rings in self.nested(lambda: self.nested(ring))])

    def nested(self, item) -> list:
        """'EMPTY' -> [] or '(' item {',' item} ')' -> list of items (an array for coordinates)."""
        if self.peek()[1].upper() == "EMPTY":
            self.i += 1
            return []
        self.take("(")
        items, starts = [], []
        while not items or self.peek()[1] == ",":
            self.i += bool(items)
            starts.append(self.peek()[2])
            items.append(item())
        self.take(")")
        if not isinstance(items[0], tuple):
            return items
        odd = [k for k, c in enumerate(items) if len(c) != len(items[0])]
        if odd:
            k = odd[0]
            self._fail(f"expected {len(items[0])} numbers per coordinate as before, got {len(items[k])}", starts[k])
        return np.array(items)

    def coordinate(self, width: tuple[int, ...], dims: str) -> tuple:
        values, start = [], self.peek()[2]
        while self.peek()[0] == "num":
            values.append(float(self.tokens[self.i][1]))
            self.i += 1
        if len(values) > max(width):
            self._fail(f"expected a coordinate of {' or '.join(map(str, width))} numbers, got {len(values)}", start)
        if len(values) < min(width):
            self._fail(
                f"expected a coordinate of {' or '.join(map(str, width))} numbers, got {len(values)} "
                f"before {self.peek()[1]!r}",
                self.peek()[2],
            )
        if not np.isfinite(values).all():
            self._fail(f"expected finite coordinates, got {_pt(values)}", start, NonFiniteError)
        return tuple(values[:2]) if dims == "M" else tuple(values[:3])
