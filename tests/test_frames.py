"""GeoDataFrames and GeoSeries into mesh_many and run_batch as they are, results back as a GeoDataFrame."""

import sys

import numpy as np
import pytest
import shapely

import autoquad
from autoquad.batch import run_batch
from autoquad.errors import DependencyError, OptionError
from autoquad.readers import read

gpd = pytest.importorskip("geopandas")


@pytest.fixture(scope="module")
def frame():
    """Five small countries indexed by ISO code, with a missing value and a null geometry added."""
    countries = gpd.read_file("data/countries.geojson").set_index("iso_a3")
    rows = countries.loc[["ITA", "CHL", "MDG", "NZL"]].copy()
    rows["size"] = [50_000.0, np.nan, 100_000.0, 80_000.0]  # metres, once projected
    nothing = gpd.GeoDataFrame({"name": ["nowhere"], "size": [1.0]}, geometry=[None], index=["XXX"], crs=rows.crs)
    return gpd.GeoDataFrame(gpd.pd.concat([rows, nothing]), crs="EPSG:4326")


def test_optional_packages_stay_unimported_until_used():
    import subprocess

    code = (
        "import sys, autoquad; autoquad.mesh('POLYGON ((0 0, 1 0, 1 1, 0 0))', crs='EPSG:4326', size=0.1); "
        "print(*(m in sys.modules for m in ('geopandas', 'pandas', 'pyproj', 'trimesh', 'networkx')))"
    )
    run = subprocess.run([sys.executable, "-W", "ignore", "-c", code], capture_output=True, text=True, check=True)
    assert run.stdout.split() == ["False"] * 5


def test_rows_are_features_with_index_ids_properties_and_the_frames_crs(frame):
    feats = read(frame)
    assert [f.id for f in feats] == ["ITA", "CHL", "MDG", "NZL", "XXX"]
    assert {f.crs for f in feats} == {"EPSG:4326"}
    assert feats[0].properties["name"] == "Italy" and feats[0].properties["size"] == 50_000
    assert feats[1].properties["size"] is None  # NaN is a missing value, not a size
    assert feats[4].geometry is None
    assert feats[2].where == "GeoDataFrame.loc['MDG']"
    series = read(frame.geometry)
    assert [f.id for f in series] == [f.id for f in feats] and series[0].properties == {}


def test_mesh_many_takes_a_geodataframe_projects_it_and_returns_a_geodataframe(frame):
    results = autoquad.mesh_many(frame, jobs=0, to_crs="EPSG:3035", divisions=1)
    assert [r.id for r in results] == ["ITA", "CHL", "MDG", "NZL", "XXX"]
    assert [r.status for r in results] == ["ok", "ok", "ok", "ok", "failed"]
    table = autoquad.to_geodataframe(results)
    assert isinstance(table, gpd.GeoDataFrame) and table.crs == "EPSG:3035"
    assert list(table["id"]) == list(frame.index) and list(table.index) == list(range(5))
    assert table.loc[4, "error_type"] == "EmptyGeometryError" and table.geometry[4] is None
    assert (table["n_elements"][:4] > 0).all() and (table["min_scaled_jacobian"][:4] > 0).all()
    expected = frame.geometry[:4].to_crs("EPSG:3035").area.to_numpy()
    assert np.allclose(table.geometry[:4].area.to_numpy(), expected, rtol=1e-9)  # outlines in the mesh's CRS
    for r in results[:4]:
        assert shapely.area(shapely.polygons(r.mesh.points[r.mesh.corners])).sum() == pytest.approx(r.outline.area, rel=1e-9)


def test_a_geoseries_goes_in_too(frame):
    results = autoquad.mesh_many(frame.geometry[:2], jobs=0, crs="EPSG:4326", to_crs="EPSG:3035")
    assert [r.mesh.crs for r in results] == ["EPSG:3035", "EPSG:3035"]


def test_run_batch_takes_a_geodataframe_and_its_properties(frame, tmp_path):
    summary = run_batch(frame.iloc[:3], tmp_path / "out", jobs=0, to_crs="EPSG:3035", properties=True)
    assert [r.status for r in summary.results] == ["ok", "ok", "ok"]
    assert sorted(p.name for p in (tmp_path / "out").glob("*.npz")) == ["CHL.npz", "ITA.npz", "MDG.npz"]
    table = autoquad.to_geodataframe(summary)
    assert table.crs == "EPSG:3035" and table.geometry.notna().all()
    again = run_batch(frame.iloc[:3], tmp_path / "out", jobs=0, to_crs="EPSG:3035", properties=True)
    assert [r.status for r in again.results] == ["skipped"] * 3  # same rows and options: nothing to redo
    assert autoquad.to_geodataframe(again).geometry.isna().all()


def test_results_in_several_crs_need_one(frame):
    results = autoquad.mesh_many(frame.iloc[:2], jobs=0, to_crs="utm", divisions=1)
    assert [r.crs for r in results] == ["EPSG:32633", "EPSG:32719"]
    with pytest.raises(OptionError, match="expected results in one CRS"):
        autoquad.to_geodataframe(results)
    assert autoquad.to_geodataframe(results, crs="EPSG:32633").crs == "EPSG:32633"


def test_missing_geopandas_names_the_pip_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "geopandas", None)
    with pytest.raises(DependencyError, match=r"to_geodataframe needs the optional package geopandas.*autoquad\[geo\]"):
        autoquad.to_geodataframe([])
