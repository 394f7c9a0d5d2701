r"""Front stage: a validated Domain becomes a conforming coarse mesh of convex, CCW quads.

``split``: a constrained quality triangulation (Shewchuk's Triangle, minimum-angle bound, holes
respected), then every triangle into three quads through its edge midpoints and centroid::

          c                      each triangle (a, b, c), CCW, gives
         / \                       (a, m_ab, g, m_ca), (b, m_bc, g, m_ab), (c, m_ca, g, m_bc)
     m_ca   m_bc                 midpoints are shared with the neighbouring triangle, so the
       /  g  \                   quad mesh is conforming; each quad is convex because the three
      a--m_ab-b                  vectors g -> m sum to zero.

``pair``: the triangulation starts from a square lattice of points turned to the boundary's
dominant direction (right isosceles triangles inside), adjacent triangles are matched into convex
quads by quality (:mod:`autoquad.pairing`), then every quad is cut into four through its edge
midpoints and centre and every unmatched triangle into three as above: near-square coarse quads.

``manual``: the paper's mode, where the user gives the coarse quads; they are checked later.

``spacing`` (a number or a callable of positions) cuts the input edges to that length and, for a
callable, refines the triangles to it (graded coarse meshes).

Boundary edges carry the input ring and input edge they lie on (Triangle's segment markers).
Where a hole touches its shell or another hole at a point, both rings' boundary edges share one
node there (the domain pinches); see :func:`_pslg`.
"""

from __future__ import annotations

import numpy as np
import shapely
import triangle

from .arrays import ranks, sort_runs
from .errors import OptionError, ResolutionError, SliverError
from .geometry import Domain, as_domain
from .limits import refuse_pieces
from .mesh import Mesh
from .pairing import match_triangles
from .sizing import size_at

__all__ = ["triangulate", "lattice_seeds", "split", "pair", "manual", "FRONTS"]

MARKER_OFFSET = 2  # Triangle reserves markers 0 and 1


def _resample(coords: np.ndarray, spacing) -> tuple[np.ndarray, np.ndarray]:
    """Ring vertices (n, 2) with every edge cut into pieces of about ``spacing``.

    ``spacing``: None (edges kept), a number, or a callable of positions (P, 2) -> (P,).
    Returns the points (n', 2) and the input edge each piece starting there lies on (n',).
    """
    n = len(coords)
    if spacing is None:
        return coords, np.arange(n)
    start, vec = coords, np.concatenate([coords[1:], coords[:1]]) - coords
    length = _norm(vec)
    if callable(spacing):
        probe = np.linspace(0.0, 1.0, 5)
        along = start[:, None, :] + probe[None, :, None] * vec[:, None, :]
        local = size_at(spacing, along.reshape(-1, 2)).reshape(n, -1).min(axis=1)
        pieces = np.maximum(1, np.ceil(length / local - 0.25))
    else:
        pieces = np.maximum(1, np.rint(length / spacing))
    refuse_pieces(float(pieces.sum()), "the front's spacing")  # before the int64 cast and the arrays
    pieces = pieces.astype(np.int64)
    edge, step = ranks(pieces)
    t = (step / pieces[edge])[:, None]
    return start[edge] + t * vec[edge], edge


def _norm(vec: np.ndarray) -> np.ndarray:
    """(n,) lengths of vectors (n, 2), as np.linalg.norm(vec, axis=1) computes them."""
    return np.sqrt(np.add.reduce(vec * vec, axis=1))


def _unique_rows(xy: np.ndarray):
    """np.unique(xy, axis=0, return_inverse=True, return_counts=True) for (n, 2) rows, by one lexsort."""
    order = np.lexsort((xy[:, 1], xy[:, 0]))
    ordered = xy[order]
    new = np.ones(len(xy), dtype=bool)
    new[1:] = (ordered[1:] != ordered[:-1]).any(axis=1)
    inverse = np.empty(len(xy), dtype=np.int64)
    inverse[order] = np.cumsum(new) - 1
    starts = np.flatnonzero(new)
    return ordered[new], inverse, np.append(starts[1:], len(xy)) - starts


