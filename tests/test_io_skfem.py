"""Proof by scikit-fem: Poisson on autoquad meshes read from .msh through meshio converges at rate 2 / 3.

Dirichlet data on the tag "outer", Neumann data on "hole-0", both found from the file's physical
groups (examples/poisson_scikit_fem.py).
"""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

import autoquad.io as aio
from io_meshes import lshape

pytest.importorskip("skfem")
meshio = pytest.importorskip("meshio")

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "poisson_scikit_fem.py"
spec = importlib.util.spec_from_file_location("poisson_scikit_fem", EXAMPLE)
poisson = importlib.util.module_from_spec(spec)
spec.loader.exec_module(poisson)


@pytest.mark.parametrize("kind, rate", [("quad4", 2), ("quad9", 3)])
def test_poisson_converges_at_the_expected_rate(tmp_path, kind, rate):
    results, slope = poisson.convergence(kind, divisions=(1, 2, 4), workdir=tmp_path)
    errors = [e for _, e in results]
    assert errors[0] > errors[1] > errors[2]
    assert rate - 0.25 < slope < rate + 0.4, (results, slope)


@pytest.mark.parametrize("kind", ["quad4", "quad9"])
def test_the_two_tags_cover_the_solver_boundary_exactly(tmp_path, kind):
    from skfem.io.meshio import from_meshio

    data = meshio.read(aio.write(lshape(kind, 2), tmp_path / "m.msh"))
    mesh = from_meshio(data)
    outer = poisson.tagged_facets(mesh, data, "outer")
    hole = poisson.tagged_facets(mesh, data, "hole-0")
    assert not np.intersect1d(outer, hole).size
    assert np.array_equal(np.sort(np.concatenate([outer, hole])), np.sort(mesh.boundary_facets()))
    bottom = poisson.tagged_facets(mesh, data, "bottom")
    assert np.isin(bottom, outer).all() and np.allclose(mesh.p[1, mesh.facets[:, bottom]], 0)
