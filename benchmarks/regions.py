"""What regions cost, each against its peer measured in the same run (best of three).

1. Downstream of the coarse mesh: building and checking a partition of 400 regions against the
   same coarse mesh as one region. The coarse mesh is a 40 x 40 grid of quads with its inner nodes
   moved (unstructured-looking shapes), cut into 20 x 20 parcels of 2 x 2 quads each: 400 regions,
   760 interfaces. The peer is the same coarse mesh with every quad in one region.
2. The whole pipeline: ``autoquad.mesh(collection, regions=True, size=h)`` (defaults otherwise:
   pair front, checked) against ``autoquad.mesh(union, size=h)``, the union of the same polygons
   as one polygon, at two sizes: a partition of hundreds of regions against one polygon.
   Partitions: 400 Voronoi cells of the unit square, a 20 x 20 grid of parcels, and the 177
   countries of data/countries.geojson in longitude/latitude (their union: 130 parts).

    python benchmarks/regions.py
"""

from __future__ import annotations

import json
import time
import warnings
from pathlib import Path

import numpy as np
import shapely

import autoquad
from autoquad.partition import as_partition

DATA = Path(__file__).resolve().parents[1] / "data"


def coarse(n: int = 40, parcels: int = 20):
    rng = np.random.default_rng(7)
    i, j = np.meshgrid(np.arange(n + 1), np.arange(n + 1), indexing="ij")
    xy = np.stack([i, j], axis=-1).astype(float)
    inner = (i > 0) & (i < n) & (j > 0) & (j < n)
    xy[inner] += rng.uniform(-0.2, 0.2, size=(int(inner.sum()), 2))
    ids = np.arange((n + 1) ** 2).reshape(n + 1, n + 1)
    quads = np.stack([ids[:-1, :-1], ids[1:, :-1], ids[1:, 1:], ids[:-1, 1:]], axis=-1).reshape(-1, 4)
    ci, cj = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    side = n // parcels
    region = ((ci // side) * parcels + cj // side).ravel()
    names = tuple(f"parcel-{k}" for k in range(parcels * parcels))
    many = autoquad.Mesh(xy.reshape(-1, 2), quads, regions=region, region_names=names)
    return many, autoquad.Mesh(xy.reshape(-1, 2), quads)


def best(f, runs: int = 3) -> tuple[float, object]:
    times, out = [], None
    for _ in range(runs):
        start = time.perf_counter()
        out = f()
        times.append(time.perf_counter() - start)
    return min(times), out


def voronoi(n: int = 400, seed: int = 0) -> list:
    rng = np.random.default_rng(seed)
    square = shapely.box(0, 0, 1, 1)
    cells = shapely.voronoi_polygons(shapely.multipoints(rng.uniform(0, 1, (n, 2))), extend_to=square)
    return list(shapely.intersection(shapely.get_parts(cells), square))


def grid(n: int = 20) -> list:
    return [shapely.box(i / n, j / n, (i + 1) / n, (j + 1) / n) for i in range(n) for j in range(n)]


def countries() -> dict:
    return json.loads((DATA / "countries.geojson").read_text())


def partitions() -> None:
    """autoquad.mesh(collection, regions=True) against autoquad.mesh(union) at the same size."""
    cases = [("400 Voronoi cells", voronoi(), (0.004, 0.0013)), ("20 x 20 parcels", grid(), (0.004, 0.0013)),
             ("177 countries", countries(), (0.5, 0.15))]
    print(f"\n{'partition (regions=True) vs union':34s} {'size':>7s} {'elements':>17s} {'regions s':>10s} "
          f"{'union s':>8s} {'ratio':>6s}")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # near-duplicates merged in the countries: the same for both
        for name, collection, sizes in cases:
            regions = as_partition(collection)
            union = regions.domain.polygon
            for size in sizes:
                t_many, many = best(lambda: autoquad.mesh(collection, size=size, regions=True))
                t_one, one = best(lambda: autoquad.mesh(union, size=size))
                print(f"{name + f' ({len(many.region_names)})':34s} {size:7g} {many.n_cells:8d}/{one.n_cells:8d} "
                      f"{t_many:10.3f} {t_one:8.3f} {t_many / t_one:6.2f}")


def main() -> None:
    many, one = coarse()
    print(f"coarse: {many.n_cells} quads, {len(many.region_names)} regions, "
          f"{len(many.interface_names)} interfaces ({len(many.interface_edges)} coarse interface edges)")
    print(f"{'stage':34s} {'elements':>9s} {'nodes':>9s} {'400 regions s':>14s} {'1 region s':>11s} {'ratio':>6s}")
    for kind, divisions in (("quad4", 25), ("quad9", 16)):
        t_many, fine_many = best(lambda: autoquad.refine(many, divisions, kind))
        t_one, fine_one = best(lambda: autoquad.refine(one, divisions, kind))
        print(f"{'refine to ' + kind:34s} {fine_many.n_cells:9d} {fine_many.n_points:9d} "
              f"{t_many:14.3f} {t_one:11.3f} {t_many / t_one:6.2f}")
        c_many, _ = best(lambda: autoquad.check(fine_many))
        c_one, _ = best(lambda: autoquad.check(fine_one))
        print(f"{'check ' + kind:34s} {fine_many.n_cells:9d} {fine_many.n_points:9d} "
              f"{c_many:14.3f} {c_one:11.3f} {c_many / c_one:6.2f}")
    derive, _ = best(lambda: fine_many.replace(regions=fine_many.regions))
    print(f"{'derive interfaces (quad9 mesh)':34s} {fine_many.n_cells:9d} {'':9s} {derive:14.3f}")
    partitions()


if __name__ == "__main__":
    main()
