"""Holes touching their shell or each other at points (GEOS-valid): accepted and meshed with one
node at the pinch; GEOS-invalid touches (along a line, cutting the interior apart) refused."""

import json
import pathlib
import warnings
import xml.etree.ElementTree as ET

import numpy as np
import pytest
import shapely
from shapely.geometry import Polygon

import autoquad
from autoquad import errors
from autoquad.check import corner_cross, element_areas
from autoquad.front import triangulate
from autoquad.geometry import as_domain

DATA = pathlib.Path(__file__).resolve().parent.parent / "data"
SQUARE = [(0, 0), (4, 0), (4, 4), (0, 4)]

# name -> (rings, touch points)
TOUCHING = {
    "hole at a shell vertex": ([SQUARE, [(0, 0), (1, 2), (2, 1)]], [(0, 0)]),
    "hole inside a shell edge": ([SQUARE, [(2, 0), (3, 1), (1, 1)]], [(2, 0)]),
    "two holes at a vertex": ([SQUARE, [(1, 1), (2, 1), (2, 2)], [(2, 2), (3, 2), (3, 3)]], [(2, 2)]),
    "shell vertex inside a hole edge": (
        [[(0, 0), (4, 0), (4, 4), (2, 2.5), (0, 4)], [(1, 2.5), (3, 2.5), (2, 1)]],
        [(2, 2.5)],
    ),
    "hole at a shell vertex of one of two parts": (
        [[SQUARE, [(0, 0), (1, 2), (2, 1)]], [[(4, 4), (6, 4), (6, 6)]]],
        [(0, 0)],
    ),
}

# earcut fixtures refused before only because rings touch; GEOS holds them valid
EARCUT_TOUCHING = [
    "boxy", "eberly-3", "hole-touching-outer", "issue119", "issue45", "rain", "self-tangent-1",
    "self-tangent-2", "self-tangent-3", "self-tangent-4", "touching-holes2", "touching-holes3",
    "touching-holes4", "touching-holes5", "touching-holes6", "touching2", "touching3", "touching4",
]


def _reference(rings) -> shapely.MultiPolygon:
    parts = rings if np.ndim(rings[0][0]) == 2 else [rings]
    return shapely.MultiPolygon([Polygon(p[0], p[1:]) for p in parts])


def _touching_rings(geom) -> bool:
    for poly in getattr(geom, "geoms", [geom]):
        lines = [poly.exterior, *poly.interiors]
        if any(a.intersects(b) for i, a in enumerate(lines) for b in lines[i + 1:]):
            return True
    return False


def _geos_touching_cases():
    for name in ("TestValid.xml", "TestIsValid.xml"):
        for k, case in enumerate(ET.parse(DATA / "geos" / name).getroot().iter("case")):
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)
                geom = shapely.from_wkt(case.find("a").text.strip())
            valid = case.find("test/op").text.strip() == "true"
            if valid and not geom.is_empty and geom.geom_type.endswith("Polygon") and _touching_rings(geom):
                yield pytest.param(geom, id=f"{name[:-4]}-{k}")


GEOS_TOUCHING = list(_geos_touching_cases())


def assert_meshed(mesh, polygon):
    """check passes, areas add up to 1e-12, quads CCW, every boundary edge on its tagged input edge."""
    autoquad.check(mesh)
    area = element_areas(mesh.points, mesh.corners).sum()
    assert abs(area - polygon.area) <= 1e-12 * polygon.area
    assert (corner_cross(mesh.points, mesh.corners) > 0).all()
    rings = as_domain(polygon).rings()
    starts = np.concatenate([xy for _, xy in rings])
    ends = np.concatenate([np.roll(xy, -1, axis=0) for _, xy in rings])
    first = np.cumsum([0] + [len(xy) for _, xy in rings])[:-1]
    edge = first[mesh.boundary_ring] + mesh.boundary_segment
    lines = shapely.linestrings(np.stack([starts[edge], ends[edge]], axis=1))
    scale = np.abs(mesh.points).max()  # rounding of interpolated nodes grows with |coordinates|
    for k in range(2):
        ends_xy = mesh.points[mesh.boundary_edges[:, k]]
        assert (shapely.distance(lines, shapely.points(ends_xy)) <= 1e-12 * scale).all()


@pytest.mark.parametrize("front", ["split", "pair"])
@pytest.mark.parametrize("name", list(TOUCHING))
def test_touching_rings_share_one_node(name, front):
    rings, touches = TOUCHING[name]
    polygon = _reference(rings)
    assert polygon.is_valid
    mesh = autoquad.mesh(rings, front=front)
    assert_meshed(mesh, polygon)
    for touch in touches:
        at = np.flatnonzero((mesh.points == touch).all(axis=1))
        assert len(at) == 1, "one node at the pinch"
        used = np.isin(mesh.boundary_edges, at).any(axis=1)
        assert used.sum() == 4, "two boundary edges of each touching ring meet there"
        assert len(np.unique(mesh.boundary_ring[used])) == 2


