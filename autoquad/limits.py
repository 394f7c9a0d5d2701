"""How large a mesh may get, checked before anything large is allocated.

    default_max_elements(kind)  elements of ``kind`` that fit in a quarter of this machine's memory
    refuse_size(elements, nodes, kind, max_elements)   ElementLimitError if the plan is too large
    refuse_unresolved(coarse, m, n, kind)   ResolutionError if its nodes would be closer than
                                            float64 resolves at their coordinates

Memory of a mesh of M elements of k nodes and N nodes: its arrays take 16 N + 8 (k + 1) M bytes
(points, cells, coarse cell of each element); building and checking it peaks at about
PEAK_FACTOR times that (measured with tracemalloc on every kind: 2.2 to 2.6).
"""

from __future__ import annotations

import os
from functools import lru_cache

import numpy as np

from .elements import element
from .errors import ElementLimitError, ResolutionError

__all__ = [
    "default_max_elements", "machine_memory", "mesh_bytes", "position_tolerance", "refuse_divisions",
    "refuse_pieces", "refuse_size", "refuse_unresolved",
]

PEAK_FACTOR = 2.6
MAX_DIVISIONS = 1 << 60  # divisions of one side, so that p x divisions stays an int64
MEMORY_SHARE = 0.25  # the default limit: what fits in this share of the machine's memory
FALLBACK_MEMORY = 8 << 30  # where the system does not say
POSITION_RTOL = 1e-12  # points this close (relative to the extent) are one point ...
ROUNDING_ULPS = 256  # ... or this many units in the last place of the largest coordinate
RESOLVED = 2.0  # planned nodes at least this many position tolerances apart


@lru_cache(maxsize=1)
def machine_memory() -> int:
    """Physical memory in bytes (or the cgroup's limit where lower); 8 GiB if the system does not say."""
    try:
        total = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (AttributeError, OSError, ValueError):
        total = FALLBACK_MEMORY
    for path in ("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"):
        try:
            with open(path, encoding="ascii") as f:
                text = f.read().strip()
        except OSError:
            continue
        if text.isdigit():
            total = min(total, int(text))
    return int(total)


def mesh_bytes(elements: int, nodes: int, kind: str) -> tuple[int, int]:
    """(bytes of the mesh's arrays, peak bytes of building and checking it)."""
    arrays = 16 * int(nodes) + 8 * (element(kind).n_nodes + 1) * int(elements)
    return arrays, int(PEAK_FACTOR * arrays)


def default_max_elements(kind: str = "quad4") -> int:
    """Elements of ``kind`` whose mesh peaks within a quarter of the machine's memory (large meshes
    have 1 + 2 (p - 1) + (k - 4 p) nodes per element of order p with k nodes)."""
    spec = element(kind)
    per_element = mesh_bytes(1, 1 + 2 * (spec.order - 1) + spec.n_nodes - 4 * spec.order, kind)[1]
    return int(MEMORY_SHARE * machine_memory()) // per_element


def _size(nbytes: float) -> str:
    """Bytes in words: '5.54 GiB', beyond 1024 PiB in powers of ten ('1.4e+39 bytes')."""
    for unit in ("bytes", "KiB", "MiB", "GiB", "TiB", "PiB"):
        if nbytes < 1024:
            return f"{int(nbytes)} bytes" if unit == "bytes" else f"{nbytes:.3g} {unit}"
        nbytes /= 1024
    return f"{nbytes * 2.0**50:.3g} bytes"


def _count(n: int) -> str:
    """An exact count with thousands separators, or in powers of ten beyond 10^15."""
    return f"{n:,}" if n < 10**15 else f"{float(n):.4g}"


def _limit(kind: str, max_elements) -> tuple[int, str]:
    if max_elements is None:
        return default_max_elements(kind), (
            f"max_elements, by default what fits in a quarter of this machine's {_size(machine_memory())}"
        )
    return int(max_elements), "max_elements"


HOW = "raise the limit with max_elements= (--max-elements on the command line), or use fewer divisions or a larger size"


