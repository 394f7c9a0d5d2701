"""Time and peak memory per stage: the paper's nonconvex 9-gon into ~1M quad4 and ~1M quad9.

    python benchmarks/pipeline.py [--elements 1000000]

Peak memory is numpy's traced allocation (tracemalloc) per stage, against the bytes of the output
arrays (points + cells). The peer is plain numpy building a structured N x N grid of quads with
the same element count, measured in the same run.
"""

from __future__ import annotations

import argparse
import time
import tracemalloc

import numpy as np

import autoquad
from autoquad.front import split
from autoquad.lattice import lattice_mesh

NINEGON = [(0.25, 0), (0.75, 0.5), (0.75, 0), (1, 0.5), (0.875, 0.625), (0.75, 0.75), (0.75, 0.85), (0.5, 1),
           (0, 0.75), (0.25, 0.5)]


def measure(fn, *args, repeat: int = 3, **kwargs):
    """(result, best wall time of ``repeat`` untraced runs, peak traced bytes of one more run)."""
    seconds = []
    for _ in range(repeat):
        start = time.perf_counter()
        result = fn(*args, **kwargs)
        seconds.append(time.perf_counter() - start)
        del result
    tracemalloc.start()
    result = fn(*args, **kwargs)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return result, min(seconds), peak


def numpy_grid(n: int):
    """The peer: an n x n structured quad grid of the unit square in plain numpy."""
    x = np.linspace(0.0, 1.0, n + 1)
    points = np.stack(np.meshgrid(x, x), axis=-1).reshape(-1, 2)
    ids = np.arange((n + 1) ** 2).reshape(n + 1, n + 1)
    cells = np.stack([ids[:-1, :-1], ids[:-1, 1:], ids[1:, 1:], ids[1:, :-1]], axis=-1).reshape(-1, 4)
    return points, cells


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--elements", type=int, default=1_000_000)
    args = parser.parse_args(argv)
    autoquad.mesh(NINEGON, divisions=2)  # warm up imports and caches

    domain, t_geom, _ = measure(autoquad.as_domain, NINEGON)
    coarse, t_front, _ = measure(split, domain)
    n = int(round(np.sqrt(args.elements / coarse.n_cells)))
    print(f"9-gon: {coarse.n_cells} coarse quads, divisions {n} x {n}")
    print(f"{'stage':<28}{'elements':>10}{'nodes':>10}{'time s':>9}{'peak MB':>9}{'out MB':>8}{'peak/out':>9}")
    print(f"{'geometry':<28}{'':>10}{'':>10}{t_geom:9.4f}")
    print(f"{'front (triangle + split)':<28}{coarse.n_cells:>10}{coarse.n_points:>10}{t_front:9.4f}")
    for kind in ("quad4", "quad9"):
        fine, t_ref, peak = measure(lattice_mesh, coarse, n, n, kind)
        out = fine.points.nbytes + fine.cells.nbytes
        _, t_chk, peak_chk = measure(autoquad.check, fine)
        print(f"{'refine+upgrade ' + kind:<28}{fine.n_cells:>10}{fine.n_points:>10}{t_ref:9.3f}"
              f"{peak / 1e6:9.1f}{out / 1e6:8.1f}{peak / out:9.2f}")
        print(f"{'check ' + kind:<28}{fine.n_cells:>10}{fine.n_points:>10}{t_chk:9.3f}{peak_chk / 1e6:9.1f}")
        _, t_all, _ = measure(autoquad.mesh, NINEGON, kind=kind, divisions=n, check=False)
        print(f"{'autoquad.mesh ' + kind + ' (no check)':<28}{fine.n_cells:>10}{fine.n_points:>10}{t_all:9.3f}")
    side = int(round(np.sqrt(args.elements)))
    (points, cells), t_np, peak_np = measure(numpy_grid, side)
    print(f"{'peer: numpy structured grid':<28}{len(cells):>10}{len(points):>10}{t_np:9.3f}{peak_np / 1e6:9.1f}"
          f"{(points.nbytes + cells.nbytes) / 1e6:8.1f}{peak_np / (points.nbytes + cells.nbytes):9.2f}")


if __name__ == "__main__":
    main()
