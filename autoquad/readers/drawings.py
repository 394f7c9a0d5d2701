"""CAD and vector drawings (.dxf, .svg): outlines with holes, through trimesh's path loaders.

trimesh parses the drawing (DXF lines, arcs, circles, polylines with bulges, splines, blocks; SVG
paths, rects, circles, ellipses, Beziers, transforms) and finds its closed loops of connected
entities (``Path2D.paths``, with networkx). Each loop becomes a ring: straight entities exactly,
curves discretised to a chordal tolerance, every chord within ``tolerance`` of its curve (arcs
exactly, Beziers and splines measured at each chord's parameter midpoint; an arc chord spans at
most 30 degrees). The default tolerance is CHORD_TOLERANCE = 1e-3 times the drawing's extent
(the longer side of its bounding box). Rings nest by containment: one inside an odd number of
others is a hole of the innermost, one inside an even number a shell (an island in a hole is a
part of its own). Entities that close no loop (centre lines, dimensions) are left out, with a
DrawingWarning saying how many where they share a layer with outlines; DXF layers holding no
outline at all (annotations) are not features.

DXF: one feature per layer holding closed loops, ``properties["layer"]`` its name as written, id
the file's stem (``<stem>-<layer>`` where several layers hold loops): ``autoquad.mesh(path,
layer="GASKET")`` picks one (any case), a batch meshes each. The layers are split here, entity by
entity, before trimesh reads them (trimesh loses the layer of bulged polylines). ``$INSUNITS``
goes to ``properties["units"]``. SVG: one feature in user units, y flipped (SVG's y axis points
down) so that the mesh looks as drawn.

Needs networkx, and for SVG also svg.path and lxml: ``pip install autoquad[drawings]``.
``read(path, tolerance=0.01)`` sets the tolerance in drawing units.
"""

from __future__ import annotations

import io
import warnings

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon

from ..errors import EmptyGeometryError, InputError, ParseError
from ..extras import require
from ..messages import caller_level
from .feature import Feature
from .files import resolved

__all__ = ["SUFFIXES", "REQUIRES", "CHORD_TOLERANCE", "MAX_ARC_STEP", "DrawingWarning", "read", "split_layers"]

SUFFIXES = (".dxf", ".svg")
REQUIRES = "networkx, svg.path, lxml (pip install autoquad[drawings])"
CHORD_TOLERANCE = 1e-3
MAX_ARC_STEP = np.radians(30.0)
_NEEDS = {".dxf": ("networkx",), ".svg": ("networkx", "svg.path", "lxml")}
_MAX_CURVE_POINTS = 1 << 16


class DrawingWarning(UserWarning):
    """Part of a drawing was left out (entities that close no outline)."""


def read(path, where: str | None = None, *, tolerance: float | None = None) -> list[Feature]:
    """The outlines of the drawing ``path``: one feature per DXF layer with closed loops, one for an SVG."""
    where = where or str(path)
    suffix = path.suffix.lower()
    if not path.is_file():
        raise ParseError(f"file not found: {str(path)!r} (looked for {resolved(path)})")
    trimesh = _require(path, suffix)
    data = path.read_bytes()
    if suffix == ".svg":
        layers = {None: _load(trimesh, data, "svg", where)}
    else:
        text = data.decode("utf-8", errors="surrogateescape")
        parts = split_layers(text)
        if parts is None:  # binary DXF, or no ENTITIES section: trimesh reads it whole
            parts = {None: text}
        layers = {name: _load(trimesh, part.encode("utf-8", errors="surrogateescape"), "dxf", where)
                  for name, part in parts.items()}
    drawings = [(name, d) for name, d in layers.items() if d is not None]
    points = [np.asarray(d.vertices)[:, :2] for _, d in drawings if len(d.vertices)]
    if not points:
        raise EmptyGeometryError(f"{where}: expected a drawing with closed outlines, got no geometry")
    allxy = np.concatenate(points)
    extent = float(np.ptp(allxy, axis=0).max())
    tol = CHORD_TOLERANCE * extent if tolerance is None else float(tolerance)
    if not tol > 0:
        raise InputError(f"{where}: tolerance: expected a positive chordal tolerance, got {tolerance!r}")
    found, open_entities = [], 0
    for name, drawing in drawings:
        label = where if name is None else f"{where} layer {name!r}"
        rings, stray = _rings(drawing, tol, flip=suffix == ".svg")
        open_entities += stray
        if rings:
            found.append((name, _nest(rings, label)))
        if rings and stray:
            warnings.warn(
                f"{label}: {stray} open {'entity' if stray == 1 else 'entities'} (lines or curves closing no "
                "outline) left out", DrawingWarning, stacklevel=caller_level(),
            )
    if not found:
        raise EmptyGeometryError(
            f"{where}: expected closed outlines (loops of connected lines, arcs or curves), got none "
            f"({open_entities} open {'entity' if open_entities == 1 else 'entities'})"
        )
    units = getattr(layers[drawings[0][0]], "units", None)
    out = []
    for k, (name, geometry) in enumerate(found):
        props = {} if name is None else {"layer": name}
        if units:
            props["units"] = str(units)
        fid = path.stem if len(found) == 1 or name is None else f"{path.stem}-{name}"
        at = where if name is None else f"{where} layer {name!r}"
        out.append(Feature(k, fid, f"{where}#{k}", geometry, props, where=at))
    return out


