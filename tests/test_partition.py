"""Polygon collections meshed as regions: shared borders meshed once, every kind, snapping, sizes."""

import json
import warnings

import numpy as np
import pytest
import shapely

import autoquad
from autoquad.boundary import interface_pairs
from autoquad.check import element_areas
from autoquad.errors import InputError, OptionError, OverlapError, SnapWarning
from autoquad.partition import as_partition
from autoquad.smooth import smooth
from partitions import boroughs, collection, continent, jittered, parcels, south_america, voronoi

PARTITIONS = {
    "voronoi": lambda: voronoi(20),
    "parcels": parcels,
    "boroughs": boroughs,
    "south america": south_america,
}


def region_polygons(obj):
    """The input polygons of a collection, in region order."""
    if isinstance(obj, dict):
        return [shapely.geometry.shape(f["geometry"]) for f in obj["features"]]
    return list(obj)


def assert_regions_are_the_input(mesh, polygons, rtol=1e-9):
    """Every region's elements cover exactly its polygon, and every border between two regions is
    an interface of the same length as the polygons' common boundary."""
    area = element_areas(mesh.points, mesh.corners)
    per_region = np.bincount(mesh.regions, weights=area, minlength=len(polygons))
    assert per_region == pytest.approx([p.area for p in polygons], rel=rtol)
    pairs, which = interface_pairs(mesh)  # check() has verified each edge lies between its two regions
    ends = mesh.points[mesh.interface_edges]
    length = np.bincount(which, weights=np.linalg.norm(ends[:, 1] - ends[:, 0], axis=1), minlength=len(pairs))
    boundaries = np.array([p.boundary for p in polygons])
    shared = shapely.length(shapely.intersection(boundaries[pairs[:, 0]], boundaries[pairs[:, 1]]))
    assert length == pytest.approx(shared, rel=1e-9)


@pytest.mark.parametrize("front", ["pair", "split"])
@pytest.mark.parametrize("name", sorted(PARTITIONS))
def test_a_partition_meshes_into_one_conforming_mesh_with_its_regions(name, front):
    obj = PARTITIONS[name]()
    mesh = autoquad.mesh(obj, regions=True, front=front)  # checked
    polygons = region_polygons(obj)
    assert len(mesh.region_names) == len(polygons)
    assert_regions_are_the_input(mesh, polygons)
    assert mesh.domain.area == pytest.approx(shapely.union_all(polygons).area, rel=1e-12)
    touching = {tuple(sorted((i, j))) for i, j in zip(*shapely.STRtree(polygons).query(polygons, predicate="intersects"))
                if i != j and shapely.intersection(polygons[i].boundary, polygons[j].boundary).length > 0}
    assert len(mesh.interface_names) == len(touching)
    assert set(mesh.ring_names) >= {"outer"}
    assert (mesh.interface_segment >= 0).all()  # every interface edge knows its border segment


@pytest.mark.parametrize("kind", autoquad.KINDS)
@pytest.mark.parametrize("front", ["pair", "split"])
def test_every_kind_shares_the_border_nodes(kind, front):
    polygons = voronoi(8, seed=2)
    mesh = autoquad.mesh(polygons, kind, divisions=2, regions=True, front=front)
    assert_regions_are_the_input(mesh, polygons)
    p = mesh.order
    for name in mesh.interface_names:
        border = mesh.boundary(name)
        assert border.edges.shape[1] == p + 1
        # every node of the edge (corners and edge nodes) is a node of the cells on both sides
        for side in (border.cells, border.other_cells):
            assert np.isin(border.edges, mesh.cells[side]).all(axis=1).all()


