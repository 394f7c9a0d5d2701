"""Proof by scikit-fem: Poisson on autoquad meshes read from .msh through meshio converges at rate 2 / 3.

Dirichlet data on the tag "outer", Neumann data on "hole-0", both found from the file's physical
groups (not from autoquad), then solved by examples/poisson_scikit_fem.py.
"""

import importlib.util
import logging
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


def tagged_facets(mesh, data, name: str) -> np.ndarray:
    """Facets of the skfem ``mesh`` under the line elements of physical group ``name`` in ``data``."""
    from scipy.spatial import cKDTree

    blocks = [b.data[idx] for b, idx in zip(data.cells, data.cell_sets[name]) if b.type.startswith("line") and len(idx)]
    lines = np.concatenate(blocks)
    line_mid = data.points[lines[:, :2], :2].mean(axis=1)
    facet_mid = mesh.p[:, mesh.facets].mean(axis=1).T
    distance, facets = cKDTree(facet_mid).query(line_mid)
    assert distance.max() < 1e-9, f"boundary tag {name!r}: line elements that match no facet"
    return facets


def from_file(mesh, workdir: Path):
    """``mesh`` written as .msh, read back by meshio and scikit-fem, tags from the physical groups."""
    from skfem.io.meshio import from_meshio

    data = meshio.read(aio.write(mesh, workdir / f"{mesh.kind}-{mesh.n_cells}.msh"))
    logging.getLogger("skfem").setLevel(logging.ERROR)  # it cannot read quad9's line3 tags itself
    skmesh = from_meshio(data)
    names = [name for name in data.cell_sets if not name.startswith("gmsh:") and name != "domain"]
    return skmesh.with_boundaries({name: tagged_facets(skmesh, data, name) for name in names})


@pytest.mark.parametrize("kind, rate", [("quad4", 2), ("quad9", 3)])
def test_poisson_converges_at_the_expected_rate(tmp_path, kind, rate):
    results, slope = poisson.convergence(kind, divisions=(1, 2, 4), convert=lambda m: from_file(m, tmp_path))
    errors = [e for _, e in results]
    assert errors[0] > errors[1] > errors[2]
    assert rate - 0.25 < slope < rate + 0.4, (results, slope)


@pytest.mark.parametrize("kind", ["quad4", "quad9"])
def test_the_two_tags_cover_the_solver_boundary_exactly(tmp_path, kind):
    mesh = from_file(lshape(kind, 2), tmp_path)
    outer, hole = mesh.boundaries["outer"], mesh.boundaries["hole-0"]
    assert not np.intersect1d(outer, hole).size
    assert np.array_equal(np.sort(np.concatenate([outer, hole])), np.sort(mesh.boundary_facets()))
    bottom = mesh.boundaries["bottom"]
    assert np.isin(bottom, outer).all() and np.allclose(mesh.p[1, mesh.facets[:, bottom]], 0)
