"""The reader registry (autoquad.readers): a registered suffix or type is used, an unknown suffix
names the known ones, collections become features whose geometry is parsed when used, and every
feature of a file keeps its place and its error."""

from __future__ import annotations

import json

import numpy as np
import pytest
import shapely

from autoquad import errors, readers
from autoquad.geometry import as_domain
from autoquad.readers import Feature, read, read_features, read_geometry, register, registry

SQUARE = [[0, 0], [2, 0], [2, 2], [0, 2], [0, 0]]


@pytest.fixture
def clean_registry(monkeypatch):
    """Registrations made by a test are undone after it."""
    monkeypatch.setattr(registry, "_TYPES", dict(registry._TYPES))
    monkeypatch.setattr(registry, "_SUFFIXES", dict(registry._SUFFIXES))


def read_pts(path, where=None):
    """A made-up format: one 'x y' vertex per line, '#' comments, one polygon per file."""
    rows = [line.split() for line in path.read_text().splitlines() if line.strip() and not line.startswith("#")]
    return [Feature(0, path.stem, str(path), shapely.Polygon(np.array(rows, float)), {"lines": len(rows)})]


class Ring:
    """A made-up in-memory type: a ring of vertices."""

    def __init__(self, xy):
        self.xy = xy


class SubRing(Ring):
    """Registered by name below, as a class of a package not imported yet would be."""


def read_ring(obj, where=None):
    return [Feature(0, None, where or "Ring", shapely.Polygon(obj.xy))]


def test_a_reader_registered_for_a_new_suffix_is_used(tmp_path, clean_registry):
    path = tmp_path / "square.pts"
    path.write_text("# a square\n0 0\n2 0\n2 2\n0 2\n")
    with pytest.raises(errors.FormatError, match=r"got suffix '\.pts'"):
        as_domain(path)
    register(read_pts, suffixes=(".PTS",))
    assert ".pts" in readers.suffixes()
    domain = as_domain(path)
    assert domain.polygon.area == pytest.approx(4.0) and domain.properties == {"lines": 4}
    assert as_domain(str(path)).polygon.area == pytest.approx(4.0)  # a string naming the file too
    (tmp_path / "other.wkt").write_text("POLYGON ((0 0, 1 0, 0 1, 0 0))")
    feats = read_features([tmp_path])  # folders hold every registered suffix, sorted by name
    assert [(f.index, f.id) for f in feats] == [(0, "other"), (1, "square")]


def test_an_unknown_suffix_names_the_known_ones(tmp_path):
    path = tmp_path / "shape.xyz"
    path.write_text("0 0\n1 0\n0 1\n")
    with pytest.raises(errors.FormatError) as info:
        read(path)
    message = str(info.value)
    assert "got suffix '.xyz'" in message
    for suffix in readers.suffixes():
        assert suffix in message
    assert "pip install autoquad[gis]" in message  # the optional ones say what they need
    with pytest.raises(errors.FormatError, match=r"\.wkt, \.geojson, \.json"):
        as_domain(str(tmp_path / "missing.xyz"))


def test_a_reader_registered_for_a_type_and_for_a_lazy_class_name(clean_registry):
    with pytest.raises(errors.GeometryTypeError, match="got Ring"):
        as_domain(Ring(SQUARE))
    register(read_ring, types=(Ring,))
    assert as_domain(Ring(SQUARE)).polygon.area == pytest.approx(4.0)

    assert as_domain(SubRing(SQUARE)).polygon.area == pytest.approx(4.0)  # found through the MRO
    register(lambda obj, where=None: read_ring(Ring(obj.xy[:-2] + [obj.xy[0]])), types=(f"{__name__}.SubRing",))
    assert as_domain(SubRing(SQUARE)).polygon.area == pytest.approx(2.0)  # the most derived class wins