def test_pairing_keeps_regions_apart_and_smoothing_keeps_border_nodes_on_their_border():
    polygons = voronoi(12, seed=4)
    partition = as_partition(polygons)
    coarse = autoquad.coarse_mesh(partition)
    smoothed = smooth(coarse)
    autoquad.check(smoothed)
    assert_regions_are_the_input(smoothed, polygons)
    moved = np.flatnonzero((smoothed.points != coarse.points).any(axis=1))
    on_border = np.unique(smoothed.interface_edges)
    assert np.isin(on_border, moved).any()  # border nodes do slide...
    lines = shapely.linestrings(partition.vertices[partition.segments[partition.sides[:, 1] >= 0]])
    gap = shapely.distance(shapely.points(smoothed.points[on_border])[:, None], lines[None, :]).min(axis=1)
    assert gap.max() < 1e-12  # ...along their border
    ends = np.repeat(smoothed.interface_regions, 2, axis=0)
    nodes = smoothed.interface_edges.ravel()
    meets = [n for n in np.unique(nodes) if len(np.unique(ends[nodes == n])) >= 3]
    assert meets and np.array_equal(smoothed.points[meets], coarse.points[meets])  # where 3 regions meet: fixed


def test_a_t_junction_becomes_a_node_of_both_sides():
    mesh = autoquad.mesh(parcels(), "quad9", regions=True)
    assert mesh.snapped.t_junctions == 3 and mesh.snapped.moved == 0
    for x in (1.0, 2.0, 3.0):  # the corners lying inside a neighbour's edge
        node = np.flatnonzero((np.abs(mesh.points - [x, 1.0]) < 1e-12).all(axis=1))
        assert len(node) == 1
        regions = set(mesh.regions[np.isin(mesh.cells, node).any(axis=1)].tolist())
        assert len(regions) == 3 if x != 2.0 else regions == {0, 1, 3}
    assert_regions_are_the_input(mesh, parcels())


def median_edge(mesh, region):
    ends = mesh.points[mesh.corners[mesh.regions == region]]
    return float(np.median(np.linalg.norm(ends[:, [1, 2, 3, 0]] - ends, axis=2)))


def test_per_region_sizes_give_conforming_counts_across_borders():
    fine, coarse = shapely.box(0, 0, 1, 1), shapely.box(1, 0, 3, 1)
    data = collection([fine, coarse], ["fine", "coarse"])
    data["features"][0]["properties"]["size"] = 0.05
    data["features"][1]["properties"]["size"] = 0.2
    mesh = autoquad.mesh(data, regions=True)  # checked: conforming across the border
    assert 0.04 < median_edge(mesh, 0) < 0.06
    # chords crossing the border share one count, so the coarse side is finer near it
    assert 0.09 < median_edge(mesh, 1) < 0.25 and median_edge(mesh, 1) > 1.8 * median_edge(mesh, 0)
    assert_regions_are_the_input(mesh, [fine, coarse])
    # size= serves the regions without a size property
    data["features"][1]["properties"].pop("size")
    mesh = autoquad.mesh(data, regions=True, size=0.025)
    assert 0.04 < median_edge(mesh, 0) < 0.06 and median_edge(mesh, 1) < 0.04


def test_chords_run_through_the_regions():
    plan = autoquad.plan(voronoi(10, seed=1), regions=True, size=0.02)
    label, _ = autoquad.sizing.chords(plan.coarse)
    regions = plan.coarse.regions
    spans = [len(np.unique(regions[(label == c).any(axis=1)])) for c in np.unique(label)]
    assert max(spans) > 1  # a chord crossing borders gets one count on both sides
    mesh = plan.build()
    assert mesh.n_cells == plan.size[0] and mesh.n_points == plan.size[1]


def test_borders_that_nearly_match_need_snap_and_what_moved_is_reported():
    polygons = jittered(voronoi(15, seed=3), 1e-7)
    with pytest.raises(OverlapError, match=r"regions .* overlapping over an area of .* around \(") as caught:
        autoquad.mesh(polygons, regions=True)
    assert caught.value.point is not None
    with pytest.warns(SnapWarning, match=r"15 regions snapped within 1e-06: \d+ vertices moved .* largest move"):
        mesh = autoquad.mesh(polygons, "quad8", regions=True, snap=1e-6)
    report = mesh.snapped
    assert report.tolerance == 1e-6 and report.merged > 0 and 0 < report.largest <= 4e-7
    assert len(mesh.interface_names) == len(autoquad.mesh(voronoi(15, seed=3), regions=True).interface_names)
    assert mesh.domain.area == pytest.approx(1.0, abs=1e-5)


