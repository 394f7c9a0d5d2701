"""Features per second of ``autoquad batch`` on data/parcels.geojson with --jobs 1 and --jobs 2.

    python benchmarks/batch.py [--kind quad4] [--divisions 1] [--repeat 2]

Each run is a full batch with --force into a fresh temporary folder (reading, meshing, checking,
writing every output, the summary), best wall time of ``repeat`` runs; then the time of a rerun
in which every ok output is already complete (skipped; the failed features are tried again).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from autoquad.batch import run_batch  # noqa: E402

PARCELS = ROOT / "data" / "parcels.geojson"


def timed_batch(inputs, jobs: int, repeat: int, **options):
    best, summary = float("inf"), None
    for _ in range(repeat):
        with tempfile.TemporaryDirectory() as out:
            start = time.perf_counter()
            summary = run_batch(inputs, out, jobs=jobs, force=True, **options)
            best = min(best, time.perf_counter() - start)
    return best, summary


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--kind", default="quad4")
    parser.add_argument("--divisions", type=int, default=1)
    parser.add_argument("--repeat", type=int, default=2)
    args = parser.parse_args()
    options = dict(kind=args.kind, divisions=args.divisions)
    for jobs in (1, 2):
        seconds, summary = timed_batch([PARCELS], jobs, args.repeat, **options)
        n, c = len(summary.results), summary.counts()
        print(
            f"parcels.geojson --jobs {jobs}: {n} features in {seconds:6.2f} s = {n / seconds:6.1f} features/s "
            f"({c['ok']} ok, {c['failed']} failed; {args.kind}, divisions {args.divisions})"
        )
    with tempfile.TemporaryDirectory() as out:
        run_batch([PARCELS], out, jobs=2, **options)
        start = time.perf_counter()
        again = run_batch([PARCELS], out, jobs=2, **options)
        seconds = time.perf_counter() - start
    print(f"rerun: {again.counts()['skipped']} skipped, {again.counts()['failed']} failed again in {seconds:.2f} s")


if __name__ == "__main__":
    main()