def test_split_shell_edge_keeps_its_tag():
    rings, _ = TOUCHING["hole inside a shell edge"]
    mesh = autoquad.mesh(rings, front="split")
    bottom = (mesh.points[mesh.boundary_edges, 1] == 0).all(axis=1)
    assert bottom.any()
    assert (mesh.boundary_ring[bottom] == 0).all() and (mesh.boundary_segment[bottom] == 0).all()
    xs = mesh.points[mesh.boundary_edges[bottom]][:, :, 0]
    assert xs.min() == 0 and xs.max() == 4 and (xs == 2).any(axis=1).sum() == 2


@pytest.mark.parametrize("front", ["split", "pair"])
@pytest.mark.parametrize("kind", list(autoquad.KINDS))
@pytest.mark.parametrize("control", [{"divisions": 2}, {"size": 0.7}])
def test_every_kind_with_divisions_and_size(kind, front, control):
    rings, _ = TOUCHING["two holes at a vertex"]
    mesh = autoquad.mesh(rings, kind=kind, front=front, **control)
    assert mesh.kind == kind
    assert_meshed(mesh, _reference(rings))


@pytest.mark.parametrize("front", ["split", "pair"])
@pytest.mark.parametrize("name", EARCUT_TOUCHING)
def test_earcut_touching_fixtures(name, front):
    path = DATA / "earcut" / f"{name}.json"
    rings = json.loads(path.read_text())
    polygon = Polygon(rings[0], rings[1:])
    assert polygon.is_valid and _touching_rings(polygon)
    assert_meshed(autoquad.mesh(path, front=front), polygon)


@pytest.mark.parametrize("front", ["split", "pair"])
@pytest.mark.parametrize("geom", GEOS_TOUCHING)
def test_geos_valid_touching_cases(geom, front):
    assert_meshed(autoquad.mesh(geom, front=front), geom)


def test_there_are_geos_touching_cases():
    assert len(GEOS_TOUCHING) >= 5


@pytest.mark.parametrize(
    "rings, expected",
    [
        ([SQUARE, [(1, 0), (2, 0), (2, 1)]], "got one touching the shell along a boundary line from"),
        ([SQUARE, [(0, 0), (4, 4), (1, 3)]], "got holes cutting it apart near .*Interior is disconnected"),
        ([SQUARE, [(1, 1), (2, 1), (2, 2)], [(2, 1), (3, 1), (2, 2)]], "got them touching along a boundary line"),
        ([SQUARE, [(0, 2), (2, 1.5), (2, 2.5)], [(2, 2.5), (4, 2), (3, 3)]], "got holes cutting it apart"),
    ],
    ids=["hole along a shell edge", "hole across the shell", "holes along an edge", "chain of holes"],
)
def test_geos_invalid_touches_are_refused(rings, expected):
    assert not Polygon(rings[0], rings[1:]).is_valid
    with pytest.raises(errors.HoleError, match=expected):
        as_domain(rings)


@pytest.mark.parametrize("name", ["touching-holes", "outside-ring"])
def test_earcut_fixtures_disconnecting_the_interior_are_refused(name):
    rings = json.loads((DATA / "earcut" / f"{name}.json").read_text())
    assert not Polygon(rings[0], rings[1:]).is_valid
    with pytest.raises(errors.HoleError, match="leave the interior connected"):
        as_domain(DATA / "earcut" / f"{name}.json")


def test_near_miss_is_a_sliver_unless_merged():
    # a hole vertex 1e-13 above the shell edge: no touch, thinner than rounding
    near_edge, near_vertex = [SQUARE, [(2, 1e-13), (3, 1), (1, 1)]], [SQUARE, [(1e-13, 1e-13), (1, 2), (2, 1)]]
    with pytest.raises(errors.SliverError, match=r"vertex 0 of ring 1 'hole-0' .* only 1e-13 from edge 0 \(vertex 0 -> 1\) of ring 0") as info:
        as_domain(near_edge, tolerance=0)
    assert info.value.point == (2, 1e-13)
    with pytest.raises(errors.SliverError, match="from vertex 0 of ring 0"):
        as_domain(near_vertex, tolerance=0)
    # merged by default: the hole touches the shell at one point, which the mesh pinches
    with pytest.warns(errors.MergeWarning, match=r"1 vertices inserted into an edge closer than that, at \(2, 1e-13\)"):
        domain = as_domain(near_edge)
    assert [2, 1e-13] in shapely.get_coordinates(domain.polygon.geoms[0].exterior).tolist()
    with pytest.warns(errors.MergeWarning, match="1 vertices moved"):
        domain = as_domain(near_vertex)
    hole, shell = domain.polygon.geoms[0].interiors[0], domain.polygon.geoms[0].exterior
    assert hole.intersection(shell).equals(shapely.Point(0, 0))
    for rings in (near_edge, near_vertex):
        with pytest.warns(errors.MergeWarning):
            mesh = autoquad.mesh(rings, kind="quad9")
        autoquad.check(mesh, domain=Polygon(rings[0], rings[1:]))


def test_unsafe_triangulator_input_is_refused_before_triangle():
    # unvalidated: a hole lying along the shell edge would give Triangle a repeated segment
    domain = as_domain([SQUARE, [(1, 0), (2, 0), (2, 1)]], check=False)
    with pytest.raises(errors.SliverError, match="got a zero-length or repeated segment at"):
        triangulate(domain)