def _split_at_touches(rings: list[np.ndarray]) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """Every ring (n, 2) of one part with the other rings' vertices lying inside its edges inserted
    (where a hole touches the shell or another hole at a point inside an edge).

    Returns per ring the vertices (n', 2) and the input edge each piece starting there lies on (n',).
    """
    if len(rings) == 1:  # a valid ring never touches itself
        return rings, [np.arange(len(rings[0]))]
    sizes = np.array([len(r) for r in rings])
    first = np.repeat(np.cumsum(sizes) - sizes, sizes)
    xy = np.concatenate(rings)
    ring_of = np.repeat(np.arange(len(rings)), sizes)
    local = np.arange(len(xy)) - first
    after = first + (local + 1) % sizes[ring_of]
    edges = shapely.linestrings(np.stack([xy, xy[after]], axis=1))
    vertex, edge = shapely.STRtree(edges).query(shapely.points(xy), predicate="intersects")
    inside = ~(xy[vertex] == xy[edge]).all(axis=1) & ~(xy[vertex] == xy[after[edge]]).all(axis=1)
    vertex, edge = vertex[inside], edge[inside]
    vec = xy[after[edge]] - xy[edge]
    t = ((xy[vertex] - xy[edge]) * vec).sum(axis=1) / (vec * vec).sum(axis=1)
    all_xy = np.concatenate([xy, xy[vertex]])
    all_edge = np.concatenate([np.arange(len(xy)), edge])
    order = np.lexsort((np.concatenate([np.zeros(len(xy)), t]), all_edge))
    cut = np.cumsum(np.bincount(ring_of[all_edge], minlength=len(rings)))[:-1]
    pieces = np.split(order, cut)
    return [all_xy[k] for k in pieces], [local[all_edge[k]] for k in pieces]


def _pslg(domain: Domain, part: int, spacing=None, rings=None):
    """Vertices, segments, segment ids (global ring, edge) and hole points of one part
    (``rings``: ``domain.rings()``, if the caller has them).

    Rings touching at a point share one vertex there: coincident vertices are merged and an edge
    with another ring's vertex inside is split at it (both halves keep the edge's id), so Triangle
    never sees a repeated vertex or a vertex inside a segment (both can crash it).
    """
    rings = domain.rings() if rings is None else rings
    ids = [r for r, (p, _) in enumerate(rings) if p == part]
    split_xy, split_src = _split_at_touches([rings[r][1] for r in ids])
    verts, segs, ring_ids, edge_ids = [], [], [], []
    offset = 0
    for r, coords, src in zip(ids, split_xy, split_src):
        coords, piece = _resample(coords, spacing)
        n = len(coords)
        verts.append(coords)
        local = np.arange(n)
        segs.append(offset + np.stack([local, (local + 1) % n], axis=1))
        ring_ids.append(np.full(n, r))
        edge_ids.append(src[piece])
        offset += n
    verts, merged, _ = _unique_rows(np.concatenate(verts))
    poly = domain.polygon.geoms[part]
    holes = np.array([np.asarray(h.representative_point().coords[0]) for h in map(type(poly), poly.interiors)])
    return (
        verts,
        merged.reshape(-1)[np.concatenate(segs)],
        np.concatenate(ring_ids),
        np.concatenate(edge_ids),
        holes.reshape(-1, 2),
    )


def _check_pslg(verts: np.ndarray, segs: np.ndarray, part: int, boundary: int) -> None:
    """SliverError unless Triangle's input is safe: vertices (V, 2) distinct, segments (S, 2)
    distinct and of positive length, no vertex inside a segment. Vertices from ``boundary`` on
    are inner seeds, kept clear of the boundary by construction: only their distinctness is tested."""
    problem, point = "", None
    distinct, _, count = _unique_rows(verts)
    lo, hi = segs.min(axis=1), segs.max(axis=1)
    _, keys, first = sort_runs(lo * np.int64(len(verts)) + hi)
    lo = keys // len(verts)
    bad = ~first | (lo == keys % len(verts))  # the same as the segment before it, or zero-length
    if (count > 1).any():
        problem, point = "a repeated vertex", distinct[np.argmax(count > 1)]
    elif bad.any():
        problem, point = "a zero-length or repeated segment", verts[lo[np.argmax(bad)]]
    else:
        lines = shapely.linestrings(verts[segs])
        vertex, seg = shapely.STRtree(lines).query(shapely.points(verts[:boundary]), predicate="intersects")
        inside = (vertex != segs[seg, 0]) & (vertex != segs[seg, 1])
        if inside.any():
            problem, point = "a vertex inside a segment", verts[vertex[np.argmax(inside)]]
    if problem:
        raise SliverError(
            f"part {part}: expected a triangulator input of distinct vertices and segments with no "
            f"vertex inside a segment, got {problem} at ({point[0]:.12g}, {point[1]:.12g}); "
            f"validate the domain (as_domain with check=True)",
            (float(point[0]), float(point[1])),
        )


