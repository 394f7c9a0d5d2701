"""The size guard: a plan too large for the limit is refused, with its size and memory, before
anything large is allocated; Plan.size is exact for any request."""

import dataclasses
import time

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import autoquad
from autoquad.cli import main
from autoquad.errors import AutoquadError, ElementLimitError, OptionError
from autoquad.front import split
from autoquad.limits import default_max_elements, machine_memory
from conftest import DOMAINS

SQUARE = shapely.box(0, 0, 1, 1)


@pytest.mark.parametrize("kind", sorted(autoquad.KINDS))
def test_plan_size_is_the_size_built(kind):
    for request in (dict(divisions=3), dict(size=0.15, front="pair")):
        plan = autoquad.plan(DOMAINS["l-shape-hole"], kind=kind, **request)
        mesh = plan.build(check=False)
        assert plan.size == (mesh.n_cells, mesh.n_points)


def test_plan_size_is_exact_beyond_int64():
    plan = autoquad.plan(SQUARE, kind="quad9", divisions=10**12)
    c = plan.coarse.n_cells
    small = dataclasses.replace(plan, m=np.full(c, 3), n=np.full(c, 3))
    f3, n3 = small.size  # quad9 nodes = V + E + F: a quadratic polynomial in the divisions d
    f1, n1 = dataclasses.replace(plan, m=np.ones(c, int), n=np.ones(c, int)).size
    f2, n2 = dataclasses.replace(plan, m=np.full(c, 2), n=np.full(c, 2)).size
    d = 10**12
    a = (n3 - 2 * n2 + n1) // 2
    b = n2 - n1 - 3 * a
    assert plan.size == (c * d * d, a * d * d + b * d + (n1 - a - b))
    assert plan.size[0] > 2**63


def test_quad25_of_a_square_at_divisions_100000_is_refused_at_once():
    start = time.perf_counter()
    with pytest.raises(ElementLimitError) as info:  # the case: the paper's front, 6 coarse quads
        autoquad.mesh(SQUARE, kind="quad25", divisions=100000, front="split")
    assert time.perf_counter() - start < 5  # nothing of 21.8 TiB was attempted
    message = str(info.value)
    elements, nodes = autoquad.plan(SQUARE, kind="quad25", divisions=100000, front="split").size
    assert f"{elements:,} elements" in message and f"{nodes:,} nodes" in message
    assert "TiB" in message and "max_elements=" in message and "--max-elements" in message
    assert f"at most {default_max_elements('quad25'):,}" in message
    assert info.value.elements == elements and info.value.nodes == nodes and info.value.nbytes > 2**40
    assert isinstance(info.value, OptionError) and isinstance(info.value, ValueError)


def test_the_default_fits_in_a_quarter_of_the_memory():
    for kind in autoquad.KINDS:
        limit = default_max_elements(kind)
        at = autoquad.limits.mesh_bytes(limit, limit * 16, kind)[1]
        assert 0 < limit and autoquad.limits.mesh_bytes(limit, 1, kind)[1] <= machine_memory() / 4 < at
    assert default_max_elements("quad25") < default_max_elements("quad9") < default_max_elements("quad4")


def test_max_elements_is_the_exact_limit():
    exact = autoquad.plan(SQUARE, kind="quad8", divisions=7).size[0]
    assert autoquad.mesh(SQUARE, kind="quad8", divisions=7, max_elements=exact).n_cells == exact
    with pytest.raises(ElementLimitError, match=f"at most {exact - 1:,} elements"):
        autoquad.mesh(SQUARE, kind="quad8", divisions=7, max_elements=exact - 1)
    plan = autoquad.plan(SQUARE, kind="quad8", divisions=7, max_elements=exact - 1)
    assert plan.size[0] == exact  # the plan itself is not refused, its build is
    with pytest.raises(ElementLimitError):
        plan.build()
    assert plan.build(max_elements=exact).n_cells == exact
    for bad in (0, -3, 2.5, True, "10"):
        with pytest.raises(OptionError, match="max_elements"):
            autoquad.mesh(SQUARE, max_elements=bad)


