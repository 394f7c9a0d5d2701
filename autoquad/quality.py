"""Per-element quality metrics: Verdict's quadrilateral metrics plus checks Verdict cannot make.

Every metric acts on the four corners P0..P3 of each element (``mesh.points[mesh.cells[:, :4]]``)
exactly as Verdict's ``V_QuadMetric.cpp`` (what VTK's ``vtkMeshQuality`` computes) does, including
its conventions (see ``shared/reference/quality.md``):

    P3 ---L2--- P2      L_i = P_{i+1} - P_i           corner normal N_i = L_{i-1} x L_i
    |            |      X1 = (P1 - P0) + (P2 - P3)    centre normal n_c = unit(X1 x X2)
    L3          L1      X2 = (P2 - P1) + (P3 - P0)    signed corner area a_i = n_c . N_i
    |            |      X12 = (P0 - P1) + (P2 - P3)
    P0 ---L0--- P1

- "infinite" is ``BIG`` = 1e30 (a quad with a non-positive corner area has condition 1e30);
- "zero" is ``TINY`` = 10 x machine epsilon (2.2e-15), and most metrics compare it with quantities
  scaled by the element's bounding-box diagonal (VTK 9.7's Verdict; its value was measured against
  VTK 9.7.2). Angles compare raw edge lengths, and the centre normal n_c is zero when
  |X1 x X2| <= 2 TINY, so a square of side 1e-8 scores Jacobian 0 and condition 1e30 (as in VTK);
  ``valid`` and the sampled det J below have no such absolute threshold;
- a *collapsed* quad (P3 == P2 exactly) is scored as the triangle P0 P1 P2 for the angles,
  equiangle skew, condition, Jacobian and scaled Jacobian;
- a quad with a zero-length edge scores min angle 360, max angle 0, scaled Jacobian 0, shape 0;
- minima and maxima are C's fmin / fmax, which skip NaN: a corner whose cosine rounds past +-1
  drops out of the angles, and 0 / 0 (e.g. the aspect ratio of a point) becomes -1e30;
- every metric ignores orientation: a clockwise square scores like a counter-clockwise one.

So :func:`quality` adds ``valid`` (all four corner cross products N_i . z > 0, i.e. counter-clockwise
and strictly convex) and, from the element's own shape functions, det J sampled at its nodes and at
Gauss points (``min_det_j`` and ``scaled_det_j`` = min / max over the samples; a sample, not a
bound: see quality.md).
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from .elements import sampled_det_j
from .errors import OptionError

__all__ = ["Quality", "MetricInfo", "METRICS", "outside_range", "quality", "corner_quality", "BIG"]

BIG = 1e30
"""Verdict's VERDICT_DBL_MAX: the value it gives for "infinite"."""
TINY = 10.0 * np.finfo(np.float64).eps
"""VERDICT_DBL_MIN of VTK 9.7's Verdict: scaled lengths and areas below it count as zero."""


def outside_range(values, low: float | None, high: float | None, open_low: bool = False) -> np.ndarray:
    """(M,) bool: ``values`` below ``low`` (at or below when ``open_low``), above ``high``, or NaN."""
    values = np.asarray(values, dtype=float)
    bad = np.isnan(values)
    if low is not None:
        bad |= values <= low if open_low else values < low
    if high is not None:
        bad |= values > high
    return bad


@dataclass(frozen=True)
class MetricInfo:
    """A metric's name, what it measures and its acceptable range [low, high].

    ``open_low``: the low end is excluded (area > 0). ``None`` ends are unbounded.
    """

    name: str
    label: str
    low: float | None
    high: float | None
    open_low: bool = False
    unit: str = ""

    def outside(self, values: np.ndarray) -> np.ndarray:
        """(M,) bool: values outside the acceptable range (NaN counts as outside)."""
        return outside_range(values, self.low, self.high, self.open_low)

    def range_text(self) -> str:
        lo = "-inf" if self.low is None else f"{self.low:g}"
        hi = "inf" if self.high is None else f"{self.high:g}"
        if self.open_low and self.high is None:
            return f"> {lo}"
        return f"{'(' if self.open_low else '['}{lo}, {hi}]"


