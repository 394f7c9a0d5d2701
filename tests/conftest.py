"""Shared fixtures: the paper's example domains (vertex lists of its MATLAB case list)."""

import numpy as np
import pytest
import shapely

SQRT3 = np.sqrt(3.0)

# Rathod et al., MATLAB case list: vertices A1..A11 of the nonconvex 9-gon and its five quads
NINEGON_POINTS = np.array(
    [(0.25, 0), (0.75, 0.5), (0.75, 0), (1, 0.5), (0.75, 0.75), (0.75, 0.85), (0.5, 1), (0, 0.75),
     (0.25, 0.5), (0.875, 0.625), (0.5, 0.625)]
)
NINEGON_QUADS = np.array([[11, 5, 6, 7], [9, 11, 7, 8], [11, 9, 1, 2], [5, 11, 2, 10], [10, 2, 3, 4]]) - 1
NINEGON_RING = NINEGON_POINTS[[0, 1, 2, 3, 9, 4, 5, 6, 7, 8]]

# convex hexagon A1..A9 (A2, A8 collinear midpoints) and its four quads
HEXAGON_POINTS = np.array(
    [(0, 0.25), (0.05, 0.125), (0.1, 0), (0.7, 0.2), (1, 0.5), (0.75, 0.85), (0.5, 1), (0.25, 0.625),
     (0.475, 0.4125)]
)
HEXAGON_QUADS = np.array([[9, 4, 5, 6], [8, 9, 6, 7], [9, 8, 1, 2], [4, 9, 2, 3]]) - 1
HEXAGON_RING = HEXAGON_POINTS[:8]

# equilateral triangle A1..A7 (midpoints A4..A6, centroid A7) and its three quads
TRIANGLE_POINTS = np.array(
    [(-0.5, 0), (0.5, 0), (0, SQRT3 / 2), (0, 0), (0.25, SQRT3 / 4), (-0.25, SQRT3 / 4), (0, SQRT3 / 6)]
)
TRIANGLE_QUADS = np.array([[7, 6, 1, 4], [7, 4, 2, 5], [7, 5, 3, 6]]) - 1
TRIANGLE_RING = TRIANGLE_POINTS[:3]

QUADRILATERAL_RING = np.array([(0, 0), (10, 0), (8, 7), (0, 10)], dtype=float)

PAPER_MANUAL = {
    "quadrilateral": (QUADRILATERAL_RING, np.array([[0, 1, 2, 3]]), QUADRILATERAL_RING),
    "triangle": (TRIANGLE_POINTS, TRIANGLE_QUADS, TRIANGLE_RING),
    "hexagon": (HEXAGON_POINTS, HEXAGON_QUADS, HEXAGON_RING),
    "ninegon": (NINEGON_POINTS, NINEGON_QUADS, NINEGON_RING),
}

L_SHAPE_WITH_HOLE = shapely.Polygon(
    [(0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)], [[(0.25, 0.25), (0.75, 0.25), (0.75, 0.75), (0.25, 0.75)]]
)


def star(n_tips: int = 20, r_in: float = 0.45, r_out: float = 1.0) -> shapely.Polygon:
    t = np.arange(2 * n_tips) * np.pi / n_tips
    r = np.where(np.arange(2 * n_tips) % 2 == 0, r_out, r_in)
    return shapely.Polygon(np.column_stack([r * np.cos(t), r * np.sin(t)]))


PAPER_DOMAINS = {name: shapely.Polygon(ring) for name, (_, _, ring) in PAPER_MANUAL.items()}
DOMAINS = {**PAPER_DOMAINS, "l-shape-hole": L_SHAPE_WITH_HOLE, "star40": star(20)}


@pytest.fixture(params=sorted(DOMAINS))
def domain(request):
    return DOMAINS[request.param]


@pytest.fixture(scope="module")
def session():
    """An initialised Gmsh API (quiet, no config files), finalised after the module."""
    gmsh = pytest.importorskip("gmsh")
    gmsh.initialize(["-noenv"], readConfigFiles=False, interruptible=False)
    gmsh.option.setNumber("General.Terminal", 0)
    yield gmsh
    gmsh.finalize()
