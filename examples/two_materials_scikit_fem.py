"""Two materials, one mesh: a Poisson problem with a conductivity jump, solved with scikit-fem.

    -div(k grad u) = f  on the plate [0, 2] x [0, 1],  k = 1 in region "left", k = 10 in "right",
    u = exact           on the whole boundary,

with the two regions meeting on the slanted line from (0.8, 0) to (1.2, 1). With s the signed
distance from that line (negative in "left") and t the coordinate along it, the exact solution

    u = (sin(2 s) / k + 1) cos(t)

is continuous, its flux k du/ds = 2 cos(2 s) cos(t) is continuous across the interface, and its
gradient jumps there (a kink). The mesh comes either from coarse quads given by hand (the paper's
manual mode, a region per quad) that autoquad refines, or from the two polygons themselves,
meshed together by ``autoquad.mesh(collection, regions=True)``; it goes through a Gmsh .msh file
and meshio into scikit-fem, which takes the conductivity from the file's physical surfaces
("left", "right").

On a mesh whose elements follow the interface the L2 error falls at the element's rate (h^2 for
quad4, h^3 for quad8 and quad9). If the regions do not conform (each meshed on its own, the border's
nodes not shared) or the conductivity is given to the wrong elements, the kink is not resolved and
the rate breaks.

    python examples/two_materials_scikit_fem.py
"""

from __future__ import annotations

import logging
import sys
import tempfile
from pathlib import Path

import numpy as np

K = {"left": 1.0, "right": 10.0}
A, B = np.array([0.8, 0.0]), np.array([1.2, 1.0])  # the interface
TANGENT = (B - A) / np.linalg.norm(B - A)
NORMAL = np.array([TANGENT[1], -TANGENT[0]])  # points from "left" into "right"


def coordinates(x, y):
    """(s, t): signed distance from the interface (positive in "right") and position along it."""
    dx, dy = x - A[0], y - A[1]
    return dx * NORMAL[0] + dy * NORMAL[1], dx * TANGENT[0] + dy * TANGENT[1]


def exact(x, y):
    s, t = coordinates(x, y)
    k = np.where(s < 0, K["left"], K["right"])
    return (np.sin(2 * s) / k + 1) * np.cos(t)


def source(x, y):
    """f = -div(k grad u) = -(F'' G + (F + k) G'') with F = sin(2 s), G = cos(t), on either side."""
    s, t = coordinates(x, y)
    k = np.where(s < 0, K["left"], K["right"])
    return (4 * np.sin(2 * s) + np.sin(2 * s) + k) * np.cos(t)


def coarse_plate():
    """4 x 2 coarse quads (trapezoids), two columns per region, the interface a column of edges."""
    import autoquad

    bottom, top = np.array([0.0, 0.4, 0.8, 1.4, 2.0]), np.array([0.0, 0.6, 1.2, 1.6, 2.0])
    v = np.array([0.0, 0.5, 1.0])
    x = bottom[:, None] * (1 - v) + top[:, None] * v  # (5, 3)
    points = np.stack([x.ravel(), np.broadcast_to(v, x.shape).ravel()], axis=1)
    ids = np.arange(len(points)).reshape(5, 3)
    quads = np.stack([ids[:-1, :-1], ids[1:, :-1], ids[1:, 1:], ids[:-1, 1:]], axis=-1).reshape(-1, 4)
    regions = np.repeat([0, 0, 1, 1], 2)
    return autoquad.Mesh(points, quads, regions=regions, region_names=("left", "right"))


def plate_polygons() -> dict:
    """The plate as two polygons meeting on the interface: a FeatureCollection, ids "left", "right"."""
    rings = {"left": [(0, 0), (*A,), (*B,), (0, 1)], "right": [(*A,), (2, 0), (2, 1), (*B,)]}
    return {"type": "FeatureCollection", "features": [
        {"type": "Feature", "id": name, "properties": {}, "geometry": {"type": "Polygon", "coordinates": [ring + ring[:1]]}}
        for name, ring in rings.items()
    ]}


def from_polygons(kind: str, divisions: int):
    """The two polygons meshed as regions of one mesh: the same coarse mesh, divided ``divisions`` times."""
    import autoquad

    return autoquad.mesh(plate_polygons(), kind, divisions, regions=True)


def refined(kind: str, divisions: int):
    import autoquad

    return autoquad.upgrade(autoquad.refine(coarse_plate(), divisions), kind)


def separately(kind: str, divisions: int):
    """Each region refined on its own ("right" one division finer) and the two meshes put side by
    side: the border's nodes are not shared (a non-conforming interface; autoquad.check refuses it)."""
    import autoquad

    coarse = coarse_plate()
    parts, offset = [], 0
    for r in range(len(coarse.region_names)):
        used, quads = np.unique(coarse.corners[coarse.regions == r], return_inverse=True)
        part = autoquad.upgrade(autoquad.refine(autoquad.Mesh(coarse.points[used], quads.reshape(-1, 4)), divisions + r), kind)
        parts.append((part.points, part.cells + offset, np.full(part.n_cells, r)))
        offset += part.n_points
    points, cells, regions = (np.concatenate(x) for x in zip(*parts))
    return autoquad.Mesh(points, cells, kind, regions=regions, region_names=coarse.region_names)