METRICS: tuple[MetricInfo, ...] = (
    MetricInfo("scaled_jacobian", "scaled Jacobian", 0.3, 1.0),
    MetricInfo("min_angle", "min angle", 45.0, 90.0, unit="deg"),
    MetricInfo("max_angle", "max angle", 90.0, 135.0, unit="deg"),
    MetricInfo("aspect_ratio", "aspect ratio", 1.0, 1.3),
    MetricInfo("edge_ratio", "edge ratio", 1.0, 1.3),
    MetricInfo("skew", "skew", 0.0, 0.5),
    MetricInfo("taper", "taper", 0.0, 0.7),
    MetricInfo("stretch", "stretch", 0.25, 1.0),
    MetricInfo("condition", "condition", 1.0, 4.0),
    MetricInfo("shape", "shape", 0.3, 1.0),
    MetricInfo("jacobian", "Jacobian", 0.0, None),
    MetricInfo("area", "area", 0.0, None, open_low=True),
    # quality.md gives no range; [0, 0.5] is what the angle ranges (45 to 135 degrees) imply.
    MetricInfo("equiangle_skew", "equiangle skew", 0.0, 0.5),
    MetricInfo("min_det_j", "min det J (sampled)", 0.0, None, open_low=True),
    MetricInfo("scaled_det_j", "scaled det J (sampled)", 0.0, 1.0, open_low=True),
)
"""The metrics a report carries, in report order, with the acceptable ranges of quality.md."""


@dataclass(frozen=True, eq=False)
class Quality:
    """Per-element quality of a mesh; every array has shape (M,), element order.

    The first thirteen are Verdict's quad metrics on the corners (quality.md). ``valid`` is True
    where all four corner cross products are > 0 against +z. ``min_det_j`` / ``scaled_det_j``:
    the smallest det J of the element's own shape functions over its nodes and Gauss points, and
    that minimum over the largest |det J| sampled (in [-1, 1]; min / max for a valid element).
    """

    kind: str
    scaled_jacobian: np.ndarray
    min_angle: np.ndarray
    max_angle: np.ndarray
    aspect_ratio: np.ndarray
    edge_ratio: np.ndarray
    skew: np.ndarray
    taper: np.ndarray
    stretch: np.ndarray
    condition: np.ndarray
    shape: np.ndarray
    jacobian: np.ndarray
    area: np.ndarray
    equiangle_skew: np.ndarray
    min_det_j: np.ndarray
    scaled_det_j: np.ndarray
    valid: np.ndarray

    def __len__(self) -> int:
        return len(self.valid)

    def __getitem__(self, name: str) -> np.ndarray:
        if name not in self.metric_names():
            raise OptionError(f"unknown quality metric: expected one of {', '.join(self.metric_names())}, got {name!r}")
        return getattr(self, name)

    @staticmethod
    def metric_names() -> tuple[str, ...]:
        return tuple(f.name for f in fields(Quality) if f.name not in ("kind",))

    def as_dict(self) -> dict[str, np.ndarray]:
        """{metric name: (M,) array} for every metric and ``valid``."""
        return {name: getattr(self, name) for name in self.metric_names()}

    def __repr__(self) -> str:
        """The metrics table: statistics and counts outside the acceptable ranges (autoquad.report)."""
        from .report import quality_text

        return quality_text(self)

    def _repr_html_(self) -> str:
        from .report import quality_html

        return quality_html(self)


def _clamp(x: np.ndarray) -> np.ndarray:
    """Verdict's final clamp with C's fmin / fmax: positives capped at BIG, the rest (NaN too) >= -BIG."""
    return np.where(x > 0, np.fmin(x, BIG), np.fmax(x, -BIG))


def _char_size(p: np.ndarray) -> np.ndarray:
    """(M,) Verdict's element scale: the bounding-box diagonal of the points p (M, k, 2), 1 if tiny."""
    diagonal = np.hypot(*(p.max(axis=1) - p.min(axis=1)).T)
    return np.where(diagonal < TINY, 1.0, diagonal)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """z-component of a x b for (..., 2) vectors."""
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1]


def _norm(a: np.ndarray) -> np.ndarray:
    return np.sqrt(_dot(a, a))


def _angle_deg(cos: np.ndarray) -> np.ndarray:
    """Degrees of arccos(cos), the cosine clamped to [-1, 1] as VerdictVector::interior_angle does."""
    return np.arccos(np.clip(cos, -1.0, 1.0)) * (180.0 / np.pi)


