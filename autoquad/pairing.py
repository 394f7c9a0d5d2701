r"""Pairing adjacent triangles into convex quads by a maximum-quality matching.

Every interior triangle edge (a, b) joins triangles t1 = (a, b, o1) and t2 = (b, a, o2); removing it
gives the candidate quad (a, o2, b, o1), counter-clockwise::

        o1 ------ b              weight = scaled Jacobian of the candidate (min over its corners
        |  t1   / |              of L_{k-1} x L_k / (|L_{k-1}| |L_k|)); candidates that are not
        |     /   |              convex, or score below ``min_quality``, are not offered.
        |   /  t2 |
        a ------ o2

The matching is the greedy "locally dominant" one (each round takes every candidate that is the best
of both its triangles; ties broken by edge id), run in vectorised rounds until no candidate is left.
It is the sequential greedy matching computed in parallel: at least half the optimum weight, and in
practice close to it on quality triangulations (the idea of Blossom-Quad, Remacle et al. 2012,
without the exact blossom algorithm).
"""

from __future__ import annotations

import numpy as np

from .arrays import sort_runs
from .smooth import scaled_jacobian

__all__ = ["candidate_pairs", "match_triangles"]


def candidate_pairs(points: np.ndarray, tris: np.ndarray):
    """Candidate quads over the interior edges of CCW triangles ``tris`` (T, 3).

    Returns pairs (P, 2) triangle ids, quads (P, 4) node ids CCW (a, o2, b, o1) and their scaled
    Jacobian (P,).
    """
    t = len(tris)
    ends = tris[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)  # side k of triangle i at row 3i+k
    opposite = tris[:, [2, 0, 1]].ravel()
    lo, hi = np.minimum(ends[:, 0], ends[:, 1]), np.maximum(ends[:, 0], ends[:, 1])
    order, _, first = sort_runs(lo * np.int64(len(points)) + hi)
    same = (~first[1:]).nonzero()[0]  # sorted side j + 1 is the other side of sorted side j's edge
    first, second = order[same], order[same + 1]
    pairs = np.stack([first // 3, second // 3], axis=1)
    a, b = ends[first, 0], ends[first, 1]
    quads = np.stack([a, opposite[second], b, opposite[first]], axis=1)
    if not t or not len(quads):
        return pairs.reshape(-1, 2), quads.reshape(-1, 4), np.zeros(len(quads))
    return pairs, quads, scaled_jacobian(points, quads)


def match_triangles(points: np.ndarray, tris: np.ndarray, min_quality: float = 0.35, labels=None):
    """Greedy maximum-quality matching of CCW triangles into convex quads.

    labels  optional (T,) label per triangle (e.g. its region): only triangles of one label pair

    Returns quads (Q, 4) CCW and the unmatched triangles (R, 3); 2 Q + R = T.
    """
    pairs, quads, weight = candidate_pairs(points, tris)
    keep = weight > min_quality
    if labels is not None:
        labels = np.asarray(labels)
        keep &= labels[pairs[:, 0]] == labels[pairs[:, 1]]
    pairs, quads, weight = pairs[keep], quads[keep], weight[keep]
    t = len(tris)
    # rank candidates by weight (ties by position) so that "best" is a unique integer per triangle
    rank = np.empty(len(weight), dtype=np.int64)
    rank[(-weight).argsort(kind="stable")] = np.arange(len(weight))
    alive = np.ones(len(weight), dtype=bool)
    matched = np.zeros(t, dtype=bool)
    chosen = np.zeros(len(weight), dtype=bool)
    big = np.int64(len(weight) + 1)
    while alive.any():
        live = np.flatnonzero(alive)
        best = np.full(t, big, dtype=np.int64)
        np.minimum.at(best, pairs[live, 0], rank[live])
        np.minimum.at(best, pairs[live, 1], rank[live])
        win = live[(best[pairs[live, 0]] == rank[live]) & (best[pairs[live, 1]] == rank[live])]
        chosen[win] = True
        matched[pairs[win].ravel()] = True
        alive &= ~(matched[pairs[:, 0]] | matched[pairs[:, 1]])
    return quads[chosen], tris[~matched]
