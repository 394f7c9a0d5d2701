"""Connected components of an undirected graph in numpy (no scipy at import time).

    components(n, a, b) -> (count, labels)

Vertices 0..n-1, edges a[i] -- b[i]. Every round hooks the larger root of each edge's ends
onto the smaller one (``np.minimum.at``) and then halves the paths (``parent = parent[parent]``)
until every vertex points at its root: O(log n) rounds of vectorised work, even on long chains.
"""

from __future__ import annotations

import numpy as np

from .arrays import unique_ints

__all__ = ["components"]


def components(n: int, a: np.ndarray, b: np.ndarray) -> tuple[int, np.ndarray]:
    """(number of components, (n,) component of every vertex, numbered by smallest vertex)."""
    parent = np.arange(n, dtype=np.int64)
    a, b = np.asarray(a, dtype=np.int64).ravel(), np.asarray(b, dtype=np.int64).ravel()
    while len(a):
        ra, rb = parent[a], parent[b]
        differ = ra != rb
        if not differ.any():
            break
        a, b, ra, rb = a[differ], b[differ], ra[differ], rb[differ]
        np.minimum.at(parent, np.maximum(ra, rb), np.minimum(ra, rb))
        while True:
            grand = parent[parent]
            if np.array_equal(grand, parent):
                break
            parent = grand
    roots, labels = unique_ints(parent, inverse=True)
    return len(roots), labels
