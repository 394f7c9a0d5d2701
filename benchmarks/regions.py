"""What regions cost downstream of the coarse mesh: building and checking a partition of 400 regions
against the same coarse mesh as one region, in the same run (best of three).

The coarse mesh is a 40 x 40 grid of quads with its inner nodes moved (unstructured-looking
shapes), cut into 20 x 20 parcels of 2 x 2 quads each: 400 regions, 760 interfaces. The peer is
the same coarse mesh with every quad in one region.

    python benchmarks/regions.py
"""

from __future__ import annotations

import time

import numpy as np

import autoquad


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


if __name__ == "__main__":
    main()
