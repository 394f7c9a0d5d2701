"""Preparing input: near-duplicates merged by default, repair and simplify on request, and the
checks that hold the result to its input (autoquad.prepare)."""

import csv
import json
import re
import sys
import warnings
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import MultiPolygon, Polygon, shape

import autoquad
from autoquad import errors
from autoquad.cli import main
from autoquad.errors import MergeWarning, RepairWarning, SimplifyWarning
from autoquad.geometry import as_domain
from autoquad.prepare import TOLERANCE, prepare
from autoquad.readers import read_geometry
from conftest import L_SHAPE_WITH_HOLE, star

DATA = Path(__file__).resolve().parents[1] / "data"
quiet = pytest.mark.filterwarnings("ignore::autoquad.errors.AutoquadWarning")


def countries():
    return {f["id"]: f for f in json.loads((DATA / "countries.geojson").read_text())["features"]}


def polygonal_part(geom):
    """The polygons of ``geom`` (what repair keeps of shapely.make_valid's result)."""
    parts = [p for p in shapely.get_parts(shapely.get_parts(geom)) if p.geom_type == "Polygon"]
    return MultiPolygon(parts)


def extent(geom) -> float:
    x0, y0, x1, y1 = geom.bounds
    return max(x1 - x0, y1 - y0)


# --------------------------------------------------------------------------------------------
# options


@pytest.mark.parametrize(
    "options, expected",
    [
        ({"tolerance": -1e-9}, "tolerance: expected a number from 0"),
        ({"tolerance": 0.5}, "tolerance: expected a number from 0 .* to 0.01"),
        ({"tolerance": "1e-8"}, "tolerance"),
        ({"repair": "yes"}, "repair: expected True or False"),
        ({"simplify": -1.0}, "simplify: expected a distance >= 0"),
        ({"simplify": float("nan")}, "simplify"),
    ],
)
def test_bad_options_are_option_errors(options, expected):
    with pytest.raises(errors.OptionError, match=expected):
        autoquad.mesh(L_SHAPE_WITH_HOLE, **options)


def test_valid_input_without_near_duplicates_passes_unchanged():
    with warnings.catch_warnings():
        warnings.simplefilter("error", errors.AutoquadWarning)
        prepared = prepare(L_SHAPE_WITH_HOLE, {"a": 1}, repair=True)
    assert prepared.geometry is L_SHAPE_WITH_HOLE and prepared.changes == () and prepared.properties == {"a": 1}


# --------------------------------------------------------------------------------------------
# near-duplicates merged: the countries refused before


REFUSED_BEFORE = ("SOM", "SOL", "SDN")  # Somalia, Somaliland: 1.1e-13 apart; Sudan: 3.4e-14 from an edge


@pytest.mark.parametrize("iso", REFUSED_BEFORE)
def test_countries_with_near_duplicates_are_merged_and_meshed(iso):
    feature = countries()[iso]
    with pytest.raises(errors.SliverError, match="only [0-9.]+e-1[34] from"):
        as_domain(feature, tolerance=0)  # validation alone refuses them
    with pytest.warns(MergeWarning, match=r"merged near-duplicates closer than the tolerance \(1e-08 x the part's extent\): 1 vertices moved|inserted") as caught:
        mesh = autoquad.mesh(feature, kind="quad9")
    assert re.search(r"at \([0-9.]+, [0-9.]+\)", str(caught[0].message))
    given = shape(feature["geometry"])
    autoquad.check(mesh, domain=given)  # within the merge tolerance of the input
    assert mesh.domain.area == pytest.approx(given.area, rel=1e-12)
    assert shapely.hausdorff_distance(mesh.domain.boundary, given.boundary) < TOLERANCE * extent(given) or iso == "SDN"


def test_merging_needs_only_the_core_dependencies(monkeypatch):
    """scipy is no dependency of autoquad: vertices move onto their cluster's first without it."""
    monkeypatch.setitem(sys.modules, "scipy", None)  # any import of scipy now fails
    monkeypatch.setitem(sys.modules, "scipy.sparse", None)
    ring = [(0, 0), (1, 0), (1, 1), (0.5, 1), (0.5 + 1e-12, 1 + 1e-12), (0, 1)]
    with pytest.warns(MergeWarning, match="1 vertices moved onto a vertex"):
        domain = as_domain(ring)
    assert shapely.get_num_coordinates(domain.polygon) == 6  # five vertices, ring closed


