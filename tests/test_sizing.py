"""Size control: chords of the coarse mesh, one count per chord, sizes near the target."""

import pathlib

import numpy as np
import pytest
import shapely

import autoquad
from autoquad.api import coarse_mesh
from autoquad.check import element_areas
from autoquad.errors import OptionError
from autoquad.geometry import Domain, as_domain
from autoquad.lattice import lattice_mesh
from autoquad.sizing import chord_counts, chords
from conftest import DOMAINS, NINEGON_RING

DATA = pathlib.Path(__file__).resolve().parent.parent / "data"


def grid_mesh(nx: int, ny: int, turn=None):
    """nx x ny unit quads; ``turn`` (nx*ny,) rotates each quad's starting corner."""
    i, j = np.meshgrid(np.arange(nx + 1), np.arange(ny + 1), indexing="ij")
    pts = np.column_stack([i.ravel(), j.ravel()]).astype(float)
    a, b = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    v = lambda x, y: (x * (ny + 1) + y).ravel()  # noqa: E731
    quads = np.stack([v(a, b), v(a + 1, b), v(a + 1, b + 1), v(a, b + 1)], axis=1)
    if turn is not None:
        quads = np.take_along_axis(quads, (np.arange(4) + np.asarray(turn)[:, None]) % 4, axis=1)
    return autoquad.Mesh(pts, quads)


def edge_counts(mesh, m, n):
    """Division count of every (quad, local edge) and the edge id it sits on."""
    per_side = np.stack([m, n, m, n], axis=1)
    return mesh.edge_table.cell_edges.ravel(), per_side.ravel()


def test_grid_chords_are_rows_and_columns():
    label, count = chords(grid_mesh(3, 2))
    assert count == 3 + 2
    # quads in one column (same x) share the chord through their horizontal edges (class 0)
    by_column = label[:, 0].reshape(3, 2)
    assert (by_column == by_column[:, :1]).all() and len(np.unique(by_column[:, 0])) == 3
    by_row = label[:, 1].reshape(3, 2)
    assert (by_row == by_row[:1, :]).all() and len(np.unique(by_row[0])) == 2


def test_chords_follow_quads_whose_corners_start_elsewhere():
    rng = np.random.default_rng(3)
    mesh = grid_mesh(4, 3, turn=rng.integers(0, 4, 12))
    _, count = chords(mesh)
    assert count == 4 + 3
    sizes = lambda xy: np.where(xy[:, 0] < 2, 0.25, 0.5)  # noqa: E731
    m, n = chord_counts(mesh, sizes)
    edge, counts = edge_counts(mesh, m, n)
    for e in np.unique(edge):
        assert len(set(counts[edge == e])) == 1
    fine = lattice_mesh(mesh, m, n, "quad4")  # raises where neighbours disagree
    autoquad.check(fine)
    assert (m != n).any()


@pytest.mark.parametrize("name", ["ninegon", "l-shape-hole", "star40"])
def test_every_chord_gets_one_count_on_real_coarse_meshes(name):
    coarse = coarse_mesh(DOMAINS[name], front="pair", smooth=True)
    m, n = chord_counts(coarse, lambda xy: 0.02 + 0.05 * np.abs(xy[:, 0]))
    edge, counts = edge_counts(coarse, m, n)
    order = np.argsort(edge, kind="stable")
    e, c = edge[order], counts[order]
    same_edge = e[1:] == e[:-1]
    assert (c[1:][same_edge] == c[:-1][same_edge]).all()
    label, _ = chords(coarse)
    side_chord = label[:, [0, 1, 0, 1]].ravel()
    for chord in np.unique(side_chord)[:50]:
        assert len(set(counts[side_chord == chord])) == 1


def fine_edge_lengths(mesh):
    p = mesh.points[mesh.corners]
    return np.linalg.norm(np.roll(p, -1, axis=1) - p, axis=2).ravel()


@pytest.mark.parametrize("front", ["pair", "split"])
@pytest.mark.parametrize("name", ["ninegon", "quadrilateral", "l-shape-hole"])
def test_size_gives_edges_near_the_target(name, front):
    poly = DOMAINS[name]
    h = np.sqrt(poly.area / 3000)
    m = autoquad.mesh(poly, size=h, front=front)
    median = np.median(fine_edge_lengths(m))
    assert 0.75 * h <= median <= 1.25 * h
    assert 0.5 * poly.area / h**2 < m.n_cells < 2.0 * poly.area / h**2


