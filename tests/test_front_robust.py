"""The default front on hard real outlines: checked meshes, no element worse than the domain's
own sharpest corner forces, no collapsed coarse edge, bounded coarse meshes on slivers."""

import json
import pathlib
import warnings
import xml.etree.ElementTree as ET

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import autoquad
from autoquad.api import DEFAULT_FRONT, Plan
from autoquad.check import element_areas
from autoquad import errors
from autoquad.errors import InputError, MergeWarning
import autoquad.front as front_module
from autoquad.front import _pslg
from autoquad.geometry import as_domain
from autoquad.smooth import scaled_jacobian

DATA = pathlib.Path(__file__).resolve().parent.parent / "data"


def min_wedge(domain) -> float:
    """The domain's sharpest corner, degrees: the smallest angle between consecutive boundary
    directions around any boundary vertex, on the domain side (pinch points give two wedges)."""
    worst = 360.0
    for part in range(len(domain.polygon.geoms)):
        v, segs, *_ = _pslg(domain, part)
        a, b = segs[:, 0], segs[:, 1]
        at = np.concatenate([a, b])
        vec = np.concatenate([v[b] - v[a], v[a] - v[b]])
        angle = np.arctan2(vec[:, 1], vec[:, 0]) % (2 * np.pi)
        leaving = np.r_[np.ones(len(a), bool), np.zeros(len(b), bool)]
        order = np.lexsort((angle, at))
        at, angle, leaving = at[order], angle[order], leaving[order]
        first = np.r_[True, at[1:] != at[:-1]]
        start = np.maximum.accumulate(np.where(first, np.arange(len(at)), 0))
        following = np.where(np.r_[first[1:], True], start, np.arange(len(at)) + 1)
        wedge = (angle[following] - angle) % (2 * np.pi)  # domain lies left of a leaving edge
        worst = min(worst, float(np.degrees(wedge[leaving]).min()))
    return worst


def assert_fit(mesh, domain):
    """Checked (mesh() ran autoquad.check), and no element below a quarter of sin(sharpest corner)."""
    bound = 0.25 * np.sin(np.radians(min(min_wedge(domain), 90.0)))
    assert scaled_jacobian(mesh.points, mesh.corners).min() >= bound


def coarse_edge_ratio(coarse) -> float:
    """Smallest shortest-over-longest edge of any coarse quad."""
    p = coarse.points[coarse.corners]
    length = np.linalg.norm(np.roll(p, -1, axis=1) - p, axis=2)
    return float((length.min(axis=1) / length.max(axis=1)).min())


def test_min_wedge_sees_pinch_points():
    assert min_wedge(as_domain(shapely.box(0, 0, 1, 1))) == pytest.approx(90.0)
    # a hole touching the shell at (40, 260): wedges of 51.3 and 11.3 degrees there
    pinched = as_domain("POLYGON ((240 260, 40 260, 40 80, 240 80, 240 260), (140 180, 40 260, 140 240, 140 180))")
    assert min_wedge(pinched) == pytest.approx(np.degrees(np.arctan2(20, 100)))


def test_the_default_front_is_pair_everywhere(tmp_path):
    from autoquad.cli import main

    assert DEFAULT_FRONT == "pair"
    poly = shapely.Polygon([(0, 0), (1, 0), (1, 1), (0.3, 0.8)])
    paired, split = (autoquad.coarse_mesh(poly, front=f).n_cells for f in ("pair", "split"))
    assert paired != split
    assert autoquad.coarse_mesh(poly).n_cells == paired
    assert autoquad.plan(poly).coarse.n_cells == paired
    assert autoquad.mesh(poly).n_cells == paired
    assert autoquad.mesh_many([poly], jobs=0)[0].n_elements == paired
    assert main(["mesh", poly.wkt, "-o", str(tmp_path / "m.npz")]) == 0
    assert autoquad.io.read(tmp_path / "m.npz").n_cells == paired


def bronx_window():
    """A 5,000 ft window of the Bronx outline around the spot where the max-min pass used to slide a
    boundary node to 2 micrometres from an input vertex (287 vertices, two parts)."""
    bronx = as_domain(DATA / "bronx-main.wkt").polygon
    return bronx.intersection(shapely.box(1035377, 250114, 1040377, 255114))