def _require(path, suffix: str):
    """trimesh, once the optional packages its ``suffix`` loader needs import (DependencyError if not)."""
    for name in _NEEDS[suffix]:
        require(name, f"{path}: reading {suffix} drawings")
    import trimesh

    return trimesh


def _load(trimesh, data: bytes, file_type: str, where: str):
    """trimesh's Path2D of a drawing (None if it holds no entities); ParseError if it does not parse."""
    try:
        drawing = trimesh.load_path(io.BytesIO(data), file_type=file_type)
    except Exception as exc:  # trimesh and its parsers raise many types
        raise ParseError(f"{where}: cannot read as a .{file_type} drawing: {type(exc).__name__}: {exc}") from None
    if drawing is None or not len(drawing.entities):
        return None
    vertices = np.asarray(drawing.vertices)
    if vertices.shape[1] == 3 and np.ptp(vertices[:, 2]) > 0:
        raise ParseError(f"{where}: expected a flat drawing (constant z), got z from {vertices[:, 2].min()} "
                         f"to {vertices[:, 2].max()}")
    return drawing


# --------------------------------------------------------------------------------------------
# DXF layers


def split_layers(text: str) -> dict[str, str] | None:
    """One DXF text per layer of ``text`` (header, tables and blocks kept, the ENTITIES section
    holding that layer's entities), in order of first use; None if there is no ENTITIES section.

    An entity's layer is its group 8 ("0" without one); VERTEX, SEQEND and ATTRIB records follow
    the entity they belong to.
    """
    lines = text.splitlines()
    codes = [c.strip() for c in lines[0::2]]
    values = [v.strip() for v in lines[1::2]]
    pairs = list(zip(codes, values))
    try:
        start = next(k for k in range(len(pairs) - 1)
                     if pairs[k] == ("0", "SECTION") and pairs[k + 1] == ("2", "ENTITIES")) + 2
        end = next(k for k in range(start, len(pairs)) if pairs[k] == ("0", "ENDSEC"))
    except StopIteration:
        return None
    records: list[tuple[str, list]] = []
    layer = "0"
    for code, value in pairs[start:end]:
        if code == "0":
            if value not in ("VERTEX", "SEQEND", "ATTRIB"):
                layer = "0"
            records.append([layer, [(code, value)], value not in ("VERTEX", "SEQEND", "ATTRIB")])
        elif records:
            records[-1][1].append((code, value))
            if code == "8" and records[-1][2]:
                records[-1][0] = layer = value
    by_layer: dict[str, list] = {}
    for name, body, _ in records:
        by_layer.setdefault(name, []).extend(body)
    head, tail = pairs[:start], pairs[end:]
    return {name: "".join(f"{c}\n{v}\n" for c, v in head + body + tail) for name, body in by_layer.items()}


# --------------------------------------------------------------------------------------------
# loops into rings


def _rings(drawing, tol: float, flip: bool) -> tuple[list[np.ndarray], int]:
    """(n, 2) vertices of every closed loop of ``drawing``, and the number of entities in no loop."""
    from trimesh.path.entities import Text

    vertices = np.asarray(drawing.vertices, dtype=np.float64)[:, :2] * ([1.0, -1.0] if flip else [1.0, 1.0])
    entities = drawing.entities
    loops = [list(loop) for loop in drawing.paths]
    used = {int(i) for loop in loops for i in loop}
    stray = sum(i not in used and not isinstance(e, Text) for i, e in enumerate(entities))
    return [_ring(entities, vertices, loop, tol) for loop in loops], stray


