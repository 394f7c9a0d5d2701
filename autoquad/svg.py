"""Light SVG pictures of meshes for notebooks (``Mesh._repr_svg_``): numpy and text, no matplotlib.

What is drawn depends on the size, so the picture stays small for any mesh:

    corner edges <= EDGE_LIMIT            every element's corner edges, the boundary thicker
    else coarse quads <= COARSE_LIMIT     the edges between coarse quads (``mesh.coarse_cells``)
    else                                  the boundary only

Coordinates are fitted into a box of ``width`` x ``height`` pixels (y up) and written with one
decimal in one string-formatting call per path. A set of more than EDGE_LIMIT segments (a very
long boundary) is snapped to a pixel grid first: pieces shorter than a pixel shrink to points and
are dropped, the rest merge where they coincide, and chains stay connected.
"""

from __future__ import annotations

import html

import numpy as np

__all__ = ["coarse_edges", "coarse_quad_edges", "svg", "EDGE_LIMIT", "COARSE_LIMIT"]

EDGE_LIMIT = 6000
"""Most segments drawn one by one (a picture of about 150 kB at most)."""
COARSE_LIMIT = 2000
"""Most coarse quads whose edges are drawn when the elements are too many."""

EDGE = "#1f2d3d"
BOUNDARY = "#e67e22"


def coarse_edges(mesh) -> np.ndarray:
    """(C, 2) corner node ids of the edges between different coarse cells or on the boundary."""
    table = mesh.edge_table
    owner = np.repeat(mesh.coarse_cells, 4)
    flat = table.cell_edges.ravel()
    low = np.full(len(table.edges), np.iinfo(np.int64).max)
    high = np.full(len(table.edges), np.iinfo(np.int64).min)
    np.minimum.at(low, flat, owner)
    np.maximum.at(high, flat, owner)
    return table.edges[(table.counts == 1) | (low != high)]