def test_bronx_window_every_kind():
    """Before the edge-ratio guard in smoothing, quad8 and higher failed the check here ("2 pairs of
    nodes sharing a position")."""
    window = bronx_window()
    domain = as_domain(window)
    plan = autoquad.plan(domain)
    unsmoothed = autoquad.coarse_mesh(domain)
    assert coarse_edge_ratio(plan.coarse) >= min(0.5 * coarse_edge_ratio(unsmoothed), 0.1)
    for kind in autoquad.KINDS:
        mesh = Plan(plan.coarse, plan.m, plan.n, kind).build()  # checked
        assert mesh.n_cells == plan.coarse.n_cells
    assert_fit(mesh, domain)


def _geos_valid_polygons():
    for name in ("TestValid.xml", "TestIsValid.xml"):
        for k, case in enumerate(ET.parse(DATA / "geos" / name).getroot().iter("case")):
            if case.find("test/op").text.strip() != "true":
                continue
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)
                geom = shapely.from_wkt(case.find("a").text.strip())
            if geom.geom_type in ("Polygon", "MultiPolygon"):
                yield pytest.param(geom, id=f"{name[:-4]}-{k}")


@pytest.mark.parametrize("geom", list(_geos_valid_polygons()))
def test_geos_valid_cases_mesh_with_the_default_front(geom):
    try:
        domain = as_domain(geom)
    except InputError:  # the documented stricter rules (e.g. nothing left to mesh)
        return
    assert_fit(autoquad.mesh(domain, kind="quad9"), domain)


def test_sliver_of_aspect_1e5_gets_a_bounded_coarse_mesh():
    """GEOS TestValid2 case 90, a right triangle 1e6 long and 10 wide (a 5.7e-4 degree corner):
    the lattice pitch used to follow the area (223 ft: 9,000 boundary pieces, 950k coarse quads in
    18 s); now at least 1/400 of the perimeter, and Triangle's refinement capped."""
    parcels = json.loads((DATA / "parcels.geojson").read_text())["features"]
    feature = next(f for f in parcels if f["properties"]["id"] == "geos-TestValid2-90")
    plan = autoquad.plan(feature)
    assert plan.coarse.n_cells < 40_000
    autoquad.check(plan.coarse)


@st.composite
def outlines_with_close_vertices(draw):
    """Star-shaped polygons in which some vertices get a companion at 10^-k (k = 2..9) of the
    extent along the next edge, bent off it by up to as much: clusters of vertices much closer
    than the front's pitch, short edges next to long resampled ones (as on real coastlines)."""
    n = draw(st.integers(5, 10))
    radii = np.array(draw(st.lists(st.floats(0.4, 1.0), min_size=n, max_size=n)))
    t = (np.arange(n) + np.array(draw(st.lists(st.floats(-0.3, 0.3), min_size=n, max_size=n)))) * 2 * np.pi / n
    ring = np.column_stack([radii * np.cos(t), radii * np.sin(t)])
    out = []
    for i in range(n):
        out.append(ring[i])
        if draw(st.booleans()):
            step = ring[(i + 1) % n] - ring[i]
            eps = 10.0 ** -draw(st.integers(2, 9))
            bend = draw(st.floats(-1.0, 1.0))
            unit = step / np.linalg.norm(step)
            out.append(ring[i] + eps * unit + bend * eps * np.array([-unit[1], unit[0]]))
    return shapely.Polygon(out)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(outlines_with_close_vertices(), st.sampled_from(["quad4", "quad9", "quad25"]), st.booleans())
def test_close_vertices_give_checked_meshes_without_collapsed_edges(poly, kind, sized):
    if not poly.is_valid:
        return
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MergeWarning)  # companions under 1e-8 of the extent merge
        domain = as_domain(poly)
    options = dict(size=np.sqrt(poly.area / 2000)) if sized else {}
    plan = autoquad.plan(domain, kind, **options)
    mesh = plan.build()  # checked
    assert_fit(mesh, domain)
    unsmoothed = autoquad.plan(domain, kind, smooth=False, **options).coarse
    assert coarse_edge_ratio(plan.coarse) >= min(0.5 * coarse_edge_ratio(unsmoothed), 0.1) - 1e-12