def test_gaps_within_the_merge_distance_close_by_default_larger_ones_with_snap_and_overlaps_are_refused_where_they_are():
    left = shapely.box(0, 0, 1, 1)
    with pytest.warns(SnapWarning, match=r"snapped within 1e-08: 2 vertices moved .* largest move 1e-09"):
        mesh = autoquad.mesh([left, shapely.box(1 + 1e-9, 0, 2, 1)], regions=True)  # tolerance 1e-8 x extent 1
    assert mesh.interface_names == ("region-0|region-1",) and mesh.snapped.merged == 2
    right = shapely.box(1 + 1e-6, 0, 2, 1)
    apart = autoquad.mesh([left, right], regions=True)
    assert apart.interface_names == () and apart.ring_names == ("outer", "outer") and apart.snapped.moved == 0
    with pytest.warns(SnapWarning, match="2 vertices moved"):
        mesh = autoquad.mesh([left, right], regions=True, snap=1e-5)
    assert mesh.interface_names == ("region-0|region-1",) and mesh.ring_names == ("outer",)
    assert mesh.snapped.largest == pytest.approx(1e-6, rel=1e-3) and mesh.snapped.tolerance == 1e-5
    with pytest.warns(SnapWarning, match=r"within 2e-12: 2 vertices"):  # tolerance=0: rounding only
        mesh = autoquad.mesh([left, shapely.box(1 + 1e-13, 0, 2, 1)], regions=True, tolerance=0)
    assert mesh.interface_names == ("region-0|region-1",)
    overlapping = shapely.box(0.99, 0.2, 2, 0.8)
    with pytest.raises(OverlapError, match=r"'region-0' and 'region-1'.*area of 0\.006 \(about 0\.00984 wide\) around \(0\.99") as caught:
        autoquad.mesh([left, overlapping], regions=True, snap=1e-6)
    assert 0.99 < caught.value.point[0] < 1.0 and 0.2 < caught.value.point[1] < 0.8


def test_africa_shares_its_borders_only_nearly_and_is_joined_by_default():
    from autoquad.errors import MergeWarning

    data = continent("Africa")
    with pytest.warns(SnapWarning, match="51 regions snapped") as caught:
        mesh = autoquad.mesh(data, regions=True, front="split")
    assert any(issubclass(w.category, MergeWarning) for w in caught)  # near-duplicates inside Somalia, ...
    report = mesh.snapped
    assert report.merged == 1 and report.bent == 2 and 0 < report.largest < 1e-12
    assert "SOM" in mesh.region_names and "LSO" in mesh.region_names and "ZAF|LSO" in mesh.interface_names
    area = np.bincount(mesh.regions, weights=element_areas(mesh.points, mesh.corners))
    assert area == pytest.approx([p.area for p in region_polygons(data)], rel=1e-12)
    # against the regions as prepared: Sudan's zero-width spikes along its neighbours removed
    with pytest.warns(SnapWarning):
        prepared = [d.polygon for d in as_partition(data).regions]
    assert_regions_are_the_input(mesh, prepared)


def test_real_borders_pulled_apart_are_joined_by_snap():
    data = boroughs()
    names = [f["id"] for f in data["features"]]
    moved = jittered([shapely.geometry.shape(f["geometry"]) for f in data["features"]], 0.01)  # feet
    with pytest.raises(OverlapError):
        autoquad.mesh(collection(moved, names), regions=True)
    with pytest.warns(SnapWarning, match=r"16 regions snapped within 0\.1: \d+ vertices moved"):
        mesh = autoquad.mesh(collection(moved, names), "quad8", regions=True, snap=0.1)
    assert mesh.interface_names == autoquad.mesh(data, regions=True).interface_names
    assert 0.005 < mesh.snapped.largest < 0.03


