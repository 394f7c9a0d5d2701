"""Quality report, picture and in-memory conversion times from 1e3 to 1e6 elements (prints a table).

    python benchmarks/report.py [largest divisions]

The L-shape with a square hole as quad4 (the paper's split front, autoquad's defaults). Each
figure is the best of ``REPEAT`` runs. Peers, measured in the same run on the same mesh:

- ``quality``: autoquad.quality alone (what every report computes first);
- ``mpl faces``: matplotlib drawing the same faces the plain way (one PolyCollection path per
  element and one LineCollection path per edge, saved as PNG), up to ``PEER_LIMIT`` elements;
- ``meshio .vtu``: writing the mesh with autoquad.io (the file a notebook would otherwise need).
"""

from __future__ import annotations

import io
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import shapely

import autoquad
import autoquad.io
from autoquad.report import render, summarize

DOMAIN = shapely.from_wkt(
    "POLYGON ((0 0, 2 0, 2 1, 1 1, 1 2, 0 2, 0 0), (0.25 0.25, 0.25 0.75, 0.75 0.75, 0.75 0.25, 0.25 0.25))"
)
REPEAT = 3
PEER_LIMIT = 200_000


def best(run) -> float:
    times = []
    for _ in range(REPEAT):
        start = time.perf_counter()
        run()
        times.append(time.perf_counter() - start)
    return min(times)


def plain_matplotlib(mesh) -> None:
    from matplotlib.collections import LineCollection, PolyCollection
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7, 6), dpi=150)
    ax = fig.add_subplot()
    ax.add_collection(PolyCollection(mesh.points[mesh.corners], facecolors="#eef3f8"))
    ax.add_collection(LineCollection(mesh.points[mesh.edges], colors="k", linewidths=0.25))
    ax.autoscale_view()
    fig.savefig(io.BytesIO(), format="png")


def main(largest: int = 136) -> int:
    header = ["elements", "quality", "json", "html", "plot png", "mpl faces", "svg repr", "to_meshio", "to_skfem",
              "to_pyvista", ".vtu write"]
    print("  ".join(f"{h:>10}" for h in header) + "   (seconds, best of 3)")
    with tempfile.TemporaryDirectory() as tmp:
        for divisions in [d for d in (3, 10, 32, largest) if d <= largest]:
            mesh = autoquad.mesh(DOMAIN, divisions=divisions)
            q = autoquad.quality(mesh)
            summary = summarize(mesh, quality=q)
            row = [
                best(lambda: autoquad.quality(mesh)),
                best(lambda: render(summarize(mesh, quality=q), "json")),
                best(lambda: render(summary, "html", mesh=mesh, quality=q)),
                best(lambda: autoquad.plot(mesh).savefig(io.BytesIO(), format="png")),
                best(lambda: plain_matplotlib(mesh)) if mesh.n_cells <= PEER_LIMIT else np.nan,
                best(mesh._repr_svg_),
                best(mesh.to_meshio),
                best(mesh.to_skfem),
                best(lambda: mesh.to_pyvista(quality=q)),
                best(lambda: autoquad.io.write(mesh, Path(tmp) / "m.vtu")),
            ]
            print(f"{mesh.n_cells:>10}  " + "  ".join(f"{t:>10.3f}" for t in row), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(int(sys.argv[1]) if len(sys.argv) > 1 else 136))
