"""Hypothesis strategies of meshes for the report, plot and picture tests.

- ``pipeline_meshes``: what autoquad makes: the shared test domains (holes, a star, the paper's
  9-gon) in every kind, divided 1 or 2 times, scaled by 1e-6 to 1e6 and moved as far as 1e6 (so
  elements far from the origin carry rounding noise);
- ``array_meshes``: anything the Mesh type accepts: a few nodes, often coincident, and cells of
  random node ids (inverted, collapsed, zero-area and zero-length elements; Verdict's 1e30);
- ``special_meshes``: one element; a grid whose metrics are all exactly equal; one element whose
  four corners coincide;
- ``meshes``: any of them.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import shapely
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import autoquad
from autoquad.elements import element
from autoquad.mesh import Mesh
from conftest import DOMAINS, star
from quad_meshes import grid

KINDS = list(autoquad.KINDS)
POLYGONS = {
    "l-shape-hole": DOMAINS["l-shape-hole"],
    "ninegon": DOMAINS["ninegon"],
    "triangle": DOMAINS["triangle"],
    "star12": star(6),
    "square": shapely.box(0, 0, 1, 1),
}


@lru_cache(maxsize=None)
def made(name: str, kind: str, divisions: int) -> Mesh:
    return autoquad.mesh(POLYGONS[name], kind=kind, divisions=divisions)


@st.composite
def pipeline_meshes(draw) -> Mesh:
    mesh = made(draw(st.sampled_from(sorted(POLYGONS))), draw(st.sampled_from(KINDS)), draw(st.integers(1, 2)))
    scale = 10.0 ** draw(st.integers(-6, 6))
    shift = draw(st.sampled_from([0.0, -37.5, 1e3, 1e6]))
    return mesh.replace(points=mesh.points * scale + shift, domain=None)


@st.composite
def array_meshes(draw) -> Mesh:
    kind = draw(st.sampled_from(KINDS))
    n = draw(st.integers(1, 10))
    coordinate = st.one_of(st.integers(-2, 2).map(float), st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False))
    points = draw(arrays(np.float64, (n, 2), elements=coordinate))
    cells = draw(arrays(np.int64, (draw(st.integers(1, 5)), element(kind).n_nodes), elements=st.integers(0, n - 1)))
    return Mesh(points, cells, kind)


def _special() -> list[Mesh]:
    square = Mesh([(0, 0), (1, 0), (1, 1), (0, 1)], [[0, 1, 2, 3]])
    point = Mesh([(3, 3)] * 4, [[0, 1, 2, 3]])
    return [square, grid(4, 3), point, made("square", "quad25", 1), made("l-shape-hole", "quad9", 1)]


SPECIAL = _special()
special_meshes = st.sampled_from(SPECIAL)
meshes = st.one_of(special_meshes, pipeline_meshes(), array_meshes())
