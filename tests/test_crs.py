"""Coordinate reference systems: read from the input, projected with to_crs, carried by the mesh
into its files, and the size warnings (present where the size cannot be meant, absent otherwise)."""

import json
import sys
import warnings

import numpy as np
import pytest
import shapely

import autoquad
import autoquad.io as aio
from autoquad import crs as aqcrs
from autoquad.crs import SizeWarning
from autoquad.errors import DependencyError, NonFiniteError, OptionError, ParseError, SelfIntersectionError
from autoquad.readers import Feature, read, read_feature

pyproj = pytest.importorskip("pyproj")

SQUARE = "POLYGON ((0 0, 1000 0, 1000 1000, 0 1000, 0 0))"


@pytest.fixture(scope="module")
def countries():
    return {f.id: f for f in read("data/countries.geojson")}


@pytest.fixture(scope="module")
def boroughs():
    return {f.properties["BoroName"]: f for f in read("data/nybb.geojson")}


@pytest.fixture(scope="module")
def manhattan(boroughs):
    """Manhattan validated once, in its CRS (NY Long Island, US survey feet)."""
    return autoquad.as_domain(boroughs["Manhattan"])


def projected_area(geometry, source, target):
    """The area of ``geometry`` projected by pyproj and shapely alone (the reference)."""
    transformer = pyproj.Transformer.from_crs(source, target, always_xy=True)
    return shapely.transform(geometry, lambda xy: np.column_stack(transformer.transform(xy[:, 0], xy[:, 1]))).area


# --------------------------------------------------------------------------------------------
# names


@pytest.mark.parametrize(
    "given, kept",
    [(None, None), ("", None), (4326, "EPSG:4326"), ("epsg:2263", "EPSG:2263"),
     ("urn:ogc:def:crs:EPSG::2263", "EPSG:2263"), ("urn:ogc:def:crs:OGC:1.3:CRS84", "OGC:CRS84"),
     ("+proj=utm +zone=32 +datum=WGS84", "+proj=utm +zone=32 +datum=WGS84")],
)
def test_normalise_keeps_a_crs_as_text(given, kept):
    assert aqcrs.normalise(given) == kept


def test_normalise_takes_a_pyproj_crs_and_refuses_other_objects():
    assert aqcrs.normalise(pyproj.CRS.from_epsg(32632)) == "EPSG:32632"
    with pytest.raises(OptionError, match="crs: expected a CRS"):
        aqcrs.normalise(3.5)


def test_geojson_crs_member_is_the_features_crs(boroughs):
    assert {f.crs for f in boroughs.values()} == {"EPSG:2263"}
    collection = {
        "type": "FeatureCollection", "crs": {"type": "name", "properties": {"name": "EPSG:3857"}},
        "features": [
            {"type": "Feature", "properties": {}, "geometry": json.loads(shapely.to_geojson(shapely.box(0, 0, 1, 1)))},
            {"type": "Feature", "properties": {}, "crs": {"type": "EPSG", "properties": {"code": 32632}},
             "geometry": json.loads(shapely.to_geojson(shapely.box(0, 0, 1, 1)))},
        ],
    }
    assert [f.crs for f in read(collection)] == ["EPSG:3857", "EPSG:32632"]
    assert autoquad.as_domain(collection["features"][1]).crs == "EPSG:32632"


def test_geojson_without_crs_is_unknown_not_wgs84(countries):
    assert countries["ITA"].crs is None
    assert autoquad.as_domain(countries["ITA"]).crs is None


def test_malformed_crs_member_is_a_parse_error_naming_it():
    bad = {"type": "Feature", "properties": {}, "crs": {"type": "link", "properties": {"href": "x"}},
           "geometry": json.loads(shapely.to_geojson(shapely.box(0, 0, 1, 1)))}
    with pytest.raises(ParseError, match=r"GeoJSON\.crs: expected a named CRS"):
        autoquad.as_domain(bad)
    members = read({"type": "FeatureCollection", "features": [bad]})
    assert isinstance(members[0].error, ParseError)  # one bad member fails alone


def test_vector_file_crs_comes_through_pyogrio(tmp_path):
    raw = pytest.importorskip("pyogrio.raw")
    path = tmp_path / "p.gpkg"
    wkb = np.array([shapely.to_wkb(shapely.box(500000, 0, 501000, 1000))], dtype=object)
    raw.write(str(path), wkb, [], [], geometry_type="Polygon", crs="EPSG:32632")
    assert read(path)[0].crs == "EPSG:32632"
    assert autoquad.mesh(path, divisions=1).crs == "EPSG:32632"


