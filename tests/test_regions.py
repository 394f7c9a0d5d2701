"""Regions and interface tags: the data model, refining and upgrading, Mesh.boundary("a|b"), check."""

import numpy as np
import pytest

import autoquad
from autoquad.errors import ConformityError, OptionError
from region_meshes import MESHES, layers, parcels, plate, voronoi


def independent_interfaces(mesh):
    """{(sorted corner pair): (left region, right region)} from a plain loop over the cells."""
    sides = {}
    for c, quad in enumerate(mesh.corners.tolist()):
        for k in range(4):
            a, b = quad[k], quad[(k + 1) % 4]
            sides.setdefault(frozenset((a, b)), []).append((a, b, int(mesh.regions[c])))
    out = {}
    for key, uses in sides.items():
        if len(uses) == 2 and uses[0][2] != uses[1][2]:
            left = min(uses, key=lambda u: u[2])
            out[(left[0], left[1])] = (left[2], max(u[2] for u in uses))
    return out


def test_a_mesh_without_regions_is_one_region_named_domain():
    m = autoquad.mesh("POLYGON ((0 0, 2 0, 2 1, 0 1, 0 0))", divisions=2)
    assert m.region_names == ("domain",)
    assert m.regions.dtype == np.int64 and (m.regions == 0).all() and len(m.regions) == m.n_cells
    assert m.interface_edges.shape == (0, 2) and m.interface_names == ()
    assert m.boundary_names == ("outer",)


def test_regions_without_names_are_named_region_k():
    m = autoquad.Mesh([[0, 0], [1, 0], [2, 0], [0, 1], [1, 1], [2, 1]], [[0, 1, 4, 3], [1, 2, 5, 4]], regions=[0, 2])
    assert m.region_names == ("region-0", "region-1", "region-2")
    assert m.interface_names == ("region-0|region-2",)
    assert m.interface_edges.tolist() == [[1, 4]]  # region 0 (left cell) runs 1 -> 4


@pytest.mark.parametrize("name", sorted(MESHES))
def test_derived_interfaces_are_the_edges_between_regions(name):
    m = MESHES[name]()
    want = independent_interfaces(m)
    got = dict(zip(map(tuple, m.interface_edges.tolist()), map(tuple, m.interface_regions.tolist())))
    assert got == want and len(got) == len(m.interface_edges) > 0
    assert set(m.interface_names) == {f"{m.region_names[a]}|{m.region_names[b]}" for a, b in want.values()}
    assert (m.interface_segment == -1).all()
    autoquad.check(m)


def test_parcels_meet_four_at_a_point():
    m = parcels()
    assert len(m.region_names) == 6 and len(m.interface_names) == 7
    # inner parcel corners: nodes on interfaces of four parcels
    ends = m.interface_edges.ravel()
    pair = np.repeat(m.interface_regions, 2, axis=0)
    for node in np.unique(ends):
        regions = set(pair[ends == node].ravel().tolist())
        assert len(regions) in (2, 4)
    assert sum(len(set(pair[ends == n].ravel().tolist())) == 4 for n in np.unique(ends)) == 2


@pytest.mark.parametrize("kind", autoquad.KINDS)
@pytest.mark.parametrize("name", sorted(MESHES))
def test_regions_and_interfaces_survive_refining_and_upgrading(name, kind):
    coarse = MESHES[name]()
    m = autoquad.upgrade(autoquad.refine(coarse, divisions=3 if kind == "quad4" else 2), kind)
    autoquad.check(m)
    assert m.region_names == coarse.region_names
    assert np.array_equal(m.regions, coarse.regions[m.coarse_cells])
    assert m.interface_names == coarse.interface_names
    for tag in m.interface_names:
        b, b0 = m.boundary(tag), coarse.boundary(tag)
        ends = m.points[b.edges[:, :2]]
        length = np.linalg.norm(ends[:, 1] - ends[:, 0], axis=1).sum()
        ends0 = coarse.points[b0.edges[:, :2]]
        assert length == pytest.approx(np.linalg.norm(ends0[:, 1] - ends0[:, 0], axis=1).sum(), rel=1e-12)
        assert len(b) == len(b0) * (3 if kind == "quad4" else 2)
        # every node of the edge (corner and edge nodes) belongs to both cells: meshed once
        for cells in (b.cells, b.other_cells):
            assert all(np.isin(row, m.cells[c]).all() for row, c in zip(b.edges, cells))
        first, second = tag.split("|")
        assert (m.regions[b.cells] == m.region_names.index(first)).all()
        assert (m.regions[b.other_cells] == m.region_names.index(second)).all()
        # edge nodes lie evenly between the two ends, in Gmsh line order
        t = np.arange(1, m.order) / m.order
        inner = ends[:, :1] + t[None, :, None] * (ends[:, 1:] - ends[:, :1])
        assert np.allclose(m.points[b.edges[:, 2:]], inner, atol=1e-12)