def test_a_region_in_another_regions_hole_shares_the_hole_ring():
    ring = shapely.Polygon([(0, 0), (4, 0), (4, 4), (0, 4)], [[(1, 1), (1, 3), (3, 3), (3, 1)]])
    inside = shapely.box(1, 1, 3, 3)
    mesh = autoquad.mesh(collection([ring, inside], ["ring", "core"]), "quad9", regions=True)
    assert mesh.ring_names == ("outer",) and mesh.interface_names == ("ring|core",)
    assert_regions_are_the_input(mesh, [ring, inside])
    # a region inside another without a hole overlaps it
    with pytest.raises(OverlapError, match="'outer' and 'core'"):
        autoquad.mesh(collection([shapely.box(0, 0, 4, 4), inside], ["outer", "core"]), regions=True)


def test_gaps_between_regions_are_holes_of_the_domain():
    frame = [shapely.box(0, 0, 3, 1), shapely.box(0, 2, 3, 3), shapely.box(0, 1, 1, 2), shapely.box(2, 1, 3, 2)]
    mesh = autoquad.mesh(frame, regions=True, front="split")
    assert mesh.ring_names == ("outer", "hole-0")
    assert mesh.domain.area == pytest.approx(8.0)
    assert len(mesh.interface_names) == 4


def test_region_names_come_from_ids_then_names_then_positions():
    data = collection([shapely.box(0, 0, 1, 1), shapely.box(1, 0, 2, 1), shapely.box(2, 0, 3, 1)])
    data["features"][0]["id"] = "first"
    data["features"][1]["properties"]["name"] = "second"
    assert as_partition(data).region_names == ("first", "second", "region-2")
    data["features"][2]["properties"]["name"] = "second"
    with pytest.raises(InputError, match="distinct names.*'second' for features 1 .* and 2"):
        as_partition(data)
    data["features"][2]["properties"]["name"] = "a|b"
    with pytest.raises(InputError, match=r"without '\|'"):
        as_partition(data)


def test_a_bad_region_is_named_in_the_error():
    bowtie = shapely.Polygon([(1, 0), (2, 1), (2, 0), (1, 1)])
    with pytest.raises(InputError, match=r"region 'region-1' \(list\[1\]\): ring 0 .* crosses itself"):
        autoquad.mesh([shapely.box(0, 0, 1, 1), bowtie], regions=True)
    with pytest.raises(OptionError, match="region 'b', property size"):
        data = collection([shapely.box(0, 0, 1, 1), shapely.box(1, 0, 2, 1)], ["a", "b"])
        data["features"][1]["properties"]["size"] = -1
        autoquad.mesh(data, regions=True)


@pytest.mark.parametrize(
    "make",
    [
        lambda p: p,  # list of shapely polygons
        lambda p: shapely.GeometryCollection(p),
        lambda p: shapely.GeometryCollection(p).wkt,
        lambda p: [g.wkt for g in p],
        lambda p: [shapely.geometry.mapping(g) for g in p],
        lambda p: json.dumps({"type": "GeometryCollection", "geometries": [shapely.geometry.mapping(g) for g in p]}),
        lambda p: collection(p),
        lambda p: json.dumps(collection(p)),
        lambda p: [[np.asarray(g.exterior.coords).tolist()] for g in p],  # polygons of rings
    ],
    ids=["list", "GeometryCollection", "WKT collection", "WKT list", "GeoJSON list", "GeoJSON collection text",
         "FeatureCollection", "FeatureCollection text", "coordinates"],
)
def test_every_collection_form_reads_as_regions(make):
    polygons = parcels()
    mesh = autoquad.mesh(make(polygons), regions=True, front="split")
    assert_regions_are_the_input(mesh, polygons)


def test_collection_files_read_as_regions(tmp_path):
    polygons = parcels()
    (tmp_path / "c.wkt").write_text(shapely.GeometryCollection(polygons).wkt)
    (tmp_path / "c.geojson").write_text(json.dumps(collection(polygons, list("abcde"))))
    for path in (tmp_path / "c.wkt", tmp_path / "c.geojson", str(tmp_path / "c.geojson")):
        assert len(as_partition(path).region_names) == 5
    assert as_partition(tmp_path / "c.geojson").region_names == tuple("abcde")