def _commensurate_pitch(local: np.ndarray, longest: float, spacing: float) -> float:
    """A pitch within about -20 %..+25 % of ``spacing`` dividing the longest edge into whole steps
    and putting the most ring vertices (``local`` (V, 2), lattice frame) on lattice points (then
    the lattice fits rectilinear domains exactly); ties go to the pitch nearest ``spacing``.
    ``spacing`` itself where the longest edge is under 4 of it: a whole number of steps would
    then be far off (the Bronx's 1,882 ft edge gave 1,882 ft for any asked pitch up to 1,500)."""
    k0 = longest / spacing
    if k0 < 4.0:
        return float(spacing)
    steps = np.arange(int(np.floor(0.8 * k0)), int(np.ceil(1.25 * k0)) + 1)
    ij = local[None] / (longest / steps)[:, None, None]  # (K, V, 2)
    on = (np.abs(ij - np.rint(ij)) < 1e-6 * np.maximum(1.0, np.abs(ij))).all(axis=2).sum(axis=1)
    best = np.lexsort((np.abs(steps - k0), -on))[0]
    return float(longest / steps[best])


def lattice_seeds(domain: Domain, part: int, spacing: float, clearance: float = 0.7):
    """Square-lattice points (P, 2) of pitch about ``spacing`` inside one part, and the pitch.

    For a pairing front; cut the boundary to the same pitch.

    The lattice is turned to the rings' dominant direction modulo 90 degrees (the length-weighted
    mean of 4 x edge angle), anchored at the start of the longest edge, its pitch adjusted to
    fit the ring vertices (:func:`_commensurate_pitch`), so a Delaunay
    triangulation of it is right isosceles triangles that pair into squares aligned with the
    boundary. Points closer than ``clearance`` x pitch to the boundary are dropped: all of them in
    a part at most 2 ``clearance`` pitches wide across either lattice axis (no point inside it is
    farther from the boundary than half that), which is then not searched.
    """
    poly = domain.polygon.geoms[part]
    rings = [np.asarray(r.coords) for r in [poly.exterior, *poly.interiors]]
    vec = np.concatenate([r[1:] - r[:-1] for r in rings])
    start = np.concatenate([r[:-1] for r in rings])
    length = _norm(vec)
    turn = 0.25 * np.angle(np.sum(length * np.exp(4j * np.arctan2(vec[:, 1], vec[:, 0]))))
    axis_u = np.array([np.cos(turn), np.sin(turn)])
    axis_v = np.array([-axis_u[1], axis_u[0]])
    origin = start[np.argmax(length)]
    local = (start - origin) @ np.stack([axis_u, axis_v], axis=1)
    spacing = _commensurate_pitch(local, float(length.max()), spacing)
    if (local.max(axis=0) - local.min(axis=0)).min() < 2 * clearance * spacing * (1 - 1e-9):
        return np.empty((0, 2)), spacing
    lo = np.floor(local.min(axis=0) / spacing)
    hi = np.ceil(local.max(axis=0) / spacing)
    i, j = np.arange(lo[0], hi[0] + 1), np.arange(lo[1], hi[1] + 1)
    i, j = i.repeat(len(j)), np.tile(j, len(i))  # every (i, j), i major
    xy = origin + spacing * (i[:, None] * axis_u + j[:, None] * axis_v)
    xy = xy[shapely.contains_xy(poly, xy[:, 0], xy[:, 1])]
    if not len(xy):
        return xy, spacing
    edges = shapely.linestrings(np.concatenate([np.stack([r[:-1], r[1:]], axis=1) for r in rings]))
    near = shapely.STRtree(edges).query(shapely.points(xy), predicate="dwithin", distance=clearance * spacing)[0]
    far = np.ones(len(xy), dtype=bool)
    far[near] = False
    return xy[far], spacing


