"""Notebook display: Mesh's one-line repr and light SVG picture, Quality's table; optional
dependencies named in clear errors; nothing heavy imported for any of it."""

import re
import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from mesh_strategies import meshes

import autoquad
from autoquad import svg as svg_module
from autoquad.errors import AutoquadError, DependencyError
from autoquad.report import summarize
from conftest import L_SHAPE_WITH_HOLE
from io_meshes import lshape
from quad_meshes import grid
from region_meshes import layers

SVG = "{http://www.w3.org/2000/svg}"


def parse(text: str):
    root = ET.fromstring(text)
    assert root.tag == f"{SVG}svg"
    paths = root.findall(f"{SVG}path")
    return root, [p.get("d") for p in paths]


def segments(d: str) -> np.ndarray:
    """(S, 2, 2) pixel segments of a path made of "Mx yLx y" pieces."""
    numbers = [float(v) for v in re.findall(r"-?\d+(?:\.\d+)?", d)]
    return np.array(numbers).reshape(-1, 2, 2)


def test_repr_is_one_line_with_kind_counts_and_tags():
    m = lshape("quad9", 1)
    text = repr(m)
    assert "\n" not in text
    assert text.startswith(f"Mesh(quad9: {m.n_cells} elements, {m.n_points} nodes, boundary tags: outer, hole-0, bottom")
    assert text.endswith(f"... ({len(m.boundary_names)} tags))")
    assert repr(grid(2, 2)) == "Mesh(quad4: 4 elements, 9 nodes, boundary tags: boundary)"
    assert repr(layers()).endswith("boundary tags: boundary, rock|clay, clay|sand; regions: rock, clay, sand)")


def test_small_meshes_draw_every_corner_edge():
    m = lshape("quad9", 1)
    root, (inner, outline) = parse(m._repr_svg_())
    drawn = segments(inner)
    assert len(drawn) == len(m.edges)
    assert len(segments(outline)) == len(m.boundary_edges)
    width, height = float(root.get("width")), float(root.get("height"))
    assert width <= 400 and height <= 330
    assert drawn[..., 0].min() >= 0 and drawn[..., 0].max() <= width and drawn[..., 1].max() <= height
    # y points down in SVG: the L-shape's top edge (y = 2) is drawn at the smallest pixel y
    top = drawn[..., 1].min()
    assert np.isclose(top, 6.0) and "elements drawn" in m._repr_svg_()
    # to scale: the L-shape is as high (2) as it is wide
    pixels_per_unit = (drawn[..., 0].max() - drawn[..., 0].min()) / 2.0
    assert abs(np.ptp(segments(outline)[..., 1]) - 2.0 * pixels_per_unit) < 0.2


def test_big_meshes_draw_the_coarse_quads_then_the_outline_and_stay_small():
    big = autoquad.mesh(L_SHAPE_WITH_HOLE, divisions=12, front="split")  # a small coarse mesh: its quads are drawn
    coarse = autoquad.coarse_mesh(L_SHAPE_WITH_HOLE, front="split")
    text = big._repr_svg_()
    _, (inner, outline) = parse(text)
    assert len(big.edges) > svg_module.EDGE_LIMIT and "coarse quads drawn" in text
    assert len(segments(inner)) == len(coarse.edges)  # each coarse edge one straight line
    assert len(segments(outline)) == 10  # the polygon's ten edges, each one line
    assert len(text) < 20_000
    no_coarse = big.replace(coarse_cells=None)  # every element its own coarse cell: outline only
    text = no_coarse._repr_svg_()
    _, (inner, outline) = parse(text)
    assert inner == "" and "outline drawn" in text and len(segments(outline)) == 10


def test_a_boundary_of_many_pieces_is_snapped_to_pixels_and_stays_connected():
    ring = np.column_stack([np.cos(np.linspace(0, 2 * np.pi, 9001)[:-1]), np.sin(np.linspace(0, 2 * np.pi, 9001)[:-1])])
    n = len(ring)
    points = np.concatenate([ring, [[0.0, 0.0]]])
    cells = np.column_stack([np.full(n // 2, n), np.arange(0, n, 2), np.arange(1, n, 2), (np.arange(2, n + 2, 2)) % n])
    m = autoquad.Mesh(points, cells, boundary_edges=np.column_stack([np.arange(n), (np.arange(n) + 1) % n]))
    _, (_, outline) = parse(m._repr_svg_())
    drawn = segments(outline)
    assert 100 < len(drawn) <= svg_module.EDGE_LIMIT
    ends, counts = np.unique(drawn.reshape(-1, 2), axis=0, return_counts=True)
    assert (counts >= 2).all()  # a closed chain: every end shared


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mesh=meshes)
def test_any_mesh_shows_itself(mesh):
    assert "\n" not in repr(mesh)
    root, paths = parse(mesh._repr_svg_())
    assert len(paths) == 2 and float(root.get("width")) <= 400
    for d in paths:
        assert np.isfinite(segments(d)).all() if d else True


def test_quality_shows_its_table():
    m = lshape("quad9", 1)
    q = autoquad.quality(m)
    text = repr(q)
    lines = text.splitlines()
    assert lines[0] == f"quad9 quality: {m.n_cells} elements, {m.n_cells} valid (counter-clockwise and convex)"
    assert lines[1].split()[:3] == ["metric", "acceptable", "min"] and len(lines) == 2 + 15
    row = summarize(m, quality=q)["metrics"]["scaled_jacobian"]
    assert re.match(rf"scaled Jacobian +\[0\.3, 1\] +{row['min']:.6g} ", lines[2])
    html = q._repr_html_()
    table = ET.fromstring(html)
    assert table.tag == "table" and len(table.findall("tr")) == 16


MISSING = [("to_meshio", "meshio", "meshio"), ("to_skfem", "skfem", "fem"), ("to_pyvista", "pyvista", "viz")]


@pytest.mark.parametrize("method, module, extra", MISSING)
def test_a_missing_optional_package_names_its_extra(monkeypatch, method, module, extra):
    monkeypatch.setitem(sys.modules, module, None)  # import of it now fails
    with pytest.raises(DependencyError, match=rf"Mesh\.{method}\(\) needs .* pip install 'autoquad\[{extra}\]'") as info:
        getattr(lshape("quad4", 1), method)()
    assert isinstance(info.value, ImportError) and isinstance(info.value, AutoquadError)


def test_showing_a_mesh_imports_no_converter_and_the_svg_needs_no_matplotlib():
    code = (
        "import sys, autoquad\n"
        "m = autoquad.mesh('POLYGON ((0 0, 1 0, 1 1, 0 1, 0 0))', kind='quad9')\n"
        "repr(m); m._repr_svg_(); repr(autoquad.quality(m))\n"
        "print(sorted(n for n in ('meshio', 'skfem', 'pyvista', 'vtk') if n in sys.modules))\n"
        "sys.modules['matplotlib'] = None\n"  # any import of matplotlib fails from here on
        "sys.modules.pop('autoquad.svg')\n"
        "import autoquad.svg\n"
        "print(autoquad.svg.svg(m)[:4])\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split("\n")[:2] == ["[]", "<svg"]