def test_explicit_crs_overrides_the_inputs(manhattan):
    assert autoquad.as_domain(manhattan, crs="EPSG:2908").crs == "EPSG:2908"
    assert autoquad.as_domain("POLYGON ((0 0, 1 0, 1 1, 0 0))", crs=4326).crs == "EPSG:4326"


# --------------------------------------------------------------------------------------------
# projecting


@pytest.mark.parametrize("iso, zone", [("ITA", "EPSG:32633"), ("CHL", "EPSG:32719"), ("MDG", "EPSG:32738"),
                                       ("JPN", "EPSG:32653")])
def test_countries_to_utm_keep_pyproj_shapelys_projected_area(countries, iso, zone):
    feature = countries[iso]
    mesh = autoquad.mesh(feature, crs="EPSG:4326", to_crs="utm")
    assert mesh.crs == zone  # the zone of the centre, as pyproj's own UTM query finds it
    info = pyproj.database.query_utm_crs_info(
        datum_name="WGS 84",
        area_of_interest=pyproj.aoi.AreaOfInterest(*shapely.centroid(shapely.envelope(read_feature(feature).geometry)).coords[0] * 2),
    )
    assert zone in {f"{i.auth_name}:{i.code}" for i in info}
    expected = projected_area(read_feature(feature).geometry, "EPSG:4326", zone)
    assert shapely.area(shapely.polygons(mesh.points[mesh.corners])).sum() == pytest.approx(expected, rel=1e-9)
    assert mesh.domain.area == pytest.approx(expected, rel=1e-12)


def test_manhattan_to_utm_18n_keeps_projected_area_and_square_feet(boroughs, manhattan):
    domain = autoquad.as_domain(manhattan, to_crs="EPSG:32618")
    geometry = read_feature(boroughs["Manhattan"]).geometry
    assert domain.crs == "EPSG:32618" and domain.ring_names == manhattan.ring_names
    assert domain.polygon.area == pytest.approx(projected_area(geometry, "EPSG:2263", "EPSG:32618"), rel=1e-12)
    # US survey feet to metres; both projections distort areas by less than 0.2 % here
    assert domain.polygon.area == pytest.approx(geometry.area * (1200 / 3937) ** 2, rel=2e-3)
    assert autoquad.as_domain(domain, to_crs="EPSG:32618").polygon is domain.polygon  # already there
    lonlat = autoquad.as_domain(domain, to_crs="EPSG:4326")
    assert autoquad.as_domain(lonlat, to_crs="EPSG:32618").polygon.area == pytest.approx(domain.polygon.area, rel=1e-9)
    mesh = autoquad.mesh(shapely.simplify(geometry, 50), crs="EPSG:2263", to_crs="utm")
    assert mesh.crs == "EPSG:32618"
    assert shapely.area(shapely.polygons(mesh.points[mesh.corners])).sum() == pytest.approx(
        projected_area(shapely.simplify(geometry, 50), "EPSG:2263", "EPSG:32618"), rel=1e-9
    )


def test_to_crs_without_a_known_source_crs_says_to_pass_crs(countries):
    with pytest.raises(OptionError, match="declares no CRS; pass crs="):
        autoquad.mesh(countries["ITA"], to_crs="utm")


def test_unknown_crs_is_an_option_error():
    with pytest.raises(OptionError, match="to_crs: expected a CRS pyproj knows"):
        autoquad.mesh(SQUARE, crs="EPSG:32632", to_crs="EPSG:999999")


def test_vertex_the_projection_cannot_map_is_named():
    polar = shapely.Polygon([(0, 80), (10, 80), (10, 91), (0, 90)])  # no Mercator y beyond the pole
    with pytest.raises(NonFiniteError, match=r"vertex \(10, 91\)"):
        autoquad.mesh(polar, crs="EPSG:4326", to_crs="EPSG:3857")


def test_polygon_invalid_only_after_projecting_says_so(countries):
    with pytest.raises(SelfIntersectionError, match="after projecting from EPSG:4326 to EPSG:"):
        autoquad.mesh(countries["FJI"], crs="EPSG:4326", to_crs="utm")  # parts meet across the antimeridian