def skfem_mesh(path):
    """The scikit-fem mesh, element and each element's conductivity (from the physical surfaces of
    the .msh file ``path``, as meshio reads them)."""
    import meshio
    from skfem import ElementQuad1, ElementQuad2, ElementQuadS2, MeshQuad1
    from skfem.io.meshio import from_meshio

    data = meshio.read(path, file_format="gmsh")
    quad = next(b.type for b in data.cells if b.type.startswith("quad"))
    per_block = [np.zeros(len(b.data)) for b in data.cells]
    for name, value in K.items():
        for k, idx in zip(per_block, data.cell_sets[name]):
            k[idx] = value
    k = np.concatenate([k for b, k in zip(data.cells, per_block) if b.type == quad])
    if quad == "quad8":  # scikit-fem has no 8-node geometry; the elements are straight-sided
        corners = np.concatenate([b.data[:, :4] for b in data.cells if b.type == quad])
        used, corners = np.unique(corners, return_inverse=True)
        return MeshQuad1(data.points[used, :2].T, corners.reshape(-1, 4).T), ElementQuadS2(), k
    return from_meshio(data), ElementQuad2() if quad == "quad9" else ElementQuad1(), k


def on_outer_boundary(x):
    """True on the plate's outline (not on a border between regions meshed twice)."""
    return (np.abs(x[0]) < 1e-9) | (np.abs(x[0] - 2) < 1e-9) | (np.abs(x[1]) < 1e-9) | (np.abs(x[1] - 1) < 1e-9)


def solve(path) -> tuple[float, float]:
    """Solve on the .msh file ``path``; returns (largest element edge, L2 error)."""
    from skfem import Basis, BilinearForm, ElementQuad0, Functional, LinearForm, condense, solve as linsolve
    from skfem.helpers import dot, grad

    mesh, element, k = skfem_mesh(path)
    basis = Basis(mesh, element, intorder=8)
    conductivity = basis.with_element(ElementQuad0()).interpolate(k)

    @BilinearForm
    def diffusion(u, v, w):
        return w["k"] * dot(grad(u), grad(v))

    @LinearForm
    def load(v, w):
        return source(*w.x) * v

    @Functional
    def squared_error(w):
        return (w["uh"] - exact(*w.x)) ** 2

    a = diffusion.assemble(basis, k=conductivity)
    b = load.assemble(basis)
    fixed = basis.get_dofs(mesh.facets_satisfying(on_outer_boundary, boundaries_only=True)).all()
    u = basis.zeros()
    u[fixed] = exact(*basis.doflocs[:, fixed])
    u = linsolve(*condense(a, b, x=u, D=fixed))
    error = np.sqrt(squared_error.assemble(basis, uh=basis.interpolate(u)))
    h = np.linalg.norm(mesh.p[:, mesh.facets[1]] - mesh.p[:, mesh.facets[0]], axis=0).max()
    return float(h), float(error)


def convergence(kind: str, divisions=(2, 4, 8), workdir=None, build=refined, relabel=None):
    """(h, error) per refinement and the log-log slope of error against h.

    build    refined or from_polygons (conforming, regions right) or separately (border meshed twice)
    relabel  None, or a function (mesh -> regions) that gives the elements other regions
    """
    import autoquad.io

    workdir = Path(workdir or tempfile.mkdtemp(prefix="autoquad-two-materials-"))
    results = []
    for d in divisions:
        mesh = build(kind, d)
        if relabel is not None:
            mesh = mesh.replace(regions=relabel(mesh))
        results.append(solve(autoquad.io.write(mesh, workdir / f"{kind}-{d}.msh")))
    h, err = np.log(np.array(results)).T
    return results, float(np.polyfit(h, err, 1)[0])


def vertical_split(mesh):
    """Regions by x < 1 at element centres: the conductivity jump moved off the interface."""
    return (mesh.points[mesh.corners].mean(axis=1)[:, 0] > 1.0).astype(np.int64)


def one_layer_off(mesh):
    """The "left" elements touching the interface given to "right": the jump one element off."""
    touching = np.isin(mesh.corners, mesh.interface_edges).any(axis=1)
    return np.where(touching, 1, mesh.regions)


def main() -> int:
    logging.getLogger("skfem").setLevel(logging.ERROR)  # skfem cannot read quad9's line3 tags itself
    cases = [("conforming", refined, None), ("regions=True", from_polygons, None),
             ("one layer mislabelled", refined, one_layer_off),
             ("mislabelled (x < 1)", refined, vertical_split), ("border meshed twice", separately, None)]
    for kind, divisions in (("quad4", (1, 2, 4, 8)), ("quad8", (1, 2, 4, 8)), ("quad9", (1, 2, 4, 8))):
        for label, build, relabel in cases:
            results, slope = convergence(kind, divisions, build=build, relabel=relabel)
            errors = "  ".join(f"{e:.2e}" for _, e in results)
            print(f"{kind}  {label:22s} L2 errors {errors}   rate {slope:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
