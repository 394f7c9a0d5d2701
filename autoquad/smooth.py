r"""Coarse-mesh smoothing: move nodes so the coarse quads come close to squares.

Vectorised ideal-square sweeps (in the spirit of GETMe, Vartziotis et al.), each over all restless
nodes at once: every quad proposes, for each corner, the corner of its least-squares best-fit
square (same centre, rotation and size fitted); a node goes to the mean of its quads' proposals::

        quad corners z_k (complex)      r = (-1-1j, 1-1j, 1+1j, -1+1j)
        centre c = mean z_k             a = sum conj(r_k) (z_k - c) / 8
        proposal z_k' = c + a r_k       (rotation + scale of the best square)

then a max-min pass: a few rounds in which independent nodes of the worst quads each try 9
positions and keep the one that maximises the smallest scaled Jacobian around them. (A
length-weighted Laplacian sweep first, tried, changed the medians by under 1e-4 and cost a
tenth of the smoothing.)

Constrained edges (the boundary edges, tagged with the input ring and edge they lie on, and the
interface edges between regions, tagged with their border segment) decide which nodes may move: a
node on exactly two constrained edges of one input line slides along that line, kept between its
two neighbours on it (in a sweep a quarter of the way from either, in the max-min pass 5 %); a
node on constrained edges of two lines (an input vertex) or on more than two is fixed. Nodes whose
quads are all squares to within ``settled`` do not move, so exact squares stay exact.

Guards, per quad: its scaled Jacobian stays at least min(its own, max(the mesh's worst, 0.2)),
and its shortest edge at least min(half its own ratio, 0.1) times its longest. The scaled
Jacobian alone is blind to edge length (a triangle with a corner cut off scores 0.87 however
small the cut), so without the second guard a node could slide onto a neighbour. After every
sweep the nodes of quads breaking a guard are put back, and the quads around them scored again,
until none breaks one: the mesh stays valid, its minimum never drops and no edge collapses.
"""

from __future__ import annotations

import numpy as np

from .errors import OptionError
from .mesh import Mesh

__all__ = ["smooth", "scaled_jacobian"]

SQUARE = np.array([-1 - 1j, 1 - 1j, 1 + 1j, -1 + 1j])
NEXT, PREV = [1, 2, 3, 0], [3, 0, 1, 2]
SJ_FLOOR, RATIO_FLOOR = 0.2, 0.1
TINY = 1e-300
LIFT_RADII = (0.5, 0.15)  # trial steps of the max-min pass, in mean edge lengths
SWEEP_CLIP, LIFT_CLIP = 0.25, 0.05  # sliding nodes keep this share of the way from either neighbour


def _quality_of(px: np.ndarray, py: np.ndarray):
    """Scaled Jacobian (M,) and shortest / longest edge (M,) of quads with corners px, py (4, M)."""
    ex, ey = px[NEXT] - px, py[NEXT] - py  # edge k leaves corner k
    l2 = ex * ex + ey * ey
    cross = ex[PREV] * ey - ey[PREV] * ex
    sj = (cross / np.sqrt(np.maximum(l2 * l2[PREV], TINY))).min(axis=0)
    return sj, np.sqrt(l2.min(axis=0) / np.maximum(l2.max(axis=0), TINY))


def _quality(x: np.ndarray, y: np.ndarray, corners_t: np.ndarray):
    """:func:`_quality_of` the quads ``corners_t`` (4, M), corner-major, over positions x, y (n,)."""
    return _quality_of(x[corners_t], y[corners_t])


def scaled_jacobian(points: np.ndarray, corners: np.ndarray) -> np.ndarray:
    """(M,) Verdict scaled Jacobian: min over corners of L_{k-1} x L_k / (|L_{k-1}| |L_k|)."""
    return _quality(points[:, 0], points[:, 1], np.asarray(corners).T)[0]


def sliding_nodes(n: int, edges: np.ndarray, line: np.ndarray):
    """Roles of nodes on constrained edges ``edges`` (K, 2), each on input line ``line`` (K,)
    (-1: unknown, its ends are fixed).

    Returns sliding nodes (S,) with their two neighbours along the line (S,), (S,), and the fixed
    nodes (F,): on constrained edges of two lines, or on more or fewer than two constrained edges.
    """
    ends = edges.ravel()
    order = np.argsort(ends, kind="stable")
    node, other = ends[order], edges[:, ::-1].ravel()[order]
    on_line = np.repeat(line, 2)[order]
    first = np.flatnonzero(np.r_[True, node[1:] != node[:-1]])
    count = np.diff(np.r_[first, len(node)])
    two = first[count == 2]
    slides = (on_line[two] == on_line[two + 1]) & (on_line[two] >= 0)
    fixed = np.ones(len(first), dtype=bool)
    fixed[np.flatnonzero(count == 2)[slides]] = False
    return node[two[slides]], other[two[slides]], other[two[slides] + 1], node[first[fixed]]


