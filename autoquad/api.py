"""The one-call pipeline: polygon -> validated domain -> coarse quads -> refined, upgraded, checked mesh."""

from __future__ import annotations

import numbers

from .check import check as check_mesh
from .errors import OptionError
from .front import FRONTS
from .geometry import as_domain
from .mesh import Mesh
from .refine import align, division_counts
from .lattice import lattice_mesh

__all__ = ["mesh", "coarse_mesh"]


def coarse_mesh(geometry, front: str = "split", min_angle: float = 30.0, max_area: float | None = None) -> Mesh:
    """The coarse all-quad decomposition of ``geometry`` made by the front stage ``front``."""
    try:
        make = FRONTS[front]
    except KeyError:
        raise OptionError(f"front: expected one of {', '.join(FRONTS)}, got {front!r}") from None
    return make(as_domain(geometry), min_angle=min_angle, max_area=max_area)


def mesh(
    geometry,
    kind: str = "quad4",
    divisions=1,
    *,
    front: str = "split",
    min_angle: float = 30.0,
    max_area: float | None = None,
    check: bool = True,
) -> Mesh:
    """Mesh ``geometry`` with conforming, convex, counter-clockwise quadrilaterals of ``kind``.

    geometry   shapely (Multi)Polygon, WKT, GeoJSON (str or dict), a path to .wkt/.geojson/.json,
               or an (n, 2) array of vertices
    kind       quad4, quad8, quad9, quad12, quad16, quad17 or quad25
    divisions  N (every coarse quad N x N) or (m, n) where the coarse mesh allows it
    front      "split" (triangles into three quads)
    min_angle  minimum triangle angle of the constrained triangulation, degrees
    max_area   maximum triangle area of the triangulation (finer coarse mesh)
    check      run :func:`autoquad.check` on the result (on by default)
    """
    coarse = coarse_mesh(geometry, front=front, min_angle=min_angle, max_area=max_area)
    m, n = division_counts(divisions, coarse.n_cells)
    if not isinstance(divisions, numbers.Integral) and (m != n).any():
        coarse = align(coarse)
    result = lattice_mesh(coarse, m, n, kind)
    if check:
        check_mesh(result)
    return result