@pytest.mark.parametrize("front", ["pair", "split"])
@pytest.mark.parametrize("ring", [
    [(0, 0), (1, 0), (1, 1), (0, 1), (5e-324, 0.5)],
    [(5e-324, 0), (1, 0), (1, 1), (0, 1)],
    [(0, 0), (1, 2e-310), (1, 1), (0, 1)],
])
def test_subnormal_coordinates_are_zeros_and_never_reach_triangle(ring, front):
    """Triangle's exact predicates fail on subnormal numbers (a segfault for the first ring with
    split): they are flushed to 0 while validating, and the mesh is the one of the rounded ring."""
    domain = as_domain(ring)
    xy = shapely.get_coordinates(domain.polygon)
    assert not ((np.abs(xy) > 0) & (np.abs(xy) < np.finfo(float).tiny)).any()
    mesh = autoquad.mesh(ring, front=front)
    autoquad.check(mesh, domain=domain)
    assert element_areas(mesh.points, mesh.corners).sum() == pytest.approx(1.0, rel=1e-12)


@pytest.mark.parametrize("front", ["pair", "split"])
def test_needles_mesh_or_are_refused_before_the_front(front):
    """A needle thinner than the merge distance everywhere has no area at that tolerance; kept as
    given (tolerance=0), one sharper than the check's convexity tolerance is refused at its tip,
    and one just wider meshes into a checked mesh (its area to rounding of the boundary)."""
    with pytest.raises(errors.ZeroAreaError, match="merging near-duplicates leaves empty"):
        autoquad.mesh([(0, 0), (1e-7, 0), (4, 1)], front=front)
    with pytest.raises(errors.SliverError, match=r"expected corners of at least 1e-09 rad .* got 7.35e-10 rad at vertex 2 \(4, 1\)"):
        autoquad.mesh([(0, 0), (1.25e-8, 0), (4, 1)], front=front, tolerance=0)
    mesh = autoquad.mesh([(0, 0), (1e-7, 0), (4, 1)], front=front, tolerance=0)  # tip 5.9e-9 rad
    assert scaled_jacobian(mesh.points, mesh.corners).min() > 0
    assert element_areas(mesh.points, mesh.corners).sum() == pytest.approx(5e-8, rel=1e-6)


# fuzzed: 2e-8 across, 1.4e6 from the origin (Triangle failed on it in absolute coordinates)
FAR_TINY = 'POLYGON ((1386333.0057626048 1386333.0057559228, 1386333.005754054 1386333.0057540506, 1386333.0057546494 1386333.0057547798, 1386333.005756163 1386333.00575741, 1386333.00575477 1386333.0057602332, 1386333.005748675 1386333.0057668844, 1386333.005752608 1386333.005757204, 1386333.0057539965 1386333.0057541223, 1386333.00574387 1386333.0057572413, 1386333.0057476 1386333.0057531432, 1386333.0057538417 1386333.005753948, 1386333.005754028 1386333.0057540245, 1386333.00575008 1386333.0057492233, 1386333.0057513374 1386333.005749441, 1386333.005754382 1386333.005753235, 1386333.0057547987 1386333.0057531733, 1386333.0057626048 1386333.0057559228))'


def test_triangle_runs_in_an_exact_local_frame():
    """Far from the origin Triangle works on coordinates translated exactly (Sterbenz), so the
    front's coarse mesh exists and keeps the input vertices bit for bit; the element mesh is then
    refused as finer than float64 resolves there, not a RuntimeError from Triangle."""
    polygon = shapely.from_wkt(FAR_TINY)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MergeWarning)
        domain = as_domain(polygon)
    coarse = autoquad.coarse_mesh(domain)
    given = shapely.get_coordinates(domain.polygon)
    assert (np.isin(given.view(complex), coarse.points.view(complex))).all()
    assert element_areas(coarse.points, coarse.corners).min() > 0
    with pytest.raises(errors.ResolutionError, match="move the polygon near the origin"):
        autoquad.mesh(domain)


def test_a_triangle_failure_is_a_resolution_error_naming_the_part(monkeypatch):
    """Triangle reports running out of precision as a bare RuntimeError; autoquad names it."""
    def fail(*args, **kwargs):
        raise RuntimeError("Triangulation failed")

    monkeypatch.setattr(front_module.triangle, "triangulate", fail)
    with pytest.raises(errors.ResolutionError, match=r"got Triangulation failed \(Triangle\) for the part spanning \(0, 0\) to \(2, 1\)"):
        autoquad.mesh([(0, 0), (2, 0), (2, 1), (0, 1)])
