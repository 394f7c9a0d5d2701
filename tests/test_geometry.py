"""Reading and validating polygons (autoquad.geometry): every input form, every refusal with its
message, the normalisation and edge-name carrying, and the real-polygon corpora (earcut, polylabel,
GEOS validity cases)."""

from __future__ import annotations

import json
import math
import pathlib
import re
import warnings
import xml.etree.ElementTree as ET

import numpy as np
import pytest
import shapely
from hypothesis import example, given, settings
from hypothesis import strategies as st
from shapely.geometry import GeometryCollection, LinearRing, LineString, MultiPolygon, Point, Polygon

from autoquad import errors
from autoquad.front import triangulate
from autoquad.geometry import REL_TOL, Domain, as_domain, read_geometry, validate

DATA = pathlib.Path(__file__).resolve().parent.parent / "data"

SHELL = [(0, 0), (4, 0), (4, 3), (0, 3)]  # counter-clockwise
HOLE = [(1, 1), (1, 2), (2, 2), (2, 1)]  # clockwise
HOLE_2x1 = [(1, 1), (3, 1), (3, 2), (1, 2)]
EXPECTED = Polygon(SHELL, [HOLE])


def assert_normalised(domain: Domain) -> None:
    """The Domain invariants: valid, shells CCW, holes CW, no repeated or duplicate vertices."""
    assert isinstance(domain.polygon, MultiPolygon)
    assert domain.polygon.is_valid
    rings = domain.rings()
    assert len(domain.ring_names) == len(rings)
    assert domain.edge_names == () or len(domain.edge_names) == len(rings)
    k = 0
    for poly in domain.polygon.geoms:
        assert poly.exterior.is_ccw
        assert not any(ring.is_ccw for ring in poly.interiors)
        for _ in [poly.exterior, *poly.interiors]:
            xy = rings[k][1]
            assert len(xy) >= 3
            assert not (xy == np.roll(xy, -1, axis=0)).all(1).any(), "consecutive duplicate vertex"
            k += 1


def rings_of(domain: Domain) -> list[np.ndarray]:
    return [xy for _, xy in domain.rings()]


# ---------------------------------------------------------------------------------------------
# input forms


class GeoInterface:
    __geo_interface__ = {"type": "Polygon", "coordinates": [SHELL, HOLE]}


def _files(tmp_path: pathlib.Path) -> dict[str, pathlib.Path]:
    files = {
        "wkt": tmp_path / "square.wkt",
        "geojson": tmp_path / "square.geojson",
        "json": tmp_path / "rings.json",
    }
    files["wkt"].write_text(EXPECTED.wkt)
    feature = {"type": "Feature", "properties": {"a": 1}, "geometry": EXPECTED.__geo_interface__}
    files["geojson"].write_text(json.dumps(feature))
    files["json"].write_text(json.dumps([SHELL, HOLE]))
    return files


INPUTS = {
    "shapely Polygon": lambda f: EXPECTED,
    "shapely MultiPolygon": lambda f: MultiPolygon([EXPECTED]),
    "WKT": lambda f: EXPECTED.wkt,
    "WKT with SRID": lambda f: "SRID=4326;" + EXPECTED.wkt,
    "WKT lower case": lambda f: EXPECTED.wkt.lower(),
    "WKT multipolygon": lambda f: MultiPolygon([EXPECTED]).wkt,
    "GeoJSON text": lambda f: json.dumps(EXPECTED.__geo_interface__),
    "GeoJSON dict": lambda f: {"type": "Polygon", "coordinates": [SHELL, HOLE]},
    "GeoJSON MultiPolygon": lambda f: {"type": "MultiPolygon", "coordinates": [[SHELL, HOLE]]},
    "GeoJSON Feature": lambda f: {"type": "Feature", "properties": None, "geometry": EXPECTED.__geo_interface__},
    "GeoJSON FeatureCollection": lambda f: {
        "type": "FeatureCollection",
        "features": [{"type": "Feature", "properties": {}, "geometry": EXPECTED.__geo_interface__}],
    },
    "__geo_interface__": lambda f: GeoInterface(),
    "path str .wkt": lambda f: str(f["wkt"]),
    "Path .wkt": lambda f: f["wkt"],
    "Path .geojson": lambda f: f["geojson"],
    "path str .json rings": lambda f: str(f["json"]),
    "list of rings": lambda f: [SHELL, HOLE],
    "list of rings as arrays": lambda f: [np.array(SHELL, float), np.array(HOLE, float)],
    "JSON ring list text": lambda f: json.dumps([SHELL, HOLE]),
}


@pytest.mark.parametrize("form", INPUTS)
def test_every_input_form_gives_the_same_domain(form, tmp_path):
    domain = as_domain(INPUTS[form](_files(tmp_path)))
    assert_normalised(domain)
    assert domain.polygon.equals(EXPECTED)
    assert domain.ring_names == ("outer", "hole-0")
    assert domain.polygon.area == pytest.approx(11.0)


