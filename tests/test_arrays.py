"""Sort-based index algebra: the same answers as numpy's unique, on every path."""

import numpy as np
import pytest

from autoquad.arrays import pair_groups, sort_runs, unique_ints


@pytest.mark.parametrize("low, high, shape", [
    (0, 50, (1000,)), (0, 10**6, (300, 4)), (-40, 40, (257,)), (0, 2**61, (64,)), (-(2**62), 2**62, (99, 2)),
    (0, 1, (0,)), (7, 8, (5,)),
])
def test_unique_ints_is_numpys_unique(low, high, shape):
    values = np.random.default_rng(7).integers(low, high, size=shape)
    want, want_inverse = np.unique(values, return_inverse=True)
    np.testing.assert_array_equal(unique_ints(values), want)
    got, inverse = unique_ints(values, inverse=True)
    np.testing.assert_array_equal(got, want)
    np.testing.assert_array_equal(inverse, want_inverse.ravel())
    np.testing.assert_array_equal(got[inverse], values.ravel())


@pytest.mark.parametrize("high", [30, 2**60])  # packed sort, and the argsort beyond the packed range
def test_sort_runs_is_a_stable_sort_with_run_starts(high):
    keys = np.random.default_rng(3).integers(0, high, size=500)
    keys[::7] = keys[0]  # long runs of one key
    order, ordered, first = sort_runs(keys)
    np.testing.assert_array_equal(order, np.argsort(keys, kind="stable"))
    np.testing.assert_array_equal(ordered, keys[order])
    np.testing.assert_array_equal(first, np.r_[True, ordered[1:] != ordered[:-1]])


@pytest.mark.parametrize("high", [9, 2**40])  # one int key, and pairs beyond it
def test_pair_groups_lists_every_distinct_pair_once_with_its_members(high):
    rng = np.random.default_rng(5)
    a, b = rng.integers(1, high, size=300), rng.integers(1, high, size=300)
    b[3:100] = b[3]  # shared counts
    b[:3] = high - 1
    groups = pair_groups(a, b)
    assert [(x, y) for x, y, _ in groups] == sorted({(int(x), int(y)) for x, y in zip(a, b)})
    members = np.concatenate([ids for _, _, ids in groups])
    np.testing.assert_array_equal(np.sort(members), np.arange(300))
    for x, y, ids in groups:
        assert (a[ids] == x).all() and (b[ids] == y).all()