def test_graded_size_makes_smaller_elements_where_asked():
    poly = shapely.Polygon(NINEGON_RING)
    size = lambda xy: 0.01 + 0.06 * xy[:, 0]  # noqa: E731
    m = autoquad.mesh(poly, size=size, front="pair")
    centres = m.points[m.corners].mean(axis=1)
    area = element_areas(m.points, m.corners)
    left, right = centres[:, 0] < 0.25, centres[:, 0] > 0.75
    # asked: about 0.016 on the left, 0.06 on the right (area ratio ~ 14)
    assert np.median(area[right]) > 5 * np.median(area[left])
    edge = np.sqrt(np.median(area[left]))
    assert 0.5 * 0.0175 < edge < 1.5 * 0.0175


def test_size_from_the_domain_properties():
    base = as_domain(DOMAINS["hexagon"])
    with_size = Domain(base.polygon, base.ring_names, base.edge_names, {"size": 0.02})
    m = autoquad.mesh(with_size, front="pair")
    assert 0.75 * 0.02 <= np.median(fine_edge_lengths(m)) <= 1.25 * 0.02


def test_size_from_a_geojson_feature():
    feature = {
        "type": "Feature",
        "properties": {"size": 0.03},
        "geometry": shapely.geometry.mapping(DOMAINS["ninegon"]),
    }
    m = autoquad.mesh(feature, front="pair")
    assert 0.75 * 0.03 <= np.median(fine_edge_lengths(m)) <= 1.25 * 0.03
    assert autoquad.mesh(feature, front="pair", size=0.06).n_cells < 0.4 * m.n_cells  # an argument wins


def test_higher_order_kinds_with_size():
    m = autoquad.mesh(DOMAINS["triangle"], "quad9", size=0.1, front="pair")
    assert m.kind == "quad9"


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(size=0.1, divisions=2), "divisions or size"),
        (dict(size=-1.0), "positive"),
        (dict(size="big"), "positive"),
        (dict(size=lambda xy: -np.ones(len(xy))), "positive finite size"),
        (dict(size=lambda xy: np.ones((len(xy), 2))), "one positive number per position"),
    ],
)
def test_bad_sizes_raise_option_errors(kwargs, message):
    with pytest.raises(OptionError, match=message):
        autoquad.mesh(DOMAINS["triangle"], front="pair", **kwargs)


def test_cli_size_and_pair_front(tmp_path, capsys):
    from autoquad.cli import main

    out = tmp_path / "m.npz"
    wkt = shapely.Polygon(NINEGON_RING).wkt
    assert main(["mesh", wkt, "-o", str(out), "--size", "0.05", "--front", "pair"]) == 0
    data = np.load(out)
    p = data["points"][data["cells"]]
    median = np.median(np.linalg.norm(np.roll(p, -1, axis=1) - p, axis=2))
    assert 0.75 * 0.05 <= median <= 1.25 * 0.05
    with pytest.raises(SystemExit) as info:  # a usage error: argparse exits with 2
        main(["mesh", wkt, "-o", str(out), "--size", "0.05", "--divisions", "2"])
    assert info.value.code == 2
    assert "not allowed with argument --size" in capsys.readouterr().err


def test_size_is_honoured_inside_a_densely_digitised_outline():
    """A 6,000 ft window of the Bronx outline (203 vertices, edges of 20 ft among 6,000 ft of
    water): the outline forces small coarse quads along it. With chord counts from the unweighted
    mean of length / size, 31 % of the area had elements over 1.4 h; area weights bring it under 2 %."""
    bronx = as_domain(DATA / "bronx-main.wkt").polygon
    window = bronx.intersection(shapely.box(1027000, 242000, 1033000, 248000))
    h = np.sqrt(window.area / 1000)
    m = autoquad.mesh(window, size=h)
    p = m.points[m.corners]
    area = 0.5 * np.abs((p[..., 0] * np.roll(p[..., 1], -1, 1) - p[..., 1] * np.roll(p[..., 0], -1, 1)).sum(1))
    too_big = np.sqrt(area) >= np.sqrt(2.0) * h
    assert area[too_big].sum() < 0.03 * area.sum()
    assert m.n_cells < 5 * 1000  # small elements along the outline: more than area / h^2, boundedly


def test_a_chord_of_quads_without_area_gets_the_plain_mean():
    """Manual coarse quads flattened to a line: no area to weigh by, the counts still follow size."""
    flat = autoquad.Mesh(np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [2.0, 0.0], [1.0, 0.0], [0.0, 0.0]]),
                         [[0, 1, 4, 5], [1, 2, 3, 4]])
    with np.errstate(all="raise"):
        m, n = chord_counts(flat, 0.25)
    assert m.tolist() == [4, 4]
