"""Sort-based index algebra shared by the stages.

``np.unique`` on this project's numpy (2.4) costs 5x to 20x one sort of the same integers (it
hashes, then sorts; with ``return_inverse`` it argsorts): 0.75 ms against 0.04 ms for 8,000 node
ids. The meshes here are made of such arrays, so the hot paths use these instead.
"""

from __future__ import annotations

import numpy as np

__all__ = ["pair_groups", "ranks", "sort_runs", "unique_ints"]


def unique_ints(values, inverse: bool = False):
    """Sorted distinct values (U,) of the integer array ``values`` (any shape, flattened), as
    ``np.unique``; with ``inverse`` also the index into them of every value (N,)."""
    flat = np.ravel(np.asarray(values, dtype=np.int64))
    if not inverse:
        ordered = np.sort(flat)
        return ordered[_firsts(ordered)]
    order, ordered, first = sort_runs(flat)
    where = np.empty(len(flat), dtype=np.int64)
    where[order] = np.cumsum(first) - 1
    return ordered[first], where


def pair_groups(a: np.ndarray, b: np.ndarray) -> list[tuple[int, int, np.ndarray]]:
    """(a, b, members (G,)) for every distinct pair of the non-negative int arrays a, b (N,), in
    sorted order of the pairs: one integer key a * (max b + 1) + b, exact as long as it fits."""
    wide = int(b.max(initial=0)) + 1
    if int(a.max(initial=0)) * wide < 1 << 62:
        keys, group_of = unique_ints(a * wide + b, inverse=True)
        pairs = [divmod(key, wide) for key in keys.tolist()]
    else:  # beyond any buildable mesh; exact all the same
        pairs, group_of = np.unique(np.stack([a, b], axis=1), axis=0, return_inverse=True)
        pairs, group_of = pairs.tolist(), group_of.ravel()
    return [(int(x), int(y), np.flatnonzero(group_of == g)) for g, (x, y) in enumerate(pairs)]


def ranks(counts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For groups of sizes ``counts`` (G,): the group (N,) and the rank within it (N,) of every
    member, N = counts.sum(), groups one after the other."""
    group = np.repeat(np.arange(len(counts)), counts)
    starts = np.cumsum(counts) - counts
    return group, np.arange(len(group)) - starts[group]


def sort_runs(keys: np.ndarray):
    """The stable sort of int64 ``keys`` (N,): order (N,), keys[order] (N,), and where each run of
    equal keys starts in it (N,) bool.

    Positions are packed into the low bits of non-negative keys where that fits in int64 (one
    plain sort, several times faster than an argsort), else a stable argsort; ties keep their
    order either way.
    """
    bits = max(int(len(keys) - 1).bit_length(), 1)
    if len(keys) and keys.min() >= 0 and int(keys.max()) < 1 << (62 - bits):
        packed = np.sort((keys << bits) | np.arange(len(keys)))
        order, ordered = packed & ((1 << bits) - 1), packed >> bits
    else:
        order = np.argsort(keys, kind="stable")
        ordered = keys[order]
    return order, ordered, _firsts(ordered)


def _firsts(ordered: np.ndarray) -> np.ndarray:
    """(N,) bool: True where a sorted array starts a run of equal values."""
    first = np.empty(len(ordered), dtype=bool)
    first[:1] = True
    np.not_equal(ordered[1:], ordered[:-1], out=first[1:])
    return first
