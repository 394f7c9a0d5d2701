"""Triangle's .poly files: regions as Triangle assigns them, holes, .node files, errors with line numbers."""

import numpy as np
import pytest
import triangle

import autoquad
from autoquad.errors import FormatError, ParseError
from autoquad.partition import as_partition
from autoquad.readers import read

# two unit squares side by side; a square hole in the right one; regions 1 and 2.5
TWO_SQUARES = """\
# vertices: number, x, y, one attribute, a boundary marker
12 2 1 1
1 0 0 0 1
2 1 0 0 1
3 2 0 0 1
4 2 1 0 1
5 1 1 0 1
6 0 1 0 1

7 1.25 0.25 0 0
8 1.75 0.25 0 0
9 1.75 0.75 0 0
10 1.25 0.75 0 0
11 0.5 0.5 0 0   # an isolated vertex
12 5 5 0 0       # and one far off
# segments
11 1
1 1 2 1
2 2 3 1
3 3 4 1
4 4 5 1
5 5 6 1
6 6 1 1
7 2 5 0
8 7 8 0
9 8 9 0
10 9 10 0
11 10 7 0
1
1 1.5 0.5
2
1 0.5 0.5 1 0.1
2 1.9 0.1 2.5 -1
"""


def poly_file(tmp_path, text, name="m.poly"):
    path = tmp_path / name
    path.write_text(text)
    return path


def triangle_areas(vertices, segments, holes, regions):
    """Area per regional attribute of Triangle's own triangulation of the PSLG (switches p and A)."""
    pslg = dict(vertices=vertices, segments=segments, holes=holes, regions=regions)
    out = triangle.triangulate(pslg, "pAQ")
    xy = out["vertices"][out["triangles"]]
    d1, d2 = xy[:, 1] - xy[:, 0], xy[:, 2] - xy[:, 0]
    area = 0.5 * np.abs(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0])
    attr = out["triangle_attributes"][:, 0]
    return {f"{a:g}": float(area[attr == a].sum()) for a in np.unique(attr)}


def test_regions_and_holes_as_triangle_assigns_them(tmp_path):
    features = read(poly_file(tmp_path, TWO_SQUARES))
    assert [f.id for f in features] == ["1", "2.5"]
    assert [f.properties["attribute"] for f in features] == [1.0, 2.5]
    vertices = np.array([[0, 0], [1, 0], [2, 0], [2, 1], [1, 1], [0, 1], [1.25, 0.25], [1.75, 0.25], [1.75, 0.75], [1.25, 0.75]])
    segments = np.array([[0, 1], [1, 2], [2, 3], [3, 4], [4, 5], [5, 0], [1, 4], [6, 7], [7, 8], [8, 9], [9, 6]])
    want = triangle_areas(vertices, segments, [[1.5, 0.5]], [[0.5, 0.5, 1, 0.1], [1.9, 0.1, 2.5, -1]])
    assert {f.id: f.geometry.area for f in features} == pytest.approx(want, rel=1e-12)
    assert len(features[1].geometry.interiors) == 1


def test_a_poly_file_meshes_as_regions(tmp_path):
    path = poly_file(tmp_path, TWO_SQUARES)
    mesh = autoquad.mesh(path, "quad9", regions=True)
    assert mesh.region_names == ("1", "2.5")
    assert mesh.interface_names == ("1|2.5",) and mesh.ring_names == ("outer", "hole-0")
    assert mesh.domain.area == pytest.approx(2.0 - 0.25)
    border = mesh.points[mesh.boundary("1|2.5").nodes]
    assert np.allclose(border[:, 0], 1.0) and np.ptp(border[:, 1]) == pytest.approx(1.0)


def test_without_regions_the_file_is_one_polygon_named_after_it(tmp_path):
    text = TWO_SQUARES[: TWO_SQUARES.index("2\n1 0.5 0.5")]
    path = poly_file(tmp_path, text, "plate.poly")
    (feature,) = read(path)
    assert feature.id == "plate" and feature.geometry.area == pytest.approx(1.75)
    mesh = autoquad.mesh(path)  # one feature: meshes as one polygon
    assert mesh.ring_names == ("outer", "hole-0")


def test_faces_reached_by_no_region_point_take_attribute_zero_and_dangling_segments_are_left_out(tmp_path):
    text = TWO_SQUARES.replace("2 1.9 0.1 2.5 -1\n", "").replace("\n2\n1 0.5 0.5 1 0.1", "\n1\n1 0.5 0.5 1 0.1")
    text = text.replace("11 1\n", "12 1\n").replace("11 10 7 0\n", "11 10 7 0\n12 11 12 0\n")
    with pytest.warns(UserWarning, match="2 segment lines bound no face"):
        features = read(poly_file(tmp_path, text))
    assert [f.id for f in features] == ["0", "1"]


def test_vertices_may_come_from_the_node_file_and_be_numbered_from_zero(tmp_path):
    (tmp_path / "sq.node").write_text("4 2 0 0\n0 0 0\n1 3 0\n2 3 2\n3 0 2\n")
    path = poly_file(tmp_path, "0 2 0 0\n4 0\n0 0 1\n1 1 2\n2 2 3\n3 3 0\n0\n", "sq.poly")
    (feature,) = read(path)
    assert feature.geometry.area == pytest.approx(6.0)
    (tmp_path / "sq.node").unlink()
    with pytest.raises(FormatError, match=r"sq.poly: expected the vertices in .*sq.node .*no such file"):
        read(path)


@pytest.mark.parametrize(
    "text, message",
    [
        ("3 2 0 0\n1 0 0\n2 1 0\n", r"line 3 .*expected vertex 2|end of the file"),
        ("3 2 0 0\n1 0 0\n2 1 0\n3 0 x\n", r"line 4: expected vertex 2: .* as numbers, got '3 0 x'"),
        ("3 2 0 0\n1 0 0\n2 1 0\n3 0 1\n3 0\n1 1 2\n2 2 3\n3 3 4\n0\n", r"line 8: expected segment endpoints among the vertices 1..3, got 3 4"),
        ("3 3 0 0\n", r"expected the vertex header <#vertices> 2 <#attributes> <0\|1>, got 3 3 0 0"),
        ("3 2 0 0\n1 0 0\n2 1 0\n3 0 1\n3 0\n1 1 2\n2 2 3\n3 3 1\n", r"expected the hole count, got the end of the file"),
        ("3 2 0 0\n1 0 0\n2 1 0\n3 nan 1\n", r"line 4: expected finite coordinates"),
    ],
    ids=["truncated", "not a number", "bad endpoint", "dimension", "no holes line", "nan"],
)
def test_malformed_files_say_where(tmp_path, text, message):
    with pytest.raises(autoquad.AutoquadError, match=message):
        read(poly_file(tmp_path, text))


def test_a_parse_error_is_an_input_error(tmp_path):
    with pytest.raises(ParseError):
        as_partition(poly_file(tmp_path, "4 2 0\n"))
