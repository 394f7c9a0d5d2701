"""Pictures of meshes with matplotlib (Agg; no pyplot, so no global figure state).

:func:`plot` draws the straight corner edges of every element, corner nodes and higher-order
nodes in different colours, element and node numbers for small meshes (as in the paper's
figures), the coarse decomposition (``mesh.coarse_cells``) in thicker lines, optionally exploded
(each coarse quad's elements pushed away from the domain centroid, as in the paper's Figs. 4-5),
and optionally the elements coloured by a quality metric. Everything is drawn with a handful of
collections, whatever the mesh size; numbers are drawn only below ``NUMBER_LIMIT`` elements, and
above ``DENSE`` elements the faces become one triangle mesh without element edges (a million
elements draw in seconds).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .errors import OptionError
from .svg import COARSE_LIMIT, coarse_edges, coarse_quad_edges

if TYPE_CHECKING:  # matplotlib loads on first use
    from matplotlib.figure import Figure

__all__ = ["plot", "draw_mesh", "coarse_edges", "explode_offsets", "outline_segments", "FORMATS"]

FORMATS = (".png", ".svg", ".pdf")
NUMBER_LIMIT = 60
"""Meshes with at most this many elements get element numbers by default."""
NODE_NUMBER_LIMIT = 120
"""Meshes with at most this many nodes get node numbers by default."""
LABEL_CAP = 2000
"""Numbers are never drawn for more elements than this (one text artist each)."""
DENSE = 20000
"""Above this many elements the faces are one Gouraud triangle mesh (two flat-coloured triangles
per element, drawn by Agg in one call instead of a path per element) and element edges are left
out (at that density they fill every pixel); the coarse quads are drawn up to COARSE_LIMIT."""

EDGE = "#1f2d3d"
CORNER_NODE = "#c0392b"
HIGHER_NODE = "#2e86de"
FACE = "#eef3f8"
COARSE = "#111111"
OUTLINE = "#e67e22"


def _centroids_and_areas(mesh):
    """(M, 2) vertex centroids and (M,) shoelace areas of the corner quads."""
    p = mesh.points[mesh.corners]
    q = np.roll(p, -1, axis=1)
    areas = 0.5 * (p[..., 0] * q[..., 1] - p[..., 1] * q[..., 0]).sum(axis=1)
    return p.mean(axis=1), areas


def explode_offsets(mesh, factor: float) -> np.ndarray:
    """(M, 2) shift of each element: ``factor`` x (its coarse quad's centroid - the domain's)."""
    centroids, areas = _centroids_and_areas(mesh)
    weights = np.abs(areas)
    n_coarse = int(mesh.coarse_cells.max()) + 1 if mesh.n_cells else 0
    mass = np.bincount(mesh.coarse_cells, weights, minlength=n_coarse)
    coarse_centre = np.stack(
        [np.bincount(mesh.coarse_cells, weights * centroids[:, k], minlength=n_coarse) for k in range(2)], axis=1
    ) / np.maximum(mass, np.finfo(float).tiny)[:, None]
    domain_centre = (weights[:, None] * centroids).sum(axis=0) / max(weights.sum(), np.finfo(float).tiny)
    return factor * (coarse_centre[mesh.coarse_cells] - domain_centre)


def outline_segments(mesh) -> np.ndarray:
    """(S, 2, 2) segments of the input polygon: ``mesh.domain``'s rings when set, else the boundary edges."""
    domain = getattr(mesh, "domain", None)
    polygon = getattr(domain, "polygon", domain)  # a Domain or a shapely geometry
    if polygon is not None:
        import shapely

        rings = shapely.get_rings(shapely.get_parts(polygon))
        coords, index = shapely.get_coordinates(rings, return_index=True)
        same_ring = index[1:] == index[:-1]
        return np.stack([coords[:-1][same_ring], coords[1:][same_ring]], axis=1)
    return mesh.points[mesh.boundary_edges]


