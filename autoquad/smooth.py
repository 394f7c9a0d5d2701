r"""Coarse-mesh smoothing: move nodes so the coarse quads come close to squares.

Vectorised ideal-square sweeps (in the spirit of GETMe, Vartziotis et al.), each over all restless
nodes at once: every quad proposes, for each corner, the corner of its least-squares best-fit
square (same centre, rotation and size fitted); a node goes to the mean of its quads' proposals::

        quad corners z_k (complex)      r = (-1-1j, 1-1j, 1+1j, -1+1j)
        centre c = mean z_k             a = sum conj(r_k) (z_k - c) / 8
        proposal z_k' = c + a r_k       (rotation + scale of the best square)

Then a max-min pass: a few rounds in which independent nodes of the worst quads each try 9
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

Positions are kept as one (2, n) array, x then y, so that a quad's eight corner coordinates are
one gather (``_Quads.ct8``) and its best-fit square a few row operations on it. Every quad's
score is kept (``_Guard.sj``) and computed again only where a corner moved (the max-min pass keeps
the score it computed for the trial it takes); where most quads are active a sweep works on all
of them, since gathering the subset would cost more than it saves. The arithmetic is elementwise,
in the order of the formulas above: no matrix product or einsum, whose rounding follows memory
alignment and threads, so every run gives the same mesh.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .arrays import ranks, sort_runs
from .errors import OptionError
from .mesh import Mesh

__all__ = ["smooth", "scaled_jacobian"]

SQUARE = np.array([-1 - 1j, 1 - 1j, 1 + 1j, -1 + 1j])
NEXT, PREV, OPPOSITE = [1, 2, 3, 0], [3, 0, 1, 2], [2, 3, 0, 1]
R_RE, R_IM = SQUARE.real[:, None], SQUARE.imag[:, None]  # (4, 1)
SJ_FLOOR, RATIO_FLOOR = 0.2, 0.1
TINY = 1e-300
LIFT_RADII = (0.5, 0.15)  # trial steps of the max-min pass, in mean edge lengths
SWEEP_CLIP, LIFT_CLIP = 0.25, 0.05  # sliding nodes keep this share of the way from either neighbour
_BEFORE_AFTER_OPPOSITE = np.array([PREV, NEXT, OPPOSITE])  # (3, 4): corners before, after, opposite corner k
ABO = np.concatenate([_BEFORE_AFTER_OPPOSITE, _BEFORE_AFTER_OPPOSITE + 4]).T  # (4, 6): their rows in (x_0..x_3, y_0..y_3)
ALL = slice(None)  # every quad, where a subset would cost more to gather than it saves
STEPS = [np.r_[0j, r * np.exp(0.25j * np.pi * np.arange(8))] for r in LIFT_RADII]  # (9,) trial steps by round


def _quality_of(p: np.ndarray):
    """Scaled Jacobian (M,) and shortest / longest edge (M,) of quads with corner coordinates
    p (8, M): x of corners 0..3, then y."""
    px, py = p[:4], p[4:]
    ex, ey = px[NEXT] - px, py[NEXT] - py  # edge k leaves corner k
    l2 = ex * ex + ey * ey
    cross = ex[PREV] * ey - ey[PREV] * ex
    sj = (cross / np.sqrt(np.maximum(l2 * l2[PREV], TINY))).min(axis=0)
    return sj, np.sqrt(l2.min(axis=0) / np.maximum(l2.max(axis=0), TINY))


def _corner_coordinates(points: np.ndarray, corners: np.ndarray) -> np.ndarray:
    """(8, M) x of corners 0..3, then y, of quads ``corners`` (M, 4) over ``points`` (N, 2)."""
    corners = np.asarray(corners)
    return np.concatenate([points[corners, 0].T, points[corners, 1].T])


def scaled_jacobian(points: np.ndarray, corners: np.ndarray) -> np.ndarray:
    """(M,) Verdict scaled Jacobian: min over corners of L_{k-1} x L_k / (|L_{k-1}| |L_k|)."""
    return _quality_of(_corner_coordinates(points, corners))[0]


def sliding_nodes(edges: np.ndarray, line: np.ndarray):
    """Roles of nodes on constrained edges ``edges`` (K, 2), each on input line ``line`` (K,)
    (-1: unknown, its ends are fixed).

    Returns sliding nodes (S,) with their two neighbours along the line (S,), (S,), and the fixed
    nodes (F,): on constrained edges of two lines, or on more or fewer than two constrained edges.
    """
    ends = edges.ravel()
    order, node, new = sort_runs(ends)
    other, on_line = edges[:, ::-1].ravel()[order], line.repeat(2)[order]
    first = new.nonzero()[0]
    count = np.append(first[1:], len(node)) - first
    two = first[count == 2]
    slides = (on_line[two] == on_line[two + 1]) & (on_line[two] >= 0)
    fixed = np.ones(len(first), dtype=bool)
    fixed[np.flatnonzero(count == 2)[slides]] = False
    return node[two[slides]], other[two[slides]], other[two[slides] + 1], node[first[fixed]]


class _Quads:
    """What the smoothing needs of the quads (M, 4) of n nodes, fixed for the mesh: the corners
    ``ct`` (4, M) corner-major and ``ct8`` (8, M) into positions (2, n) raveled (x then y); the slots
    (4 q + corner) grouped by node ``slots`` (4M,), each node's first one ``start`` (n + 1,) and its
    valence (at least 1), twice (2n,)."""

    def __init__(self, corners: np.ndarray, n: int):
        self.n, self.m = n, len(corners)
        self.ct = np.ascontiguousarray(corners.T)
        self.ct8 = np.concatenate([self.ct, self.ct + n])
        self.slots = sort_runs(corners.ravel())[0]
        valence = np.bincount(corners.ravel(), minlength=n)
        self.start = np.zeros(n + 1, dtype=np.int64)
        np.cumsum(valence, out=self.start[1:])
        self.valence = np.tile(np.maximum(valence, 1).astype(np.float64), 2)  # (2n,)

    def slots_of(self, nodes: np.ndarray):
        """The slots of every node in ``nodes``, grouped by node: slots (T,), each group's first
        position (G,) and size (G,)."""
        start = self.start[nodes]
        count = self.start[nodes + 1] - start
        group, k = ranks(count)
        return self.slots[start[group] + k], count.cumsum() - count, count

    def subset(self, quads: np.ndarray):
        """The quads ``quads`` (K,), or ``ALL`` where they are most of the mesh."""
        return ALL if len(quads) > 0.8 * self.m else quads

    def ideal_square(self, xy: np.ndarray, quads) -> np.ndarray:
        """(2, n) mean over the quads ``quads`` (indices or ``ALL``) of each corner of their
        best-fit square, for the nodes all of whose quads are in ``quads`` (less elsewhere)."""
        ct8 = self.ct8[:, quads]
        p = xy.ravel()[ct8]
        x, y = p[:4], p[4:]
        # with sum conj(r_k) = 0, a = sum conj(r_k) z_k / 8 = (ax, ay) from conj(r) = (-1+1j, 1+1j, 1-1j, -1-1j)
        ax = 0.125 * ((x[1] + x[2] - x[0] - x[3]) + (y[2] + y[3] - y[0] - y[1]))
        ay = 0.125 * ((x[0] + x[1] - x[2] - x[3]) + (y[1] + y[2] - y[0] - y[3]))
        cx, cy = 0.25 * np.add.reduce(x), 0.25 * np.add.reduce(y)
        # c + a r_k, k = 0..3: x (cx - ax + ay, cx + ax + ay, cx + ax - ay, cx - ax - ay), y likewise
        proposal = np.concatenate([(cx + R_RE * ax) - R_IM * ay, (cy + R_RE * ay) + R_IM * ax])  # (8, K)
        total = np.bincount(ct8.ravel(), proposal.ravel(), 2 * self.n)  # elementwise: no BLAS, no SIMD sums
        return (total / self.valence).reshape(2, self.n)


class _Guard:
    """Per-quad floors of the scaled Jacobian and edge ratio (see the module doc), and every quad's
    current scaled Jacobian ``sj`` (M,)."""

    def __init__(self, p):
        sj, ratio = _quality_of(p)
        worst = max(min(float(sj.min()), 1.0), 0.0)
        self.sj = sj
        self.sj_floor = np.maximum(np.minimum(sj, max(worst, SJ_FLOOR)) - 1e-12, min(1e-6, 0.5 * worst))
        self.ratio_floor = np.minimum(0.5 * ratio, RATIO_FLOOR)

    def breaks(self, sj, ratio, quads):
        return ~((sj >= self.sj_floor[quads]) & (ratio >= self.ratio_floor[quads]))


def _accept(xy, proposed, quads: _Quads, check, guard):
    """Positions (2, n) after putting back the nodes of quads breaking the guard, repeatedly.

    ``proposed`` (2, n) are the proposed positions, ``check`` the quads whose corners may have
    moved (indices or ``ALL``); ``guard.sj`` is updated for every quad scored.
    """
    while True:
        sj, ratio = _quality_of(proposed.ravel()[quads.ct8[:, check]])
        guard.sj[check] = sj
        bad = guard.breaks(sj, ratio, check)
        if not bad.any():
            return proposed
        back = np.zeros(quads.n, dtype=bool)
        back[quads.ct[:, bad.nonzero()[0] if check is ALL else check[bad]]] = True
        back &= (proposed != xy).any(axis=0)
        if not back.any():
            return proposed
        proposed = np.where(back, xy, proposed)
        check = quads.subset(back[quads.ct].any(axis=0).nonzero()[0])


def _moved_corner_quality(abo, tx, ty, ratio_floor):
    """Scaled Jacobian (R, K) of quads whose corners after a moved node are b, o, a, CCW, at
    ``abo`` (R, 6) (x of a, b, o, then y), with the node at each of the trial positions tx, ty
    (R, K), and whether the edge ratio keeps ``ratio_floor`` (R,); only the three corners the node
    touches change."""
    ax, bx, ox, ay, by, oy = (abo[:, k, None] for k in range(6))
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
    # shortest / longest >= floor, squared: no square root or division over the trials
    shortest = np.minimum(np.minimum(l_in, l_out), np.minimum(l_bo, l_oa))
    longest = np.maximum(np.maximum(l_in, l_out), np.maximum(l_bo, l_oa))
    return sj, shortest >= (ratio_floor * ratio_floor)[:, None] * np.maximum(longest, TINY)


def _lift_worst(xy, quads: _Quads, movable, line_ends, guard, rounds: int, below: float):
    """Max-min optimisation of the nodes of quads scoring under ``below``; positions (2, n).

    Each round takes an independent set of their movable nodes (each the worst-ranked candidate
    in all its quads, so no two share a quad) and moves each to whichever of 9 trial positions
    (the current one, 8 directions at a radius of ``LIFT_RADII`` times the smallest mean edge
    of its quads, the radii taken in turn round by round; for sliding nodes, whose
    neighbours on their line are ``line_ends`` (n, 2) (-1 elsewhere), the same steps projected
    on the line and kept at least 5 % of the way from either neighbour) maximises the smallest
    scaled Jacobian of its quads without breaking the edge-ratio guard. No quad's score falls
    below the smallest score around the node before the move. The moved quads' scores, computed
    for the trials, are kept in ``guard.sj``.
    """
    pool = movable & (np.bincount(quads.ct[:, guard.sj < below].ravel(), minlength=quads.n) > 0)
    flat = xy.ravel().copy()  # the caller's positions stay as they were
    for round_ in range(rounds):
        steps = STEPS[round_ % len(STEPS)]
        cand = pool.nonzero()[0]
        if not len(cand):
            break
        slot, first, count = quads.slots_of(cand)
        quad = slot // 4
        worst = np.minimum.reduceat(guard.sj[quad], first)
        low = worst < below
        if not low.any():
            break
        if not low.all():  # the low candidates and their slots
            keep = low.repeat(count)
            cand, worst, slot, quad, count = cand[low], worst[low], slot[keep], quad[keep], count[low]
            first = count.cumsum() - count
        rank = np.empty(len(cand), dtype=np.int64)
        rank[worst.argsort(kind="stable")] = np.arange(len(cand))  # ties by node: cand is sorted
        best = np.full(quads.m, len(cand), dtype=np.int64)  # best-ranked candidate of every quad
        np.minimum.at(best, quad, rank.repeat(count))
        chosen = np.minimum.reduceat(best[quad], first) == rank  # independent: no shared quad
        keep = chosen.repeat(count)
        slot, quad, count, chosen = slot[keep], quad[keep], count[chosen], cand[chosen]
        first = count.cumsum() - count
        row = np.arange(len(chosen)).repeat(count)  # (R,) chosen node of each incident slot
        # trial positions (C, K) of the chosen nodes, scaled to the smallest mean edge of their quads
        z = flat[chosen] + 1j * flat[chosen + quads.n]
        p = flat[quads.ct8[:, quad]]  # (8, R)
        zq = p[:4] + 1j * p[4:]
        local = np.minimum.reduceat(0.25 * np.add.reduce(np.abs(zq[NEXT] - zq)), first)
        trial = z[:, None] + local[:, None] * steps
        ends = line_ends[chosen]
        sliding = ends[:, 0] >= 0
        if sliding.any():  # along the line only
            ends = ends[sliding]
            a = flat[ends[:, 0]] + 1j * flat[ends[:, 0] + quads.n]
            d = flat[ends[:, 1]] + 1j * flat[ends[:, 1] + quads.n] - a
            t = ((z[sliding] - a) / d).real[:, None] + steps.real * (local[sliding] / np.abs(d))[:, None]
            trial[sliding] = a[:, None] + np.minimum(np.maximum(t, LIFT_CLIP), 1 - LIFT_CLIP) * d[:, None]
            trial[sliding, 0] = z[sliding]
        abo = p[ABO[slot % 4], np.arange(len(slot))[:, None]]  # (R, 6)
        sj, keeps = _moved_corner_quality(abo, trial.real[row], trial.imag[row], guard.ratio_floor[quad])
        score = np.where(keeps, sj, -np.inf)  # (R, K)
        lowest = np.minimum.reduceat(score, first, axis=0)  # (C, K)
        total = np.add.reduceat(np.maximum(score, -1.0), first, axis=0)
        # the highest minimum; among trials within 1e-9 of it (a corner no trial can change often
        # decides the minimum) the highest sum
        tied = lowest >= np.maximum.reduce(lowest, axis=1)[:, None] - 1e-9
        choice = np.where(tied, total, -np.inf).argmax(axis=1)
        pick = trial[np.arange(len(chosen)), choice]
        flat[chosen], flat[chosen + quads.n] = pick.real, pick.imag
        moved = (choice != 0).repeat(count)  # (R,) slots of moved nodes
        changed = quad[moved]  # each quad once: the chosen nodes share none
        pool[chosen[choice == 0]] = False  # tried and stayed: retried only if something around moves
        pool[quads.ct[:, changed]] = True
        pool &= movable
        guard.sj[changed] = sj[moved, choice[row[moved]]]
    return flat.reshape(2, quads.n)


def _sweep(xy, quads: _Quads, movable, sliding, guard, sweeps: int, settled: float):
    """Positions (2, n) after ``sweeps`` ideal-square sweeps of the movable nodes (n,) bool of
    quads scoring under 1 - ``settled``; ``sliding`` (nodes, previous, next neighbour on their
    line), each (S,). The moved quads' scores are kept in ``guard.sj``."""
    slide, prv, nxt = sliding
    ends = np.concatenate([prv, nxt])
    for _ in range(sweeps):
        restless = np.bincount(quads.ct[:, guard.sj < 1.0 - settled].ravel(), minlength=quads.n) > 0
        restless &= movable
        if not restless.any():
            break
        active = quads.subset(restless[quads.ct].any(axis=0).nonzero()[0])
        proposed = np.where(restless, quads.ideal_square(xy, active), xy)
        if len(slide):  # projected on the line through the neighbours, kept between them
            g = xy[:, ends]  # (2, 2S): the neighbours before, then after
            a, d = g[:, :len(slide)], g[:, len(slide):] - g[:, :len(slide)]
            t = np.add.reduce((proposed[:, slide] - a) * d) / np.add.reduce(d * d)
            t = np.minimum(np.maximum(t, SWEEP_CLIP), 1 - SWEEP_CLIP)
            proposed[:, slide] = np.where(restless[slide], a + t * d, xy[:, slide])
        xy = _accept(xy, proposed, quads, active, guard)
    return xy


