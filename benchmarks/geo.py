"""What reading maps and drawings costs: projecting with to_crs, and DXF / SVG outlines.

    python benchmarks/geo.py [--repeat 5]

Best wall time of ``repeat`` rounds, each round running every candidate once in turn (so a load
swing on the shared machine hits all alike), the peers measured in the same rounds:

- the five New York boroughs (data/nybb.geojson, 75,000 vertices, EPSG:2263): ``as_domain``
  without and with ``to_crs="EPSG:32618"``; peer: pyproj + shapely projecting the same
  geometries alone (what to_crs adds on top of validating);
- the three test drawings (data/drawings/): autoquad's reader (layers, chords to the tolerance,
  nesting); peer: trimesh's ``load_path`` alone (parsing and loop finding, ``paths``).
"""

from __future__ import annotations

import argparse
import sys
import time
import warnings
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402
import pyproj  # noqa: E402
import shapely  # noqa: E402
import trimesh  # noqa: E402

import autoquad  # noqa: E402
from autoquad.readers import read, read_feature  # noqa: E402

DRAWINGS = [ROOT / "data" / "drawings" / name for name in ("plate.dxf", "two-layers.dxf", "plate.svg")]


def best(repeat: int, *runs) -> list[float]:
    """Best time of each of ``runs`` over ``repeat`` interleaved rounds."""
    times = [float("inf")] * len(runs)
    for _ in range(repeat):
        for k, run in enumerate(runs):
            start = time.perf_counter()
            run()
            times[k] = min(times[k], time.perf_counter() - start)
    return times


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()

    boroughs = [read_feature(f) for f in read(ROOT / "data" / "nybb.geojson")]
    vertices = sum(shapely.get_num_coordinates(f.geometry) for f in boroughs)
    transformer = pyproj.Transformer.from_crs("EPSG:2263", "EPSG:32618", always_xy=True)

    def peer():
        for f in boroughs:
            shapely.transform(f.geometry, lambda xy: np.column_stack(transformer.transform(xy[:, 0], xy[:, 1])))

    plain, projected, alone = best(
        args.repeat,
        lambda: [autoquad.as_domain(f) for f in boroughs],
        lambda: [autoquad.as_domain(f, to_crs="EPSG:32618") for f in boroughs],
        peer,
    )
    print(f"New York boroughs: 5 features, {vertices:,} vertices")
    print(f"  as_domain                          {plain * 1e3:8.1f} ms")
    print(f"  as_domain, to_crs='EPSG:32618'     {projected * 1e3:8.1f} ms   (+{(projected - plain) * 1e3:.1f} ms)")
    print(f"  peer: pyproj + shapely alone       {alone * 1e3:8.1f} ms")

    print("drawings: autoquad reader vs trimesh.load_path + paths alone")
    for path in DRAWINGS:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ours, theirs = best(args.repeat, lambda: read(path), lambda: trimesh.load_path(str(path)).paths)
            rings = sum(len(shapely.get_rings(f.geometry)) for f in read(path))
        print(f"  {path.name:16s} {rings} rings   {ours * 1e3:7.1f} ms   trimesh {theirs * 1e3:7.1f} ms   "
              f"ratio {ours / theirs:.2f}")


if __name__ == "__main__":
    main()