def _dense_faces(ax, polygons: np.ndarray, values, cmap: str, clim):
    """Faces (M, 4, 2) as one TriMesh, each element two triangles of its own value (or FACE)."""
    from matplotlib.colors import ListedColormap

    m = len(polygons)
    xy = polygons.reshape(-1, 2)
    triangles = (4 * np.arange(m)[:, None] + np.array([0, 1, 2, 0, 2, 3])).reshape(-1, 3)
    if values is None:
        colour, cmap = np.zeros(4 * m), ListedColormap([FACE])
    else:
        colour = np.repeat(np.asarray(values, dtype=float), 4)
    faces = ax.tripcolor(xy[:, 0], xy[:, 1], triangles, colour, shading="gouraud", cmap=cmap, zorder=1)
    if clim is not None:
        faces.set_clim(*clim)
    return faces


def _number_elements(ax, mesh, offsets, fontsize):
    """Element numbers at the centroids (small meshes only: one text artist per element)."""
    centroids, _ = _centroids_and_areas(mesh)
    for i, (x, y) in enumerate(centroids + offsets):
        ax.text(
            x, y, str(i), ha="center", va="center", fontsize=fontsize, color=EDGE, weight="bold", zorder=7,
            bbox={"boxstyle": "round,pad=0.15", "facecolor": "white", "alpha": 0.75, "linewidth": 0},
        )


def _number_nodes(ax, mesh, offsets, corner_ids, higher_ids, fontsize):
    """Node numbers beside the nodes, coloured like them (small meshes only)."""
    # a node of an exploded mesh appears once per element; number each copy where it is drawn
    if offsets.any():
        cells = mesh.cells.ravel()
        where = (mesh.points[mesh.cells] + offsets[:, None]).reshape(-1, 2)
    else:
        cells = np.arange(mesh.n_points)
        where = mesh.points
    colour = np.where(np.isin(cells, higher_ids), HIGHER_NODE, CORNER_NODE)
    used = np.isin(cells, corner_ids) | np.isin(cells, higher_ids)
    for node, (x, y), c in zip(cells[used], where[used], colour[used]):
        ax.annotate(str(node), (x, y), xytext=(2, 2), textcoords="offset points", fontsize=fontsize * 0.8, color=c)


def draw_mesh(
    ax,
    mesh,
    *,
    values: np.ndarray | None = None,
    cmap: str = "viridis",
    clim: tuple[float, float] | None = None,
    numbers: bool | None = None,
    coarse: bool = True,
    explode: float = 0.0,
    nodes: bool | None = None,
    outline: bool = True,
    marked: np.ndarray | None = None,
):
    """Draw ``mesh`` into the matplotlib Axes ``ax``; returns the faces (a PolyCollection, or a
    TriMesh above DENSE elements).

    values   (M,) per-element values to colour the faces by (else a flat fill)
    numbers  element and node numbers (default: element numbers up to NUMBER_LIMIT elements,
             node numbers up to NODE_NUMBER_LIMIT nodes; never above LABEL_CAP elements)
    coarse   draw the coarse decomposition's edges thicker (when elements share coarse cells)
    explode  shift each coarse quad's elements by explode x (its centroid - domain centroid)
    nodes    draw the nodes (default: meshes of at most 5000 elements)
    marked   element ids to circle (e.g. the worst elements)
    """
    from matplotlib.collections import LineCollection, PolyCollection

    small = mesh.n_cells <= NUMBER_LIMIT
    element_numbers = small if numbers is None else numbers and mesh.n_cells <= LABEL_CAP
    node_numbers = mesh.n_points <= NODE_NUMBER_LIMIT if numbers is None else element_numbers
    nodes = mesh.n_cells <= 5000 and values is None if nodes is None else nodes
    offsets = explode_offsets(mesh, explode) if explode else np.zeros((mesh.n_cells, 2))
    exploded = bool(explode)
    polygons = mesh.points[mesh.corners] + offsets[:, None]
    width = 0.6 if mesh.n_cells < 2000 else 0.25
    dense = mesh.n_cells > DENSE
    if dense:
        faces = _dense_faces(ax, polygons, values, cmap, clim)
    else:
        faces = PolyCollection(
            polygons,
            facecolors=FACE if values is None else None,
            edgecolors=EDGE if exploded else "none",
            linewidths=width,
            cmap=cmap if values is not None else None,
            zorder=1,
        )
        if values is not None:
            faces.set_array(np.asarray(values, dtype=float))
            if clim is not None:
                faces.set_clim(*clim)
        ax.add_collection(faces)
    if not exploded and not dense:
        ax.add_collection(LineCollection(mesh.points[mesh.edges], colors=EDGE, linewidths=width, zorder=2))
    n_coarse = len(np.unique(mesh.coarse_cells))
    if coarse and n_coarse < mesh.n_cells and not exploded and (not dense or n_coarse <= COARSE_LIMIT):
        lines = coarse_quad_edges(mesh) if dense else None
        lines = coarse_edges(mesh) if lines is None else lines
        ax.add_collection(LineCollection(mesh.points[lines], colors=COARSE, linewidths=2.2 * width + 0.6, zorder=3))
    if outline and not exploded:
        ax.add_collection(
            LineCollection(outline_segments(mesh), colors=OUTLINE, linewidths=1.2, linestyles="--", zorder=4)
        )
    if nodes or node_numbers:
        corner_ids = np.unique(mesh.corners)
        higher_ids = np.setdiff1d(np.unique(mesh.cells[:, 4:]), corner_ids)
    if nodes:
        size = 14 if small else max(1.0, 6.0 - np.log10(max(mesh.n_cells, 1)))
        for ids, colour in ((corner_ids, CORNER_NODE), (higher_ids, HIGHER_NODE)):
            if exploded:
                mask = np.isin(mesh.cells, ids)
                xy = (mesh.points[mesh.cells] + offsets[:, None])[mask]
            else:
                xy = mesh.points[ids]
            ax.scatter(xy[:, 0], xy[:, 1], s=size, c=colour, zorder=5, linewidths=0)
    if marked is not None and len(marked):
        centre = (polygons[marked]).mean(axis=1)
        ax.scatter(centre[:, 0], centre[:, 1], s=110, facecolors="none", edgecolors="#6c3483", linewidths=2.0, zorder=6)
    fontsize = 7 if mesh.n_cells > 20 else 9
    if element_numbers:
        _number_elements(ax, mesh, offsets, fontsize)
    if node_numbers:
        _number_nodes(ax, mesh, offsets, corner_ids, higher_ids, fontsize)
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.margins(0.04)
    ax.set_xticks([])
    ax.set_yticks([])
    return faces