def test_a_vector_layer_reads_as_regions(tmp_path):
    pytest.importorskip("pyogrio")
    from pyogrio.raw import write  # no pandas needed

    polygons = voronoi(6, seed=8)
    path = tmp_path / "cells.gpkg"
    write(path, np.array([shapely.to_wkb(p) for p in polygons], dtype=object), [np.array([f"cell{k}" for k in range(6)])],
          ["id"], geometry_type="Polygon", crs="EPSG:3857")
    mesh = autoquad.mesh(path, regions=True)
    assert mesh.region_names == tuple(f"cell{k}" for k in range(6))
    assert_regions_are_the_input(mesh, polygons, rtol=1e-6)


def test_gmsh_reads_back_the_regions_of_a_meshed_collection(session, tmp_path):
    import autoquad.io

    obj = boroughs()
    mesh = autoquad.mesh(obj, "quad9", regions=True)
    session.clear()
    session.open(str(autoquad.io.write(mesh, tmp_path / "nyc.msh")))
    groups = {session.model.getPhysicalName(d, t): (d, t) for d, t in session.model.getPhysicalGroups()}
    assert set(groups) == {*mesh.boundary_names, *mesh.region_names}
    for r, name in enumerate(mesh.region_names):
        dim, tag = groups[name]
        ids = np.concatenate([session.model.mesh.getElements(2, e)[1][0] for e in session.model.getEntitiesForPhysicalGroup(dim, tag)])
        assert dim == 2 and np.array_equal(np.sort(ids).astype(int) - 1, np.flatnonzero(mesh.regions == r))
    for name in mesh.interface_names:
        dim, tag = groups[name]
        count = sum(len(session.model.mesh.getElements(1, e)[1][0]) for e in session.model.getEntitiesForPhysicalGroup(dim, tag))
        assert dim == 1 and count == len(mesh.boundary(name))


