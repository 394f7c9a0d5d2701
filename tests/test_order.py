"""Radix orders of node ids and node pairs: the same as numpy's stable argsort of the ids or keys."""

import numpy as np
import pytest

from autoquad.order import RADIX_BOUND, pair_order, stable_order


@pytest.mark.parametrize("bound", [7, 3000, RADIX_BOUND, RADIX_BOUND + 1, 10**7])
def test_orders_are_the_stable_argsort(bound):
    """Below 2**16 the ids go through a 16-bit radix sort, above it through int64 keys: both are the
    stable order of the ids and of the keys first * bound + second, ties in input order."""
    rng = np.random.default_rng(bound)
    first, second = rng.integers(0, bound, 5000), rng.integers(0, bound, 5000)
    first[:100], second[:100] = first[100:200], second[100:200]  # repeated pairs: ties
    np.testing.assert_array_equal(stable_order(first, bound), np.argsort(first, kind="stable"))
    np.testing.assert_array_equal(pair_order(first, second, bound), np.argsort(first * bound + second, kind="stable"))


def test_the_largest_id_below_the_bound_keeps_its_place():
    ids = np.array([RADIX_BOUND - 1, 0, RADIX_BOUND - 1, 1])
    np.testing.assert_array_equal(stable_order(ids, RADIX_BOUND), [1, 3, 0, 2])
    np.testing.assert_array_equal(pair_order(ids, ids[::-1], RADIX_BOUND), [1, 3, 2, 0])