def test_an_interface_runs_with_its_first_region_on_the_left():
    m = autoquad.refine(voronoi(), 2)
    for tag in m.interface_names:
        b = m.boundary(tag)
        a, e = m.points[b.edges[:, 0]], m.points[b.edges[:, 1]]
        for cells, sign in ((b.cells, 1), (b.other_cells, -1)):
            c = m.points[m.corners[cells]].mean(axis=1)
            cross = (e - a)[:, 0] * (c - a)[:, 1] - (e - a)[:, 1] * (c - a)[:, 0]
            assert (sign * cross > 0).all()


def test_outer_tags_have_no_other_side():
    b = layers().boundary("boundary")
    assert (b.other_cells == -1).all() and (b.other_local_edges == -1).all()
    assert len(b) == 20


def test_given_segments_are_kept_through_refining():
    coarse = layers()
    segment = np.arange(len(coarse.interface_edges)) + 10
    given = coarse.replace(interface_edges=coarse.interface_edges[:, ::-1],  # reversed and pairs swapped:
                           interface_regions=coarse.interface_regions[:, ::-1],  # normalised on construction
                           interface_segment=segment)
    assert np.array_equal(given.interface_edges, coarse.interface_edges)
    assert np.array_equal(given.interface_regions, coarse.interface_regions)
    fine = autoquad.upgrade(autoquad.refine(given, 4), "quad9")
    autoquad.check(fine)
    assert np.bincount(fine.interface_segment)[10:].tolist() == [4] * len(segment)
    for s, (a, b) in zip(segment, coarse.points[coarse.interface_edges]):
        ends = fine.points[fine.interface_edges[fine.interface_segment == s]]  # (4, 2, 2) on that coarse edge
        cross = (b - a)[0] * (ends - a)[..., 1] - (b - a)[1] * (ends - a)[..., 0]
        assert np.abs(cross).max() < 1e-12


def test_new_regions_derive_their_interfaces_afresh():
    m = plate()
    swapped = m.replace(regions=1 - m.regions)
    assert len(swapped.interface_edges) == len(m.interface_edges)
    assert np.array_equal(np.sort(swapped.interface_edges, axis=1), np.sort(m.interface_edges[:, ::-1], axis=1))
    one = m.replace(regions=np.zeros(m.n_cells, dtype=int))
    assert one.interface_names == () and one.boundary_names == ("boundary",)
    autoquad.check(swapped)
    autoquad.check(one)


@pytest.mark.parametrize(
    "changes, message",
    [
        (dict(regions=[0, 1]), "expected 24 entries"),
        (dict(regions=np.full(24, 3)), r"region ids in \[0, 2\]"),
        (dict(region_names=("rock", "clay|x", "sand")), "without '\\|'"),
        (dict(region_names=("rock", "rock", "sand")), "distinct names"),
        (dict(region_names=("rock", "clay")), r"region ids in \[0, 1\]"),
        (dict(interface_edges=[[0, 1]], interface_regions=[[1, 1]]), "two different regions"),
        (dict(interface_edges=[[0, 1]], interface_regions=[[0, 5]]), r"region ids in \[0, 2\]"),
        (dict(interface_edges=[[0, 1]], interface_regions=[[0, 1], [1, 2]]), "equal lengths"),
        (dict(interface_edges=[[0, 99]], interface_regions=[[0, 1]]), r"node ids in \[0, 34\]"),
        (dict(ring_names=("rock|clay",)), "distinct from the ring and edge names"),
    ],
)
def test_bad_region_data_is_refused_with_what_was_expected(changes, message):
    with pytest.raises(OptionError, match=message):
        layers().replace(**changes)


def test_check_refuses_wrong_missing_and_doubled_interface_tags():
    m = autoquad.refine(layers(), 2)
    edges, pair = m.interface_edges, m.interface_regions
    with pytest.raises(ConformityError, match="without an interface tag"):
        autoquad.check(m.replace(interface_edges=edges[1:], interface_regions=pair[1:]))
    with pytest.raises(ConformityError, match="tagged 2 times"):
        autoquad.check(m.replace(interface_edges=edges[[0, *range(len(edges))]], interface_regions=pair[[0, *range(len(pair))]]))
    wrong = pair.copy()
    wrong[3] = [0, 2]  # rock|sand on an edge between rock and clay
    with pytest.raises(ConformityError, match="interface edge 3"):
        autoquad.check(m.replace(interface_edges=edges, interface_regions=wrong))
    boundary_edge = m.boundary_edges[:1]
    with pytest.raises(ConformityError, match="not, e.g. interface edge 0"):
        autoquad.check(m.replace(interface_edges=boundary_edge, interface_regions=[[0, 1]]))