def _triangle(p: np.ndarray) -> dict[str, np.ndarray]:
    """Verdict's triangle metrics of P0 P1 P2 for collapsed quads; p (T, 3, 2)."""
    s0 = p[:, 1] - p[:, 0]
    s1 = p[:, 2] - p[:, 1]
    s2 = p[:, 2] - p[:, 0]
    sq = np.stack([_dot(s0, s0), _dot(s1, s1), _dot(s2, s2)], axis=1)  # (T, 3)
    lengths = np.sqrt(sq)
    rows = np.arange(len(p))
    zero = (sq == 0.0).any(axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        # angle opposite side k: side 0 at P2 (s2, s1), side 1 at P0 (s0, s2), side 2 at P1 (s0, -s1)
        opposite = np.stack(
            [
                _angle_deg(_dot(s2, s1) / (lengths[:, 2] * lengths[:, 1])),
                _angle_deg(_dot(s0, s2) / (lengths[:, 0] * lengths[:, 2])),
                _angle_deg(-_dot(s0, s1) / (lengths[:, 0] * lengths[:, 1])),
            ],
            axis=1,
        )
        min_angle = np.where(zero, 0.0, opposite[rows, np.argmin(sq, axis=1)])
        max_angle = np.where(zero, 0.0, opposite[rows, np.argmax(sq, axis=1)])
        twice_area = np.abs(_cross(s0, s2))
        condition = np.where(
            twice_area == 0.0,
            BIG,
            np.minimum((sq[:, 0] + sq[:, 2] - _dot(s0, s2)) / (twice_area * np.sqrt(3.0)), BIG),
        )
        products = np.maximum(
            lengths[:, 0] * lengths[:, 2],
            np.maximum(lengths[:, 2] * lengths[:, 1], lengths[:, 0] * lengths[:, 1]),
        )
        scaled = np.where(products / _char_size(p) ** 2 < TINY, 0.0, _clamp(twice_area * (2.0 / np.sqrt(3.0)) / products))
    return {
        "min_angle": min_angle,
        "max_angle": max_angle,
        "condition": condition,
        "jacobian": twice_area,
        "scaled_jacobian": scaled,
    }


def corner_quality(corners: np.ndarray) -> dict[str, np.ndarray]:
    """Verdict's quad metrics and the +z validity flag of quads with corners ``corners`` (M, 4, 2).

    Returns {name: (M,) array} for the thirteen Verdict metrics of METRICS and ``valid``.
    """
    p = np.asarray(corners, dtype=np.float64)
    if p.ndim != 3 or p.shape[1:] != (4, 2):
        raise OptionError(f"corner_quality: expected corners of shape (M, 4, 2), got {p.shape}")
    edges = np.roll(p, -1, axis=1) - p  # L_i = P_{i+1} - P_i, (M, 4, 2)
    prev = np.roll(edges, 1, axis=1)  # L_{i-1}
    length = _norm(edges)  # (M, 4)
    sq = _dot(edges, edges)
    normals = _cross(prev, edges)  # N_i . z, (M, 4)
    centre = _cross(edges[:, 0] - edges[:, 2], edges[:, 1] - edges[:, 3])
    # VerdictVector::normalize zeroes the centre normal when |X1 x X2| <= 2 TINY (measured, VTK 9.7.2)
    unit_centre = np.where(np.abs(centre) > 2.0 * TINY, np.sign(centre), 0.0)
    size = _char_size(p)
    areas = unit_centre[:, None] * normals  # a_i, (M, 4)
    prev_length = np.roll(length, 1, axis=1)
    prev_sq = np.roll(sq, 1, axis=1)
    x1 = p[:, 1] + p[:, 2] - p[:, 3] - p[:, 0]
    x2 = p[:, 2] + p[:, 3] - p[:, 0] - p[:, 1]
    x12 = p[:, 0] + p[:, 2] - p[:, 1] - p[:, 3]
    len1, len2 = _norm(x1), _norm(x2)
    diagonal_sq = np.maximum(_dot(p[:, 2] - p[:, 0], p[:, 2] - p[:, 0]), _dot(p[:, 3] - p[:, 1], p[:, 3] - p[:, 1]))
    short_edge = (length / size[:, None] < TINY).any(axis=1)
    any_negative = (areas < 0).any(axis=1)
    out: dict[str, np.ndarray] = {}
    with np.errstate(divide="ignore", invalid="ignore"):
        # angle at corner i+1 between L_i and L_{i+1}, radians; a cosine pushed past +-1 by rounding
        # gives NaN, which Verdict's fmin / fmax skip (its running minimum starts at "360")
        radians = np.arccos(-_dot(edges, np.roll(edges, -1, axis=1)) / (length * np.roll(length, -1, axis=1)))
        to_degrees = 180.0 / np.pi
        degenerate = (length <= TINY).any(axis=1)
        min_angle = np.fmin.reduce(np.column_stack([np.full(len(p), 360.0), radians]), axis=1) * to_degrees
        max_angle = np.fmax.reduce(np.column_stack([np.zeros(len(p)), radians]), axis=1) * to_degrees
        min_angle = np.where(degenerate, 360.0, min_angle)
        max_angle = np.where(degenerate, 0.0, np.where(any_negative, 360.0 - max_angle, max_angle))
        scaled = np.fmin.reduce(np.column_stack([np.full(len(p), BIG), areas / (length * prev_length)]), axis=1)
        out["scaled_jacobian"] = np.where(short_edge, 0.0, _clamp(scaled))
        out["min_angle"] = min_angle
        out["max_angle"] = max_angle
        out["aspect_ratio"] = _clamp(length.max(axis=1) * length.sum(axis=1) / areas.sum(axis=1))
        m2, big2 = sq.min(axis=1), sq.max(axis=1)
        out["edge_ratio"] = np.where(m2 / size**2 < TINY, BIG, _clamp(np.sqrt(big2 / m2)))
        skew = np.abs(_dot(x1, x2) / (len1 * len2))
        # VerdictVector::normalize zeroes vectors up to 2 TINY long (measured), the axes are scaled
        out["skew"] = np.where(np.minimum(len1, len2) / size <= 2.0 * TINY, 0.0, np.fmin(skew, BIG))
        shortest_axis = np.minimum(len1, len2)
        out["taper"] = np.where(shortest_axis / size < TINY, BIG, np.fmin(_norm(x12) / shortest_axis, BIG))
        stretch = np.sqrt(2.0) * np.sqrt(sq.min(axis=1) / diagonal_sq)
        out["stretch"] = np.where(diagonal_sq / size**2 < TINY, BIG, np.fmin(stretch, BIG))
        # corner i: |P_i - P_{i+1}|^2 + |P_i - P_{i-1}|^2 over a_i
        corner_condition = np.where(areas / size[:, None] ** 2 < TINY, BIG, (sq + prev_sq) / areas)
        worst = np.fmax.reduce(np.column_stack([np.zeros(len(p)), corner_condition]), axis=1)
        out["condition"] = np.where(worst >= BIG, BIG, worst / 2.0)
        shape = 2.0 * np.fmin.reduce(np.column_stack([np.full(len(p), BIG), areas / (sq + prev_sq)]), axis=1)
        shape = np.where(shape < TINY, 0.0, _clamp(shape))
        out["shape"] = np.where((sq / size[:, None] ** 2 <= TINY).any(axis=1), 0.0, shape)
        out["jacobian"] = _clamp(np.fmin.reduce(areas, axis=1))
        out["area"] = _clamp(0.25 * areas.sum(axis=1))
    collapsed = (p[:, 3] == p[:, 2]).all(axis=1)
    if collapsed.any():
        tri = _triangle(p[collapsed, :3])
        for name, values in tri.items():
            out[name][collapsed] = values
    out["equiangle_skew"] = np.maximum((out["max_angle"] - 90.0) / 90.0, (90.0 - out["min_angle"]) / 90.0)
    out["valid"] = (normals > 0).all(axis=1)
    return out


def quality(mesh) -> Quality:
    """Per-element quality of ``mesh`` (an autoquad Mesh): see :class:`Quality`."""
    corners = mesh.points[mesh.cells[:, :4]]
    metrics = corner_quality(corners)
    low, high = sampled_det_j(mesh.points, mesh.cells, mesh.kind)
    largest = np.maximum(np.abs(low), np.abs(high))
    with np.errstate(divide="ignore", invalid="ignore"):
        scaled = np.where(largest > 0, low / largest, 0.0)
    return Quality(kind=mesh.kind, min_det_j=low, scaled_det_j=scaled, **metrics)
