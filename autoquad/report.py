"""Quality reports: a summary of :func:`autoquad.quality.quality` with pass / fail thresholds.

:func:`summarize` returns a plain dict (the JSON document); :func:`render` turns it into JSON,
Markdown or one self-contained HTML page (inline CSS and base64 PNG pictures, no scripts, no
network); :func:`write_report` picks the format from the file suffix.

JSON schema ``autoquad-quality-report``, ``schema_version`` 1 (fields are only ever added within a
version; a removal or change of meaning bumps it)::

    {
      "schema": "autoquad-quality-report", "schema_version": 1, "generator": "autoquad 0.1.0",
      "source": str | null,                      # the input the mesh came from, if known
      "passed": bool,                            # every check below passed
      "mesh": {"kind": str, "order": int, "nodes": int, "elements": int, "boundary_edges": int,
               "coarse_cells": int, "rings": [str], "area": float, "boundary_length": float,
               "bbox": [xmin, ymin, xmax, ymax], "crs": str | null},   # the coordinates' CRS
      "validity": {"valid_elements": int, "invalid_elements": int,   # all 4 corner crosses > 0 vs +z
                   "nonpositive_det_j": int,                         # sampled det J <= 0 somewhere
                   "invalid_ids": [int]},                            # the first 20 invalid elements
      "metrics": {NAME: {"label": str, "unit": str,
                         "acceptable": {"low": float | null, "high": float | null, "low_open": bool},
                         "min", "p01", "median", "mean", "max": float | null,
                         "outside": int, "outside_fraction": float}},   # outside the acceptable range
      "worst": [{"rank": int, "element": int, "scaled_jacobian": float, "min_angle": float,
                 "max_angle": float, "centroid": [x, y], "coarse_cell": int}],  # by scaled Jacobian
      "checks": [{"name": str, "metric": str, "low": float | null, "high": float | null,
                  "strict": bool, "observed_min": float | null, "observed_max": float | null,
                  "failing_elements": int, "passed": bool}],
      "regions": [{"name": str, "elements": int, "area": float, "invalid_elements": int,
                   "scaled_jacobian_min", "scaled_jacobian_median", "min_angle_min",
                   "max_angle_max": float | null}],          # one per region, mesh.region_names order
      "interfaces": [{"name": str, "edges": int, "length": float}]   # one per interface tag "a|b"
    }

NAME runs over :data:`autoquad.quality.METRICS` in that order. Verdict's "infinite" is the number
1e30; a statistic that is not a number (NaN, from elements of zero size) is null. p01 is the 1st
percentile (linear interpolation).
"""

from __future__ import annotations

import base64
import html
import io
import json
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import OptionError
from .quality import BIG, METRICS, Quality, outside_range, quality as compute_quality

__all__ = [
    "SCHEMA",
    "SCHEMA_VERSION",
    "FORMATS",
    "Threshold",
    "DEFAULT_CHECKS",
    "parse_threshold",
    "summarize",
    "metric_summary",
    "quality_text",
    "quality_html",
    "render",
    "to_json",
    "to_markdown",
    "to_html",
    "format_of",
    "histogram_bins",
    "draw_histogram",
    "write_report",
]

SCHEMA = "autoquad-quality-report"
SCHEMA_VERSION = 1
FORMATS = {".json": "json", ".md": "md", ".markdown": "md", ".html": "html", ".htm": "html"}
WORST = 10
_METRIC_INFO = {m.name: m for m in METRICS}


@dataclass(frozen=True)
class Threshold:
    """A pass / fail check: every element's ``metric`` >= ``low`` (> when ``strict``) and <= ``high``."""

    metric: str
    low: float | None = None
    high: float | None = None
    strict: bool = False
    label: str | None = None

    @property
    def name(self) -> str:
        if self.label:
            return self.label
        parts = []
        if self.low is not None:
            parts.append(f"{self.metric} {'>' if self.strict else '>='} {self.low:g}")
        if self.high is not None:
            parts.append(f"{self.metric} <= {self.high:g}")
        return " and ".join(parts) or f"{self.metric} (no bound)"

    def failing(self, values: np.ndarray) -> np.ndarray:
        """(M,) bool: elements that break the check (NaN breaks it)."""
        return outside_range(values, self.low, self.high, self.strict)