def test_sudan_spikes_thinner_than_the_tolerance_are_removed():
    given = shape(countries()["SDN"]["geometry"])
    with pytest.warns(MergeWarning, match="2 vertices inserted into an edge closer than that, 2 zero-width spikes removed"):
        mesh = autoquad.mesh(given)
    # each spike is 1e-14 wide but 0.8 degrees long: the merged boundary follows one side of it
    assert given.boundary.length - mesh.domain.boundary.length > 1
    autoquad.check(mesh, domain=given)
    with pytest.raises(errors.ConformityError, match="covering the domain's boundary"):
        autoquad.check(mesh, domain=given, tolerance=0)


@quiet
def test_every_country_is_accepted():
    for iso, feature in countries().items():
        domain = as_domain(feature)
        assert domain.polygon.area == pytest.approx(shape(feature["geometry"]).area, rel=1e-9), iso


def test_check_accepts_a_boundary_within_the_tolerance_and_refuses_one_farther_off():
    mesh = autoquad.mesh(Polygon([(0, 0), (2, 0), (2, 1), (0, 1)]), divisions=2)
    node = int(np.flatnonzero(np.isclose(mesh.points[:, 1], 0) & np.isclose(mesh.points[:, 0], 1))[0])
    box = shapely.box(0, 0, 2, 1)
    for offset, passes in ((0.5, True), (2.0, False)):
        points = mesh.points.copy()
        points[node, 1] -= offset * TOLERANCE * 2  # the box is 2 across: TOLERANCE x 2 absolute
        moved = mesh.replace(points=points, domain=None)
        if passes:
            autoquad.check(moved, domain=box)
        else:
            with pytest.raises(errors.ConformityError, match="off it"):
                autoquad.check(moved, domain=box)
        autoquad.check(moved, domain=box, tolerance=4 * TOLERANCE)
        with pytest.raises(errors.MeshError):
            autoquad.check(moved, domain=box, tolerance=0)


def test_a_merge_that_would_break_validity_is_left_as_given_and_named():
    ring = [(0, 0), (1, 0), (1, 1), (0.5, 3e-14), (0, 1)]  # a notch down to 3e-14 above the bottom edge
    with pytest.warns(MergeWarning, match=r"left near-duplicates .* as given at \(0.5, 3e-14\) \(Ring Self-intersection\)"):
        with pytest.raises(errors.SliverError, match="near-duplicates were left as given: .*pass repair=True") as info:
            autoquad.mesh(ring)
    assert info.value.point == (0.5, 3e-14)
    with pytest.warns(RepairWarning, match="after merging near-duplicates .* parts 1 -> 2"), pytest.warns(MergeWarning):
        mesh = autoquad.mesh(ring, repair=True)
    assert len(mesh.domain.geoms) == 2 and mesh.domain.area == pytest.approx(0.5)
    autoquad.check(mesh, domain=Polygon(ring))


def test_a_gap_merged_only_where_it_keeps_the_polygon_valid():
    # two near-duplicates: one merges cleanly, the other would pinch the ring; validation
    # accepts the unmerged one because it is far above REL_TOL
    ring = [(0, 0), (1, 0), (1, 1), (0.5, 5e-9), (0, 1), (-1e-13, 1)]
    with pytest.warns(MergeWarning) as caught:
        domain = as_domain(ring)
    texts = [str(w.message) for w in caught]
    assert any("1 vertices moved" in t for t in texts) and any("left near-duplicates" in t for t in texts)
    assert len(domain.rings()[0][1]) == 5 and [0.5, 5e-9] in domain.rings()[0][1].tolist()


def test_rings_thinner_than_the_tolerance_are_dropped():
    sliver = [(1, 1), (3, 1), (2, 1 + 1e-9)]  # a hole 1e-9 high in a 4 x 4 square
    with pytest.warns(MergeWarning, match="1 rings thinner than that dropped"):
        domain = as_domain([[(0, 0), (4, 0), (4, 4), (0, 4)], sliver])
    assert len(domain.rings()) == 1 and domain.polygon.area == 16
    kept = as_domain([[(0, 0), (4, 0), (4, 4), (0, 4)], sliver], tolerance=1e-12)
    assert len(kept.rings()) == 2


