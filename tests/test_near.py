"""Points near segments: the grid and GEOS's STRtree find the same pairs."""

import numpy as np
import pytest
import shapely

from autoquad import near


def soup(rng, n_segments=400, n_points=600, spread=1.0):
    a = rng.uniform(0, 10, size=(n_segments, 2))
    b = a + rng.normal(scale=spread, size=(n_segments, 2))
    on = rng.integers(0, n_segments, size=n_points // 2)  # half the points on or next to segments
    t = rng.uniform(0, 1, size=(len(on), 1))
    points = np.concatenate([a[on] + t * (b[on] - a[on]) + rng.normal(scale=1e-3, size=(len(on), 2)),
                             rng.uniform(0, 10, size=(n_points - len(on), 2))])
    return points, a, b


def pairs(found):
    return sorted(zip(*(f.tolist() for f in found)))


@pytest.mark.parametrize("seed, reach", [(0, 2e-3), (1, 0.05), (2, 0.0), (3, 0.2)])
def test_grid_finds_the_pairs_the_tree_finds(seed, reach):
    points, a, b = soup(np.random.default_rng(seed))
    assert near._by_grid(points, a, b, reach) is not None
    grid = near.near_segments(points, a, b, reach)
    tree = near.near_segments(points, a, b, reach, grid=False)
    assert pairs(grid) == pairs(tree)
    np.testing.assert_array_equal(grid[0], np.sort(grid[0]))  # by point, as the tree gives them
    if reach:
        assert len(grid[0]) > 100
    want = shapely.distance(shapely.points(points[grid[0]]), shapely.linestrings(np.stack([a, b], 1))[grid[1]])
    assert (want <= reach + 1e-12).all()


def test_segments_of_very_different_lengths_go_to_the_tree():
    rng = np.random.default_rng(4)
    points, a, b = soup(rng, spread=0.01)
    a, b = np.vstack([a, [[0, 0]]]), np.vstack([b, [[10, 10]]])  # one diagonal across everything
    points = np.vstack([points, [[2.5, 2.5 + 1e-4], [7.0, 7.0]]])
    assert near._by_grid(points, a, b, 1e-3) is None
    found = near.near_segments(points, a, b, 1e-3)
    assert pairs(found) == pairs(near._by_tree(points, a, b, 1e-3))
    assert (found[1] == len(a) - 1).any()


@pytest.mark.parametrize("points, a", [(np.zeros((0, 2)), np.ones((3, 2))), (np.ones((3, 2)), np.zeros((0, 2)))])
def test_nothing_to_pair(points, a):
    found = near.near_segments(points, a, a + 1.0, 0.1)
    assert len(found[0]) == len(found[1]) == 0


def test_far_off_coordinates_keep_their_digits():
    offset = np.array([3.5e7, -1.25e7])
    a = offset + np.array([[0.0, 0.0], [1.0, 0.0]])
    b = offset + np.array([[1.0, 0.0], [1.0, 1.0]])
    points = offset + np.array([[0.5, 1e-9], [0.5, 1e-6], [1.0 - 1e-9, 0.5]])
    assert pairs(near._by_grid(points, a, b, 1e-7)) == pairs(near._by_tree(points, a, b, 1e-7)) == [(0, 0), (2, 1)]


def test_few_segments_go_to_the_tree(monkeypatch):
    points, a, b = soup(np.random.default_rng(6), n_segments=near.GRID_MIN - 1)
    monkeypatch.setattr(near, "_by_grid", lambda *args: pytest.fail("the grid ran"))
    assert len(near.near_segments(points, a, b, 1e-2)[0])


def test_a_point_far_beyond_the_cells_goes_to_the_tree():
    points, a, b = soup(np.random.default_rng(8))
    points = np.vstack([points, [[1e12, 1e12]]])
    assert near._by_grid(points, a, b, 1e-3) is None
    assert pairs(near.near_segments(points, a, b, 1e-3)) == pairs(near._by_tree(points, a, b, 1e-3))