@pytest.mark.parametrize(
    "request_",
    [
        dict(size=1e-12),  # a polygon 1e6 across: int64 overflow of the counts before
        dict(size=1e-12, front="pair"),
        dict(divisions=10**12),  # a MemoryError before
        dict(divisions=10**20),  # beyond int64
        dict(divisions=(10**20, 1)),
        dict(size=1e-300),
        dict(size=1e-300, front="pair"),
        dict(size=lambda xy: np.full(len(xy), 1e-9)),
    ],
)
def test_absurd_requests_are_refused_before_allocation(request_):
    with pytest.raises(ElementLimitError):
        autoquad.mesh(shapely.box(0, 0, 1e6, 1e6), **request_)


def test_the_front_refuses_a_boundary_cut_too_fine():
    domain = autoquad.as_domain(shapely.box(0, 0, 1e6, 1e6))
    with pytest.raises(ElementLimitError, match="pieces"):
        split(domain, spacing=1e-9)  # 4e15 boundary pieces: the front's own guard
    with pytest.raises(ElementLimitError, match="pieces"):  # the plan's guard, at the caller's limit
        autoquad.plan(shapely.box(0, 0, 1e5, 1), size=0.001, max_elements=5_000)


def test_running_out_of_memory_becomes_an_element_limit_error(monkeypatch):
    def no_memory(*args, **kwargs):
        raise MemoryError

    monkeypatch.setattr(autoquad.api, "lattice_mesh", no_memory)
    with pytest.raises(ElementLimitError, match="MemoryError"):
        autoquad.mesh(SQUARE, divisions=2)


def test_cli_refuses_with_one_line_and_exit_2(tmp_path, capsys):
    code = main(["mesh", "POLYGON ((0 0, 1 0, 1 1, 0 1, 0 0))", "--kind", "quad25", "--divisions", "100000",
                 "-o", str(tmp_path / "m.npz")])
    err = capsys.readouterr().err
    assert code == 2 and err.startswith("autoquad: ElementLimitError: ") and err.count("\n") == 1
    assert "Traceback" not in err and not (tmp_path / "m.npz").exists()
    assert main(["mesh", "POLYGON ((0 0, 1 0, 1 1, 0 1, 0 0))", "--divisions", "3", "--max-elements", "100",
                 "-o", str(tmp_path / "m.npz")]) == 2  # 3600 elements with the default front
    limit = autoquad.plan("POLYGON ((0 0, 1 0, 1 1, 0 1, 0 0))", divisions=3).size[0]
    assert main(["mesh", "POLYGON ((0 0, 1 0, 1 1, 0 1, 0 0))", "--divisions", "3", "--max-elements", str(limit),
                 "-o", str(tmp_path / "m.npz")]) == 0


SHAPES = [SQUARE, DOMAINS["ninegon"], DOMAINS["l-shape-hole"], shapely.box(0, 0, 40, 1)]


@pytest.mark.filterwarnings("ignore::autoquad.crs.SizeWarning")  # sizes up to 3x the domain are fuzzed too
@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    shape=st.sampled_from(range(len(SHAPES))),
    scale=st.integers(-6, 6),
    kind=st.sampled_from(sorted(autoquad.KINDS)),
    front=st.sampled_from(["split", "pair"]),
    how=st.one_of(
        st.tuples(st.just("size"), st.floats(-14, 0.5)),
        st.tuples(st.just("divisions"), st.floats(0, 19)),
    ),
)
def test_fuzzed_sizes_give_a_mesh_or_an_autoquad_error(shape, scale, kind, front, how):
    polygon = shapely.affinity.scale(SHAPES[shape], 10.0**scale, 10.0**scale, origin=(0, 0))
    extent = 10.0**scale
    option = {"size": extent * 10 ** how[1]} if how[0] == "size" else {"divisions": int(10 ** how[1])}
    try:
        mesh = autoquad.mesh(polygon, kind=kind, front=front, max_elements=3000, **option)
    except AutoquadError:
        return
    assert 0 < mesh.n_cells <= 3000


def test_refine_and_upgrade_are_guarded_too():
    square = autoquad.Mesh([(0, 0), (1, 0), (1, 1), (0, 1)], [[0, 1, 2, 3]])
    with pytest.raises(ElementLimitError, match=r"1e\+18 elements"):
        autoquad.refine(square, divisions=10**9, kind="quad16")
    assert autoquad.upgrade(square, "quad25").n_points == 25
