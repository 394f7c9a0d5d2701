"""Snapping the rings of several regions together, so that the borders they share match exactly.

    snap_rings(xy, ring, region, tolerance) -> (rings, Snapped)

``xy`` (V, 2) holds every ring vertex, rings one after another in order, ``ring`` (V,) the ring of
each vertex and ``region`` (G,) the region of each ring. Two vectorised steps:

1. merge: vertices of different regions within ``tolerance`` of each other (and chains of them:
   the connected components of the within-tolerance graph) move to one position, that of the
   first vertex of their cluster; identical positions are one vertex in any case;
2. T-junctions: a vertex within ``tolerance`` of an edge of another region's ring, not at one of
   its ends nor anywhere else on that ring, is inserted into that edge, so that it becomes a node
   of both sides; the edge bends
   to pass through it and the vertex stays. A vertex exactly on an edge of another ring of its own
   region (a hole touching its shell inside an edge) is inserted too::

       region a:  o-----------o           o-----o-----o      the vertex of b on a's edge
       region b:  o-----o-----o    ->     o-----o-----o      becomes a vertex of a as well

Afterwards a shared border is the same chain of bit-identical vertices on both sides. Returns the
new vertices of every ring (a list of (n', 2) arrays; consecutive duplicates may remain where a
ring's own vertices merged) and a :class:`Snapped` report of what moved.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely
from .graph import components
from .messages import pt

__all__ = ["Snapped", "snap_rings"]


@dataclass(frozen=True)
class Snapped:
    """What snapping changed to make the regions' borders match.

    tolerance    the snapping distance used (input units)
    merged       vertices moved onto a vertex of another region (by more than 0)
    bent         edges bent to pass through a vertex of another region lying off them (by more than 0)
    t_junctions  vertices inserted into another region's edge, exact ones included
    largest      the largest move (vertex moved or edge bent), 0.0 if nothing moved
    at           (x, y) of the largest move, or None
    """

    tolerance: float
    merged: int = 0
    bent: int = 0
    t_junctions: int = 0
    largest: float = 0.0
    at: tuple[float, float] | None = None

    @property
    def moved(self) -> int:
        """Vertices and edges moved (merged + bent)."""
        return self.merged + self.bent

    def __str__(self) -> str:
        where = f" at {pt(self.at)}" if self.at is not None else ""
        return (
            f"snapped within {self.tolerance:.3g}: {self.merged} vertices moved onto another region's vertex, "
            f"{self.bent} edges bent through another region's vertex ({self.t_junctions} T-junctions in all), "
            f"largest move {self.largest:.3g}{where}"
        )


def snap_rings(xy: np.ndarray, ring: np.ndarray, region: np.ndarray, tolerance: float):
    """Merge near vertices and insert T-junctions (see the module doc); returns (rings, Snapped)."""
    xy = np.asarray(xy, dtype=float)
    n = len(xy)
    owner = region[ring]
    first = np.flatnonzero(np.r_[True, ring[1:] != ring[:-1]])
    count = np.diff(np.r_[first, n])
    after = np.arange(n) + 1
    after[first + count - 1] = first

    # 1. merge near vertices of different regions (identical positions always)
    i, j = shapely.STRtree(shapely.points(xy)).query(shapely.points(xy), predicate="dwithin", distance=tolerance)
    near = (i < j) & ((owner[i] != owner[j]) | (xy[i] == xy[j]).all(axis=1))
    _, cluster = components(n, i[near], j[near])
    lead = np.full(cluster.max() + 1 if n else 0, n, dtype=np.int64)
    np.minimum.at(lead, cluster, np.arange(n))
    snapped = xy[lead[cluster]]
    shift = np.hypot(*(snapped - xy).T)

    # 2. T-junctions: vertices near (or, in their own region, exactly on) another ring's edge
    a, b = snapped, snapped[after]
    real = np.flatnonzero((a != b).any(axis=1))
    lines = shapely.linestrings(np.stack([a[real], b[real]], axis=1))
    points = shapely.points(snapped)
    vertex, k = shapely.STRtree(lines).query(points, predicate="dwithin", distance=tolerance)
    edge = real[k]
    off_ends = ~(snapped[vertex] == a[edge]).all(axis=1) & ~(snapped[vertex] == b[edge]).all(axis=1)
    other = owner[vertex] != owner[edge]
    own = ~other & (ring[vertex] != ring[edge]) & off_ends
    own[own] = shapely.intersects(points[vertex[own]], lines[k[own]])
    present = ring.astype(np.int64) * n + cluster  # a ring never takes a point it already has
    already = np.isin(ring[edge].astype(np.int64) * n + cluster[vertex], present)
    take = off_ends & (other | own) & ~already
    vertex, edge = vertex[take], edge[take]
    vec = b[edge] - a[edge]
    t = ((snapped[vertex] - a[edge]) * vec).sum(axis=1) / (vec * vec).sum(axis=1)
    inside = (t > 0) & (t < 1)
    vertex, edge, t = vertex[inside], edge[inside], t[inside]
    _, once = np.unique(np.stack([edge, cluster[vertex]], axis=1), axis=0, return_index=True)
    vertex, edge, t = vertex[once], edge[once], t[once]
    foot = a[edge] + t[:, None] * (b[edge] - a[edge])
    bend = np.hypot(*(foot - snapped[vertex]).T)

    all_xy = np.concatenate([snapped, snapped[vertex]])
    all_edge = np.concatenate([np.arange(n), edge])
    order = np.lexsort((np.concatenate([np.zeros(n), t]), all_edge))
    cut = np.cumsum(np.bincount(ring[all_edge], minlength=int(ring.max()) + 1 if n else 0))[:-1]
    rings = [all_xy[part] for part in np.split(order, cut)]

    moves = np.concatenate([shift, bend])
    where = np.concatenate([xy, snapped[vertex]])
    big = int(np.argmax(moves)) if len(moves) else 0
    largest = float(moves[big]) if len(moves) else 0.0
    report = Snapped(
        tolerance=float(tolerance),
        merged=int((shift > 0).sum()),
        bent=int((bend > 0).sum()),
        t_junctions=len(vertex),
        largest=largest,
        at=(float(where[big, 0]), float(where[big, 1])) if largest > 0 else None,
    )
    return rings, report

