"""Write and read times and file sizes of every format for a large mesh (prints a table).

    python benchmarks/io_formats.py [divisions]
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

import shapely

import autoquad
import autoquad.io

DOMAIN = shapely.from_wkt(
    "POLYGON ((0 0, 2 0, 2 1, 1 1, 1 2, 0 2, 0 0), (0.25 0.25, 0.25 0.75, 0.75 0.75, 0.75 0.25, 0.25 0.25))"
)
CASES = [("quad4", ".msh", {}), ("quad4", ".msh", {"version": "2.2"}), ("quad9", ".msh", {}),
         ("quad9", ".vtu", {}), ("quad16", ".vtu", {}), ("quad9", ".xdmf", {}), ("quad8", ".inp", {}),
         ("quad17", ".npz", {}), ("quad17", ".json", {})]


def main(divisions: int = 16) -> int:
    meshes = {}
    with tempfile.TemporaryDirectory() as tmp:
        print(f"{'kind':7} {'format':12} {'nodes':>8} {'cells':>7} {'write s':>8} {'read s':>7} {'MB':>7}")
        for kind, suffix, options in CASES:
            mesh = meshes.setdefault(kind, autoquad.mesh(DOMAIN, kind=kind, divisions=divisions))
            path = Path(tmp) / f"m{suffix}"
            t0 = time.perf_counter()
            autoquad.io.write(mesh, path, **options)
            t1 = time.perf_counter()
            readable = suffix in autoquad.io.READERS
            if readable:
                autoquad.io.read(path)
            t2 = time.perf_counter()
            size = path.stat().st_size + (path.with_suffix(".h5").stat().st_size if suffix == ".xdmf" else 0)
            label = suffix + (f" {options['version']}" if options else "")
            read_s = f"{t2 - t1:7.3f}" if readable else "      -"
            print(f"{kind:7} {label:12} {mesh.n_points:8d} {mesh.n_cells:7d} {t1 - t0:8.3f} {read_s} {size / 1e6:7.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main(int(sys.argv[1]) if len(sys.argv) > 1 else 16))
