"""Drawings in: DXF and SVG outlines through trimesh, curves within the stated chordal tolerance.

The drawings in data/drawings/ are written by data/drawings/build_drawings.py from exact shapes;
the references here are those shapes built by shapely alone (buffers with 1024 segments per
quarter circle, chord error < 4e-6) and a cubic Bezier evaluated in numpy.
"""

import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
import shapely

import autoquad
from autoquad.batch import run_batch
from autoquad.errors import DependencyError, EmptyGeometryError, InputError, OptionError, ParseError
from autoquad.readers import drawings, read

pytest.importorskip("networkx")
PLATE, LAYERS, SVG = "data/drawings/plate.dxf", "data/drawings/two-layers.dxf", "data/drawings/plate.svg"
FINE = 1024


def circle(x, y, r):
    return shapely.Point(x, y).buffer(r, quad_segs=FINE)


def plate_shape():
    rounded = shapely.box(10, 10, 110, 70).buffer(10, quad_segs=FINE)
    slot = shapely.LineString([(70, 40), (95, 40)]).buffer(6, quad_segs=FINE)
    return rounded.difference(circle(35, 40, 12)).difference(slot)


def assert_within_tolerance(geometry, exact, tol, curved_length):
    """Every vertex on the exact outline, every chord within ``tol`` of it, and the area between
    them at most tol x the curved length (a chord's segment is thinner than its sagitta)."""
    outline = exact.boundary
    shapely.prepare(outline)
    for ring in shapely.get_rings(geometry):
        xy = shapely.get_coordinates(ring)
        assert shapely.distance(shapely.points(xy), outline).max() < 1e-5
        assert shapely.distance(shapely.points(0.5 * (xy[1:] + xy[:-1])), outline).max() <= tol * 1.001
    assert shapely.symmetric_difference(geometry, exact).area <= tol * curved_length


def test_plate_with_hole_and_slot_from_arcs_and_bulges():
    (feature,) = read(PLATE)
    assert feature.id == "plate" and feature.properties == {"layer": "PLATE", "units": "millimeters"}
    domain = autoquad.as_domain(feature)
    assert domain.ring_names == ("outer", "hole-0", "hole-1")
    tol = drawings.CHORD_TOLERANCE * 120
    assert_within_tolerance(domain.polygon, plate_shape(), tol, 56 * np.pi)
    assert domain.polygon.area == pytest.approx(8900 - 80 * np.pi, abs=36 * np.pi * tol)


def test_a_tighter_tolerance_converges_on_the_exact_plate():
    exact = plate_shape()
    gaps = [shapely.symmetric_difference(drawings.read(Path(PLATE), tolerance=t)[0].geometry, exact).area
            for t in (0.4, 0.1, 0.025)]
    assert gaps[0] > 2 * gaps[1] > 4 * gaps[2]  # the area between chords and arcs falls with the tolerance
    for tol, gap in zip((0.4, 0.1, 0.025), gaps):
        assert gap <= tol * 56 * np.pi


def test_meshing_a_drawing_by_its_path():
    mesh = autoquad.mesh(PLATE, kind="quad9", size=6)
    assert mesh.boundary_names == ("outer", "hole-0", "hole-1")
    area = shapely.area(shapely.polygons(mesh.points[mesh.corners])).sum()
    assert area == pytest.approx(autoquad.as_domain(PLATE).polygon.area, rel=1e-9)
    assert mesh.crs is None  # drawings carry no CRS


def test_two_layers_are_two_features_and_layer_picks_one():
    with warnings.catch_warnings():
        warnings.simplefilter("error", drawings.DrawingWarning)  # NOTES holds no outline: not a feature
        feats = read(LAYERS)
    assert [(f.id, f.properties["layer"]) for f in feats] == [("two-layers-PLATE", "PLATE"), ("two-layers-GASKET", "GASKET")]
    with pytest.raises(InputError, match=r"2 features \(layers 'PLATE', 'GASKET'\): pick one with layer="):
        autoquad.mesh(LAYERS)
    gasket = autoquad.as_domain(LAYERS, layer="gasket")  # any case
    tol = drawings.CHORD_TOLERANCE * 112
    exact = circle(100, 15, 12).difference(circle(100, 15, 7))
    assert_within_tolerance(gasket.polygon, exact, tol, 38 * np.pi)
    plate = autoquad.as_domain(LAYERS, layer="PLATE")
    assert_within_tolerance(plate.polygon, shapely.box(0, 0, 50, 30).difference(circle(25, 15, 5)), tol, 10 * np.pi)
    with pytest.raises(OptionError, match=r"layer='lid'.*layers: 'GASKET', 'PLATE'"):
        autoquad.mesh(LAYERS, layer="lid")
    with pytest.raises(OptionError, match="expected an input with layers"):
        autoquad.mesh("data/nonconvex-9gon.geojson", layer="PLATE")


def test_svg_with_a_hole_looks_as_drawn():
    (feature,) = read(SVG)
    assert feature.id == "plate" and feature.properties == {}
    domain = autoquad.as_domain(feature)
    exact = shapely.box(0, -80, 100, 0).difference(circle(30, -40, 15)).difference(shapely.box(60, -50, 80, -20))
    assert domain.polygon.bounds == (0, -80, 100, 0)  # y flipped: SVG's y axis points down
    assert_within_tolerance(domain.polygon, exact, drawings.CHORD_TOLERANCE * 100, 30 * np.pi)
    assert len(domain.polygon.geoms) == 1 and len(domain.polygon.geoms[0].interiors) == 2