def _exact_origin(verts: np.ndarray) -> np.ndarray:
    """(2,) a translation that is exact for every vertex (V, 2): per axis the coordinate nearest
    zero where all lie within a factor 2 of it (Sterbenz: their differences are then exact), else
    0. Far from the origin it brings the coordinates down to the domain's own size."""
    lo, hi = verts.min(axis=0), verts.max(axis=0)
    near = np.where(lo > 0, lo, np.where(hi < 0, hi, 0.0))
    exact = ((lo > 0) & (hi <= 2 * lo)) | ((hi < 0) & (lo >= 2 * hi))
    return np.where(exact, near, 0.0)


def run_triangle(pslg: dict, opts: str, spacing, min_angle: float, steiner_cap: int) -> dict:
    """Triangle's output for ``pslg`` with switches ``opts`` (then refined to a graded ``spacing``),
    computed in a frame translated exactly to the vertices (:func:`_exact_origin`): every
    orientation test is the same as in the caller's frame, and a small domain far from the origin
    keeps the precision its Steiner points need. Where Triangle still fails (it runs out of
    precision), a ResolutionError says so instead of Triangle's RuntimeError."""
    origin = _exact_origin(pslg["vertices"])
    moved = dict(pslg, vertices=pslg["vertices"] - origin)
    for key in ("holes", "regions"):
        if key in pslg:
            moved[key] = np.array(pslg[key], dtype=float)
            moved[key][:, :2] -= origin
    try:
        out = triangle.triangulate(moved, opts)
        if callable(spacing):
            out = _refine_to_size(out, spacing, min_angle, steiner_cap, origin)
    except RuntimeError as exc:
        lo, hi = pslg["vertices"].min(axis=0), pslg["vertices"].max(axis=0)
        at = 0.5 * (lo + hi)
        raise ResolutionError(
            f"expected a domain Triangle can triangulate in float64, got {exc} (Triangle) for the part "
            f"spanning ({lo[0]:.10g}, {lo[1]:.10g}) to ({hi[0]:.10g}, {hi[1]:.10g}): features too fine "
            f"for their coordinates; move the polygon near the origin or merge them (a larger tolerance=)",
            (float(at[0]), float(at[1])),
        ) from None
    out["vertices"] = out["vertices"] + origin
    return out


def _refine_to_size(out: dict, size, min_angle: float, steiner_cap: int, origin: np.ndarray) -> dict:
    """Refine a Triangle result (coordinates less ``origin``) until triangle areas are at most
    those of equilateral ones of ``size``."""
    for _ in range(8):
        tri_xy = out["vertices"][out["triangles"]]
        d1, d2 = tri_xy[:, 1] - tri_xy[:, 0], tri_xy[:, 2] - tri_xy[:, 0]
        area = 0.5 * np.abs(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0])
        target = 0.25 * np.sqrt(3.0) * size_at(size, tri_xy.mean(axis=1) + origin) ** 2
        if (area <= 1.5 * target).all():
            break
        out = dict(out, triangle_max_area=np.where(area > 1.5 * target, target, -1.0))
        out = triangle.triangulate(out, f"rpq{min_angle:g}aS{steiner_cap}Q")
    return out


