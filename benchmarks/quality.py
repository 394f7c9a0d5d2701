"""Time autoquad.quality on a structured 1000 x 1000 quad mesh (1e6 elements) and its quad9 form."""

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from autoquad.mesh import Mesh  # noqa: E402
from autoquad.quality import corner_quality, quality  # noqa: E402


def structured(n: int) -> Mesh:
    x, y = np.meshgrid(np.linspace(0, 1, n + 1), np.linspace(0, 1, n + 1), indexing="ij")
    ids = np.arange((n + 1) ** 2).reshape(n + 1, n + 1)
    cells = np.stack([ids[:-1, :-1].ravel(), ids[1:, :-1].ravel(), ids[1:, 1:].ravel(), ids[:-1, 1:].ravel()], axis=1)
    return Mesh(np.stack([x.ravel(), y.ravel()], axis=1), cells, boundary_edges=np.zeros((0, 2), dtype=np.int64))


def _quad9(mesh: Mesh):
    """Straight-sided quad9 cells over ``mesh`` (nodes not shared: enough for timing)."""
    from autoquad.elements import element

    corners = mesh.points[mesh.corners]  # (M, 4, 2)
    nodes = np.einsum("kc,mcd->mkd", element("quad4").shape(element("quad9").nodes), corners)
    return nodes.reshape(-1, 2), np.arange(nodes.shape[0] * 9).reshape(-1, 9)


def timed(label, fn, repeat=3):
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - start)
    print(f"{label}: {best:.2f} s (best of {repeat})")


if __name__ == "__main__":
    mesh = structured(1000)
    timed("corner_quality, 1e6 quads", lambda: corner_quality(mesh.points[mesh.corners]))
    timed("quality (with sampled det J), 1e6 quad4", lambda: quality(mesh))
    quad9 = Mesh(*_quad9(mesh), kind="quad9")
    timed("quality (with sampled det J), 1e6 quad9", lambda: quality(quad9))