@pytest.mark.parametrize("suffix", [".svg", ".dxf"])
def test_bezier_and_spline_chords_stay_within_tolerance(tmp_path, monkeypatch, suffix):
    control = np.array([(0, 0), (0, 60), (100, 60), (100, 0)], dtype=float)
    path = tmp_path / f"arch{suffix}"
    if suffix == ".svg":
        path.write_text('<svg xmlns="http://www.w3.org/2000/svg"><path d="M 0 0 C 0 60, 100 60, 100 0 Z"/></svg>')
    else:  # a clamped cubic B-spline with four control points is that Bezier
        monkeypatch.syspath_prepend("data/drawings")
        from build_drawings import dxf, entity, line

        pairs = [(70, 8), (71, 3), (72, 8), (73, 4), *[(40, k) for k in (0, 0, 0, 0, 1, 1, 1, 1)]]
        pairs += [p for x, y in control for p in ((10, x), (20, -y), (30, 0))]
        path.write_text(dxf(entity("SPLINE", "0", *pairs) + line((100, 0), (0, 0), "0")))
    t = np.linspace(0, 1, 20_001)[:, None]
    curve = (1 - t) ** 3 * control[0] + 3 * (1 - t) ** 2 * t * control[1] + 3 * (1 - t) * t**2 * control[2] + t**3 * control[3]
    exact = shapely.Polygon(curve * [1, -1])  # the drawn arch, y up (SVG) or drawn downwards (DXF)
    assert exact.area == pytest.approx(3600, rel=1e-8)  # 6/10 of its 100 x 60 box
    (feature,) = read(path)
    assert_within_tolerance(feature.geometry, exact, 0.1, 170)
    assert autoquad.mesh(path, kind="quad8").n_cells > 0


def test_batch_meshes_every_layer_or_the_one_asked_for(tmp_path):
    summary = run_batch([LAYERS, SVG], tmp_path / "all", jobs=0, divisions=1)
    assert [(r.id, r.status) for r in summary.results] == [
        ("two-layers-PLATE", "ok"), ("two-layers-GASKET", "ok"), ("plate", "ok")]
    one = run_batch([LAYERS, SVG], tmp_path / "one", jobs=0, layer="gasket")
    assert [(r.id, r.status) for r in one.results] == [("two-layers-GASKET", "ok"), ("plate", "failed")]
    assert isinstance(one.results[1].error, OptionError)  # the SVG has no layers: it fails alone


def test_cli_meshes_a_layer(tmp_path, capsys):
    from autoquad.cli import main

    out = tmp_path / "g.msh"
    assert main(["mesh", LAYERS, "--layer", "GASKET", "-o", str(out), "--kind", "quad9"]) == 0
    assert main(["mesh", LAYERS, "-o", str(out)]) == 2
    assert "pick one with layer=" in capsys.readouterr().err


def test_bad_drawings_are_named_errors(tmp_path, monkeypatch):
    garbage = tmp_path / "x.dxf"
    garbage.write_text("hello\nworld\n")
    with pytest.raises(ParseError, match="x.dxf: cannot read as a .dxf drawing"):
        read(garbage)
    open_only = tmp_path / "lines.dxf"
    monkeypatch.syspath_prepend("data/drawings")
    from build_drawings import dxf, line

    open_only.write_text(dxf(line((0, 0), (1, 1), "0")))
    with pytest.raises(EmptyGeometryError, match=r"expected closed outlines .*, got none \(1 open entity\)"):
        read(open_only)
    stray = tmp_path / "stray.dxf"
    stray.write_text(dxf(line((0, 0), (1, 0), "0") + line((1, 0), (0, 1), "0") + line((0, 1), (0, 0), "0")
                         + line((5, 5), (6, 6), "0")))
    with pytest.warns(drawings.DrawingWarning, match="layer '0': 1 open entity"):
        assert read(stray)[0].geometry.area == pytest.approx(0.5)
    with pytest.raises(InputError, match="tolerance: expected a positive"):
        drawings.read(Path(PLATE), tolerance=0)
    summary = run_batch([garbage, PLATE], tmp_path / "out", jobs=0)
    assert [r.status for r in summary.results] == ["failed", "ok"]  # one bad drawing fails alone


@pytest.mark.parametrize("missing, suffix", [("networkx", ".dxf"), ("svg.path", ".svg"), ("lxml", ".svg")])
def test_missing_drawing_packages_name_the_pip_install(monkeypatch, missing, suffix):
    monkeypatch.setitem(sys.modules, missing, None)
    with pytest.raises(DependencyError, match=rf"reading {suffix} drawings needs the optional package {missing}.*autoquad\[drawings\]"):
        read(PLATE if suffix == ".dxf" else SVG)


def test_split_layers_keeps_header_and_polyline_vertices_with_their_entity():
    text = "0\nSECTION\n2\nENTITIES\n0\nPOLYLINE\n8\nA\n0\nVERTEX\n8\nA\n0\nSEQEND\n0\nLINE\n8\nB\n0\nENDSEC\n0\nEOF\n"
    parts = drawings.split_layers(text)
    assert list(parts) == ["A", "B"]
    assert "VERTEX" in parts["A"] and "SEQEND" in parts["A"] and "\nLINE\n" not in parts["A"]
    assert parts["B"].endswith("0\nENDSEC\n0\nEOF\n")
    assert drawings.split_layers("0\nSECTION\n2\nHEADER\n0\nENDSEC\n") is None
