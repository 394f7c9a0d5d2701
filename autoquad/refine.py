"""Bilinear refiner: every coarse quad divided m x n through the paper's bilinear map (eq. 5).

``divisions`` is an int N (N x N everywhere), a pair (m, n), or per-quad arrays (C,) / (C, 2).
Neighbouring quads must give a shared edge the same count; ``align`` rotates the quads' starting
corners so that a pair (m, n) is conforming where the coarse mesh allows it.
"""

from __future__ import annotations

import numbers

import numpy as np
from .errors import OptionError
from .graph import components
from .lattice import lattice_mesh
from .limits import refuse_divisions
from .mesh import Mesh

__all__ = ["refine", "align", "division_counts"]


def division_counts(divisions, n_quads: int) -> tuple[np.ndarray, np.ndarray]:
    """Per-quad counts (m (C,), n (C,)) from an int, an (m, n) pair or per-quad arrays."""
    if isinstance(divisions, numbers.Integral) and not isinstance(divisions, bool):
        refuse_divisions(int(divisions), "divisions")
        m = n = np.full(n_quads, int(divisions), dtype=np.int64)
    else:
        arr = np.asarray(divisions)
        if arr.dtype.kind == "O" and all(isinstance(v, numbers.Integral) for v in arr.flat):
            refuse_divisions(max(arr.flat), "divisions")  # integers beyond int64
        if arr.dtype.kind not in "iu":
            raise OptionError(
                f"divisions: expected an int, an (m, n) pair or per-quad integer arrays, got {divisions!r}"
            )
        if arr.shape == (2,):
            m, n = np.full(n_quads, arr[0]), np.full(n_quads, arr[1])
        elif arr.shape == (n_quads,):
            m = n = arr
        elif arr.shape == (n_quads, 2):
            m, n = arr[:, 0], arr[:, 1]
        else:
            raise OptionError(
                f"divisions: expected an int, (m, n), ({n_quads},) or ({n_quads}, 2), got shape {arr.shape}"
            )
    if n_quads:
        refuse_divisions(max(int(np.max(m)), int(np.max(n))), "divisions")
    m, n = np.asarray(m, dtype=np.int64), np.asarray(n, dtype=np.int64)
    if n_quads and min(m.min(), n.min()) < 1:
        raise OptionError(f"divisions: expected counts >= 1, got {min(m.min(), n.min())}")
    return m, n


def refine(mesh: Mesh, divisions=1, kind: str | None = None) -> Mesh:
    """Divide every element of ``mesh`` (by its corners) m x n; keeps the kind unless given."""
    m, n = division_counts(divisions, mesh.n_cells)
    return lattice_mesh(mesh, m, n, kind or mesh.kind)


def align(mesh: Mesh) -> Mesh:
    """Rotate each quad's starting corner so every chord crosses its quads the same way.

    After alignment, edges 0 and 2 of every quad lie on u-chords and edges 1 and 3 on v-chords,
    so divisions (m, n) with m != n stay conforming. Raises OptionError where a chord turns back
    on itself (as around the centroid of a triangle split into three quads).
    """
    side_a, side_b = mesh.edge_table.shared_sides()
    flip = (side_a + side_b) % 2  # turns s_a xor s_b must equal this (parity of the local edges)
    a, b = 2 * (side_a // 4), 2 * (side_b // 4)
    rows = np.concatenate([a, a + 1])
    cols = np.concatenate([b + flip, b + 1 - flip])
    n = 2 * mesh.n_cells
    _, comp = components(n, rows, cols)
    comp = comp.reshape(-1, 2)
    clash = np.flatnonzero(comp[:, 0] == comp[:, 1])
    if len(clash):
        raise OptionError(
            "divisions (m, n) with m != n: expected a coarse mesh whose chords cross every quad the "
            f"same way, got a chord that turns back through coarse quads {clash[:6].tolist()}; "
            "use divisions=N or per-quad counts"
        )
    turn = (comp[:, 0] > comp[:, 1]).astype(np.int64)
    cols = (np.arange(4) + turn[:, None]) % 4
    corners = np.take_along_axis(mesh.corners, cols, axis=1)
    if mesh.kind != "quad4":
        raise OptionError(f"align: expected a quad4 mesh, got {mesh.kind}")
    return mesh.replace(cells=corners)