def test_missing_pyproj_names_the_pip_install(monkeypatch, countries):
    monkeypatch.setitem(sys.modules, "pyproj", None)
    with pytest.raises(DependencyError, match=r"to_crs='EPSG:32632' needs the optional package pyproj.*autoquad\[geo\]"):
        autoquad.mesh(countries["ITA"], crs="EPSG:4326", to_crs="EPSG:32632")
    assert aqcrs.is_geographic("EPSG:4326") is True  # known without pyproj
    assert aqcrs.is_geographic("EPSG:32632") is None
    assert autoquad.mesh(SQUARE, crs="EPSG:32632").crs == "EPSG:32632"  # tagging needs no pyproj


# --------------------------------------------------------------------------------------------
# the CRS travels with the mesh


def test_every_stage_keeps_the_crs():
    coarse = autoquad.coarse_mesh(autoquad.as_domain(SQUARE, crs="EPSG:32632"), front="pair", smooth=True)
    assert coarse.crs == "EPSG:32632"
    fine = autoquad.upgrade(autoquad.refine(autoquad.align(coarse), divisions=2), "quad9")
    assert fine.crs == "EPSG:32632"
    assert fine.replace(points=fine.points + 1).crs == "EPSG:32632"
    assert autoquad.manual([[0, 0], [1, 0], [1, 1], [0, 1]], [[0, 1, 2, 3]]).crs is None
    assert "crs: EPSG:32632" in repr(fine)


@pytest.mark.parametrize("suffix", [".npz", ".json", ".msh", ".vtu", ".xdmf"])
def test_files_keep_the_crs(tmp_path, suffix):
    mesh = autoquad.mesh(SQUARE, kind="quad9", divisions=2, crs="urn:ogc:def:crs:EPSG::32632")
    path = aio.write(mesh, tmp_path / f"m{suffix}")
    assert aio.read(path).crs == "EPSG:32632"
    assert aio.read(aio.write(mesh.replace(crs=None), tmp_path / f"n{suffix}")).crs is None


@pytest.mark.parametrize("form", ["json", "md", "html"])
def test_quality_reports_name_the_crs(tmp_path, form):
    from autoquad.report import write_report

    for crs, shown in (("EPSG:32632", "EPSG:32632"), (None, "unknown")):
        path = tmp_path / f"r.{form}"
        summary = write_report(autoquad.mesh(SQUARE, divisions=2, crs=crs), path)
        assert summary["mesh"]["crs"] == crs
        text = path.read_text()
        if form == "json":
            assert json.loads(text)["mesh"]["crs"] == crs
        else:
            assert "coordinates (CRS)" in text and shown in text


def test_pyvista_grid_holds_the_crs_as_field_data():
    pv = pytest.importorskip("pyvista")
    grid = autoquad.mesh(SQUARE, divisions=2, crs="EPSG:32632").to_pyvista()
    assert isinstance(grid, pv.UnstructuredGrid) and grid.field_data["crs"][0] == "EPSG:32632"
    assert "crs" not in autoquad.mesh(SQUARE, divisions=2).to_pyvista().field_data


def test_other_readers_see_the_crs_where_the_format_holds_it(tmp_path, session):
    meshio = pytest.importorskip("meshio")
    wkt = pyproj.CRS.from_epsg(2263).to_wkt()
    mesh = autoquad.mesh(SQUARE, kind="quad4", divisions=2, crs=wkt)
    vtu = aio.write(mesh, tmp_path / "m.vtu")
    assert bytes(meshio.read(vtu).field_data["crs"]).decode() == wkt
    msh = aio.write(mesh, tmp_path / "m.msh")
    assert meshio.read(msh).points.shape[0] == mesh.n_points  # the extra section is skipped
    session.clear()
    session.open(str(msh))
    assert len(session.model.mesh.getNodes()[0]) == mesh.n_points
    assert aio.read(msh).crs == wkt  # multi-line-free WKT survives as one JSON line
    import xml.etree.ElementTree as ET

    xdmf = aio.write(mesh, tmp_path / "m.xdmf")
    infos = {i.get("Name"): i.get("Value") for i in ET.parse(xdmf).getroot().find("Domain").findall("Information")}
    assert infos["crs"] == wkt  # where dolfinx's read_information("crs") looks


# --------------------------------------------------------------------------------------------
# size warnings


def test_size_in_metres_on_longitude_latitude_warns_naming_degrees_and_to_crs(countries):
    with pytest.warns(SizeWarning, match=r"degrees.*to_crs='utm' \(here EPSG:32633\)"):
        autoquad.plan(countries["ITA"], size=50_000)