DEFAULT_CHECKS = (
    Threshold("valid", low=1.0, label="valid: counter-clockwise and convex"),
    Threshold("min_det_j", low=0.0, strict=True, label="min_det_j > 0 (sampled det J positive)"),
)
"""Checks every report makes unless told otherwise: all elements counter-clockwise and convex,
and det J positive at every sample."""

_THRESHOLD = re.compile(r"^\s*([a-z_]+)\s*(>=|>|<=)\s*([-+0-9.eE]+|inf)\s*$")


def parse_threshold(text: str) -> Threshold:
    """A Threshold from text such as ``"scaled_jacobian>=0.3"``, ``"max_angle<=150"``, ``"area>0"``."""
    match = _THRESHOLD.match(text)
    names = Quality.metric_names()
    if not match or match.group(1) not in names:
        raise OptionError(
            f"threshold: expected METRIC>=VALUE, METRIC>VALUE or METRIC<=VALUE with METRIC one of "
            f"{', '.join(names)}, got {text!r}"
        )
    metric, op, value = match.group(1), match.group(2), float(match.group(3))
    if op == "<=":
        return Threshold(metric, high=value)
    return Threshold(metric, low=value, strict=op == ">")


def _number(x) -> float | None:
    x = float(x)
    return None if np.isnan(x) else x


def _statistics(values: np.ndarray) -> dict:
    if len(values) == 0 or np.isnan(values).all():
        return dict.fromkeys(("min", "p01", "median", "mean", "max"))
    return {
        "min": _number(np.nanmin(values)),
        "p01": _number(np.nanpercentile(values, 1)),
        "median": _number(np.nanmedian(values)),
        "mean": _number(np.nanmean(values)),
        "max": _number(np.nanmax(values)),
    }


def metric_summary(q: Quality) -> dict:
    """The report's ``metrics`` section of the quality ``q``: {name: statistics and outside counts}."""
    metrics = {}
    for info in METRICS:
        values = q[info.name]
        outside = int(info.outside(values).sum())
        metrics[info.name] = {
            "label": info.label,
            "unit": info.unit,
            "acceptable": {"low": info.low, "high": info.high, "low_open": info.open_low},
            **_statistics(values),
            "outside": outside,
            "outside_fraction": outside / max(len(q), 1),
        }
    return metrics


def summarize(
    mesh,
    *,
    thresholds=(),
    default_checks: bool = True,
    quality: Quality | None = None,
    source: str | None = None,
) -> dict:
    """The report document of ``mesh`` (see the module docstring for its schema).

    thresholds      extra :class:`Threshold` checks (or their text, see :func:`parse_threshold`)
    default_checks  include DEFAULT_CHECKS (validity and positive sampled det J)
    quality         precomputed metrics of ``mesh`` (computed when None)
    """
    from . import __version__

    q = compute_quality(mesh) if quality is None else quality
    checks = [parse_threshold(t) if isinstance(t, str) else t for t in thresholds]
    for check in checks:
        if check.metric not in Quality.metric_names():
            raise OptionError(f"threshold: unknown metric {check.metric!r}; expected one of {', '.join(Quality.metric_names())}")
    if default_checks:
        checks = list(DEFAULT_CHECKS) + checks
    corners = mesh.points[mesh.corners]
    centroids = corners.mean(axis=1)
    ends = mesh.points[mesh.boundary_edges]
    order = np.argsort(q.scaled_jacobian, kind="stable")[:WORST]
    worst = [
        {
            "rank": rank + 1,
            "element": int(e),
            "scaled_jacobian": _number(q.scaled_jacobian[e]),
            "min_angle": _number(q.min_angle[e]),
            "max_angle": _number(q.max_angle[e]),
            "centroid": [float(centroids[e, 0]), float(centroids[e, 1])],
            "coarse_cell": int(mesh.coarse_cells[e]),
        }
        for rank, e in enumerate(order)
    ]
    check_rows = []
    for check in checks:
        values = np.asarray(q[check.metric], dtype=float)
        stats = _statistics(values)
        failing = int(check.failing(values).sum())
        check_rows.append(
            {
                "name": check.name,
                "metric": check.metric,
                "low": check.low,
                "high": check.high,
                "strict": check.strict,
                "observed_min": stats["min"],
                "observed_max": stats["max"],
                "failing_elements": failing,
                "passed": failing == 0,
            }
        )
    lo = mesh.points.min(axis=0) if mesh.n_points else np.zeros(2)
    hi = mesh.points.max(axis=0) if mesh.n_points else np.zeros(2)
    return {
        "schema": SCHEMA,
        "schema_version": SCHEMA_VERSION,
        "generator": f"autoquad {__version__}",
        "source": source,
        "passed": all(row["passed"] for row in check_rows),
        "mesh": {
            "kind": mesh.kind,
            "order": mesh.order,
            "nodes": mesh.n_points,
            "elements": mesh.n_cells,
            "boundary_edges": len(mesh.boundary_edges),
            "coarse_cells": int(len(np.unique(mesh.coarse_cells))),
            "rings": list(mesh.ring_names),
            "area": float(q.area.sum()),
            "boundary_length": float(np.linalg.norm(ends[:, 1] - ends[:, 0], axis=1).sum()),
            "bbox": [float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1])],
            "crs": mesh.crs,
        },
        "validity": {
            "valid_elements": int(q.valid.sum()),
            "invalid_elements": int((~q.valid).sum()),
            "nonpositive_det_j": int((q.min_det_j <= 0).sum()),
            "invalid_ids": np.flatnonzero(~q.valid)[:20].tolist(),
        },
        "metrics": metric_summary(q),
        "worst": worst,
        "checks": check_rows,
        "regions": region_rows(mesh, q),
        "interfaces": interface_rows(mesh),
    }