@dataclass(frozen=True, eq=False)
class _Setup:
    """What :func:`smooth` starts from: the quads, the nodes' roles (sliding: nodes, previous and
    next neighbour on their line, each (S,); ``line_ends`` (n, 2) the same neighbours, -1 for the
    others; ``movable`` (n,)), positions in the unit frame (2, n) with its origin (2,) and scale,
    and the guard with the starting scores."""

    quads: _Quads
    sliding: tuple
    line_ends: np.ndarray
    movable: np.ndarray
    xy: np.ndarray
    origin: np.ndarray
    scale: float
    guard: _Guard


def _setup(mesh: Mesh) -> _Setup:
    """The :class:`_Setup` of the quad4 ``mesh`` (at least one quad)."""
    n = mesh.n_points
    line = np.where(mesh.boundary_segment >= 0, mesh.boundary_ring * (int(mesh.boundary_segment.max()) + 1)
                    + mesh.boundary_segment, -1)
    border = np.where(mesh.interface_segment >= 0, max(int(line.max()) + 1, 0) + mesh.interface_segment, -1)
    slide, prv, nxt, fixed = sliding_nodes(
        np.concatenate([mesh.boundary_edges, mesh.interface_edges]), np.concatenate([line, border])
    )
    movable = np.ones(n, dtype=bool)
    movable[fixed] = False
    line_ends = np.full((n, 2), -1, dtype=np.int64)
    line_ends[slide, 0], line_ends[slide, 1] = prv, nxt
    quads = _Quads(mesh.corners, n)
    # a unit frame: scores stay in range for any coordinates; nodes that do not move keep their bits
    origin = mesh.points.min(axis=0)
    scale = float((mesh.points.max(axis=0) - origin).max()) or 1.0
    xy = (mesh.points.T - origin[:, None]) / scale  # (2, n)
    return _Setup(quads, (slide, prv, nxt), line_ends, movable, xy, origin, scale, _Guard(xy.ravel()[quads.ct8]))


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
    if not mesh.n_cells:
        return mesh
    s = _setup(mesh)
    xy = _sweep(s.xy, s.quads, s.movable, s.sliding, s.guard, sweeps, settled)
    xy = _lift_worst(xy, s.quads, s.movable, s.line_ends, s.guard, lift_rounds, lift_below)
    moved = (xy != s.xy).any(axis=0)
    points = mesh.points.copy()
    points[moved] = s.origin + s.scale * xy[:, moved].T
    return mesh.replace(points=points)