def plot(
    mesh,
    path=None,
    *,
    color_by: str | None = None,
    quality=None,
    numbers: bool | None = None,
    coarse: bool = True,
    explode: float = 0.0,
    title: str | None = None,
    figsize: tuple[float, float] = (7.0, 6.0),
    dpi: int = 150,
) -> Figure:
    """A picture of ``mesh``; written to ``path`` (.png, .svg or .pdf) when given.

    color_by  a metric name of :class:`autoquad.quality.Quality` (e.g. "scaled_jacobian") to colour
              the elements by, with a colour bar; ``quality`` may pass precomputed metrics
    numbers   element and node numbers (default: small meshes)
    coarse    draw the coarse decomposition (mesh.coarse_cells) in thicker lines
    explode   > 0 pushes each coarse quad's elements away from the domain centroid by this
              fraction of their offset (0.15 to 0.3 reads well)
    Returns the matplotlib Figure (no pyplot state is touched).
    """
    suffix = Path(path).suffix.lower() if path is not None else None
    if suffix is not None and suffix not in FORMATS:
        raise OptionError(f"plot: expected a {', '.join(FORMATS)} path, got {str(path)!r}")
    if explode < 0:
        raise OptionError(f"plot: expected explode >= 0, got {explode}")
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, dpi=dpi, layout="constrained")
    ax = fig.add_subplot()
    values = None
    if color_by is not None:
        if quality is None:
            from .quality import quality as compute_quality

            quality = compute_quality(mesh)
        values = quality[color_by]
    faces = draw_mesh(ax, mesh, values=values, numbers=numbers, coarse=coarse, explode=explode)
    if values is not None:
        fig.colorbar(faces, ax=ax, shrink=0.8, label=color_by.replace("_", " "))
    n_coarse = len(np.unique(mesh.coarse_cells))
    default = f"{mesh.kind}: {mesh.n_cells} elements, {mesh.n_points} nodes"
    if coarse and n_coarse < mesh.n_cells:
        default += f" ({n_coarse} coarse quads)"
    ax.set_title(title if title is not None else default)
    if path is not None:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path)
    return fig