def _separately(coarse, divisions):
    """Each region refined on its own, nodes not shared: the border meshed twice."""
    parts, offset = [], 0
    for r in range(len(coarse.region_names)):
        keep = coarse.regions == r
        used, quads = np.unique(coarse.corners[keep], return_inverse=True)
        part = autoquad.refine(autoquad.Mesh(coarse.points[used], quads.reshape(-1, 4)), divisions[r])
        parts.append((part.points, part.cells + offset, np.full(part.n_cells, r)))
        offset += part.n_points
    points, cells, regions = (np.concatenate(x) for x in zip(*parts))
    return autoquad.Mesh(points, cells, regions=regions, region_names=coarse.region_names)


@pytest.mark.parametrize("divisions", [(2, 2, 2), (2, 3, 2)])
def test_check_refuses_a_border_meshed_twice(divisions):
    m = _separately(layers(), divisions)
    with pytest.raises(ConformityError, match="regions that touch to share their nodes"):
        autoquad.check(m)
    with pytest.raises(ConformityError):  # against its domain: border edges lie inside it
        autoquad.check(m, domain=layers().domain)


def test_check_refuses_a_hanging_node_on_a_border():
    """Region rock refined 2 x 2 next to one clay quad, nodes shared where they coincide: the
    rock node at (1, 0.5) hangs on the clay quad's edge (a T-junction across the border)."""
    rock = autoquad.refine(autoquad.Mesh([[0, 0], [1, 0], [1, 1], [0, 1]], [[0, 1, 2, 3]]), 2)
    at = lambda x, y: int(np.flatnonzero((rock.points == [x, y]).all(axis=1))[0])  # noqa: E731
    points = np.concatenate([rock.points, [[2, 0], [2, 1]]])
    clay = [[at(1, 0), rock.n_points, rock.n_points + 1, at(1, 1)]]
    m = autoquad.Mesh(points, np.concatenate([rock.cells, clay]), regions=[0, 0, 0, 0, 1])
    assert m.interface_names == ()  # no edge is shared: the border is not conforming
    with pytest.raises(ConformityError, match=f"hanging nodes, got node\\(s\\) \\[{at(1, 0.5)}\\]"):
        autoquad.check(m)


def test_boundary_names_list_interfaces_after_the_outer_tags():
    m = voronoi()
    names = m.boundary_names
    assert names[: len(m.ring_names)] == m.ring_names
    assert names[-len(m.interface_names):] == m.interface_names
    assert all("|" in n for n in m.interface_names)
    total = sum(len(m.boundary(n)) for n in m.interface_names)
    assert total == len(m.interface_edges)
    with pytest.raises(OptionError, match="unknown boundary tag"):
        m.boundary("cell-1|cell-0")  # the lower region comes first


def test_the_quality_report_has_a_row_per_region_and_interface():
    from autoquad.report import _tables, summarize, to_markdown

    m = autoquad.upgrade(voronoi(), "quad9")
    q = autoquad.quality(m)
    summary = summarize(m, quality=q)
    rows = summary["regions"]
    assert [r["name"] for r in rows] == list(m.region_names)
    assert sum(r["elements"] for r in rows) == m.n_cells
    assert sum(r["area"] for r in rows) == pytest.approx(summary["mesh"]["area"], rel=1e-12)
    for r, row in enumerate(rows):
        inside = m.regions == r
        assert row["elements"] == inside.sum()
        assert row["scaled_jacobian_min"] == q.scaled_jacobian[inside].min()
        assert row["scaled_jacobian_median"] == pytest.approx(np.median(q.scaled_jacobian[inside]), abs=1e-15)
        assert row["min_angle_min"] == q.min_angle[inside].min()
        assert row["max_angle_max"] == q.max_angle[inside].max()
        assert row["invalid_elements"] == 0
    lengths = {row["name"]: row["length"] for row in summary["interfaces"]}
    for name in m.interface_names:
        ends = m.points[m.boundary(name).edges[:, :2]]
        assert lengths[name] == pytest.approx(np.linalg.norm(ends[:, 1] - ends[:, 0], axis=1).sum(), rel=1e-12)
    text = to_markdown(summary)
    assert "## Regions" in text and "## Interfaces" in text
    assert all(f"| {name} |" in text for name in m.region_names)
    assert [t[0] for t in _tables(summary)][2:4] == ["Regions", "Interfaces"]  # the HTML page's tables too
    one = summarize(autoquad.refine(layers().replace(regions=np.zeros(24, dtype=int), region_names=("rock",)), 2))
    assert len(one["regions"]) == 1 and one["interfaces"] == []
    assert "## Regions" not in to_markdown(one)


def test_regions_touching_at_a_point_may_keep_their_own_nodes():
    """Two squares meeting at one corner, nodes not shared (as MultiPolygon parts may): allowed."""
    m = autoquad.Mesh([[0, 0], [1, 0], [1, 1], [0, 1], [1, 1.0], [2, 1], [2, 2], [1, 2]],
                      [[0, 1, 2, 3], [4, 5, 6, 7]], regions=[0, 1])
    autoquad.check(autoquad.refine(m, 3))
