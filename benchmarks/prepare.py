"""What preparing input costs: as_domain with the default merge tolerance against as_domain with
tolerance=0 (reading and validating only: the peer), and against meshing, on real outlines.

    python benchmarks/prepare.py

Rounds are interleaved (peer, prepared, peer, ...) and the best of ``ROUNDS`` is kept, since the
machine is shared. Prints, per data set: features, vertices, seconds for validation alone, for
the default (merge) and for repair=True, their ratio, and the mesh time (quad4, defaults) as a
scale.
"""

from __future__ import annotations

import json
import time
import warnings
from pathlib import Path

import shapely

import autoquad

DATA = Path(__file__).resolve().parents[1] / "data"
ROUNDS = 3


def _features(name: str) -> list:
    return [f for f in json.loads((DATA / name).read_text())["features"] if f["geometry"]]


def _accepted(features, **options) -> list:
    out = []
    for f in features:
        try:
            autoquad.as_domain(f, **options)
        except autoquad.AutoquadError:
            continue
        out.append(f)
    return out


def _time(features, **options) -> float:
    start = time.perf_counter()
    for f in features:
        autoquad.as_domain(f, **options)
    return time.perf_counter() - start


def main() -> None:
    warnings.simplefilter("ignore", autoquad.errors.AutoquadWarning)
    sets = {
        "countries (lon/lat)": _features("countries.geojson"),
        "NYC boroughs (feet)": _features("nybb.geojson"),
        "parcels, valid": _features("parcels.geojson"),
    }
    print(f"{'data set':<22} {'features':>8} {'vertices':>9} {'validate s':>10} {'default s':>9} "
          f"{'ratio':>6} {'repair s':>8} {'mesh s':>7}")
    for name, feats in sets.items():
        feats = _accepted(feats, tolerance=0)  # both sides accept them all
        vertices = sum(int(shapely.get_num_coordinates(autoquad.as_domain(f).polygon)) for f in feats)
        peer, default, repaired = [], [], []
        for _ in range(ROUNDS):
            peer.append(_time(feats, tolerance=0))
            default.append(_time(feats))
            repaired.append(_time(feats, repair=True))
        start = time.perf_counter()
        for f in feats:
            autoquad.plan(f).build(check=False)
        meshing = time.perf_counter() - start
        print(f"{name:<22} {len(feats):>8} {vertices:>9} {min(peer):>10.3f} {min(default):>9.3f} "
              f"{min(default) / min(peer):>6.2f} {min(repaired):>8.3f} {meshing:>7.2f}")


if __name__ == "__main__":
    main()