def _incidence(corners: np.ndarray, n: int):
    """Slots (4M,) of ``corners`` (M, 4) grouped by node and each node's first slot (n + 1,)."""
    slots = np.argsort(corners.ravel(), kind="stable")
    start = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(corners.ravel(), minlength=n), out=start[1:])
    return slots, start


def _quads_of(nodes: np.ndarray, slots: np.ndarray, start: np.ndarray, m: int) -> np.ndarray:
    """Sorted quads (of ``m``) having a corner in ``nodes``."""
    hit = np.zeros(m, dtype=bool)
    hit[_slots_of(nodes, slots, start)[0] // 4] = True
    return np.flatnonzero(hit)


def _slots_of(nodes: np.ndarray, slots: np.ndarray, start: np.ndarray):
    """The slots (4 q + corner) of every node in ``nodes``, grouped by node: slots (T,), each
    group's first position (G,) and size (G,)."""
    count = start[nodes + 1] - start[nodes]
    first = np.cumsum(count) - count
    return slots[np.repeat(start[nodes] - first, count) + np.arange(int(count.sum()))], first, count


def _ideal_square(x, y, corners_t, n):
    """(n,), (n,) mean over the quads ``corners_t`` (4, K) of each corner of their best-fit square.

    With sum conj(r_k) = 0 the fit is a = sum conj(r_k) z_k / 8, and corner k's proposal c + a r_k.
    """
    px, py = x[corners_t], y[corners_t]  # (4, K)
    cx, cy = px.mean(axis=0), py.mean(axis=0)
    # a = (ax + i ay) from conj(r) = (-1+1j, 1+1j, 1-1j, -1-1j)
    sx, sy = px[1] + px[2] - px[0] - px[3], py[2] + py[3] - py[0] - py[1]
    dx, dy = px[0] + px[1] - px[2] - px[3], py[1] + py[2] - py[0] - py[3]
    ax, ay = 0.125 * (sx + sy), 0.125 * (dx + dy)
    tx = np.concatenate([cx - ax + ay, cx + ax + ay, cx + ax - ay, cx - ax - ay])  # c + a r_k, k = 0..3
    ty = np.concatenate([cy - ay - ax, cy + ay - ax, cy + ay + ax, cy - ay + ax])
    ids = corners_t.ravel()
    count = np.maximum(np.bincount(ids, minlength=n), 1)
    return np.bincount(ids, tx, n) / count, np.bincount(ids, ty, n) / count


class _Guard:
    """Per-quad floors of the scaled Jacobian and edge ratio (see the module doc)."""

    def __init__(self, x, y, corners_t):
        sj, ratio = _quality(x, y, corners_t)
        worst = max(min(float(sj.min()), 1.0), 0.0)
        self.sj = sj
        self.sj_floor = np.maximum(np.minimum(sj, max(worst, SJ_FLOOR)) - 1e-12, min(1e-6, 0.5 * worst))
        self.ratio_floor = np.minimum(0.5 * ratio, RATIO_FLOOR)

    def breaks(self, sj, ratio, quads):
        return ~(sj >= self.sj_floor[quads]) | ~(ratio >= self.ratio_floor[quads])


def _accept(x, y, nx, ny, corners, ct, quads, guard, slots, start):
    """Positions (n,), (n,) after putting back the nodes of quads breaking the guard, repeatedly.

    ``nx, ny`` are the proposed positions, ``quads`` the quads whose corners may have moved;
    ``guard.sj`` is updated for every quad scored.
    """
    check = quads
    while len(check):
        sj, ratio = _quality(nx, ny, ct[:, check])
        guard.sj[check] = sj
        bad = check[guard.breaks(sj, ratio, check)]
        if not len(bad):
            break
        back = np.unique(corners[bad])
        back = back[(nx[back] != x[back]) | (ny[back] != y[back])]
        if not len(back):
            break
        nx[back], ny[back] = x[back], y[back]
        check = _quads_of(back, slots, start, len(corners))
    return nx, ny


def _moved_corner_quality(x, y, quads_t, corner, tx, ty):
    """Scaled Jacobian and edge ratio (R, K) of quads ``quads_t`` (4, R) with corner ``corner`` (R,)
    moved to each of the trial positions tx, ty (R, K); only the three corners it touches change."""
    r = np.arange(len(corner))
    a, b, o = (quads_t[(corner + k) % 4, r] for k in (3, 1, 2))  # previous, next, opposite
    ax, ay, bx, by, ox, oy = (v[:, None] for v in (x[a], y[a], x[b], y[b], x[o], y[o]))
    inx, iny, outx, outy = tx - ax, ty - ay, bx - tx, by - ty  # edges (a -> moved), (moved -> b)
    box, boy, oax, oay = ox - bx, oy - by, ax - ox, ay - oy  # edges (b -> o), (o -> a): fixed
    l_in, l_out = inx * inx + iny * iny, outx * outx + outy * outy
    l_bo, l_oa = box * box + boy * boy, oax * oax + oay * oay
    sj = np.minimum(
        np.minimum((inx * outy - iny * outx) / np.sqrt(np.maximum(l_in * l_out, TINY)),
                   (outx * boy - outy * box) / np.sqrt(np.maximum(l_out * l_bo, TINY))),
        np.minimum((oax * iny - oay * inx) / np.sqrt(np.maximum(l_oa * l_in, TINY)),
                   (box * oay - boy * oax) / np.sqrt(np.maximum(l_bo * l_oa, TINY))),
    )
    shortest = np.minimum(np.minimum(l_in, l_out), np.minimum(l_bo, l_oa))
    longest = np.maximum(np.maximum(l_in, l_out), np.maximum(l_bo, l_oa))
    return sj, np.sqrt(shortest / np.maximum(longest, TINY))


def _lift_worst(x, y, corners, ct, movable, line_ends, guard, slots, start, rounds: int, below: float):
    """Max-min optimisation of the nodes of quads scoring under ``below``.

    Each round takes an independent set of their movable nodes (each the worst-ranked candidate
    in all its quads, so no two share a quad) and moves each to whichever of 9 trial positions
    (the current one, 8 directions at a radius of ``LIFT_RADII`` mean edges of its quads, the
    radii taken in turn round by round; for sliding nodes, whose
    neighbours on their line are ``line_ends`` (n, 2) (-1 elsewhere), the same steps projected
    on the line and kept at least 5 % of the way from either neighbour) maximises the smallest
    scaled Jacobian of its quads without breaking the edge-ratio guard. No quad's score falls
    below the smallest score around the node before the move.
    """
    n = len(x)
    angle = np.arange(8) * np.pi / 4
    ring = np.exp(1j * angle)
    big = np.iinfo(np.int64).max
    pool = movable & (np.bincount(corners[guard.sj < below].ravel(), minlength=n) > 0)
    for round_ in range(rounds):
        steps = np.r_[0j, LIFT_RADII[round_ % len(LIFT_RADII)] * ring]  # (K,) this round's trial steps
        cand = np.flatnonzero(pool)
        slot, first, count = _slots_of(cand, slots, start)
        worst = np.minimum.reduceat(guard.sj[slot // 4], first) if len(cand) else np.empty(0)
        low = worst < below
        cand, worst = cand[low], worst[low]
        if not len(cand):
            break
        slot, first, count = _slots_of(cand, slots, start)
        rank = np.empty(len(cand), dtype=np.int64)
        rank[np.lexsort((cand, worst))] = np.arange(len(cand))
        best = np.full(len(corners), big, dtype=np.int64)  # best-ranked candidate of every quad
        np.minimum.at(best, slot // 4, np.repeat(rank, count))
        chosen = np.minimum.reduceat(best[slot // 4], first) == rank  # independent: no shared quad
        chosen = cand[chosen]
        slot, first, count = _slots_of(chosen, slots, start)
        row = np.repeat(np.arange(len(chosen)), count)  # (R,) chosen node of each incident slot
        quad, corner = slot // 4, slot % 4
        # trial positions (C, K) of the chosen nodes, scaled to the mean edge of their quads
        z = x[chosen] + 1j * y[chosen]
        zq = x[ct[:, quad]] + 1j * y[ct[:, quad]]  # (4, R)
        local = np.minimum.reduceat(np.abs(zq[NEXT] - zq).mean(axis=0), first)
        trial = z[:, None] + local[:, None] * steps[None, :]
        ends = line_ends[chosen]
        sliding = ends[:, 0] >= 0
        if sliding.any():  # along the line only
            a = x[ends[sliding, 0]] + 1j * y[ends[sliding, 0]]
            d = x[ends[sliding, 1]] + 1j * y[ends[sliding, 1]] - a
            t = ((z[sliding] - a) / d).real[:, None] + steps.real[None, :] * (local[sliding] / np.abs(d))[:, None]
            trial[sliding] = a[:, None] + np.clip(t, LIFT_CLIP, 1 - LIFT_CLIP) * d[:, None]
            trial[sliding, 0] = z[sliding]
        sj, ratio = _moved_corner_quality(x, y, ct[:, quad], corner, trial.real[row], trial.imag[row])
        score = np.where(ratio >= guard.ratio_floor[quad, None], sj, -np.inf)  # (R, K)
        lowest = np.minimum.reduceat(score, first, axis=0)  # (C, K)
        total = np.add.reduceat(np.maximum(score, -1.0), first, axis=0)
        # the highest minimum; among trials within 1e-9 of it (a corner no trial can change often
        # decides the minimum) the highest sum
        tied = lowest >= lowest.max(axis=1, keepdims=True) - 1e-9
        choice = np.argmax(np.where(tied, total, -np.inf), axis=1)
        pick = trial[np.arange(len(chosen)), choice]
        x, y = x.copy(), y.copy()
        x[chosen], y[chosen] = pick.real, pick.imag
        changed = _quads_of(chosen[choice != 0], slots, start, len(corners))
        pool[chosen[choice == 0]] = False  # tried and stayed: retried only if something around moves
        pool[corners[changed].ravel()] = True
        pool &= movable
        guard.sj[changed] = _quality(x, y, ct[:, changed])[0]
    return x, y


def smooth(
    mesh: Mesh,
    sweeps: int = 8,
    settled: float = 1e-5,
    lift_rounds: int = 4,
    lift_below: float = 0.8,
) -> Mesh:
    """A copy of the quad4 ``mesh`` with its nodes moved towards square quads (see module doc).

    Node ids, cells and boundary tags are unchanged; input vertices stay where they are and
    boundary nodes stay on their input edge. No quad gets a scaled Jacobian below the smallest
    one of ``mesh``. Nodes whose quads all score above 1 - ``settled`` are left alone in a sweep
    (squares stay exact squares; the work goes where the mesh is irregular). Last,
    ``lift_rounds`` rounds of max-min optimisation move the nodes of quads scoring under
    ``lift_below`` (:func:`_lift_worst`).
    """
    if mesh.kind != "quad4":
        raise OptionError(f"smooth: expected a quad4 (coarse) mesh, got {mesh.kind}")
    n = mesh.n_points
    corners = mesh.corners
    if not len(corners):
        return mesh
    line = np.where(mesh.boundary_segment >= 0, mesh.boundary_ring * (int(mesh.boundary_segment.max()) + 1)
                    + mesh.boundary_segment, -1)
    border = np.where(mesh.interface_segment >= 0, max(int(line.max()) + 1, 0) + mesh.interface_segment, -1)
    slide, prv, nxt, fixed = sliding_nodes(
        n, np.concatenate([mesh.boundary_edges, mesh.interface_edges]), np.concatenate([line, border])
    )
    pinned = np.zeros(n, dtype=bool)
    pinned[fixed] = True
    slots, start = _incidence(corners, n)
    # a unit frame: scores stay in range for any coordinates; nodes that do not move keep their bits
    origin = mesh.points.min(axis=0)
    scale = float(np.ptp(mesh.points, axis=0).max()) or 1.0
    x, y = (mesh.points[:, 0] - origin[0]) / scale, (mesh.points[:, 1] - origin[1]) / scale
    x0, y0 = x.copy(), y.copy()
    ct = np.ascontiguousarray(corners.T)  # (4, M) corner-major
    guard = _Guard(x, y, ct)
    for _ in range(sweeps):
        restless = np.bincount(corners[guard.sj < 1.0 - settled].ravel(), minlength=n) > 0
        restless &= ~pinned
        if not restless.any():
            break
        active = np.flatnonzero(restless[corners].any(axis=1))
        tx, ty = _ideal_square(x, y, ct[:, active] if len(active) < len(corners) else ct, n)
        tx, ty = np.where(restless, tx, x), np.where(restless, ty, y)
        if len(slide):
            ax, ay, dx, dy = x[prv], y[prv], x[nxt] - x[prv], y[nxt] - y[prv]
            t = np.clip(((tx[slide] - ax) * dx + (ty[slide] - ay) * dy) / (dx * dx + dy * dy), SWEEP_CLIP, 1 - SWEEP_CLIP)
            keep = ~restless[slide]
            tx[slide] = np.where(keep, x[slide], ax + t * dx)
            ty[slide] = np.where(keep, y[slide], ay + t * dy)
        x, y = _accept(x, y, tx, ty, corners, ct, active, guard, slots, start)
    line_ends = np.full((n, 2), -1, dtype=np.int64)
    line_ends[slide, 0], line_ends[slide, 1] = prv, nxt
    x, y = _lift_worst(x, y, corners, ct, ~pinned, line_ends, guard, slots, start, lift_rounds, lift_below)
    moved = (x != x0) | (y != y0)
    points = mesh.points.copy()
    points[moved] = origin + scale * np.column_stack([x[moved], y[moved]])
    return mesh.replace(points=points)