@pytest.mark.parametrize("vertices", [SHELL, np.array(SHELL, float), [list(p) for p in SHELL], tuple(SHELL)])
def test_vertex_list_or_array(vertices):
    domain = as_domain(vertices)
    assert domain.polygon.equals(Polygon(SHELL))
    assert domain.ring_names == ("outer",)


def test_list_of_polygons_is_a_multipolygon():
    far = [(10, 0), (11, 0), (11, 1)]
    domain = as_domain([[SHELL, HOLE], [far]])
    assert len(domain.polygon.geoms) == 2
    assert domain.ring_names == ("outer", "hole-0", "outer")
    assert [part for part, _ in domain.rings()] == [0, 0, 1]


def test_domain_passes_through_and_read_is_separate_from_validate():
    domain = as_domain(EXPECTED)
    assert as_domain(domain) is domain
    geom, props = read_geometry({"type": "Feature", "properties": {"k": "v"}, "geometry": EXPECTED.__geo_interface__})
    assert geom.equals(EXPECTED) and props == {"k": "v"}
    assert validate(geom, props).properties == {"k": "v"}
    bowtie = "POLYGON ((0 0, 2 2, 2 0, 0 2, 0 0))"
    assert not read_geometry(bowtie)[0].is_valid  # reading does not validate
    with pytest.raises(errors.SelfIntersectionError):
        as_domain(bowtie)
    unchecked = as_domain(bowtie, check=False)  # normalised, not checked
    assert len(unchecked.rings()[0][1]) == 4


def test_feature_properties_reach_the_domain():
    domain = as_domain(DATA / "quadrilateral.geojson")
    assert domain.properties["name"] == "quadrilateral"
    extra = as_domain(EXPECTED.wkt, properties={"ring_names": ["wall", "bore"]})
    assert extra.ring_names == ("wall", "bore")


# ---------------------------------------------------------------------------------------------
# strings: path, WKT or JSON


def test_missing_file_path_is_file_not_found(tmp_path):
    for missing in ["data/no-such.geojson", "polygon.wkt", str(tmp_path / "x.wkt"), tmp_path / "y.json", "shapes/a"]:
        with pytest.raises(errors.FormatError, match="file not found") as info:
            as_domain(missing)
        assert str(pathlib.Path(missing).name) in str(info.value)


def test_unknown_file_suffix(tmp_path):
    path = tmp_path / "poly.txt"
    path.write_text(EXPECTED.wkt)
    with pytest.raises(errors.FormatError, match=r"expected a \.wkt, \.geojson, \.json(, \.[a-z]+)* file, got suffix '\.txt'"):
        as_domain(path)


def test_string_neither_path_wkt_nor_json():
    with pytest.raises(errors.ParseError, match="expected WKT .* got 'hello world'"):
        as_domain("hello world")
    with pytest.raises(errors.EmptyGeometryError, match="empty string"):
        as_domain("   ")


def test_existing_file_wins_over_text(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "POLYGON.wkt").write_text("POLYGON ((0 0, 1 0, 0 1, 0 0))")
    assert as_domain("POLYGON.wkt").polygon.area == pytest.approx(0.5)


# ---------------------------------------------------------------------------------------------
# malformed input: ParseError with position


@pytest.mark.parametrize(
    "text, where",
    [
        ("POLYGON ((0 0, 1 0 1 1))", "line 1, column 16: expected a coordinate of 2 or 3 numbers, got 4"),
        ("POLYGON ((0 0, 1 0, 1 1", "line 1, column 24: expected ')', got 'end of input'"),
        ("POLYGON ((0 0,\n 1 0,\n 1 x 1, 0 0))", "line 3, column 4: expected a coordinate of 2 or 3 numbers, got 1"),
        ("POLYGON ((0 0, 1 0, 1 1, 0 0)) junk", "line 1, column 32: expected end of input"),
        ("POLYGON ((0 0, 1 0 5, 1 1, 0 0))", "line 1, column 16: expected 2 numbers per coordinate as before, got 3"),
        ("POLYGON Z ((0 0, 1 0, 1 1, 0 0))", "line 1, column 16: expected a coordinate of 3 numbers, got 2"),
        ("POLYGON ((0 0, 1 0, 1 1, 0 0)#", "line 1, column 30: unexpected character '#'"),
        ("POLYGON [(0 0, 1 0, 1 1, 0 0)]", "line 1, column 9: unexpected character '['"),
    ],
)
def test_malformed_wkt_gives_line_and_column(text, where):
    with pytest.raises(errors.ParseError, match="malformed WKT at " + re.escape(where)):
        as_domain(text)


def test_malformed_json_gives_line_and_column(tmp_path):
    path = tmp_path / "bad.geojson"
    path.write_text('{"type": "Polygon",\n "coordinates": [[[0, 0], [1, 0] [1, 1]]]}')
    with pytest.raises(errors.ParseError, match=r"bad\.geojson: malformed JSON at line 2, column 34: Expecting ','"):
        as_domain(path)
    with pytest.raises(errors.ParseError, match="JSON text: malformed JSON at line 1, column 2"):
        as_domain("{oops}")