def test_rounding_near_duplicates_merge_whatever_the_extent():
    # make_valid of this ring leaves a part 9e-9 across at x = 4 with vertices 1.5e-16 apart
    ring = [(0, 0), (4, 0), (4.0000000087043217, 2.2225781714723194e-09), (4.000000000000001, 0), (0, 2)]
    with pytest.warns(RepairWarning), pytest.warns(MergeWarning, match="1 rings thinner than that dropped"):
        mesh = autoquad.mesh(ring, repair=True)
    assert len(mesh.domain.geoms) == 1 and mesh.domain.area == pytest.approx(4.0)


def test_names_follow_the_merge():
    props = json.loads((DATA / "l-shape-hole.geojson").read_text())["properties"]
    shell, hole = L_SHAPE_WITH_HOLE.exterior.coords[:-1], L_SHAPE_WITH_HOLE.interiors[0].coords[:-1]
    doubled = [*shell[:3], (shell[2][0] + 1e-12, shell[2][1]), *shell[3:]]  # a near-duplicate of vertex 2
    names = [props["edge_names"][0][:2] + ["dup"] + props["edge_names"][0][2:], props["edge_names"][1]]
    with pytest.warns(MergeWarning):
        domain = as_domain([doubled, hole], properties={"ring_names": props["ring_names"], "edge_names": names})
    reference = as_domain(DATA / "l-shape-hole.geojson")
    assert domain.ring_names == reference.ring_names and domain.edge_names == reference.edge_names


# --------------------------------------------------------------------------------------------
# random near-duplicates of valid polygons


BASES = {"star": star(7, 0.5), "l-hole": L_SHAPE_WITH_HOLE, "square": shapely.box(0, 0, 3, 2)}


@st.composite
def near_duplicates(draw):
    """A valid base polygon with near-duplicate vertices (some ring vertex doubled, moved by
    eps in a random direction) and a triangle hole or a second part whose tip lies eps from the
    shell's bottom edge, every eps below half the merge tolerance."""
    base = BASES[draw(st.sampled_from(sorted(BASES)))]
    size = extent(base)
    eps = st.floats(1e-16, 0.5 * TOLERANCE).map(lambda e: e * size)
    shell = np.asarray(base.exterior.coords)[:-1]
    for k in sorted(draw(st.sets(st.integers(0, len(shell) - 1), max_size=3)), reverse=True):
        angle = draw(st.floats(0, 2 * np.pi))
        twin = shell[k] + draw(eps) * np.array([np.cos(angle), np.sin(angle)])
        shell = np.insert(shell, k + 1, twin, axis=0)
    holes = [np.asarray(r.coords)[:-1] for r in base.interiors]
    parts = [[shell, *holes]]
    lowest = int(np.argmin(shell[:, 1] + 1e-3 * shell[:, 0]))
    a, b = shell[lowest], shell[(lowest + 1) % len(shell)]
    if b[0] - a[0] > 0.5 and abs(b[1] - a[1]) < 1e-9:  # a horizontal bottom edge (square, l-hole)
        x = draw(st.floats(a[0] + 0.2, b[0] - 0.2))
        side = draw(st.sampled_from([1, -1]))  # +1: a hole inside, -1: a part outside
        tip = (x, a[1] + side * draw(eps))
        wing = [(x + 0.1, a[1] + side * 0.1), (x - 0.1, a[1] + side * 0.1)][:: side]
        if side > 0 and not holes:
            parts[0].append(np.array([tip, *wing]))
        elif side < 0:
            parts.append([np.array([tip, *wing])])
    return MultiPolygon([Polygon(p[0], p[1:]) for p in parts])


@quiet
@settings(max_examples=25, deadline=None)
@given(near_duplicates())
def test_near_duplicate_perturbations_mesh_and_pass_the_check_against_the_input(given_polygon):
    mesh = autoquad.mesh(given_polygon, kind="quad8")
    autoquad.check(mesh, domain=given_polygon)
    assert abs(mesh.domain.area - given_polygon.area) <= TOLERANCE * extent(given_polygon) * given_polygon.length


