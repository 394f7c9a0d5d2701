"""Meshes for the io tests, made by the real pipeline on the shared test domains.

``lshape(kind, divisions)``: the L-shape with a square hole of conftest, its outer ring's edges
named (so tags overlap: every named edge also carries "outer"). ``ninegon(kind, divisions)``: the
paper's nonconvex 9-gon (one ring, no edge names).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

import autoquad
from conftest import L_SHAPE_WITH_HOLE, NINEGON_RING

#: outer ring of L_SHAPE_WITH_HOLE: (0,0) (2,0) (2,1) (1,1) (1,2) (0,2)
OUTER_EDGES = ("bottom", "right", "step-top", "step-side", "top", "left")
EDGE_LINES = {  # tag -> (axis, value) of the line its edges lie on
    "bottom": (1, 0.0), "right": (0, 2.0), "step-top": (1, 1.0), "step-side": (0, 1.0),
    "top": (1, 2.0), "left": (0, 0.0),
}
KINDS = list(autoquad.KINDS)


@lru_cache(maxsize=None)
def lshape(kind: str = "quad4", divisions: int = 1) -> autoquad.Mesh:
    mesh = autoquad.mesh(L_SHAPE_WITH_HOLE, kind=kind, divisions=divisions)
    return mesh.replace(edge_names=(OUTER_EDGES, None))


@lru_cache(maxsize=None)
def ninegon(kind: str = "quad4", divisions: int = 1) -> autoquad.Mesh:
    return autoquad.mesh(NINEGON_RING, kind=kind, divisions=divisions)


def abaqus_blocks(text: str) -> dict[str, str]:
    """{keyword line without '*': the lines after it} of an Abaqus .inp text."""
    blocks = {}
    for chunk in text.split("\n*")[1:]:
        head, _, body = chunk.partition("\n")
        blocks[head] = body
    return blocks


def abaqus_surface(blocks: dict[str, str], label: str) -> set[tuple[int, int]]:
    """(element id 0-based, local edge) of every face of the element-based surface ``label``."""
    got = set()
    for line in blocks[f"SURFACE, TYPE=ELEMENT, NAME={label}"].splitlines():
        if line:
            elset, face = [s.strip() for s in line.split(",")]
            ids = np.array(blocks[f"ELSET, ELSET={elset}"].replace(",", " ").split(), dtype=int) - 1
            got |= {(i, int(face[1]) - 1) for i in ids.tolist()}
    return got