@pytest.mark.parametrize(
    "obj, message",
    [
        ({"coordinates": []}, "expected a GeoJSON object with a 'type' member"),
        ({"type": "Polygonal", "coordinates": []}, r"\.type: expected a GeoJSON type .*, got 'Polygonal'"),
        ({"type": "Polygon", "coordinates": 5}, r"\.coordinates: expected a list, got 5"),
        ({"type": "Polygon", "coordinates": [[0, 0], [1, 0], [1, 1]]}, "expected a Polygon's 3-level .* got 2 levels"),
        (
            {"type": "Polygon", "coordinates": [[[0, 0], [1, "a"], [1, 1]]]},
            r"coordinates\[0\]\[1\]: expected a vertex \[x, y\] of 2 to 4 numbers, got \[1, \"a\"\]",
        ),
        ({"type": "Polygon", "coordinates": [[[0, 0], [1], [1, 1]]]}, r"coordinates\[0\]\[1\]: expected a vertex"),
        ({"type": "Feature", "properties": 3, "geometry": None}, r"\.properties: expected an object or null, got 3"),
        ({"type": "FeatureCollection", "features": 1}, r"\.features: expected a list of features"),
        ([[[[[0, 0]]]]], "got nesting depth 5"),
    ],
)
def test_malformed_geojson_and_coordinates_say_where(obj, message):
    with pytest.raises(errors.ParseError, match=message):
        as_domain(obj)


# ---------------------------------------------------------------------------------------------
# not a polygon, empty, collections


@pytest.mark.parametrize(
    "obj, got",
    [
        (LineString([(0, 0), (1, 1)]), "got a LineString"),
        (Point(0, 0), "got a Point"),
        (GeometryCollection([Polygon(SHELL)]), "got a GeometryCollection; take the polygons out"),
        (LinearRing(SHELL), r"got a LinearRing; wrap a closed ring in shapely.Polygon\(ring\)"),
        ("LINESTRING (0 0, 1 1)", "got a LINESTRING"),
        ("GEOMETRYCOLLECTION (POLYGON ((0 0, 1 0, 0 1, 0 0)))", "got a GEOMETRYCOLLECTION"),
        ({"type": "LineString", "coordinates": [[0, 0], [1, 1]]}, "got a LineString"),
        ({"type": "GeometryCollection", "geometries": []}, "got a GeometryCollection"),
        (5, "got int"),
    ],
)
def test_not_a_polygon(obj, got):
    with pytest.raises(errors.GeometryTypeError, match="expected a .*[Pp]olygon.* " + got):
        as_domain(obj)


@pytest.mark.parametrize(
    "obj",
    [
        Polygon(),
        MultiPolygon(),
        "POLYGON EMPTY",
        "MULTIPOLYGON EMPTY",
        "POLYGON (EMPTY, EMPTY)",
        [],
        {"type": "Polygon", "coordinates": []},
        {"type": "FeatureCollection", "features": []},
        {"type": "Feature", "properties": {}, "geometry": None},
    ],
)
def test_empty_geometry(obj):
    with pytest.raises(errors.EmptyGeometryError, match="(?i)expected .*(polygon|feature).* got (an empty|null)"):
        as_domain(obj)


def test_collection_of_several_features_points_to_the_batch_api():
    feature = {"type": "Feature", "properties": {}, "geometry": EXPECTED.__geo_interface__}
    with pytest.raises(errors.InputError, match="exactly one feature, got 3 features.*batch API"):
        as_domain({"type": "FeatureCollection", "features": [feature] * 3})


def test_empty_parts_and_holes_are_dropped():
    domain = as_domain("MULTIPOLYGON (((30 10, 40 40, 20 40, 10 20, 30 10)), EMPTY)")
    assert len(domain.polygon.geoms) == 1
    assert as_domain("POLYGON ((60 280, 260 180, 60 80, 60 280), EMPTY)").ring_names == ("outer",)


# ---------------------------------------------------------------------------------------------
# refusals: what was expected, what was found, where


def test_self_crossing_names_point_and_edges():
    with pytest.raises(errors.SelfIntersectionError) as info:
        as_domain("POLYGON ((0 40, 0 0, 40 40, 40 0, 0 40))")
    message = str(info.value)
    assert "ring 0 'outer' (shell of part 0): expected a simple ring" in message
    assert "crosses itself at (20, 20)" in message
    # edge 1 runs (0,0)->(40,40), edge 3 runs (40,0)->(0,40): they cross at (20, 20)
    assert "edges 1 (vertex 1 -> 2) and 3 (vertex 3 -> 0)" in message
    assert info.value.point == (20.0, 20.0)


def test_self_touching_names_the_vertices():
    ring = "340 320, 340 200, 200 280, 200 80, 340 200, 340 20, 60 20, 60 340, 340 320"
    with pytest.raises(errors.SelfIntersectionError, match=r"touches itself at \(340, 200\), on vertices 1 and 4"):
        as_domain(f"POLYGON (({ring}))")