def test_snap_is_only_for_regions_and_must_be_a_distance():
    with pytest.raises(OptionError, match="snap: expected it with regions=True"):
        autoquad.mesh(shapely.box(0, 0, 1, 1), snap=1e-6)
    with pytest.raises(OptionError, match="snap: expected a distance >= 0"):
        autoquad.mesh(parcels(), regions=True, snap=-1.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # nothing moves: no warning
        autoquad.mesh(parcels(), regions=True, snap=1e-9)


def test_one_feature_needs_regions_true_for_a_collection():
    with pytest.raises(InputError, match=r"got 5 features.*regions=True"):
        autoquad.mesh(collection(parcels()))
    mesh = autoquad.mesh(shapely.box(0, 0, 1, 1), regions=True)
    assert mesh.region_names == ("region-0",) and mesh.interface_names == ()


def test_the_command_line_meshes_a_collection_as_regions(tmp_path, capsys):
    from autoquad.cli import main
    import autoquad.io

    source = tmp_path / "cells.geojson"
    source.write_text(json.dumps(collection(jittered(voronoi(6, seed=9), 1e-6), [f"c{k}" for k in range(6)])))
    assert main(["mesh", str(source), "-o", str(tmp_path / "one.msh")]) == 2
    assert "regions=True" in capsys.readouterr().err
    assert main(["mesh", str(source), "--regions", "-o", str(tmp_path / "m.msh")]) == 2
    assert "OverlapError" in capsys.readouterr().err
    assert main(["mesh", str(source), "--regions", "--snap", "1e-5", "--kind", "quad8", "-o", str(tmp_path / "m.msh")]) == 0
    captured = capsys.readouterr()
    assert "6 regions" in captured.out and "SnapWarning: 6 regions snapped within 1e-05" in captured.err
    back = autoquad.io.read(tmp_path / "m.msh")
    assert back.region_names == tuple(f"c{k}" for k in range(6)) and len(back.interface_names) > 0


def test_input_options_apply_to_every_region():
    from autoquad.errors import RepairWarning

    bowtie = shapely.Polygon([(1, 0), (2, 1), (2, 0), (1, 1)])
    with pytest.raises(InputError, match="region 'region-1'.*repair=True"):
        autoquad.mesh([shapely.box(0, 0, 1, 1), bowtie], regions=True)
    with pytest.warns(RepairWarning):
        mesh = autoquad.mesh([shapely.box(0, 0, 1, 1), bowtie], regions=True, repair=True)
    assert mesh.interface_names == ("region-0|region-1",) and mesh.domain.area == pytest.approx(1.5)
    for option in ({"simplify": 0.1}, {"layer": "walls"}):
        with pytest.raises(OptionError, match="expected None with regions=True"):
            autoquad.mesh(parcels(), regions=True, **option)


def test_regions_share_one_crs_and_to_crs_utm_takes_the_zone_of_their_centre():
    pytest.importorskip("pyproj")
    mesh = autoquad.mesh(south_america(), regions=True, crs="EPSG:4326", to_crs="utm", front="split")
    assert mesh.crs == "EPSG:32721"  # the zone (21 S) of the centre of all regions, 58.1 W 21.6 S
    assert len(mesh.region_names) == 13 and mesh.domain.area > 1e13  # square metres
    left, right = collection(parcels()[:1]), collection(parcels()[1:2])
    for data, code in ((left, "EPSG:3857"), (right, "EPSG:32632")):
        data["crs"] = {"type": "name", "properties": {"name": f"urn:ogc:def:crs:{code.replace(':', '::')}"}}
    with pytest.raises(OptionError, match="expected one CRS for all regions, got 2"):
        autoquad.mesh([left, right], regions=True)
    assert autoquad.mesh([left, right], regions=True, crs="EPSG:3857").crs == "EPSG:3857"


def test_a_geodataframe_reads_as_regions_with_its_crs():
    geopandas = pytest.importorskip("geopandas")
    frame = geopandas.GeoDataFrame(geometry=parcels(), index=[f"p{k}" for k in range(5)], crs="EPSG:3857")
    mesh = autoquad.mesh(frame, regions=True, front="split")
    assert mesh.region_names == tuple(f"p{k}" for k in range(5)) and mesh.crs == "EPSG:3857"
    assert_regions_are_the_input(mesh, parcels())


def test_region_meshes_are_proved_through_the_lattice_and_broken_interfaces_are_refused():
    from autoquad.check import _position_tolerance, lattice_proof
    from autoquad.errors import ConformityError

    def proved(m):
        return lattice_proof(m, m.domain, _position_tolerance(m), 1e-9)

    mesh = autoquad.mesh(voronoi(12, seed=6), "quad9", divisions=3, regions=True, check=False)
    assert proved(mesh)
    autoquad.check(mesh, full=True)
    inner = int(np.flatnonzero(~np.isin(mesh.corners, mesh.boundary_edges).any(axis=1))[0])
    other = np.where(np.arange(mesh.n_cells) == inner, (mesh.regions + 1) % len(mesh.region_names), mesh.regions)
    tags = dict(interface_edges=mesh.interface_edges, interface_regions=mesh.interface_regions, lattice=mesh.lattice)
    relabelled = mesh.replace(regions=other, lattice=mesh.lattice)  # interfaces derived again: valid, not the lattice's
    assert not proved(relabelled)
    autoquad.check(relabelled)
    stale = mesh.replace(regions=other, **tags)  # the old interfaces kept: wrong
    lost = mesh.replace(interface_edges=mesh.interface_edges[1:], interface_regions=mesh.interface_regions[1:],
                        lattice=mesh.lattice)
    wrong = mesh.interface_regions.copy()
    wrong[0] = [wrong[0, 0], (wrong[0, 1] + 1) % len(mesh.region_names) or 1]
    mistagged = mesh.replace(interface_edges=mesh.interface_edges, interface_regions=wrong, lattice=mesh.lattice)
    for broken in (stale, lost, mistagged):
        assert not proved(broken)
        with pytest.raises(ConformityError):
            autoquad.check(broken)
