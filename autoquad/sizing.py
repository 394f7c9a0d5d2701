r"""Size control: division counts per chord of a coarse quad mesh.

A chord is a sequence of coarse quads joined through opposite edges. Quad q has two edge classes,
{0, 2} (divided m times) and {1, 3} (divided n times); the graph whose nodes are (quad, class) and
whose links are the shared edges has the chords as its connected components::

    +----+----+----+      the three quads in a row form one chord through their vertical
    | q0 | q1 | q2 |      edges (class {1, 3} of each); all its edges get the same count,
    +----+----+----+      so the mesh stays conforming whatever count each chord gets.

Every edge of a chord gets the count its edges ask for on average, weighted by the area of their
quads: round(sum(A length / size) / sum(A)), size measured at each edge's midpoint, at least one.
The area weights make the quads that hold the area (the interior) get elements of the asked size;
an unweighted mean let the many small quads along a densely digitised outline pull the counts of
long chords down (Queens at size h for 1e5: 72 % of the area had elements over 1.4 h). Near the
boundary, where the outline's own vertex spacing forces coarse quads smaller than the size, every
coarse quad still gets at least one element and the chords running from the interior keep their
count through those small quads: there elements are smaller than asked and the count exceeds
area / size^2 (see the README).
"""

from __future__ import annotations

import numbers

import numpy as np
import shapely
from .errors import OptionError
from .graph import components
from .limits import refuse_divisions
from .mesh import Mesh

__all__ = ["chords", "chord_counts", "coarse_spacing", "size_function", "size_at"]


def chords(mesh: Mesh) -> tuple[np.ndarray, int]:
    """Chord id of each quad's edge classes, (C, 2) (column 0: edges 0 and 2), and the chord count."""
    n_quads = mesh.n_cells
    a, b = mesh.edge_table.shared_sides()  # slots 4 q + local of the two sides
    node_a = 2 * (a // 4) + (a % 4) % 2
    node_b = 2 * (b // 4) + (b % 4) % 2
    count, label = components(2 * n_quads, node_a, node_b)
    return label.reshape(n_quads, 2), int(count)


def size_function(size):
    """A callable (P, 2) -> (P,) from a positive number or a callable; OptionError otherwise."""
    if callable(size):
        return size
    if isinstance(size, numbers.Real) and not isinstance(size, bool) and np.isfinite(size) and size > 0:
        value = float(size)
        return lambda xy: np.full(len(xy), value)
    raise OptionError(f"size: expected a positive number or a callable of positions (P, 2), got {size!r}")


def size_at(size, xy: np.ndarray) -> np.ndarray:
    """Evaluate a size callable at ``xy`` (P, 2); expects positive finite values (P,)."""
    try:
        values = np.broadcast_to(np.asarray(size(xy), dtype=float), (len(xy),))
    except (TypeError, ValueError) as exc:
        raise OptionError(
            f"size: expected the callable to return one positive number per position, shape ({len(xy)},), "
            f"for positions of shape {xy.shape}; got an error: {exc}"
        ) from None
    bad = ~(np.isfinite(values) & (values > 0))
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise OptionError(
            f"size: expected a positive finite size at every position, got {values[i]!r} at "
            f"({xy[i, 0]:.6g}, {xy[i, 1]:.6g})"
        )
    return np.array(values)


def chord_counts(mesh: Mesh, size) -> tuple[np.ndarray, np.ndarray]:
    """Per-quad division counts (m (C,), n (C,)) giving edges of about ``size`` (number or callable).

    A chord's count is the mean of length / size over its edges weighted by their quads' areas,
    so the quads holding the area get elements of the asked size (see the module doc); the plain
    mean for a chord whose quads have no area at all.
    """
    size = size_function(size)
    label, count = chords(mesh)
    p = mesh.points[mesh.corners]  # (C, 4, 2)
    vec = p[:, [1, 2, 3, 0]] - p
    length = np.linalg.norm(vec, axis=2)
    mid = (p + 0.5 * vec).reshape(-1, 2)
    ratio = length.ravel() / size_at(size, mid)
    d1, d2 = p[:, 2] - p[:, 0], p[:, 3] - p[:, 1]
    weight = np.repeat(0.5 * np.abs(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]), 4)
    chord = label[:, [0, 1, 0, 1]].ravel()
    total = np.bincount(chord, weights=weight, minlength=count)
    flat = total == 0  # a chord of quads without area (a degenerate manual mesh): the plain mean
    weight = np.where(flat[chord], 1.0, weight)
    mean = np.bincount(chord, weights=ratio * weight, minlength=count) / np.where(flat, np.bincount(chord, minlength=count), total)
    refuse_divisions(float(np.max(mean, initial=0.0)) if np.isfinite(mean).all() else np.inf, "size")
    per_chord = np.maximum(1, np.rint(mean)).astype(np.int64)
    return per_chord[label[:, 0]], per_chord[label[:, 1]]


def coarse_spacing(domain, size, budget: int = 3000):
    """The front's triangle spacing for a final size ``size``: a number, or a callable if graded.

    The coarse mesh gets about ``budget`` quads: spacing = k x size with
    k = max(4, sqrt(4.6 N / budget)), N the estimated number of final elements, integral of
    1 / size^2 over the domain (sampled on a lattice of about 1000 points). With k >= 4 every
    coarse quad (half a triangle edge) asks for about two divisions or more per side, so rounding
    the chord counts changes element sizes by at most about a quarter.
    """
    poly = domain.polygon
    x0, y0, x1, y1 = poly.bounds
    pitch = np.sqrt((x1 - x0) * (y1 - y0) / 1000.0)
    gx, gy = np.meshgrid(np.arange(x0 + pitch / 2, x1, pitch), np.arange(y0 + pitch / 2, y1, pitch))
    xy = np.column_stack([gx.ravel(), gy.ravel()])
    xy = xy[shapely.contains_xy(poly, xy[:, 0], xy[:, 1])]
    if not len(xy):
        xy = np.asarray(poly.representative_point().coords)[:, :2]
    fn = size_function(size)
    with np.errstate(over="ignore"):  # inf for sizes below 1e-154: refused by the caller
        n_fine = poly.area * float(np.mean(size_at(fn, xy) ** -2.0))
    k = max(4.0, float(np.sqrt(4.6 * n_fine / budget)))
    if callable(size):
        return lambda p: k * size_at(fn, p)
    return k * float(size)
