"""Reports and pictures never crash: any mesh, in JSON, Markdown and HTML, and in autoquad.plot.

Property-based over the meshes of ``mesh_strategies`` (what autoquad makes, scaled and moved;
arbitrary cell arrays; all-equal metrics; one element), drawn with Agg at a low resolution to stay
fast. The regression of the issue (histogram of metrics equal up to rounding) is kept as examples.
"""

import base64
import importlib
import io
import json
import re

import matplotlib.image
import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from matplotlib.collections import PolyCollection, TriMesh
from matplotlib.figure import Figure
from mesh_strategies import made, meshes

import autoquad
from autoquad.cli import main
from autoquad.quality import BIG, quality
from autoquad.report import _quality_picture, draw_histogram, histogram_bins, render, summarize

FAST = settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
METRIC = st.sampled_from(autoquad.Quality.metric_names())


def png_bytes(fig, dpi=30) -> bytes:
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=dpi)
    return buffer.getvalue()


def assert_png(data: bytes):
    image = matplotlib.image.imread(io.BytesIO(data), format="png")
    assert image.ndim == 3 and min(image.shape[:2]) > 20


@FAST
@given(mesh=meshes, metric=METRIC)
def test_every_report_format_for_any_mesh(mesh, metric):
    q = quality(mesh)
    summary = summarize(mesh, quality=q, thresholds=["scaled_jacobian>=0.3"])
    data = json.loads(render(summary, "json"), parse_constant=lambda c: pytest.fail(f"JSON constant {c}"))
    assert data["mesh"]["elements"] == mesh.n_cells
    assert data["validity"]["valid_elements"] + data["validity"]["invalid_elements"] == mesh.n_cells
    for row in data["metrics"].values():
        numbers = [row[k] for k in ("min", "p01", "median", "mean", "max") if row[k] is not None]
        assert all(np.isfinite(numbers)) and row["outside"] <= mesh.n_cells
    assert render(summary, "md").count("\n## ") == 4
    # the HTML page's pictures, drawn by the same code at a low resolution: the bins of every
    # metric, the histogram of one, the mesh coloured by scaled Jacobian
    for name in q.metric_names():
        values = np.asarray(q[name], dtype=float)
        finite = values[np.isfinite(values) & (np.abs(values) < BIG)]
        if len(finite):
            assert np.histogram(finite, bins=histogram_bins(finite))[0].sum() == len(finite)
    fig = Figure(figsize=(3, 2))
    draw_histogram(fig.add_subplot(), q[metric], summary["metrics"].get(metric, summary["metrics"]["area"]))
    assert_png(png_bytes(fig))
    assert_png(png_bytes(_quality_picture(mesh, q, summary), dpi=15))


@settings(FAST, max_examples=6)
@given(mesh=meshes, color_by=st.none() | METRIC, explode=st.sampled_from([0.0, 0.2]), numbers=st.none() | st.booleans())
def test_plot_draws_any_mesh(mesh, color_by, explode, numbers):
    fig = autoquad.plot(mesh, color_by=color_by, explode=explode, numbers=numbers, figsize=(3, 2.5), dpi=40)
    assert fig.axes[0].get_title().startswith(f"{mesh.kind}: {mesh.n_cells} elements")
    assert_png(png_bytes(fig))


finite_values = st.floats(allow_nan=False, allow_infinity=False, width=64)


def near_equal(value: float, n: int) -> np.ndarray:
    """``n`` floats one rounding step apart from ``value`` on (inf where that overflows)."""
    with np.errstate(over="ignore", invalid="ignore"):
        return value + np.arange(n) * np.spacing(value)


@settings(max_examples=300, deadline=None)
@given(values=arrays(np.float64, st.integers(1, 50), elements=finite_values)
       | st.builds(lambda v, n: np.full(n, v), finite_values, st.integers(1, 5))
       | st.builds(near_equal, finite_values, st.integers(1, 5))
       .filter(lambda v: np.isfinite(v).all()))
@example(values=np.array([1 / 3] * 53 + [1 / 3 + 5.551115123125783e-17]))  # scaled det J of the issue
@example(values=np.array([5e-324, 1e-323]))
@example(values=np.array([-1.7976931348623157e308, 1.7976931348623157e308]))
def test_histogram_bins_hold_any_finite_values(values):
    edges = histogram_bins(values)
    assert len(edges) in (2, 41)
    assert np.isfinite(edges).all() and (np.diff(edges) > 0).all()
    assert edges[0] <= values.min() and values.max() <= edges[-1]
    counts, _ = np.histogram(values, bins=edges)
    assert counts.sum() == len(values)


@pytest.mark.parametrize("values, bars", [(np.full(7, 0.5), 1), (np.linspace(0, 1, 100), 40), (np.array([2.0]), 1)])
def test_histogram_of_one_metric(values, bars):
    fig = Figure(figsize=(3, 2), dpi=40)
    ax = fig.add_subplot()
    row = {"label": "x", "outside": 0, "acceptable": {"low": 0.0, "high": None}}
    draw_histogram(ax, np.concatenate([values, [BIG, np.nan]]), row)
    (stairs,) = [p for p in ax.patches if type(p).__name__ == "StepPatch"]
    assert len(stairs.get_data().values) == bars
    assert stairs.get_data().values.sum() == len(values)
    assert ax.get_title().endswith("2 at 1e30 or NaN")
    assert ("all" in ax.get_title()) == (bars == 1)
    png_bytes(fig)


L_SHAPE_WKT = (
    "POLYGON ((0 0, 2 0, 2 1, 1 1, 1 2, 0 2, 0 0), "
    "(0.25 0.25, 0.75 0.25, 0.75 0.75, 0.25 0.75, 0.25 0.25))"
)


def test_the_issue_l_shape_report_in_html(tmp_path, capsys):
    source = tmp_path / "L.wkt"
    source.write_text(L_SHAPE_WKT)
    assert main(["report", str(source), "--format", "html", "-o", str(tmp_path / "r.html")]) == 0
    text = (tmp_path / "r.html").read_text()
    images = re.findall(r'src="data:image/png;base64,([A-Za-z0-9+/=]+)"', text)
    assert len(images) == 2
    for data in images:
        assert_png(base64.b64decode(data))
    # a metric of that mesh is equal up to rounding on every element: one bar, named
    q = quality(autoquad.mesh(L_SHAPE_WKT))
    flat = [n for n in q.metric_names() if n != "valid" and np.ptp(q[n]) <= 1e-9 * np.abs(q[n]).max()]
    assert flat and all(len(histogram_bins(q[n])) == 2 for n in flat)


def test_dense_meshes_draw_faces_as_one_triangle_mesh(monkeypatch):
    mesh = made("l-shape-hole", "quad9", 2)
    sj = quality(mesh).scaled_jacobian
    monkeypatch.setattr(importlib.import_module("autoquad.plot"), "DENSE", 50)
    fig = autoquad.plot(mesh, color_by="scaled_jacobian", figsize=(3, 2.5), dpi=60)
    collections = fig.axes[0].collections
    (faces,) = [c for c in collections if isinstance(c, TriMesh)]
    assert not any(isinstance(c, PolyCollection) for c in collections)
    np.testing.assert_array_equal(faces.get_array(), np.repeat(sj, 4))  # 4 corners per element
    assert len(faces.get_array()) == 4 * mesh.n_cells
    image = matplotlib.image.imread(io.BytesIO(png_bytes(fig, dpi=60)), format="png")[..., :3]
    assert (image.max(axis=-1) - image.min(axis=-1) > 0.3).mean() > 0.05  # coloured, not blank