def test_self_touching_hole_and_vertex_numbering_as_given():
    # duplicates before the touching vertex: numbering stays the user's
    with pytest.raises(errors.SelfIntersectionError) as info:
        as_domain([SHELL, [(1, 1), (1, 1), (2, 1.5), (1, 2), (3, 2), (2, 1.5), (3, 1)]])
    assert "ring 1 'hole-0' (hole of part 0)" in str(info.value)
    assert "vertices 2 and 5" in str(info.value)


@pytest.mark.parametrize(
    "ring, got",
    [
        ([(0, 0), (10, 10), (0, 0)], r"got 2: \(0, 0\), \(10, 10\)"),
        ([(0, 0)] * 5, r"got 1: \(0, 0\)"),
        ([(0, 0), (1, 1)], "got 2"),
        ([(0, 0), (1, 0), (0, 0), (1, 0)], "got 2"),
    ],
)
def test_too_few_vertices(ring, got):
    expected = "ring 0 'outer' .*: expected at least 3 distinct vertices, "
    with pytest.raises(errors.TooFewVerticesError, match=expected + got):
        as_domain(ring)


def test_one_point_hole_is_too_few_vertices():
    with pytest.raises(errors.TooFewVerticesError, match="ring 1 'hole-0' .* got 1: \\(50, 50\\)"):
        as_domain(DATA / "earcut" / "steiner.json")


@pytest.mark.parametrize(
    "ring",
    [
        [(0, 0), (10, 0), (20, 0)],
        [(0, 0), (1, 1), (2, 2), (3, 3)],
        [(0, 0), (1, 1 / 3), (3, 1)],  # collinear up to rounding
        [(0, 0), (1, 0), (0.5, 1e-13)],  # thinner than REL_TOL
    ],
)
def test_zero_area(ring):
    with pytest.raises(errors.ZeroAreaError, match=f"expected a ring enclosing an area, got {len(ring)} vertices on one line"):
        as_domain(ring)


@pytest.mark.parametrize(
    "bad, value",
    [(math.nan, "nan"), (math.inf, "inf"), (-math.inf, "-inf"), (1e80, "1e\\+80")],
)
def test_non_finite_names_the_vertex(bad, value):
    hole = [(1, 1), (1, 2), (2, bad), (2, 1)]
    expected = rf"ring 1 'hole-0' \(hole of part 0\), vertex 2: expected (finite )?coordinates.*got \(2, {value}\)"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # shapely's, on building the test input
        polygon = Polygon(SHELL, [hole])
    with pytest.raises(errors.NonFiniteError, match=expected):
        validate(polygon)


@pytest.mark.parametrize("bad, value", [(math.nan, "nan"), (math.inf, "inf"), (-math.inf, "-inf")])
def test_non_finite_is_refused_while_reading(bad, value):
    # shapely cannot hold a ring starting with NaN, so coordinate readers refuse it themselves
    hole = [(2, bad), (1, 1), (1, 2), (2, 1)]
    with pytest.raises(errors.NonFiniteError, match=rf"coordinates\[1\]\[0\]: expected finite coordinates, got \(2, {value}\)"):
        as_domain([SHELL, hole])
    with pytest.raises(errors.NonFiniteError, match=r"WKT: line 1, column 16: expected finite coordinates, got \(10, nan\)"):
        as_domain("POLYGON ((0 0, 10 NaN, 20 0, 0 10, 0 0))")
    with pytest.raises(errors.NonFiniteError, match=r"JSON text: coordinates\[0\]\[2\]: expected finite"):
        as_domain("[[[0, 0], [1, 0], [NaN, 1]]]")


def test_non_numbers_are_parse_errors():
    for bad in (None, "1", [1, 2]):
        with pytest.raises(errors.ParseError, match=r"coordinates\[0\]\[1\]: expected a vertex \[x, y\] of 2 to 4 numbers"):
            as_domain([[(0, 0), (1, bad), (1, 1)]])


@pytest.mark.parametrize(
    "hole, expected",
    [
        ([(5, 1), (5, 2), (6, 2)], r"got one lying outside it; pass repair=True \(CLI: --repair\)"),
        ([(4, 1), (5, 1), (5, 2)], r"got one lying outside it, touching it at \(4, 1\)"),
        ([(3, 1), (5, 1), (5, 2)], r"got one crossing the shell at \(4, 1\) and 1 more points"),
        ([(1, 0), (2, 0), (2, 1)], r"touching it at isolated points at most, got one touching the shell along a boundary line from"),
        ([(-1, -1), (5, -1), (5, 5), (-1, 5)], "crossing the shell everywhere: the hole encloses the shell"),
    ],
)
def test_hole_against_its_shell(hole, expected):
    start = r"ring 1 'hole-0' \(hole of part 0\): expected a hole inside its shell \(ring 0 'outer' \(shell of part 0\)\)"
    with pytest.raises(errors.HoleError, match=start + ".*" + expected):
        as_domain([SHELL, hole])