def test_collections_keep_every_feature_with_its_place_and_error(tmp_path):
    features = [
        {"type": "Feature", "id": 7, "properties": {"a": 1}, "geometry": {"type": "Polygon", "coordinates": [SQUARE]}},
        {"type": "Feature", "properties": {}, "geometry": {"type": "Polygon", "coordinates": [[[0, 0], [1, "a"], [1, 1]]]}},
        5,
        {"type": "Polygon", "coordinates": [SQUARE]},
        {"type": "Feature", "properties": 3, "geometry": None},
        {"type": "Feature", "properties": None, "geometry": None},
    ]
    path = tmp_path / "c.geojson"
    path.write_text(json.dumps({"type": "FeatureCollection", "features": features}))
    feats = read(path)
    assert [f.index for f in feats] == list(range(6))
    assert [f.source for f in feats] == [f"{path}#{k}" for k in range(6)]
    assert feats[0].id == "7" and feats[0].properties == {"a": 1}
    assert isinstance(feats[0].geometry, dict)  # parsed when used, not when read
    assert as_domain(feats[0]).polygon.area == pytest.approx(4.0)
    assert as_domain(feats[3]).polygon.area == pytest.approx(4.0)  # a bare geometry member
    with pytest.raises(errors.ParseError, match=r"c\.geojson\.features\[1\]\.geometry\.coordinates\[0\]\[1\]: expected a vertex"):
        as_domain(feats[1])
    assert isinstance(feats[2].error, errors.ParseError) and "features[2]: expected a GeoJSON Feature" in str(feats[2].error)
    assert "features[4].properties: expected an object or null" in str(feats[4].error)
    with pytest.raises(errors.EmptyGeometryError, match=r"features\[5\]\.geometry: expected a Polygon .* got null"):
        read_geometry(feats[5])
    with pytest.raises(errors.InputError, match="exactly one feature, got 6 features"):
        as_domain(path)


def test_wkt_file_text_is_never_taken_for_a_path_and_keeps_its_lines(tmp_path):
    (tmp_path / "a.wkt").write_text("POLYGON ((0 0, 1 0, 0 1, 0 0))")
    named = tmp_path / "b.wkt"
    named.write_text(str(tmp_path / "a.wkt"))  # the text of b.wkt is a path: still read as WKT
    with pytest.raises(errors.ParseError, match=r"b\.wkt: malformed WKT at line 1, column 1"):
        as_domain(named)
    late = tmp_path / "c.wkt"
    late.write_text("\n\nPOLYGON ((0 0, 1 0 1, 0 1, 0 0))\n")
    (feature,) = read_features([late])
    with pytest.raises(errors.ParseError, match=r"c\.wkt: malformed WKT at line 3, column 16"):
        as_domain(feature)  # the same message in a batch as for the file alone


def test_a_folder_or_file_that_cannot_be_read_is_one_feature_with_its_error(tmp_path):
    (tmp_path / "good.json").write_text(json.dumps([SQUARE]))
    (tmp_path / "bad.geojson").write_bytes(b"\xff\xfe")
    (tmp_path / "empty.geojson").write_text('{"type": "FeatureCollection", "features": []}')
    feats = read_features([tmp_path, tmp_path / "good.json"])
    assert [(f.index, f.id) for f in feats] == [(0, "bad"), (1, "good"), (2, "good")]
    assert isinstance(feats[0].error, errors.ParseError) and "UTF-8" in str(feats[0].error)
    assert as_domain(feats[1]).polygon.area == pytest.approx(4.0)  # a coordinate list in a .json file
    with pytest.raises(errors.EmptyGeometryError, match="expected one feature, got an empty collection"):
        as_domain(tmp_path / "empty.geojson")


def test_vector_file_of_one_feature_reads_as_a_polygon(tmp_path):
    pyogrio = pytest.importorskip("pyogrio")
    path = tmp_path / "one.gpkg"
    geometry = np.array(shapely.to_wkb([shapely.box(0, 0, 3, 1)]), dtype=object)
    pyogrio.raw.write(str(path), geometry=geometry, field_data=[np.array(["strip"])], fields=["id"],
                      geometry_type="Polygon", crs="EPSG:3857", driver="GPKG")
    (feature,) = read(path)
    assert feature.id == "strip" and isinstance(feature.geometry, bytes)
    domain = as_domain(path)
    assert domain.polygon.area == pytest.approx(3.0) and domain.properties == {"id": "strip"}


def test_reading_a_vector_file_without_pyogrio_names_the_install(tmp_path, monkeypatch):
    import builtins

    real_import = builtins.__import__

    def no_pyogrio(name, *args, **kwargs):
        if name.startswith("pyogrio"):
            raise ImportError(name)
        return real_import(name, *args, **kwargs)

    path = tmp_path / "x.gpkg"
    path.write_bytes(b"")
    monkeypatch.setattr(builtins, "__import__", no_pyogrio)
    with pytest.raises(errors.InputError, match=r"pip install autoquad\[gis\]"):
        read(path)
