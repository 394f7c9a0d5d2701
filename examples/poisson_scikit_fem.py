"""Poisson's equation with scikit-fem on autoquad meshes handed over in memory (Mesh.to_skfem()).

    -laplace(u) = f  on an L-shape with a square hole,
    u = g            on the boundary tag "outer" (Dirichlet),
    du/dn = h        on the boundary tag "hole-0" (Neumann),

with the manufactured solution u = sin(2x + 1) cos(y) + x y^2. The boundary conditions are put on
scikit-fem's named ``boundaries``, which ``to_skfem()`` fills from autoquad's tags. quad4
(bilinear), quad8 (serendipity) and quad9 (biquadratic) meshes are refined; the L2 error falls like
h^2, h^3 and h^3.

    python examples/poisson_scikit_fem.py
"""

from __future__ import annotations

import sys

import numpy as np

L_SHAPE_WITH_HOLE = "POLYGON ((0 0, 2 0, 2 1, 1 1, 1 2, 0 2, 0 0), (0.25 0.25, 0.25 0.75, 0.75 0.75, 0.75 0.25, 0.25 0.25))"
#: scikit-fem element of each autoquad kind and the L2 convergence rate it should reach
ELEMENTS = {"quad4": ("ElementQuad1", 2), "quad8": ("ElementQuadS2", 3), "quad9": ("ElementQuad2", 3)}


def exact(x, y):
    return np.sin(2 * x + 1) * np.cos(y) + x * y**2


def exact_grad(x, y):
    return np.array([2 * np.cos(2 * x + 1) * np.cos(y) + y**2, -np.sin(2 * x + 1) * np.sin(y) + 2 * x * y])


def source(x, y):
    return 5 * np.sin(2 * x + 1) * np.cos(y) - 2 * x


def solve(mesh, element, dirichlet: str = "outer", neumann: str = "hole-0") -> tuple[float, float]:
    """Solve on the scikit-fem ``mesh`` (with named boundaries) with ``element``; (largest facet, L2 error)."""
    from skfem import Basis, BilinearForm, FacetBasis, Functional, LinearForm, condense, solve as linsolve
    from skfem.helpers import dot, grad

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
    b += flux.assemble(FacetBasis(mesh, element, facets=mesh.boundaries[neumann], intorder=6))
    fixed = basis.get_dofs(mesh.boundaries[dirichlet]).all()
    u = basis.zeros()
    u[fixed] = exact(*basis.doflocs[:, fixed])
    u = linsolve(*condense(a, b, x=u, D=fixed))
    error = np.sqrt(squared_error.assemble(basis, uh=basis.interpolate(u)))
    h = np.linalg.norm(mesh.p[:, mesh.facets[1]] - mesh.p[:, mesh.facets[0]], axis=0).max()
    return float(h), float(error)


def convergence(kind: str, divisions=(1, 2, 4, 8), convert=None) -> tuple[list[tuple[float, float]], float]:
    """(h, error) per refinement and the log-log slope of error against h.

    convert  autoquad Mesh -> scikit-fem mesh with named boundaries (default: ``Mesh.to_skfem``)
    """
    import shapely
    import skfem

    import autoquad

    domain = shapely.from_wkt(L_SHAPE_WITH_HOLE)
    element = getattr(skfem, ELEMENTS[kind][0])()
    convert = convert or (lambda mesh: mesh.to_skfem())
    results = [solve(convert(autoquad.mesh(domain, kind=kind, divisions=d)), element) for d in divisions]
    h, err = np.log(np.array(results)).T
    return results, float(np.polyfit(h, err, 1)[0])


def main() -> int:
    for kind, (element, rate) in ELEMENTS.items():
        results, slope = convergence(kind)
        for h, err in results:
            print(f"{kind}  h = {h:.4f}  L2 error = {err:.3e}")
        print(f"{kind}  {element}: rate = {slope:.2f} (expected {rate})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