@pytest.mark.parametrize(
    "holes, expected",
    [
        ([[(1, 1), (2, 1), (2, 2)], [(2, 1), (3, 1), (2, 2)]], r"touching along a boundary line from .*; merge them"),
        ([HOLE_2x1, [(1.5, 1.2), (2, 1.2), (2, 1.5)]], r"overlapping \(one lies inside the other\)"),
        ([HOLE_2x1, [(2, 1.5), (3.5, 1.5), (3.5, 2.5)]], "overlapping, boundaries meeting at"),
        ([HOLE, HOLE], r"overlapping \(one lies inside the other\)"),
    ],
)
def test_holes_against_each_other(holes, expected):
    start = r"ring 1 'hole-0' \(hole of part 0\) and ring 2 'hole-1' \(hole of part 0\): expected holes without overlap, meeting at isolated points at most, got them "
    with pytest.raises(errors.HoleError, match=start + expected):
        as_domain([SHELL, *holes])


def test_parts_touching_at_a_point_are_fine():
    domain = as_domain("MULTIPOLYGON (((110 110, 70 200, 150 200, 110 110)), ((110 110, 150 20, 70 20, 110 110)))")
    assert_normalised(domain)
    assert len(domain.polygon.geoms) == 2


@pytest.mark.parametrize(
    "second, expected",
    [
        ([(2, 1), (6, 1), (6, 2), (2, 2)], r"overlapping; pass repair=True \(CLI: --repair\)"),
        ([(1, 1), (2, 1), (2, 2)], "overlapping \\(one inside the other\\)"),
        ([(4, 0), (6, 0), (6, 3), (4, 3)], "sharing a boundary segment along a boundary line from .*; merge them"),
    ],
)
def test_parts_overlapping_or_sharing_an_edge(second, expected):
    start = "parts 0 and 1: expected parts meeting at isolated points at most, got them "
    with pytest.raises(errors.SelfIntersectionError, match=start + expected) as info:
        as_domain([[SHELL], [second]])
    assert info.value.point is not None


def test_sliver_vertex_near_an_edge():
    ring = [(0, 0), (1, 0), (1, 1), (0.5, 3e-14), (0, 1)]
    with pytest.raises(errors.SliverError) as info:
        as_domain(ring, tolerance=0)
    message = str(info.value)
    assert f"at least {REL_TOL:g} x the part's scale (1e-12; its extent, or its largest coordinate if larger)" in message
    assert "got vertex 3 of ring 0 'outer' (shell of part 0) at (0.5, 3e-14) only 3e-14 from edge 0 (vertex 0 -> 1)" in (
        message
    )
    assert info.value.point == (0.5, 3e-14)


def test_sliver_near_duplicate_vertices():
    ring = [(0, 0), (1, 0), (1, 1), (1 + 1e-15, 1 + 1e-15), (0, 1)]
    with pytest.raises(errors.SliverError, match=r"got vertex [23] of ring 0 .* from vertex [23] of ring 0"):
        as_domain(ring, tolerance=0)
    with pytest.warns(errors.MergeWarning, match=r"1 vertices moved onto a vertex closer than that, at \(1, 1\)"):
        merged = as_domain(ring)  # merged by default
    assert len(merged.rings()[0][1]) == 4 and merged.polygon.area == pytest.approx(1.0, abs=1e-14)


def test_sliver_parts_nearly_touching():
    parts = [[SHELL], [[(4 + 1e-13, 0), (6, 0), (6, 3)]]]
    expected = "parts 0 and 1: expected parts that touch or stay at least .* apart, got them 1e-13 apart"
    with pytest.raises(errors.SliverError, match=expected):
        as_domain(parts, tolerance=0)
    with pytest.warns(errors.MergeWarning, match="1 vertices moved"):
        merged = as_domain(parts)  # the parts now touch at (4, 0)
    a, b = merged.polygon.geoms
    assert a.touches(b) and shapely.get_coordinates(a.intersection(b)).tolist() == [[4, 0]]


def test_coordinates_within_the_triangulator_range():
    assert_normalised(as_domain(np.array(SHELL) * 1e70))
    assert_normalised(as_domain(np.array(SHELL) * 1e-70))
    with pytest.raises(errors.NonFiniteError, match="vertex 1: expected coordinates within \\+-1e\\+75, got \\(4e\\+75, 0\\)"):
        as_domain(np.array(SHELL) * 1e75)
    with pytest.raises(errors.ZeroAreaError, match="expected a ring at least 1e-75 across, got one 4e-76 across"):
        as_domain(np.array(SHELL) * 1e-76)


def test_tolerance_is_relative_to_the_extent():
    tiny = np.array([(0, 0), (1, 0), (1, 1), (0.5, 3e-4), (0, 1)]) * 1e-9  # same shape, far above REL_TOL
    assert_normalised(as_domain(tiny))
    huge = np.array([(0, 0), (1, 0), (1, 1), (0.5, 3e-14), (0, 1)]) * 1e9
    with pytest.raises(errors.SliverError):
        as_domain(huge, tolerance=0)