def test_geographic_crs_with_any_size_warns(countries):
    with pytest.warns(SizeWarning, match="geographic"):
        autoquad.plan(countries["ITA"], size=0.5, crs="EPSG:4326")
    with pytest.warns(SizeWarning, match="a size function is in degrees"):
        autoquad.plan(countries["ITA"], size=lambda xy: np.full(len(xy), 0.5), crs="OGC:CRS84")


def test_size_larger_than_a_projected_domain_warns_without_blaming_degrees(manhattan):
    with pytest.warns(SizeWarning, match=r"larger than the domain itself .*\(CRS EPSG:2263\)") as caught:
        aqcrs.check_size(manhattan.polygon, 1e6, manhattan.crs)
    assert "degrees" not in str(caught[0].message)
    with pytest.warns(SizeWarning, match="check the units"):
        autoquad.plan(SQUARE, size=5000)


def test_the_warning_points_at_the_callers_line(countries):
    with pytest.warns(SizeWarning) as caught:
        autoquad.mesh(SQUARE, size=5000)
    assert caught[0].filename == __file__


def test_no_warning_for_sensible_sizes(countries, manhattan):
    with warnings.catch_warnings():
        warnings.simplefilter("error", SizeWarning)
        autoquad.plan(SQUARE, size=100)  # engineering coordinates, sized sensibly
        autoquad.plan("POLYGON ((0 0, 1 0, 1 1, 0 1, 0 0))", size=0.1)  # fits lon/lat, yet sized below the domain
        autoquad.plan(countries["ITA"], size=0.5)  # no CRS declared: cannot tell degrees
        autoquad.plan(countries["ITA"], size=50_000, crs="EPSG:4326", to_crs="utm")
        autoquad.plan(countries["ITA"], divisions=2, crs="EPSG:4326")  # divisions are no length
        aqcrs.check_size(manhattan.polygon, 2000, manhattan.crs)


# --------------------------------------------------------------------------------------------
# batches and the command line


def test_mesh_many_and_run_batch_project_every_feature(countries, tmp_path):
    feats = [countries[k] for k in ("ITA", "CHL", "MDG")]
    results = autoquad.mesh_many(feats, jobs=0, crs="EPSG:4326", to_crs="utm")
    assert [r.mesh.crs for r in results] == ["EPSG:32633", "EPSG:32719", "EPSG:32738"]
    source = tmp_path / "three.geojson"
    source.write_text(json.dumps({"type": "FeatureCollection", "crs": {"type": "name", "properties": {"name": "EPSG:4326"}},
                                  "features": [json.loads(shapely.to_geojson(read_feature(f).geometry)) for f in feats]}))
    summary = autoquad.batch.run_batch([source], tmp_path / "out", jobs=0, to_crs="EPSG:3035")
    assert summary.counts()["ok"] == 3
    assert {aio.read(tmp_path / "out" / r.output).crs for r in summary.results} == {"EPSG:3035"}


def test_cli_crs_and_to_crs(tmp_path, countries, capsys):
    from autoquad.cli import main

    source = tmp_path / "italy.geojson"
    source.write_text(shapely.to_geojson(read_feature(countries["ITA"]).geometry))
    out = tmp_path / "italy.npz"
    assert main(["mesh", str(source), "-o", str(out), "--crs", "EPSG:4326", "--to-crs", "utm"]) == 0
    assert aio.read(out).crs == "EPSG:32633"
    capsys.readouterr()
    assert main(["report", str(source), "--crs", "EPSG:4326", "--to-crs", "EPSG:3035", "--format", "json"]) == 0
    assert json.loads(capsys.readouterr().out)["mesh"]["elements"] > 0
    assert main(["batch", str(source), "--out", str(tmp_path / "b"), "--jobs", "0", "--quiet",
                 "--crs", "EPSG:4326", "--to-crs", "EPSG:3035"]) == 0
    assert aio.read(next((tmp_path / "b").glob("*.npz"))).crs == "EPSG:3035"


def test_feature_digest_changes_with_its_crs_only_when_it_has_one():
    plain = Feature(0, None, "x", "POLYGON ((0 0, 1 0, 1 1, 0 0))")
    tagged = Feature(0, None, "x", "POLYGON ((0 0, 1 0, 1 1, 0 0))", crs="EPSG:4326")
    assert plain.digest() != tagged.digest()
    assert plain.digest() == Feature(0, None, "y", "POLYGON ((0 0, 1 0, 1 1, 0 0))").digest()
