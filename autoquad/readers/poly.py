"""Triangle's ``.poly`` files (Shewchuk's planar straight line graphs): one feature per region.

The format, as Triangle documents it (``#`` starts a comment; blank lines are skipped)::

    <# of vertices> <dimension (2)> <# of attributes> <# of boundary markers (0 or 1)>
    <vertex #> <x> <y> [attributes] [boundary marker]        one line per vertex
    <# of segments> <# of boundary markers (0 or 1)>
    <segment #> <endpoint> <endpoint> [boundary marker]      one line per segment
    <# of holes>
    <hole #> <x> <y>                                         one line per hole
    <# of regional attributes and/or area constraints>       optional
    <region #> <x> <y> <attribute> <maximum area>            optional, one line per region

Vertices are numbered from 0 or 1, as the first one is; ``<# of vertices>`` 0 means they are in
the ``.node`` file of the same name (its first section has the same layout).

As Triangle meshes it: the segments (crossings split) bound faces; a face is part of the domain
unless a hole point lies in it (Triangle eats triangles from the holes and from the convex hull
until segments stop it), and takes the regional attribute of the region point lying in it, 0 if
none does. The faces of one attribute make one feature with id the attribute (``"1"``,
``"2.5"``) and the property ``attribute``; a file without regions is one feature named after the
file. Segments bounding no face (dangling lines) are left out with a warning; vertex attributes,
boundary markers and maximum areas are read and not used (sizes come from ``size=``).
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import shapely

from ..errors import EmptyGeometryError, FormatError, NonFiniteError, ParseError
from .feature import Feature
from .files import read_text

__all__ = ["read"]


class _Lines:
    """The non-empty lines of a file as (line number, tokens), read in order."""

    def __init__(self, text: str, where: str):
        self.where = where
        self.rows = [(n, line.split("#", 1)[0].split()) for n, line in enumerate(text.splitlines(), 1)]
        self.rows = [(n, tokens) for n, tokens in self.rows if tokens]
        self.i = 0

    def next(self, what: str, optional: bool = False):
        if self.i == len(self.rows):
            if optional:
                return None, []
            raise ParseError(f"{self.where}: expected {what}, got the end of the file")
        self.i += 1
        return self.rows[self.i - 1]

    def block(self, count: int, width: int, dtype) -> np.ndarray | None:
        """The next ``count`` lines as a (count, width) array if every one holds ``width`` numbers
        of ``dtype`` (one conversion for the whole section), else None with nothing consumed (the
        caller then reads line by line and names the first bad one)."""
        rows = [tokens for _, tokens in self.rows[self.i : self.i + count]]
        if len(rows) < count or any(len(t) != width for t in rows):
            return None
        try:
            table = np.array(rows, dtype=float).reshape(count, width)
        except ValueError:
            return None
        if dtype is int and not (table == np.round(table)).all():
            return None
        self.i += count
        return table

    def numbers(self, what: str, width: int, cast=float, at_least: int | None = None) -> tuple[int, list]:
        """One line of ``width`` numbers (``at_least`` .. width if given)."""
        line, tokens = self.next(what)
        low = width if at_least is None else at_least
        if not low <= len(tokens) <= width:
            count = str(width) if at_least is None else f"{at_least} to {width}"
            raise ParseError(f"{self.where}, line {line}: expected {what} ({count} numbers), got {' '.join(tokens)!r}")
        try:
            return line, [cast(t) for t in tokens]
        except ValueError:
            kind = "integers" if cast is int else "numbers"
            raise ParseError(f"{self.where}, line {line}: expected {what} as {kind}, got {' '.join(tokens)!r}") from None


def read(path: Path, where: str | None = None) -> list[Feature]:
    """The regions of the ``.poly`` file ``path`` as features (see the module doc)."""
    where = where or str(path)
    lines = _Lines(read_text(path), where)
    _, (n_vertices, dim, n_attr, n_markers) = lines.numbers("the vertex header <#vertices> 2 <#attributes> <0|1>", 4, int)
    if n_vertices == 0:
        node = path.with_suffix(".node")
        if not node.exists():
            raise FormatError(f"{where}: expected the vertices in {node} (the header says 0 vertices), got no such file")
        node_lines = _Lines(read_text(node), str(node))
        _, (n_vertices, dim, n_attr, n_markers) = node_lines.numbers("the vertex header", 4, int)
        vertices, base = _vertices(node_lines, n_vertices, dim, n_attr, n_markers)
    else:
        vertices, base = _vertices(lines, n_vertices, dim, n_attr, n_markers)
    _, (n_segments, seg_markers) = lines.numbers("the segment header <#segments> <0|1>", 2, int)
    segments = _segments(lines, n_segments, 3 + (seg_markers > 0), base, len(vertices))
    holes = _points(lines, "hole", 3, optional=False)
    regions = _points(lines, "region", 5, optional=True)
    return _features(path, where, vertices, segments, holes, regions)


def _segments(lines: _Lines, n: int, width: int, base: int, n_vertices: int) -> np.ndarray:
    """(n, 2) segment endpoints numbered from 0; a ParseError names the first bad line."""
    table = lines.block(n, width, int) if n > 0 else None
    if table is not None:
        ends = table[:, 1:3].astype(np.int64) - base
        if ((ends >= 0) & (ends < n_vertices)).all():
            return ends
        lines.i -= n  # an endpoint out of range: read again line by line to name it
    segments = np.zeros((n, 2), dtype=np.int64)
    for k in range(n):
        line, row = lines.numbers(f"segment {k}: <segment #> <endpoint> <endpoint> [marker]", width, int, 3)
        ends = np.array(row[1:3]) - base
        if (ends < 0).any() or (ends >= n_vertices).any():
            raise ParseError(
                f"{lines.where}, line {line}: expected segment endpoints among the vertices {base}..{base + n_vertices - 1}, "
                f"got {row[1]} {row[2]}"
            )
        segments[k] = ends
    return segments


def _vertices(lines: _Lines, n: int, dim: int, n_attr: int, n_markers: int):
    if dim != 2 or n < 0 or n_attr < 0 or n_markers not in (0, 1):
        raise ParseError(
            f"{lines.where}: expected the vertex header <#vertices> 2 <#attributes> <0|1>, got "
            f"{n} {dim} {n_attr} {n_markers}"
        )
    table = lines.block(n, 3 + n_attr + n_markers, float) if n > 0 else None
    if table is not None and np.isfinite(table[:, 1:3]).all() and table[0, 0] in (0, 1):
        return table[:, 1:3].copy(), int(table[0, 0])
    if table is not None:
        lines.i -= n  # read again line by line to name what is wrong
    xy = np.zeros((n, 2))
    base = 0
    for k in range(n):
        line, row = lines.numbers(f"vertex {k}: <vertex #> <x> <y> + {n_attr} attributes + {n_markers} marker", 3 + n_attr + n_markers)
        if k == 0:
            base = int(row[0])
        xy[k] = row[1:3]
        if not np.isfinite(xy[k]).all():
            raise NonFiniteError(f"{lines.where}, line {line}: expected finite coordinates, got {row[1]} {row[2]}")
    if base not in (0, 1):
        raise ParseError(f"{lines.where}: expected vertices numbered from 0 or 1, got a first vertex numbered {base}")
    return xy, base


def _points(lines: _Lines, what: str, width: int, optional: bool) -> np.ndarray:
    """The hole points (H, 2) or region rows (R, 3): x, y, attribute."""
    line, header = lines.next(f"the {what} count", optional)
    if not header:
        return np.zeros((0, width - 1 if what == "region" else 2))
    if len(header) != 1 or not header[0].isdigit():
        raise ParseError(f"{lines.where}, line {line}: expected the number of {what}s, got {' '.join(header)!r}")
    rows = [lines.numbers(f"{what} {k}: <{what} #> <x> <y>" + (" <attribute> <maximum area>" if what == "region" else ""),
                          width, float, 4 if what == "region" else None)[1] for k in range(int(header[0]))]
    return np.array([r[1:4] for r in rows], dtype=float).reshape(-1, 3 if what == "region" else 2)


def _features(path: Path, where: str, vertices, segments, holes, regions) -> list[Feature]:
    ends = vertices[segments]
    ends = ends[(ends[:, 0] != ends[:, 1]).any(axis=1)]
    noded = shapely.unary_union(shapely.linestrings(ends))
    faces, cuts, dangles, invalid = shapely.polygonize_full([noded])
    faces = np.array(shapely.get_parts(faces))
    left_out = sum(len(shapely.get_parts(g)) for g in (cuts, dangles, invalid))
    if left_out:
        warnings.warn(f"{where}: {left_out} segment lines bound no face and are left out", UserWarning, stacklevel=4)
    if not len(faces):
        raise EmptyGeometryError(f"{where}: expected segments enclosing an area, got {len(segments)} segments enclosing none")
    tree = shapely.STRtree(faces)
    keep = np.ones(len(faces), dtype=bool)
    point, face = tree.query(shapely.points(holes), predicate="intersects")
    keep[face] = False
    attribute = np.zeros(len(faces))
    point, face = tree.query(shapely.points(regions[:, :2]), predicate="intersects")
    attribute[face] = regions[point, 2]
    if not keep.any():
        raise EmptyGeometryError(f"{where}: expected a domain left after removing the holes, got every face in a hole")
    if not len(regions):
        return [Feature(0, path.stem, str(path), shapely.union_all(faces[keep]), where=where)]
    out = []
    for value in np.unique(attribute[keep]):
        mine = keep & (attribute == value)
        name = f"{value:g}"
        out.append(Feature(len(out), name, f"{path}#{len(out)}", shapely.union_all(faces[mine]), {"attribute": float(value)},
                           where=f"{where}: region {name}"))
    return out