def test_slivers_are_measured_against_the_coordinates_too():
    # 9e-9 across at x = 4, two vertices 1.5e-16 (one unit of rounding there) apart: Triangle
    # ran out of precision on it; the part's extent alone would call that 1.7e-8 of it
    tiny = "POLYGON ((4.000000000000001 0, 4.000000008704322 2.2225781714723194e-9, 4.000000000000001 1.5012352280237647e-16, 4.000000000000001 0))"
    with pytest.raises(errors.SliverError, match=r"at least 1e-12 x the part's scale \(4e-12; .* only 1.45e-16 from vertex 0"):
        as_domain(tiny, tolerance=0)


def test_every_error_is_an_autoquad_value_error():
    for exc in (errors.SliverError, errors.HoleError, errors.ParseError, errors.FormatError):
        assert issubclass(exc, errors.AutoquadError) and issubclass(exc, ValueError)


# ---------------------------------------------------------------------------------------------
# normalisation


def test_orientation_shell_ccw_hole_cw_first_vertex_kept():
    cw_shell, ccw_hole = SHELL[::-1], HOLE[::-1]
    domain = as_domain([cw_shell, ccw_hole])
    assert_normalised(domain)
    shell, hole = rings_of(domain)
    assert tuple(shell[0]) == cw_shell[0] and tuple(hole[0]) == ccw_hole[0]
    assert domain.polygon.equals(EXPECTED)


def test_closing_and_consecutive_duplicates_removed():
    ring = [(0, 0), (0, 0), (4, 0), (4, 3), (4, 3), (4, 3), (0, 3), (0, 0), (0, 0)]
    (shell,) = rings_of(as_domain(ring))
    assert shell.tolist() == [[0, 0], [4, 0], [4, 3], [0, 3]]


def test_collinear_vertices_are_kept():
    square_with_midpoints = [(0, 0), (1, 0), (2, 0), (2, 1), (2, 2), (1, 2), (0, 2), (0, 1)]
    assert len(rings_of(as_domain(square_with_midpoints))[0]) == 8
    assert len(rings_of(as_domain(DATA / "hexagon.geojson"))[0]) == 8
    assert len(rings_of(as_domain(DATA / "nonconvex-9gon.geojson"))[0]) == 10


def test_z_is_dropped_and_varying_z_warns():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        flat = as_domain("POLYGON Z ((0 0 5, 1 0 5, 1 1 5, 0 0 5))")
    assert rings_of(flat)[0].shape == (3, 2)
    with pytest.warns(UserWarning, match="varying z .*dropped"):
        tilted = as_domain({"type": "Polygon", "coordinates": [[[0, 0, 0], [1, 0, 1], [1, 1, 2]]]})
    assert tilted.polygon.area == pytest.approx(0.5)
    assert as_domain("POLYGON M ((0 0 7, 1 0 8, 1 1 9, 0 0 7))").polygon.area == pytest.approx(0.5)
    assert as_domain("POLYGON ZM ((0 0 1 7, 1 0 1 8, 1 1 1 9, 0 0 1 7))").polygon.area == pytest.approx(0.5)


# ---------------------------------------------------------------------------------------------
# names


def _named_edges(ring: list, names: list) -> dict:
    """{frozenset of the two end points: name} for the edges of a ring as given (zero-length skipped)."""
    n = len(ring) - (ring[0] == ring[-1])
    ends = [(tuple(ring[s]), tuple(ring[(s + 1) % n])) for s in range(n)]
    return {frozenset(pair): names[s] for s, pair in enumerate(ends) if pair[0] != pair[1]}


def assert_edge_names_follow(domain: Domain, rings: list, names: list) -> None:
    """Domain.edge_names[r][s] names the edge from vertex s to s+1 of Domain.rings()[r]: the same
    pair of points carried that name as given."""
    for r, xy in enumerate(rings_of(domain)):
        expected = _named_edges([tuple(map(float, p)) for p in rings[r]], names[r])
        ends = [(tuple(xy[s]), tuple(xy[(s + 1) % len(xy)])) for s in range(len(xy))]
        got = {frozenset(pair): domain.edge_names[r][s] for s, pair in enumerate(ends)}
        assert got == expected


@pytest.mark.parametrize(
    "rings",
    [
        [SHELL, HOLE],  # already normalised
        [SHELL[::-1], HOLE[::-1]],  # both reversed
        [[(0, 0), (0, 0), (4, 0), (4, 3), (0, 3), (0, 0)], HOLE],  # duplicate and closing vertex
        [[(0, 3), (4, 3), (4, 3), (4, 0), (0, 0), (0, 0), (0, 0)], [(1, 1), (2, 1), (2, 1), (2, 2), (1, 2), (1, 1)]],
    ],
)
def test_edge_names_follow_reversal_and_duplicate_removal(rings):
    names = [[f"r{r}e{s}" for s in range(len(ring) - (ring[0] == ring[-1]))] for r, ring in enumerate(rings)]
    geometry = {"type": "Polygon", "coordinates": rings}
    feature = {"type": "Feature", "properties": {"edge_names": names}, "geometry": geometry}
    domain = as_domain(feature)
    assert_edge_names_follow(domain, rings, names)
    assert domain.properties["edge_names"] == names


