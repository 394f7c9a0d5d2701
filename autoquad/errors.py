"""The exception tree: every error autoquad raises derives from :class:`AutoquadError`.

``AutoquadError`` subclasses ``ValueError``, so ``except ValueError`` keeps working for callers
that do not know autoquad. Messages say what was expected, what was found and where.

    AutoquadError (ValueError)
    +-- InputError                 bad input geometry or options
    |   +-- ParseError             malformed WKT / GeoJSON / file (with position)
    |   +-- GeometryTypeError      not a polygon (LineString, Point, GeometryCollection, ...)
    |   +-- EmptyGeometryError     empty geometry or collection
    |   +-- NonFiniteError         NaN or infinite coordinate
    |   +-- TooFewVerticesError    fewer than 3 distinct vertices in a ring
    |   +-- ZeroAreaError          a ring or polygon with zero area
    |   +-- SelfIntersectionError  ring crosses or touches itself (with the point)
    |   |   +-- OverlapError       regions of a collection that overlap (with the point)
    |   +-- HoleError              a hole outside or crossing its shell, overlapping another, or
    |   |                          touching either along a line or so the interior falls apart
    |   +-- SliverError            vertices or edges closer than rounding can resolve (with the point)
    |   +-- OptionError            an option out of range (kind, divisions, size, ...)
    |       +-- ElementLimitError  a mesh larger than the element limit (max_elements)
    |       +-- ResolutionError    a mesh finer than float64 resolves at its coordinates
    +-- MeshError                  a mesh that fails a check
    |   +-- ConformityError        edges shared wrongly, hanging or duplicate nodes
    |   +-- ElementError           clockwise, non-convex or non-positive Jacobian elements
    |   +-- AreaError              element areas do not add up to the domain's
    +-- FormatError                a file format cannot hold a mesh or a file cannot be read
    +-- DependencyError            an optional package is missing (also an ImportError); names
                                   the ``pip install autoquad[extra]`` that brings it

Warnings (through :mod:`warnings`) when autoquad changed the input before meshing it:

    AutoquadWarning (UserWarning)
    +-- MergeWarning               near-duplicate vertices merged (autoquad.prepare, by default)
    +-- RepairWarning              invalid input repaired (repair=True)
    +-- SimplifyWarning            outline simplified (simplify=tol)
    +-- SnapWarning                regions' borders snapped together (regions=True)
"""

from __future__ import annotations

__all__ = [
    "AutoquadError",
    "InputError",
    "ParseError",
    "GeometryTypeError",
    "EmptyGeometryError",
    "NonFiniteError",
    "TooFewVerticesError",
    "ZeroAreaError",
    "SelfIntersectionError",
    "OverlapError",
    "HoleError",
    "SliverError",
    "OptionError",
    "ElementLimitError",
    "ResolutionError",
    "MeshError",
    "ConformityError",
    "ElementError",
    "AreaError",
    "FormatError",
    "DependencyError",
    "AutoquadWarning",
    "MergeWarning",
    "RepairWarning",
    "SimplifyWarning",
    "SnapWarning",
]


class AutoquadError(ValueError):
    """Root of every error autoquad raises."""


class InputError(AutoquadError):
    """The input geometry or an option is not acceptable."""


class ParseError(InputError):
    """Malformed WKT, GeoJSON or file content; the message gives the position."""


class GeometryTypeError(InputError):
    """The geometry is not a Polygon or MultiPolygon."""


class EmptyGeometryError(InputError):
    """The geometry or collection is empty."""


class NonFiniteError(InputError):
    """A coordinate is NaN or infinite."""


class TooFewVerticesError(InputError):
    """A ring has fewer than 3 distinct vertices."""


class ZeroAreaError(InputError):
    """A ring or polygon encloses no area."""


class SelfIntersectionError(InputError):
    """A ring crosses or touches itself; ``point`` holds the (x, y) where."""

    def __init__(self, message: str, point: tuple[float, float] | None = None):
        super().__init__(message)
        self.point = point


class OverlapError(SelfIntersectionError):
    """Regions of a collection overlap by more than the snapping tolerance; ``point`` holds the (x, y) where."""


class HoleError(InputError):
    """A hole lies outside its shell, crosses it, overlaps another hole, or touches its shell or
    another hole along a line or so that the interior is disconnected (point touches GEOS allows
    are accepted)."""


class SliverError(InputError):
    """A vertex nearly on another vertex or edge (a sliver); ``point`` holds the (x, y) where."""

    def __init__(self, message: str, point: tuple[float, float] | None = None):
        super().__init__(message)
        self.point = point


class OptionError(InputError):
    """An option (kind, divisions, size, ...) is out of range or inconsistent."""


class ElementLimitError(OptionError):
    """The planned mesh is larger than the element limit (``max_elements``); ``elements``,
    ``nodes`` and ``nbytes`` hold its size and the memory it would take (None where unknown)."""

    def __init__(self, message: str, elements: int | None = None, nodes: int | None = None, nbytes: int | None = None):
        super().__init__(message)
        self.elements, self.nodes, self.nbytes = elements, nodes, nbytes


class ResolutionError(OptionError):
    """The planned mesh's nodes would lie closer than float64 resolves at their coordinates (a
    small domain far from the origin, or a size near rounding); ``point`` holds the (x, y) where."""

    def __init__(self, message: str, point: tuple[float, float] | None = None):
        super().__init__(message)
        self.point = point


class MeshError(AutoquadError):
    """A mesh fails a check; ``elements`` holds the ids of the failing elements."""

    def __init__(self, message: str, elements=None):
        super().__init__(message)
        self.elements = elements


class ConformityError(MeshError):
    """Edges shared by other than one or two elements, hanging or duplicate nodes."""


class ElementError(MeshError):
    """Clockwise, non-convex, degenerate or non-positive-Jacobian elements."""


class AreaError(MeshError):
    """The element areas do not add up to the domain's area."""


class FormatError(AutoquadError):
    """A file format cannot hold the mesh, or a file cannot be read."""


class DependencyError(AutoquadError, ImportError):
    """An optional package is missing; the message names the ``pip install`` that fixes it."""
class AutoquadWarning(UserWarning):
    """Root of the warnings autoquad gives: the input was changed before meshing."""


class MergeWarning(AutoquadWarning):
    """Near-duplicate vertices (or vertices nearly on an edge) were merged; says how many and where."""


class RepairWarning(AutoquadWarning):
    """Invalid input was repaired with shapely.make_valid; says how the area, parts and rings changed."""


class SimplifyWarning(AutoquadWarning):
    """The outline was simplified; says how the vertex count and the area changed."""


class SnapWarning(AutoquadWarning):
    """Vertices of a collection's regions were moved, or edges bent, to make their borders match;
    says how many and the largest move."""