def coarse_quad_edges(mesh) -> np.ndarray | None:
    """(C, 2) node ids of the straight edges of the coarse quads, or None if they cannot be found.

    An element lattice of m x n elements in one coarse quad uses each of the quad's four corners in
    exactly one element (its edge nodes in two, its interior nodes in four); coarse cells that are
    not such lattices (not four such nodes) give None.
    """
    n = np.int64(mesh.n_points)
    keys, counts = np.unique((mesh.coarse_cells[:, None] * n + mesh.corners).ravel(), return_counts=True)
    once = keys[counts == 1]
    groups, per_group = np.unique(once // n, return_counts=True)
    if len(groups) != len(np.unique(mesh.coarse_cells)) or (per_group != 4).any():
        return None
    quads = (once % n).reshape(-1, 4)  # sorted by coarse cell, four corners each
    xy = mesh.points[quads]
    offset = xy - xy.mean(axis=1, keepdims=True)
    quads = np.take_along_axis(quads, np.argsort(np.arctan2(offset[..., 1], offset[..., 0]), axis=1), axis=1)
    edges = np.sort(np.stack([quads, np.roll(quads, -1, axis=1)], axis=-1).reshape(-1, 2), axis=1)
    return np.unique(edges, axis=0)


def _chain_ends(groups: np.ndarray, edges: np.ndarray, n_points: int) -> np.ndarray | None:
    """(G, 2) the two end nodes of each group's chain of edges (E, 2), None unless every group of
    ``groups`` (E,) is one open chain (two nodes used once)."""
    n = np.int64(n_points)
    keys, counts = np.unique((np.repeat(groups, 2) * n + edges.ravel()), return_counts=True)
    once = keys[counts == 1]
    found, per_group = np.unique(once // n, return_counts=True)
    if len(found) != len(np.unique(groups)) or (per_group != 2).any():
        return None
    return (once % n).reshape(-1, 2)


def boundary_lines(mesh) -> np.ndarray:
    """(L, 2) node ids of straight boundary lines: the boundary edges on one input edge of a ring
    (same ``boundary_ring`` and ``boundary_segment`` >= 0) merged end to end, the rest as they are."""
    edges, segment = mesh.boundary_edges, mesh.boundary_segment
    straight = segment >= 0
    groups = (mesh.boundary_ring * (int(segment.max(initial=0)) + 1) + segment)[straight]
    merged = _chain_ends(groups, edges[straight], mesh.n_points)
    return np.concatenate([edges[straight] if merged is None else merged, edges[~straight]])


def _path(segments: np.ndarray) -> str:
    """SVG path data "Mx yLx y..." of pixel segments (S, 2, 2)."""
    if len(segments) > EDGE_LIMIT:
        snapped = np.round(segments).reshape(-1, 4)
        snapped = snapped[(snapped[:, :2] != snapped[:, 2:]).any(axis=1)]
        backwards = (snapped[:, 0] > snapped[:, 2]) | ((snapped[:, 0] == snapped[:, 2]) & (snapped[:, 1] > snapped[:, 3]))
        snapped[backwards] = snapped[backwards][:, [2, 3, 0, 1]]
        segments = np.unique(snapped, axis=0).reshape(-1, 2, 2)
    return ("M%.1f %.1fL%.1f %.1f" * len(segments)) % tuple(segments.ravel().tolist())


def svg(mesh, width: int = 360, height: int = 300, title: str | None = None) -> str:
    """An SVG document picturing ``mesh`` in at most ``width`` x ``height`` pixels plus a caption line."""
    pad, caption = 6.0, 16.0
    corners = mesh.points[mesh.corners] if mesh.n_cells else mesh.points[:0]
    lo = corners.min(axis=(0, 1)) if len(corners) else np.zeros(2)
    hi = corners.max(axis=(0, 1)) if len(corners) else np.ones(2)
    span = hi - lo
    with np.errstate(divide="ignore", invalid="ignore"):
        scale = np.nanmin(np.where(span > 0, (np.array([width, height]) - 2 * pad) / span, np.inf))
    if not np.isfinite(scale):  # a point-like mesh
        scale = 1.0
    w, h = np.maximum(span * scale, 1.0) + 2 * pad
    w = max(w, width)  # room for the caption

    def pixels(ids: np.ndarray) -> np.ndarray:
        xy = mesh.points[ids]
        return np.stack([(xy[..., 0] - lo[0]) * scale + pad, (hi[1] - xy[..., 1]) * scale + pad], axis=-1)

    if (4 * mesh.n_cells + len(mesh.boundary_edges)) // 2 <= EDGE_LIMIT:  # edge count, not the edges
        inner, drawn = mesh.edges, "elements"
    elif len(np.unique(mesh.coarse_cells)) <= COARSE_LIMIT:
        inner = coarse_quad_edges(mesh)
        inner, drawn = (coarse_edges(mesh) if inner is None else inner), "coarse quads"
    else:
        inner, drawn = mesh.edges[:0], "outline"
    outline = mesh.boundary_edges if drawn == "elements" else boundary_lines(mesh)
    text = title if title is not None else f"{mesh.kind}: {mesh.n_cells} elements, {mesh.n_points} nodes ({drawn} drawn)"
    thin = 0.6 if len(inner) < 2000 or drawn != "elements" else 0.4
    return (
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0f}" height="{h + caption:.0f}" '
        f'viewBox="0 0 {w:.1f} {h + caption:.1f}">'
        f"<title>{html.escape(repr(mesh))}</title>"
        f'<rect width="100%" height="100%" fill="white"/>'
        f'<path d="{_path(pixels(inner))}" fill="none" stroke="{EDGE}" stroke-width="{thin}" stroke-linecap="round"/>'
        f'<path d="{_path(pixels(outline))}" fill="none" stroke="{BOUNDARY}" stroke-width="1.5" '
        'stroke-linecap="round"/>'
        f'<text x="{pad:.0f}" y="{h + caption - 4:.1f}" font-family="sans-serif" font-size="11" fill="{EDGE}">'
        f"{html.escape(text)}</text></svg>"
    )