def test_edge_names_of_the_l_shape_file():
    domain = as_domain(DATA / "l-shape-hole.geojson")
    assert domain.ring_names == ("outer", "hole")
    assert domain.edge_names[1] is None
    shell = rings_of(domain)[0]
    assert dict(zip(domain.edge_names[0], map(tuple, shell.tolist()))) == {
        "bottom": (0, 0), "right": (2, 0), "step-top": (2, 1), "step-right": (1, 1), "top": (1, 2), "left": (0, 2),
    }


@st.composite
def messy_star(draw):
    """A star polygon given with a random start, direction and duplicated vertices, plus names."""
    n = draw(st.integers(3, 12))
    radii = draw(st.lists(st.floats(0.3, 1.0), min_size=n, max_size=n))
    angles = 2 * np.pi * np.arange(n) / n
    ring = [(float(r * np.cos(a)), float(r * np.sin(a))) for r, a in zip(radii, angles)]
    start = draw(st.integers(0, n - 1))
    ring = ring[start:] + ring[:start]
    if draw(st.booleans()):
        ring = ring[::-1]
    repeats = draw(st.lists(st.integers(1, 3), min_size=n, max_size=n))
    ring = [p for p, k in zip(ring, repeats) for _ in range(k)]
    if draw(st.booleans()):
        ring.append(ring[0])
    return ring


@settings(max_examples=60, deadline=None)
@given(messy_star())
def test_edge_names_follow_any_messy_ring(ring):
    names = [[f"e{s}" for s in range(len(ring) - (ring[0] == ring[-1]))]]
    domain = validate(Polygon(ring), {"edge_names": names})
    assert_normalised(domain)
    assert len(rings_of(domain)[0]) == len(set(ring))
    assert_edge_names_follow(domain, [ring], names)


@pytest.mark.parametrize(
    "props, message",
    [
        ({"ring_names": ["a"]}, r"properties.ring_names: expected a list of 2 names \(one per ring\), got 1 names"),
        ({"ring_names": ["a", 3]}, r"properties.ring_names\[1\]: expected a string, got 3"),
        ({"ring_names": "ab"}, "expected a list of 2 names .*got \"ab\""),
        ({"edge_names": [None]}, r"properties.edge_names: expected a list of 2 entries .* got 1 entries"),
        (
            {"edge_names": [["a", "b", "c"], None]},
            r"properties.edge_names\[0\] \(ring 0 'outer' .*\): expected 4 names, one per edge as given, got 3 names",
        ),
        ({"edge_names": [None, ["a", "b", "c", 7]]}, r"properties.edge_names\[1\] .*\[3\]: expected a string, got 7"),
    ],
)
def test_name_lengths_are_validated(props, message):
    with pytest.raises(errors.OptionError, match=message):
        validate(EXPECTED, props)


def test_default_names_number_holes_over_all_parts():
    far_shell = [(10, 0), (14, 0), (14, 3), (10, 3)]
    far_hole = [(11, 1), (11, 2), (12, 2), (12, 1)]
    domain = as_domain([[SHELL, HOLE], [far_shell, far_hole]])
    assert domain.ring_names == ("outer", "hole-0", "outer", "hole-1")


# ---------------------------------------------------------------------------------------------
# the paper's domains and the project's shapes: known areas


@pytest.mark.parametrize(
    "name, area, n_vertices",
    [
        ("quadrilateral", 75.0, 4),
        ("triangle", math.sqrt(3) / 4, 3),
        ("hexagon", 0.535, 8),
        ("nonconvex-9gon", 0.48125, 10),
        ("l-shape-hole", 2.75, 6),
        ("star40", 8 * math.sin(math.pi / 20), 40),
    ],
)
def test_data_domains(name, area, n_vertices):
    domain = as_domain(DATA / f"{name}.geojson")
    assert_normalised(domain)
    assert domain.polygon.area == pytest.approx(area, rel=1e-12)
    assert len(rings_of(domain)[0]) == n_vertices


# ---------------------------------------------------------------------------------------------
# real polygons: earcut and polylabel fixtures


FIXTURES = sorted((DATA / "earcut").glob("*.json")) + sorted((DATA / "polylabel").glob("*.json"))


def _shapely_verdict(rings: list) -> bool:
    """GEOS-valid, from shapely alone."""
    try:
        return Polygon(rings[0], rings[1:]).is_valid
    except ValueError:  # a ring shapely cannot even build (1-point "holes")
        return False