def triangulate(domain, min_angle: float = 30.0, max_area: float | None = None, spacing=None, seeds: bool = False):
    """Constrained quality triangulation of every part of ``domain``.

    spacing    None, a target triangle edge length, or a callable of positions (P, 2) -> (P,):
               the boundary is cut to it and triangles are refined to it (a callable grades)
    seeds      with a number ``spacing``: start from a square lattice of that pitch (see
               :func:`lattice_seeds`), so that triangles pair into squares

    Returns points (N, 2), triangles (T, 3) CCW, and for the triangle edges on the boundary:
    seg_edges (S, 2), seg_ring (S,), seg_edge (S,). Parts are triangulated apart, so parts that
    touch at a point do not share a node.
    """
    domain = as_domain(domain)
    if not 0.0 < min_angle <= 33.0:
        raise OptionError(f"min_angle: expected a value in (0, 33] degrees (Triangle may not terminate above), got {min_angle}")
    points, tris, seg_edges, seg_ring, seg_edge = [], [], [], [], []
    offset, rings = 0, domain.rings()
    for part in range(len(domain.polygon.geoms)):
        inner, step = np.empty((0, 2)), spacing
        if seeds and spacing is not None and not callable(spacing):
            inner, step = lattice_seeds(domain, part, float(spacing))
        verts, segs, ring_ids, edge_ids, holes = _pslg(domain, part, step, rings)
        # a lattice front's boundary is already cut to the pitch: a quality triangulation needs
        # few more points (at most 9.2 per boundary point over the data sets), unless a corner is
        # too sharp for any quality mesh (a 1e-5 rad wedge asks for ~1e6 triangles): cap there
        steiner_cap = (20 * len(verts) + 2000 if seeds else 50 * len(verts) + 20000) + len(inner)
        n_boundary = len(verts)
        verts = np.concatenate([verts, inner])
        _check_pslg(verts, segs, part, n_boundary)
        opts = f"pq{min_angle:g}S{steiner_cap}Q"
        if max_area is not None:
            opts += f"a{max_area:.17g}"
        pslg = dict(vertices=verts, segments=segs, segment_markers=np.arange(len(segs)) + MARKER_OFFSET)
        if len(holes):
            pslg["holes"] = holes
        out = run_triangle(pslg, opts, spacing, min_angle, steiner_cap)
        source = out["segment_markers"].ravel() - MARKER_OFFSET
        points.append(out["vertices"])
        tris.append(out["triangles"] + offset)
        seg_edges.append(out["segments"] + offset)
        seg_ring.append(ring_ids[source])
        seg_edge.append(edge_ids[source])
        offset += len(out["vertices"])
    points = np.concatenate(points)
    tris = np.concatenate(tris).astype(np.int64)
    a, b, c = (points[tris[:, k]] for k in range(3))
    clockwise = (b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0] < 0
    tris[clockwise] = tris[clockwise][:, ::-1]
    return (
        points,
        tris,
        np.concatenate(seg_edges).astype(np.int64),
        np.concatenate(seg_ring).astype(np.int64),
        np.concatenate(seg_edge).astype(np.int64),
    )


def _subdivide(domain: Domain, points, quads, tris, seg_edges, seg_ring, seg_edge, regions=None, region_names=()) -> Mesh:
    r"""All-quad mesh: every quad into four and every triangle into three, midpoints shared.

    Quads (Q, 4) and triangles (T, 3) are CCW over ``points`` (N, 2) and together cover the domain
    conformingly; the segments (S, 2) are the constrained edges with their ring and input edge.
    ``regions``: None, or the region of every quad (Q,) and triangle (T,) (a partition); then the
    sub-quads keep their region and every edge between two regions is an interface edge whose
    segment is the ``seg_edge`` of the segment it halves. Node
    numbering: [points | one midpoint per side | quad centres | triangle centroids]::

        d --- m_cd --- c          quad (a, b, c, d) gives (a, m_ab, g, m_da), (b, m_bc, g, m_ab),
        |      |       |                                  (c, m_cd, g, m_bc), (d, m_da, g, m_cd)
        m_da - g ---- m_bc        (g the mean of the corners); a triangle gives three as in
        |      |       |          :func:`split`. Every sub-quad of a convex quad is convex.
        a --- m_ab --- b
    """
    n = len(points)
    sides = np.concatenate([quads[:, [[0, 1], [1, 2], [2, 3], [3, 0]]].reshape(-1, 2),
                            tris[:, [[0, 1], [1, 2], [2, 0]]].reshape(-1, 2)])
    lo, hi = np.minimum(sides[:, 0], sides[:, 1]), np.maximum(sides[:, 0], sides[:, 1])
    order, ordered, new = sort_runs(lo * np.int64(n) + hi)  # np.unique of the side keys, by one sort
    starts = new.nonzero()[0]
    keys, first = ordered[starts], order[starts]  # each side's first use
    side_id = np.empty(len(order), dtype=np.int64)
    side_id[order] = new.cumsum() - 1
    uses = np.append(starts[1:], len(order)) - starts
    mid = n + side_id
    q_mid, t_mid = mid[: 4 * len(quads)].reshape(-1, 4), mid[4 * len(quads):].reshape(-1, 3)
    q_centre = n + len(keys) + np.arange(len(quads))
    t_centre = n + len(keys) + len(quads) + np.arange(len(tris))
    pieces = []
    for corners, mids, centre in ((quads, q_mid, q_centre), (tris, t_mid, t_centre)):
        k = corners.shape[1]
        around = [corners, mids, np.broadcast_to(centre[:, None], corners.shape), mids[:, np.arange(-1, k - 1)]]
        pieces.append(np.stack(around, axis=2).reshape(-1, 4))  # sub-quad i of each: corner i, mid i, centre, mid i-1
    cells = np.concatenate(pieces)
    lo, hi = keys // n, keys % n
    coords = np.concatenate(
        [points, 0.5 * (points[lo] + points[hi]), np.add.reduce(points[quads], axis=1) / 4, np.add.reduce(points[tris], axis=1) / 3]
    )

    # boundary: each outer segment's two halves, in the direction its one cell runs it (domain on
    # the left); segments between two cells are region interfaces
    seg_keys = np.minimum(seg_edges[:, 0], seg_edges[:, 1]) * n + np.maximum(seg_edges[:, 0], seg_edges[:, 1])
    side = np.searchsorted(keys, seg_keys)
    outer = uses[side] == 1
    a, b = sides[first[side[outer]]].T
    b_edges = np.stack([a, n + side[outer], n + side[outer], b], axis=1).reshape(-1, 2)
    mesh = Mesh(
        coords,
        cells,
        "quad4",
        boundary_edges=b_edges,
        boundary_ring=np.repeat(seg_ring[outer], 2),
        boundary_segment=np.repeat(seg_edge[outer], 2),
        ring_names=domain.ring_names,
        edge_names=domain.edge_names,
        domain=domain.polygon,
        regions=None if regions is None else np.concatenate([np.repeat(regions[0], 4), np.repeat(regions[1], 3)]),
        region_names=region_names,
        crs=domain.crs,
    )
    if regions is None or not len(mesh.interface_edges):
        return mesh
    ends = mesh.interface_edges
    segment_of_side = np.full(len(keys), -1, dtype=np.int64)
    segment_of_side[side[~outer]] = seg_edge[~outer]
    segment = segment_of_side[np.where(ends[:, 0] >= n, ends[:, 0], ends[:, 1]) - n]
    return mesh.replace(interface_edges=ends, interface_regions=mesh.interface_regions, interface_segment=segment)


