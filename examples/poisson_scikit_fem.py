"""Poisson's equation with scikit-fem on autoquad meshes read back from Gmsh files through meshio.

    -laplace(u) = f  on an L-shape with a square hole,
    u = g            on the boundary tag "outer" (Dirichlet),
    du/dn = h        on the boundary tag "hole-0" (Neumann),

with the manufactured solution u = sin(2x + 1) cos(y) + x y^2. The boundary tags come from the
.msh file's physical groups, not from autoquad, so the run checks what a solver would see.
quad4 (bilinear) and quad9 (biquadratic) meshes are refined; the L2 error falls like h^2 and h^3.

    python examples/poisson_scikit_fem.py
"""

from __future__ import annotations

import logging
import sys
import tempfile
from pathlib import Path

import numpy as np

L_SHAPE_WITH_HOLE = "POLYGON ((0 0, 2 0, 2 1, 1 1, 1 2, 0 2, 0 0), (0.25 0.25, 0.25 0.75, 0.75 0.75, 0.75 0.25, 0.25 0.25))"


def exact(x, y):
    return np.sin(2 * x + 1) * np.cos(y) + x * y**2


def exact_grad(x, y):
    return np.array([2 * np.cos(2 * x + 1) * np.cos(y) + y**2, -np.sin(2 * x + 1) * np.sin(y) + 2 * x * y])


def source(x, y):
    return 5 * np.sin(2 * x + 1) * np.cos(y) - 2 * x


def tagged_facets(mesh, data, name: str) -> np.ndarray:
    """Facets of the skfem ``mesh`` under the line elements of physical group ``name`` in ``data``."""
    from scipy.spatial import cKDTree

    blocks = [b.data[idx] for b, idx in zip(data.cells, data.cell_sets[name]) if b.type.startswith("line") and len(idx)]
    lines = np.concatenate(blocks)
    line_mid = data.points[lines[:, :2], :2].mean(axis=1)
    facet_mid = mesh.p[:, mesh.facets].mean(axis=1).T
    distance, facets = cKDTree(facet_mid).query(line_mid)
    if distance.max() > 1e-9:
        raise ValueError(f"boundary tag {name!r}: {int((distance > 1e-9).sum())} line elements match no facet")
    return facets


def solve(path, dirichlet: str = "outer", neumann: str = "hole-0") -> tuple[float, float]:
    """Solve on the Gmsh file ``path`` (quad4 or quad9); returns (largest facet length, L2 error)."""
    import meshio
    from skfem import Basis, BilinearForm, ElementQuad1, ElementQuad2, FacetBasis, Functional, LinearForm
    from skfem import condense, solve as linsolve
    from skfem.helpers import dot, grad
    from skfem.io.meshio import from_meshio

    data = meshio.read(path)
    mesh = from_meshio(data)
    quadratic = "quad9" in data.cells_dict
    element = ElementQuad2() if quadratic else ElementQuad1()
    basis = Basis(mesh, element, intorder=6)

    @BilinearForm
    def laplace(u, v, _):
        return dot(grad(u), grad(v))

    @LinearForm
    def load(v, w):
        return source(*w.x) * v

    @LinearForm
    def flux(v, w):
        return dot(exact_grad(*w.x), w.n) * v

    @Functional
    def squared_error(w):
        return (w["uh"] - exact(*w.x)) ** 2

    a = laplace.assemble(basis)
    b = load.assemble(basis)
    b += flux.assemble(FacetBasis(mesh, element, facets=tagged_facets(mesh, data, neumann), intorder=6))
    fixed = basis.get_dofs(tagged_facets(mesh, data, dirichlet)).all()
    u = basis.zeros()
    u[fixed] = exact(*basis.doflocs[:, fixed])
    u = linsolve(*condense(a, b, x=u, D=fixed))
    error = np.sqrt(squared_error.assemble(basis, uh=basis.interpolate(u)))
    h = np.linalg.norm(mesh.p[:, mesh.facets[1]] - mesh.p[:, mesh.facets[0]], axis=0).max()
    return float(h), float(error)


def convergence(kind: str, divisions=(1, 2, 4, 8), workdir=None) -> tuple[list[tuple[float, float]], float]:
    """(h, error) per refinement and the log-log slope of error against h."""
    import shapely

    import autoquad
    import autoquad.io

    domain = shapely.from_wkt(L_SHAPE_WITH_HOLE)
    workdir = Path(workdir or tempfile.mkdtemp(prefix="autoquad-poisson-"))
    results = []
    for d in divisions:
        path = autoquad.io.write(autoquad.mesh(domain, kind=kind, divisions=d), workdir / f"{kind}-{d}.msh")
        results.append(solve(path))
    h, err = np.log(np.array(results)).T
    return results, float(np.polyfit(h, err, 1)[0])


def main() -> int:
    logging.getLogger("skfem").setLevel(logging.ERROR)  # skfem cannot read quad9's line3 tags itself
    for kind in ("quad4", "quad9"):
        results, slope = convergence(kind)
        for h, err in results:
            print(f"{kind}  h = {h:.4f}  L2 error = {err:.3e}")
        print(f"{kind}  rate = {slope:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
