"""Strings: a path, JSON text or WKT.

A string naming an existing file or folder is a path; otherwise it is read as JSON (it starts with { or [)
or WKT, unless it looks like a path (a registered suffix or a slash): then it is a FormatError
"file not found".
"""

from __future__ import annotations

from pathlib import Path

from ..errors import EmptyGeometryError, FormatError, ParseError
from . import files, geojson, registry, wkt
from .feature import Feature

__all__ = ["read"]


def read(text: str, where: str | None = None) -> list[Feature]:
    """The features of the file ``text`` names, or of the JSON or WKT it holds."""
    s = text.strip()
    if not s:
        raise EmptyGeometryError("expected WKT, GeoJSON or a file path, got an empty string")
    if len(s) < 4096 and not any(c in s for c in "\n({"):  # could be a path
        try:
            if Path(s).exists():
                return files.read(Path(s), where)
        except OSError:
            pass
        if s.lower().endswith(registry.suffixes()) or "/" in s or "\\" in s:
            core, extra = registry.describe_suffixes()
            raise FormatError(
                f"file not found: {s!r} (looked for {files.resolved(Path(s))}); "
                f"expected an existing {core} file{extra}"
            )
    if s[0] in "{[":
        return geojson.read_text_json(s, where)
    if wkt.is_wkt(s):
        return wkt.read(s, where)
    raise ParseError(
        f"expected WKT (e.g. 'POLYGON ((0 0, 1 0, 0 1, 0 0))'), GeoJSON or a file path, got {s[:60]!r}"
    )