def split(domain, min_angle: float = 30.0, max_area: float | None = None, spacing=None) -> Mesh:
    """Coarse all-quad mesh: triangulate, then split every triangle into three quads."""
    domain = as_domain(domain)
    points, tris, *segments = triangulate(domain, min_angle, max_area, spacing)
    return _subdivide(domain, points, np.empty((0, 4), dtype=np.int64), tris, *segments)


def pair(domain, min_angle: float = 30.0, max_area: float | None = None, spacing=None) -> Mesh:
    """Coarse all-quad mesh: triangulate (from a square lattice), pair triangles, subdivide.

    The triangles are matched into convex quads by :func:`autoquad.pairing.match_triangles`;
    then every quad is cut into four and every unmatched triangle into three. Without
    ``spacing`` (or ``max_area``) the pitch is chosen for about 100 squares over a compact
    domain, and at least 1/400 of the perimeter, so that a long thin domain (a sliver of aspect
    1e5) is cut into a few hundred boundary pieces rather than hundreds of thousands.
    """
    domain = as_domain(domain)
    if spacing is None and max_area is None:
        spacing = max(float(np.sqrt(domain.polygon.area / 100.0)), domain.polygon.length / 400.0)
    elif spacing is None:
        spacing = float(np.sqrt(2.0 * max_area))
    points, tris, *segments = triangulate(domain, min_angle, max_area, spacing, seeds=True)
    quads, left = match_triangles(points, tris)
    return _subdivide(domain, points, quads, left, *segments)


def manual(points, quads, domain=None) -> Mesh:
    """The paper's manual mode: user-given coarse quads (points (N, 2), quads (C, 4))."""
    mesh = Mesh(points, quads)
    if mesh.kind != "quad4":
        raise OptionError(f"manual coarse quads: expected (C, 4) cells, got width {mesh.cells.shape[1]}")
    if domain is None:
        return mesh
    domain = as_domain(domain)
    return mesh.replace(domain=domain.polygon, crs=domain.crs)


FRONTS = {"split": split, "pair": pair}