def region_rows(mesh, q: Quality) -> list[dict]:
    """Per region: element count, area, invalid elements and the key metrics' extremes (see schema)."""
    regions, n = mesh.regions, len(mesh.region_names)
    counts = np.bincount(regions, minlength=n)
    area = np.bincount(regions, weights=q.area, minlength=n)
    invalid = np.bincount(regions, weights=~q.valid, minlength=n).astype(int)
    starts = np.cumsum(counts) - counts
    sj = np.asarray(q.scaled_jacobian, dtype=float)
    by_sj = sj[np.lexsort((sj, regions))]  # grouped by region, ascending (NaN last) within each
    has = counts > 0
    low, mid_a, mid_b = (np.minimum(starts + offset, len(sj) - 1) for offset in (0, (counts - 1) // 2, counts // 2))
    extremes = {}
    for name, values, pick in (("min_angle_min", q.min_angle, np.fmin), ("max_angle_max", q.max_angle, np.fmax)):
        out = np.full(n, np.nan)
        pick.at(out, regions, np.asarray(values, dtype=float))
        extremes[name] = out
    return [
        {
            "name": mesh.region_names[r],
            "elements": int(counts[r]),
            "area": float(area[r]),
            "invalid_elements": int(invalid[r]),
            "scaled_jacobian_min": _number(by_sj[low[r]]) if has[r] else None,
            "scaled_jacobian_median": _number(0.5 * (by_sj[mid_a[r]] + by_sj[mid_b[r]])) if has[r] else None,
            **{name: _number(values[r]) for name, values in extremes.items()},
        }
        for r in range(n)
    ]


def interface_rows(mesh) -> list[dict]:
    """Per interface tag: its edge count and length."""
    from .boundary import interface_pairs

    _, pair = interface_pairs(mesh)
    ends = mesh.points[mesh.interface_edges]
    length = np.bincount(pair, weights=np.linalg.norm(ends[:, 1] - ends[:, 0], axis=1), minlength=len(mesh.interface_names))
    edges = np.bincount(pair, minlength=len(mesh.interface_names))
    return [{"name": name, "edges": int(edges[i]), "length": float(length[i])} for i, name in enumerate(mesh.interface_names)]


# ---- text formats ---------------------------------------------------------------------------------


def _fmt(x) -> str:
    if x is None:
        return "n/a"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, (int, np.integer)):
        return str(x)
    if x >= BIG:
        return "1e30 (inf)"
    return f"{x:.6g}"


METRIC_HEADER = ["metric", "acceptable", "min", "1st pct", "median", "mean", "max", "outside"]


def _metric_rows(metrics: dict) -> list[list[str]]:
    """Rows of the metrics table (METRIC_HEADER) from a report's ``metrics`` section."""
    return [
        [
            row["label"] + (f" ({row['unit']})" if row["unit"] else ""),
            _METRIC_INFO[name].range_text(),
            *(_fmt(row[k]) for k in ("min", "p01", "median", "mean", "max")),
            f"{row['outside']} ({100 * row['outside_fraction']:.1f}%)",
        ]
        for name, row in metrics.items()
    ]


def _quality_caption(q: Quality) -> str:
    return f"{q.kind} quality: {len(q)} elements, {int(np.sum(q.valid))} valid (counter-clockwise and convex)"


def quality_text(q: Quality) -> str:
    """The metrics table of ``q`` as aligned plain text (``repr(q)``)."""
    rows = [METRIC_HEADER, *_metric_rows(metric_summary(q))]
    widths = [max(len(row[c]) for row in rows) for c in range(len(METRIC_HEADER))]
    lines = ["  ".join(cell.ljust(w) if c == 0 else cell.rjust(w) for c, (cell, w) in enumerate(zip(row, widths))) for row in rows]
    return "\n".join([_quality_caption(q), *(line.rstrip() for line in lines)])


def quality_html(q: Quality) -> str:
    """The metrics table of ``q`` as an HTML table (``q._repr_html_()`` in notebooks)."""
    e = html.escape
    head = "".join(f"<th>{e(h)}</th>" for h in METRIC_HEADER)
    body = "".join("<tr>" + "".join(f"<td>{e(c)}</td>" for c in row) + "</tr>" for row in _metric_rows(metric_summary(q)))
    return f"<table><caption>{e(_quality_caption(q))}</caption><tr>{head}</tr>{body}</table>"


def _tables(summary: dict) -> list[tuple[str, list[str], list[list[str]]]]:
    """(title, header, rows) of every table in the report, shared by Markdown and HTML."""
    m = summary["mesh"]
    v = summary["validity"]
    mesh_rows = [
        ["kind", m["kind"]],
        ["nodes", _fmt(m["nodes"])],
        ["elements", _fmt(m["elements"])],
        ["coarse quads", _fmt(m["coarse_cells"])],
        ["boundary edges", _fmt(m["boundary_edges"])],
        ["area", _fmt(m["area"])],
        ["boundary length", _fmt(m["boundary_length"])],
        ["coordinates (CRS)", m.get("crs") or "unknown"],
        ["valid elements (CCW, convex)", f"{v['valid_elements']} of {m['elements']}"],
        ["elements with sampled det J <= 0", _fmt(v["nonpositive_det_j"])],
    ]
    worst_rows = [
        [
            str(w["rank"]),
            str(w["element"]),
            _fmt(w["scaled_jacobian"]),
            _fmt(w["min_angle"]),
            _fmt(w["max_angle"]),
            f"({w['centroid'][0]:.6g}, {w['centroid'][1]:.6g})",
            str(w["coarse_cell"]),
        ]
        for w in summary["worst"]
    ]
    check_rows = [
        [c["name"], _fmt(c["observed_min"]), _fmt(c["observed_max"]), str(c["failing_elements"]), "pass" if c["passed"] else "FAIL"]
        for c in summary["checks"]
    ]
    tables = [
        ("Mesh", ["", ""], mesh_rows),
        ("Checks", ["check", "min", "max", "failing elements", "result"], check_rows),
        ("Metrics", METRIC_HEADER, _metric_rows(summary["metrics"])),
        (
            f"Worst {len(worst_rows)} elements by scaled Jacobian",
            ["rank", "element", "scaled Jacobian", "min angle", "max angle", "centroid", "coarse quad"],
            worst_rows,
        ),
    ]
    return tables[:2] + _region_tables(summary) + tables[2:]


def _region_tables(summary: dict) -> list[tuple[str, list[str], list[list[str]]]]:
    """The per-region and per-interface tables (only for meshes of more than one region)."""
    regions = summary.get("regions", [])
    if len(regions) < 2:
        return []
    keys = ("elements", "area", "invalid_elements", "scaled_jacobian_min", "scaled_jacobian_median",
            "min_angle_min", "max_angle_max")
    out = [(
        "Regions",
        ["region", "elements", "area", "invalid", "min scaled Jacobian", "median scaled Jacobian",
         "min angle", "max angle"],
        [[row["name"], *(_fmt(row[k]) for k in keys)] for row in regions],
    )]
    if summary.get("interfaces"):
        out.append(("Interfaces", ["interface", "edges", "length"],
                    [[row["name"], _fmt(row["edges"]), _fmt(row["length"])] for row in summary["interfaces"]]))
    return out


def _verdict(summary: dict) -> str:
    failed = [c["name"] for c in summary["checks"] if not c["passed"]]
    return "PASS" if not failed else "FAIL: " + "; ".join(failed)


def to_markdown(summary: dict) -> str:
    """The report as GitHub-flavoured Markdown."""
    lines = [f"# autoquad quality report: {summary['mesh']['kind']} mesh", ""]
    if summary["source"]:
        lines += [f"Source: `{summary['source']}`", ""]
    lines += [f"**{_verdict(summary)}**", ""]
    for title, header, rows in _tables(summary):
        lines += [f"## {title}", "", "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
        lines += ["| " + " | ".join(cell.replace("|", "\\|") for cell in row) + " |" for row in rows]
        lines.append("")
    lines.append(f"{summary['generator']}, report schema {summary['schema']} v{summary['schema_version']}")
    return "\n".join(lines) + "\n"


def to_json(summary: dict) -> str:
    """The report as JSON (strict: no NaN or Infinity tokens)."""
    return json.dumps(summary, indent=2, allow_nan=False) + "\n"


# ---- HTML -----------------------------------------------------------------------------------------


def _png(fig) -> str:
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png")
    return base64.b64encode(buffer.getvalue()).decode("ascii")


BINS = 40
EQUAL = 1e-9
"""Values whose spread is at most this fraction of their size count as all equal (one bar)."""


def histogram_bins(finite: np.ndarray, bins: int = BINS) -> np.ndarray:
    """(k + 1,) strictly increasing bin edges for the finite values ``finite`` (n >= 1).

    ``bins`` equal bins over [min, max]; one bin around the value (+-5 %, or +-0.5 around 0) when
    the values are all equal up to EQUAL or their range is too small to split in floating point.
    """
    lo, hi = float(finite.min()), float(finite.max())
    if hi - lo > EQUAL * max(abs(lo), abs(hi)):
        t = np.linspace(0.0, 1.0, bins + 1)
        edges = lo * (1.0 - t) + hi * t  # no overflow of hi - lo
        edges[[0, -1]] = lo, hi
        if (np.diff(edges) > 0).all():
            return edges
    centre = 0.5 * lo + 0.5 * hi
    half = max(0.05 * abs(centre), 0.5 if centre == 0 else np.finfo(float).tiny)
    largest = np.finfo(float).max
    return np.clip(np.array([centre - half, centre + half]), -largest, largest)


def draw_histogram(ax, values: np.ndarray, row: dict) -> None:
    """The histogram of one metric's ``values`` (M,) into ``ax``; ``row`` is its report row."""
    from matplotlib.ticker import MaxNLocator

    values = np.asarray(values, dtype=float)
    finite = values[np.isfinite(values) & (np.abs(values) < BIG)]
    infinite = len(values) - len(finite)
    title = f"{row['label']}: {row['outside']} outside"
    if len(finite):
        edges = histogram_bins(finite)
        ax.stairs(np.histogram(finite, bins=edges)[0], edges, fill=True, color="#4a78a8")
        low, high = row["acceptable"]["low"], row["acceptable"]["high"]
        span_low = edges[0] if low is None else low
        span_high = max(edges[-1], span_low) if high is None else high
        ax.axvspan(span_low, span_high, color="#2ecc71", alpha=0.15, lw=0)
        if len(edges) == 2:
            title += f", all {_fmt(float(np.median(finite)))}"
    if infinite:
        title += f", {infinite} at 1e30 or NaN"
    ax.set_title(title, fontsize=9)
    ax.tick_params(labelsize=7)
    ax.xaxis.set_major_locator(MaxNLocator(5))


def _histograms(q: Quality, summary: dict):
    from matplotlib.figure import Figure

    names = list(summary["metrics"])
    cols = 3
    rows = -(-len(names) // cols)
    # a fixed grid: constrained layout would measure every tick label several times (4x slower)
    fig = Figure(figsize=(11, 2.4 * rows), dpi=90)
    grid = {"left": 0.045, "right": 0.99, "bottom": 0.5 / (2.4 * rows), "top": 1 - 0.3 / (2.4 * rows), "hspace": 0.45, "wspace": 0.2}
    axes = fig.subplots(rows, cols, squeeze=False, gridspec_kw=grid).ravel()
    for ax, name in zip(axes, names):
        draw_histogram(ax, q[name], summary["metrics"][name])
    for ax in axes[len(names) :]:
        ax.set_axis_off()
    return fig


def _quality_picture(mesh, q: Quality, summary: dict):
    from matplotlib.figure import Figure

    from .plot import draw_mesh

    fig = Figure(figsize=(9, 7), dpi=100, layout="constrained")
    ax = fig.add_subplot()
    marked = np.array([w["element"] for w in summary["worst"]], dtype=np.int64)
    faces = draw_mesh(ax, mesh, values=q.scaled_jacobian, cmap="RdYlGn", clim=(0.0, 1.0), numbers=False, marked=marked)
    fig.colorbar(faces, ax=ax, shrink=0.8, label="scaled Jacobian")
    ax.set_title(f"scaled Jacobian; circles: the {len(marked)} worst elements; dashed: input polygon")
    return fig


_CSS = """
body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 1150px; color: #1f2d3d; }
table { border-collapse: collapse; margin: 0.5em 0 1.5em; font-size: 0.9em; }
th, td { border: 1px solid #c8d1dc; padding: 0.25em 0.6em; text-align: right; }
th { background: #eef3f8; } td:first-child, th:first-child { text-align: left; }
.pass { color: #1e8449; } .fail { color: #c0392b; }
img { max-width: 100%; border: 1px solid #e0e6ed; }
"""


def to_html(summary: dict, mesh, q: Quality) -> str:
    """The report as one self-contained HTML page (tables, histograms, coloured mesh; no scripts)."""
    verdict = _verdict(summary)
    status = "pass" if summary["passed"] else "fail"
    e = html.escape
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        f"<title>autoquad quality report: {e(summary['mesh']['kind'])}</title>",
        f"<style>{_CSS}</style></head><body>",
        f"<h1>autoquad quality report: {e(summary['mesh']['kind'])} mesh</h1>",
    ]
    if summary["source"]:
        parts.append(f"<p>Source: <code>{e(summary['source'])}</code></p>")
    parts.append(f'<p class="{status}" id="verdict"><strong>{e(verdict)}</strong></p>')
    for title, header, rows in _tables(summary):
        parts.append(f"<h2>{e(title)}</h2><table>")
        if any(header):
            parts.append("<tr>" + "".join(f"<th>{e(h)}</th>" for h in header) + "</tr>")
        for row in rows:
            cls = ' class="fail"' if row[-1] == "FAIL" else ""
            parts.append(f"<tr{cls}>" + "".join(f"<td>{e(c)}</td>" for c in row) + "</tr>")
        parts.append("</table>")
        if title == "Mesh":
            picture = _png(_quality_picture(mesh, q, summary))
            parts.append(f'<h2>Mesh by scaled Jacobian</h2><img id="mesh" alt="mesh coloured by scaled Jacobian" src="data:image/png;base64,{picture}">')
    hist = _png(_histograms(q, summary))
    parts.append(f'<h2>Histograms (green: acceptable range)</h2><img id="histograms" alt="metric histograms" src="data:image/png;base64,{hist}">')
    parts.append(f"<p><small>{e(summary['generator'])}, report schema {e(summary['schema'])} v{summary['schema_version']}</small></p>")
    parts.append("</body></html>")
    return "\n".join(parts) + "\n"


def render(summary: dict, fmt: str, mesh=None, quality: Quality | None = None) -> str:
    """The report ``summary`` as ``fmt`` ("json", "md" or "html"; html needs ``mesh``)."""
    if fmt == "json":
        return to_json(summary)
    if fmt == "md":
        return to_markdown(summary)
    if fmt == "html":
        if mesh is None:
            raise OptionError("report: the html format needs the mesh to draw it")
        return to_html(summary, mesh, compute_quality(mesh) if quality is None else quality)
    raise OptionError(f"report format: expected json, md or html, got {fmt!r}")


def format_of(path) -> str:
    """The report format implied by ``path``'s suffix (.json, .md, .html)."""
    suffix = Path(path).suffix.lower()
    if suffix not in FORMATS:
        raise OptionError(f"report: expected a {', '.join(sorted(FORMATS))} file, got {str(path)!r}")
    return FORMATS[suffix]


def write_report(mesh, path, *, fmt: str | None = None, thresholds=(), source: str | None = None) -> dict:
    """Write the report of ``mesh`` to ``path`` (format from the suffix unless ``fmt``); returns the summary."""
    fmt = format_of(path) if fmt is None else fmt
    q = compute_quality(mesh)
    summary = summarize(mesh, thresholds=thresholds, quality=q, source=source)
    text = render(summary, fmt, mesh=mesh, quality=q)
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    Path(path).write_text(text, encoding="utf-8")
    return summary