# --------------------------------------------------------------------------------------------
# repair on request


BOWTIE = "POLYGON ((0 0, 2 2, 2 0, 0 2, 0 0))"


def test_invalid_input_is_refused_with_the_repair_hint():
    with pytest.raises(errors.SelfIntersectionError, match=r"crosses itself at \(1, 1\).*; pass repair=True \(CLI: --repair\)"):
        autoquad.mesh(BOWTIE)


def test_repair_makes_a_bowtie_two_triangles():
    with pytest.warns(RepairWarning, match=r"repaired an invalid polygon \(GEOS: Self-intersection\[1 1\]\).*area 0 -> 2, parts 1 -> 2"):
        mesh = autoquad.mesh(BOWTIE, kind="quad9", repair=True)
    expected = polygonal_part(shapely.make_valid(shapely.from_wkt(BOWTIE)))
    assert mesh.domain.normalize().equals(expected.normalize())
    autoquad.check(mesh, domain=expected)
    with pytest.warns(RepairWarning):
        assert as_domain(BOWTIE, repair=True).changes[0].parts == (1, 2)


def test_repair_drops_lines_and_keeps_names():
    spike = [(0, 0), (2, 0), (2, 1), (3, 1), (2, 1), (2, 2), (0, 2)]  # a zero-width spike out of the right side
    names = [[f"e{k}" for k in range(7)]]
    with pytest.warns(RepairWarning, match="1 lines or points dropped"):
        domain = as_domain(spike, properties={"ring_names": ["wall"], "edge_names": names}, repair=True)
    assert domain.polygon.area == 4 and domain.ring_names == ("wall",)
    by_start = dict(zip(map(tuple, domain.rings()[0][1].tolist()), domain.edge_names[0]))
    assert by_start[(0.0, 0.0)] == "e0" and by_start[(0.0, 2.0)] == "e6" and by_start[(2.0, 0.0)] == "e1"


def test_repair_that_leaves_no_area_is_an_empty_geometry_error():
    with pytest.raises(errors.EmptyGeometryError, match="repair .* turns into MultiLineString .* encloses no area"):
        as_domain("POLYGON ((0 0, 10 0, 20 0, 0 0, 0 0))", repair=True)


def test_repair_unites_parts_a_merge_moved_onto_each_other():
    # make_valid cuts this into 8 triangles, merging moves some onto their neighbours; repairing
    # that with make_valid's default (alternating overlaps) lost 1/16 of the area
    shell, hole = [(0, 0), (1, 0), (0, 1), (1, 2)], [(0, 0), (0, 1), (2, 1), (0, 0), (1, 1), (1, 2), (1 + 1.7324909843752725e-08, 2)]
    given = Polygon(shell, [hole])
    with pytest.warns(errors.AutoquadWarning) as caught:
        mesh = autoquad.mesh(given, repair=True)
    assert [w.category for w in caught] == [RepairWarning, MergeWarning, RepairWarning]
    assert "after merging" in str(caught[2].message)
    expected = polygonal_part(shapely.make_valid(given))
    assert mesh.domain.area == pytest.approx(expected.area, rel=1e-8)
    autoquad.check(mesh, domain=expected)


@pytest.mark.parametrize("wkt", ["POLYGON ((1 1, 1 1, 1 1, 1 1), (0 0, 0 1, 1 0, 0 0))", "MULTIPOLYGON (((1 1, 1 1, 1 1, 1 1)), ((0 0, 0 1, 1 0, 0 0)))"])
def test_repair_of_a_shell_collapsed_to_a_point(wkt):
    # make_valid's default raised GEOSException ("Overlay input is mixed-dimension") on the first
    with pytest.raises(errors.TooFewVerticesError, match="repair=True"):
        as_domain(wkt)
    if wkt.startswith("POLYGON"):  # its hole goes with it
        with pytest.raises(errors.EmptyGeometryError, match=r"turns into MultiPolygon \(empty\): it encloses no area"):
            as_domain(wkt, repair=True)
    else:
        with pytest.warns(RepairWarning, match="parts 2 -> 1"):
            assert as_domain(wkt, repair=True).polygon.area == 0.5