def _triangulated_area(domain: Domain) -> float:
    """Area of a constrained triangulation of the domain by ``triangle`` (the C library downstream),
    fed the front's cleaned PSLG (touching rings share a vertex)."""
    points, tris, *_ = triangulate(domain, min_angle=20.0)
    a, b, c = (points[tris[:, k]] for k in range(3))
    u, v = b - a, c - a
    return 0.5 * np.abs(u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]).sum()


@pytest.mark.parametrize("path", FIXTURES, ids=lambda p: f"{p.parent.name}/{p.stem}")
def test_real_fixture_is_meshable_domain_or_clear_refusal(path):
    rings = json.loads(path.read_text())
    valid = _shapely_verdict(rings)
    try:
        domain = as_domain(path)
    except errors.AutoquadError as exc:
        assert isinstance(exc, errors.InputError)
        assert "ring" in str(exc) or "part" in str(exc)
        assert not valid, "refused a valid polygon"
        return
    assert valid
    assert_normalised(domain)
    assert domain.polygon.area == pytest.approx(Polygon(rings[0], rings[1:]).area, rel=1e-12)
    assert _triangulated_area(domain) == pytest.approx(domain.polygon.area, rel=1e-9)


# ---------------------------------------------------------------------------------------------
# GEOS validity cases


def _geos_cases():
    for name in ("TestValid.xml", "TestIsValid.xml"):
        for k, case in enumerate(ET.parse(DATA / "geos" / name).getroot().iter("case")):
            expected = case.find("test/op").text.strip() == "true"
            wkt, desc = case.find("a").text.strip(), case.find("desc").text.strip()
            yield pytest.param(wkt, expected, desc, id=f"{name[:-4]}-{k}")


# GEOS's reason in the case description -> the errors we may raise for it
REASONS = {
    "self-intersection": (errors.SelfIntersectionError, errors.HoleError, errors.ZeroAreaError),
    "too few distinct points": (errors.TooFewVerticesError,),
    "invalid point": (errors.NonFiniteError,),
    "hole outside shell": (errors.HoleError,),
    "nested holes": (errors.HoleError,),
    "interior disconnected": (errors.HoleError,),
    "nested shells": (errors.SelfIntersectionError,),
}


@pytest.mark.parametrize("wkt, geos_valid, desc", list(_geos_cases()))
def test_geos_validity_cases(wkt, geos_valid, desc):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        reference = shapely.from_wkt(wkt)
    if reference.geom_type not in ("Polygon", "MultiPolygon"):
        with pytest.raises(errors.GeometryTypeError, match=f"got a {reference.geom_type.upper()}"):
            as_domain(wkt)
        return
    if not geos_valid:
        with pytest.raises(errors.InputError) as info:
            as_domain(wkt)
        allowed = [cls for reason, classes in REASONS.items() if reason in desc for cls in classes]
        assert isinstance(info.value, tuple(allowed or [errors.InputError])), desc
        return
    # GEOS-valid: we accept, except for our documented stricter rule (nothing to mesh)
    if reference.is_empty:
        with pytest.raises(errors.EmptyGeometryError):
            as_domain(wkt)
    else:
        domain = as_domain(wkt)
        assert_normalised(domain)
        assert domain.polygon.equals(_without_empty_parts(reference))


def _without_empty_parts(geom):
    """The geometry without empty parts or holes (GEOS predicates can crash on those)."""
    parts = [p for p in getattr(geom, "geoms", [geom]) if not p.is_empty]
    return MultiPolygon([Polygon(p.exterior, [r for r in p.interiors if not r.is_empty]) for p in parts])


# ---------------------------------------------------------------------------------------------
# anything else: only our errors, never shapely's or json's

_LEAF = st.one_of(st.none(), st.booleans(), st.integers(-5, 5), st.floats(), st.text(max_size=3))
_TREE = st.recursive(
    _LEAF,
    lambda inner: st.one_of(
        st.lists(inner, max_size=5),
        st.dictionaries(st.sampled_from(["type", "coordinates", "features", "geometry", "properties"]), inner, max_size=3),
    ),
    max_leaves=30,
)
_GEOJSON = st.builds(
    lambda kind, coords: {"type": kind, "coordinates": coords},
    st.sampled_from(["Polygon", "MultiPolygon", "Feature", "FeatureCollection", "Point"]),
    _TREE,
)
_WKT = st.text(alphabet="POLYGNMUTZE()., 0123456789-e\n", max_size=40).map(lambda s: "POLYGON" + s)
_RINGS = st.lists(st.lists(st.lists(st.floats(-3, 3, width=16), min_size=2, max_size=2), max_size=6), min_size=1, max_size=3)


@settings(max_examples=300, deadline=None)
@given(st.one_of(_TREE, _GEOJSON, _WKT, _RINGS, st.text(max_size=20)))
@example("\x00\\")
@example("a\x00.wkt")
def test_any_input_gives_a_valid_domain_or_an_autoquad_error(obj):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warnings.simplefilter("ignore", errors.AutoquadWarning)  # merged near-duplicates, named
        try:
            domain = as_domain(obj)
        except errors.AutoquadError:
            return
    assert_normalised(domain)