def refuse_size(elements: int, nodes: int, kind: str, max_elements: int | None = None, how: str = "") -> None:
    """Raise ElementLimitError if a mesh of ``elements`` and ``nodes`` of ``kind`` exceeds
    ``max_elements`` (None: :func:`default_max_elements`); ``how`` says what it is made from."""
    limit, which = _limit(kind, max_elements)
    if elements <= limit:
        return
    arrays, peak = mesh_bytes(elements, nodes, kind)
    raise ElementLimitError(
        f"expected at most {limit:,} elements ({which}), got a plan of {_count(elements)} elements and "
        f"{_count(nodes)} nodes ({kind}{f', {how}' if how else ''}), taking {_size(arrays)} for its arrays and about {_size(peak)} to build and "
        f"check; {HOW}",
        elements, nodes, peak,
    )


def refuse_pieces(pieces: float, spacing: str, max_elements: int | None = None) -> None:
    """Raise ElementLimitError before the boundary is cut into ``pieces`` (each the edge of at
    least one element) at ``spacing`` (words) if they exceed ``max_elements`` (None: the default
    for quad4)."""
    limit, which = _limit("quad4", max_elements)
    if pieces <= limit:
        return
    raise ElementLimitError(
        f"expected at most {limit:,} elements ({which}), got a boundary that cut at {spacing} makes "
        f"{pieces:.4g} pieces, each the edge of at least one element; {HOW}",
        int(min(pieces, 2**63 - 1)),
    )


def refuse_divisions(count: float, where: str) -> None:
    """Raise ElementLimitError for a division count above MAX_DIVISIONS (or not finite)."""
    if count <= MAX_DIVISIONS:
        return
    raise ElementLimitError(
        f"{where}: expected at most {MAX_DIVISIONS:,} divisions of a side, got {count:.4g}: "
        f"far more elements than any machine holds; use fewer divisions or a larger size"
    )


def position_tolerance(extent: float, largest: float) -> float:
    """Distance below which two positions count as one, for points spanning ``extent`` whose
    largest coordinate has magnitude ``largest``: 1e-12 of the extent, or ROUNDING_ULPS units in
    the last place of the largest coordinate where that is larger (far-off coordinates carry
    larger rounding; a small domain far from the origin keeps its own resolution)."""
    return max(POSITION_RTOL * extent, ROUNDING_ULPS * float(np.finfo(float).eps) * largest) or POSITION_RTOL


def refuse_unresolved(coarse, m, n, kind: str) -> None:
    """Raise ResolutionError if dividing the quads of ``coarse`` (C quads) m x n (C,) into
    elements of ``kind`` puts nodes closer than RESOLVED position tolerances: along an edge
    (its length over order x divisions) or across a quad (its area over its longest edge, over
    order x the larger division), where the check could no longer tell them apart."""
    corners = coarse.corners
    if not len(corners):
        return
    x, y = coarse.points[:, 0][corners], coarse.points[:, 1][corners]  # (C, 4)
    lo, hi = coarse.points.min(axis=0), coarse.points.max(axis=0)
    tol = position_tolerance(float((hi - lo).max()), float(max(np.abs(lo).max(), np.abs(hi).max())))
    order = element(kind).order
    m, n = np.broadcast_to(m, len(x)), np.broadcast_to(n, len(x))
    length = np.hypot(x[:, [1, 2, 3, 0]] - x, y[:, [1, 2, 3, 0]] - y)  # (C, 4), edge k from corner k
    cross = (x[:, 2] - x[:, 0]) * (y[:, 3] - y[:, 1]) - (y[:, 2] - y[:, 0]) * (x[:, 3] - x[:, 1])
    with np.errstate(divide="ignore", invalid="ignore"):  # a degenerate quad: spacing 0 or NaN, refused
        along = np.minimum(np.minimum(length[:, 0], length[:, 2]) / m, np.minimum(length[:, 1], length[:, 3]) / n)
        across = 0.5 * np.abs(cross) / (length.max(axis=1) * np.maximum(m, n))
        spacing = np.minimum(along, across) / order
    worst = int(np.argmin(spacing))
    if spacing[worst] >= RESOLVED * tol:
        return
    at = np.array([x[worst].mean(), y[worst].mean()])
    raise ResolutionError(
        f"expected nodes at least {RESOLVED:g} x {tol:.3g} apart (what float64 resolves here: "
        f"{ROUNDING_ULPS} units in the last place of the largest coordinate, "
        f"{float(np.abs(coarse.points).max()):.6g}, or 1e-12 of the extent), got a plan of {kind} "
        f"elements whose nodes would be {spacing[worst]:.3g} apart near ({at[0]:.15g}, {at[1]:.15g}); "
        f"move the polygon near the origin (subtract its centroid) or use a larger size or fewer divisions",
        (float(at[0]), float(at[1])),
    )
