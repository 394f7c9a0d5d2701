"""Element upgrader: quad4 to quad8/9/12/16/17/25 by inserting nodes on each element's bilinear map.

Edge nodes are made once per edge and shared by its two elements; each element lists them in its
own direction (Gmsh order, see ``autoquad.elements``). Nodes are rebuilt from the corners, so the
input may be of any kind.
"""

from __future__ import annotations

from .lattice import lattice_mesh
from .mesh import Mesh

__all__ = ["upgrade"]


def upgrade(mesh: Mesh, kind: str) -> Mesh:
    """The mesh with every element converted to ``kind`` (e.g. ``"quad17"``)."""
    return lattice_mesh(mesh, 1, 1, kind)