def _geos_cases():
    for path in sorted((DATA / "geos").glob("*.xml")):
        for k, case in enumerate(ET.parse(path).getroot().iter("case")):
            text = case.find("a").text.strip()
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)
                geom = shapely.from_wkb(text) if re.fullmatch(r"[0-9A-Fa-f]+", text) else shapely.from_wkt(text)
            if geom.geom_type in ("Polygon", "MultiPolygon") and not geom.is_empty:
                yield pytest.param(geom, id=f"{path.stem}-{k}")


GEOS_CASES = list(_geos_cases())


def test_there_are_geos_cases_of_every_file():
    names = {p.id.rsplit("-", 1)[0] for p in GEOS_CASES}
    assert names == {"TestValid", "TestIsValid", "TestValid2", "TestValid2-big", "makevalid"}
    assert len(GEOS_CASES) >= 300


@quiet
@pytest.mark.parametrize("geom", GEOS_CASES)
def test_every_geos_case_is_meshed_or_repaired_and_meshed(geom):
    """Valid cases mesh as they are, invalid ones with repair=True; refused only: NaN coordinates,
    and input with no area at the merge tolerance (repair leaves lines, or thinner than it)."""
    if not np.isfinite(shapely.get_coordinates(geom)).all():
        with pytest.raises(errors.NonFiniteError):
            as_domain(geom, repair=True)
        return
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        valid = geom.is_valid
    expected = polygonal_part(geom if valid else shapely.make_valid(geom))  # without empty parts
    if not valid:
        try:
            as_domain(geom)
        except errors.InputError as exc:
            assert "repair=True" in str(exc)
    size = extent(geom)
    if expected.is_empty or expected.area <= TOLERANCE * size * expected.length:
        with pytest.raises((errors.EmptyGeometryError, errors.ZeroAreaError)):
            as_domain(geom, repair=True)
        return
    domain = as_domain(geom, repair=True)
    slack = TOLERANCE * size * expected.length  # what merging near-duplicates may change
    assert domain.polygon.area == pytest.approx(expected.area, rel=1e-9, abs=slack)
    assert domain.polygon.symmetric_difference(expected).area <= 1e-9 * expected.area + slack
    assert len(domain.polygon.geoms) == len(expected.geoms)
    if valid and not domain.changes:
        return  # unchanged by preparing: meshed in test_batch's run over data/parcels.geojson
    autoquad.check(autoquad.mesh(domain, check=False), domain=expected)


# --------------------------------------------------------------------------------------------
# simplify on request


def test_simplify_thins_a_dense_outline():
    bronx = shapely.from_wkt((DATA / "bronx-main.wkt").read_text())
    with pytest.warns(SimplifyWarning, match=r"simplified the outline with tolerance 50 .*: vertices 5803 -> [0-9]{3}, area"):
        mesh = autoquad.mesh(bronx, simplify=50.0)
    simplified = shapely.simplify(bronx, 50.0, preserve_topology=True)
    assert mesh.domain.equals(simplified) and len(simplified.exterior.coords) < 1000
    assert shapely.hausdorff_distance(mesh.domain.boundary, bronx.boundary) <= 50.0
    with pytest.warns(SimplifyWarning):
        assert as_domain(bronx, simplify=50.0).changes[0].vertices == (5803, len(simplified.exterior.coords) - 1)


# --------------------------------------------------------------------------------------------
# batch and command line


@quiet
def test_mesh_many_reports_what_preparing_changed():
    results = autoquad.mesh_many([BOWTIE, L_SHAPE_WITH_HOLE, countries()["SOM"]["geometry"]], jobs=0, repair=True)
    assert [r.status for r in results] == ["ok"] * 3
    assert results[0].prepared == {"merged": 0, "repaired": True, "simplified": False, "area_change": 2.0}
    assert results[1].prepared["repaired"] is False and results[1].prepared["area_change"] == 0
    assert results[2].prepared["merged"] == 1
    refused = autoquad.mesh_many([BOWTIE], jobs=0)[0]
    assert refused.status == "failed" and "repair=True" in str(refused.error) and refused.prepared is None