def _ring(entities, vertices: np.ndarray, loop: list[int], tol: float) -> np.ndarray:
    """The vertices of one loop of entities, each entity run from where the previous one ended."""
    pieces, end = [], None
    for k, i in enumerate(loop):
        entity = entities[i]
        pts = _discrete(entity, vertices, tol)
        first, last = int(entity.points[0]), int(entity.points[-1])
        if len(loop) > 1:
            forward = last in entities[loop[1]].points[[0, -1]] if end is None else first == end
            if not forward:
                pts, first, last = pts[::-1], last, first
            end = last
        pieces.append(pts[:-1])
    return np.concatenate(pieces)


def _discrete(entity, vertices: np.ndarray, tol: float) -> np.ndarray:
    """(n, 2) points along ``entity`` from its first to its last point, within ``tol`` of it."""
    from trimesh.path.curve import discretize_bezier, discretize_bspline
    from trimesh.path.entities import Arc, Bezier, BSpline

    control = vertices[entity.points]
    if isinstance(entity, Arc):
        return _arc(control, bool(entity.closed), tol)
    if isinstance(entity, Bezier):
        return _curve(lambda count: discretize_bezier(control, count=count), tol)
    if isinstance(entity, BSpline):
        return _curve(lambda count: discretize_bspline(control, entity.knots, count=count)[:, :2], tol)
    return control


def _arc(three: np.ndarray, closed: bool, tol: float) -> np.ndarray:
    """Points on the circular arc through three points (a full circle if ``closed``): chords within
    ``tol`` of the arc (sagitta r (1 - cos(step / 2)) <= tol) and spanning at most MAX_ARC_STEP."""
    from trimesh.path.arc import arc_center

    try:
        info = arc_center(three, return_normal=False, return_angle=False)
    except ValueError:  # collinear: a straight piece
        return three
    centre, radius = np.asarray(info.center)[:2], float(info.radius)
    angle = np.arctan2(*(three - centre)[:, ::-1].T)
    (ax, ay), (bx, by) = three[1] - three[0], three[2] - three[1]
    sense = 1.0 if ax * by - ay * bx > 0 else -1.0
    span = 2 * np.pi if closed else (sense * (angle[2] - angle[0])) % (2 * np.pi)
    step = min(2 * np.arccos(np.clip(1 - tol / radius, -1.0, 1.0)), MAX_ARC_STEP)
    count = max(int(np.ceil(span / step - 1e-9)), 1)
    t = angle[0] + sense * np.linspace(0.0, span, count + 1)
    pts = centre + radius * np.column_stack([np.cos(t), np.sin(t)])
    pts[0], pts[-1] = three[0], three[0] if closed else three[2]
    return pts


def _curve(sample, tol: float) -> np.ndarray:
    """``sample(count)`` with the fewest doublings of count whose chords keep their parameter
    midpoints within ``tol``."""
    count = 9
    coarse = np.asarray(sample(count))[:, :2]
    while count < _MAX_CURVE_POINTS:
        fine = np.asarray(sample(2 * count - 1))[:, :2]
        a, mid, b = fine[:-1:2], fine[1::2], fine[2::2]
        (cx, cy), (dx, dy) = (b - a).T, (mid - a).T
        if (np.abs(cx * dy - cy * dx) / np.maximum(np.hypot(cx, cy), 1e-300)).max() <= tol:
            return coarse
        count, coarse = 2 * count - 1, fine
    return coarse


def _nest(rings: list[np.ndarray], label: str):
    """A (Multi)Polygon of ``rings`` nested by containment (even depth: shell, odd: hole)."""
    polys = np.array([Polygon(r) for r in rings], dtype=object)
    try:
        inside = shapely.contains(polys[:, None], polys[None, :])
    except shapely.errors.GEOSException as exc:
        raise ParseError(f"{label}: cannot nest the outlines ({exc})") from None
    np.fill_diagonal(inside, False)
    depth = inside.sum(axis=0)
    parts = []
    for i in np.flatnonzero(depth % 2 == 0):
        holes = [rings[j] for j in np.flatnonzero(inside[i] & (depth == depth[i] + 1))]
        parts.append(Polygon(rings[i], holes))
    return parts[0] if len(parts) == 1 else MultiPolygon(parts)
