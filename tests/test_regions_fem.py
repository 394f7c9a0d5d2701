"""Proof by scikit-fem: two materials, a conductivity jump across a slanted interface.

The conductivity comes from the .msh file's physical surfaces (examples/two_materials_scikit_fem.py).
On the conforming multi-region mesh (coarse quads by hand, or the two polygons meshed by
``autoquad.mesh(..., regions=True)``) the L2 error falls at the element's rate; with one layer of
elements mislabelled, or with the border meshed twice (nodes not shared), it does not.
"""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

import autoquad
import autoquad.io
from autoquad.errors import ConformityError

pytest.importorskip("skfem")
pytest.importorskip("meshio")

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "two_materials_scikit_fem.py"
spec = importlib.util.spec_from_file_location("two_materials_scikit_fem", EXAMPLE)
example = importlib.util.module_from_spec(spec)
spec.loader.exec_module(example)

RATES = [("quad4", 2, (2, 4, 8)), ("quad8", 3, (1, 2, 4)), ("quad9", 3, (1, 2, 4))]


def test_the_exact_solution_is_continuous_with_continuous_flux_across_the_interface():
    t = np.linspace(0.0, 1.0, 7)
    on = example.A + t[:, None] * (example.B - example.A)
    eps = 1e-6
    left, right = on - eps * example.NORMAL, on + eps * example.NORMAL
    assert np.allclose(example.exact(*left.T), example.exact(*right.T), atol=1e-5)
    du = lambda p, k: k * (example.exact(*(p + eps * example.NORMAL).T) - example.exact(*(p - eps * example.NORMAL).T)) / (2 * eps)  # noqa: E731
    far = 10 * eps
    flux_left = du(on - far * example.NORMAL, example.K["left"])
    flux_right = du(on + far * example.NORMAL, example.K["right"])
    assert np.allclose(flux_left, flux_right, rtol=1e-3)
    assert not np.allclose(flux_left / example.K["left"], flux_right / example.K["right"], rtol=0.5)  # a kink


@pytest.mark.parametrize("kind, rate, divisions", RATES)
def test_two_materials_converge_at_the_element_rate(tmp_path, kind, rate, divisions):
    for d in divisions:
        autoquad.check(example.refined(kind, d))
    results, slope = example.convergence(kind, divisions, workdir=tmp_path)
    errors = [e for _, e in results]
    assert errors[0] > errors[1] > errors[2]
    assert rate - 0.25 < slope < rate + 0.4, (results, slope)


@pytest.mark.parametrize("kind, rate", [("quad4", 2), ("quad8", 3), ("quad9", 3)])
def test_two_polygons_meshed_as_regions_converge_at_the_element_rate(tmp_path, kind, rate):
    mesh = example.from_polygons(kind, 1)
    assert mesh.region_names == ("left", "right") and mesh.interface_names == ("left|right",)
    border = mesh.points[mesh.boundary("left|right").nodes]
    assert np.abs(example.coordinates(*border.T)[0]).max() < 1e-12  # every border node on the interface
    results, slope = example.convergence(kind, (1, 2, 4), workdir=tmp_path, build=example.from_polygons)
    errors = [e for _, e in results]
    assert errors[0] > errors[1] > errors[2]
    assert rate - 0.25 < slope < rate + 0.4, (results, slope)


@pytest.mark.parametrize("kind, rate, divisions", RATES)
def test_the_rate_breaks_with_one_layer_of_elements_mislabelled(tmp_path, kind, rate, divisions):
    results, slope = example.convergence(kind, divisions, workdir=tmp_path, relabel=example.one_layer_off)
    _, right = example.solve(autoquad.io.write(example.refined(kind, divisions[-1]), tmp_path / "right.msh"))
    assert slope < 1.2 < rate - 0.7, (results, slope)
    assert results[-1][1] > 20 * right


@pytest.mark.parametrize("kind, rate, divisions", RATES)
def test_the_rate_breaks_when_the_border_is_meshed_twice(tmp_path, kind, rate, divisions):
    with pytest.raises(ConformityError, match="share their nodes"):
        autoquad.check(example.separately(kind, divisions[0]))
    results, slope = example.convergence(kind, divisions, workdir=tmp_path, build=example.separately)
    assert slope < 0.3, (results, slope)
    assert min(e for _, e in results) > 0.1  # no convergence at all: the materials are not coupled