def test_cli_mesh_refuses_then_repairs(tmp_path, capsys):
    src = tmp_path / "bowtie.wkt"
    src.write_text(BOWTIE)
    assert main(["mesh", str(src), "-o", str(tmp_path / "m.npz")]) == 2
    assert "--repair" in capsys.readouterr().err
    assert main(["mesh", str(src), "-o", str(tmp_path / "m.npz"), "--repair", "--kind", "quad8"]) == 0
    err = capsys.readouterr().err
    assert "autoquad: RepairWarning: repaired an invalid polygon" in err and "area 0 -> 2" in err
    assert main(["report", str(src), "--repair", "--format", "json", "-o", str(tmp_path / "r.json")]) == 0
    assert json.loads((tmp_path / "r.json").read_text())["mesh"]["elements"] > 0


def test_cli_tolerance_and_simplify(tmp_path, capsys):
    src = tmp_path / "som.geojson"
    src.write_text(json.dumps(countries()["SOM"]))
    assert main(["mesh", str(src), "-o", str(tmp_path / "m.npz"), "--tolerance", "0"]) == 2
    assert "SliverError" in capsys.readouterr().err
    assert main(["mesh", str(src), "-o", str(tmp_path / "m.npz"), "--simplify", "0.5"]) == 0
    err = capsys.readouterr().err
    assert "SimplifyWarning: simplified the outline with tolerance 0.5" in err


def _parcels():
    return json.loads((DATA / "parcels.geojson").read_text())["features"]


def _geos_invalid(feature) -> bool:
    try:
        geom = read_geometry(feature)[0]
    except errors.InputError:
        return False
    if geom.geom_type not in ("Polygon", "MultiPolygon"):
        return False
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return not geom.is_empty and not geom.is_valid


@quiet
def test_parcels_with_repair_every_polygonal_feature_with_an_area_is_accepted():
    """The parcels GEOS holds invalid (which the default run refuses) are accepted with repair,
    but for those without area; the valid ones mesh by default (test_batch)."""
    invalid = [f for f in _parcels() if _geos_invalid(f)]
    assert len(invalid) >= 75
    refused = {}
    for feature in invalid:
        try:
            domain = as_domain(feature, repair=True)
        except errors.EmptyGeometryError as exc:
            refused[feature["properties"]["id"]] = str(exc)
            continue
        assert domain.changes and domain.changes[0].step == "repair"
    assert len(invalid) - len(refused) == 76
    assert all("encloses no area" in text for text in refused.values()) and len(refused) == 4


def test_cli_batch_repair_fills_the_summary_columns(tmp_path):
    feats = _parcels()
    invalid = [f for f in feats if _geos_invalid(f) and len(json.dumps(f["geometry"])) < 1500]
    others = [f for f in feats if not (f["geometry"] and f["geometry"]["type"] in ("Polygon", "MultiPolygon"))]
    src = tmp_path / "in.geojson"
    src.write_text(json.dumps({"type": "FeatureCollection", "features": invalid[:30] + others[:8]}))
    assert main(["batch", str(src), "--out", str(tmp_path / "out"), "--repair", "--jobs", "0", "--quiet"]) == 1
    with open(tmp_path / "out" / "summary.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    repaired = [r for r in rows if r["repaired"] == "True"]
    assert len(repaired) >= 25 and all(r["status"] == "ok" and r["area_change"] for r in repaired)
    failed = [r for r in rows if r["status"] == "failed"]
    assert {r["error_type"] for r in failed} <= {"GeometryTypeError", "ParseError", "EmptyGeometryError"}
    assert len(failed) == len(rows) - len(repaired) and all(r["repaired"] == "" for r in failed)
    main(["batch", str(src), "--out", str(tmp_path / "out"), "--repair", "--jobs", "0", "--quiet"])
    with open(tmp_path / "out" / "summary.csv", newline="") as f:
        again = list(csv.DictReader(f))  # skipped features keep their columns
    assert [(r["repaired"], r["area_change"]) for r in again] == [(r["repaired"], r["area_change"]) for r in rows]
