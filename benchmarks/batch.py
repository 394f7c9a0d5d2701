"""Features per second of ``autoquad batch`` with --jobs 1 and 2, its per-feature costs, and the floor.

    python benchmarks/batch.py [--kind quad4] [--divisions 1] [--repeat 3]

On data/countries.geojson (177 Natural Earth outlines, lon/lat) and data/parcels.geojson (459 real
and broken features), with the defaults of ``autoquad.mesh`` otherwise:

- batch: run_batch with --force into a fresh folder, everything a user waits for (reading,
  worker start, meshing, checking, every output, its journal line and the summary written), best of
  ``repeat``;
- peers, in the same run and in turns with the batches: the plain loop
  ``for f in features: autoquad.mesh(f)``, no files (features already read; failures caught), in
  this process (the floor of --jobs 1) and in two forked processes at once, each on every other
  feature (the floor of --jobs 2: what two cores of this shared machine give at that minute);
- both with the default front and again with ``front="split"``;
- the cost per feature of each step of a batch, in this process, on the countries;
- the parent's CPU per feature in the --jobs 2 batches (what it takes from the two workers' cores);
- worker start, forked (the default on Linux) and as fresh interpreters, a round trip, the rerun of
  a complete folder, and how long Ctrl-C takes to stop a CLI batch.
"""

from __future__ import annotations

import argparse
import io
import json
import multiprocessing
import os
import pickle
import resource
import signal
import subprocess
import sys
import tempfile
import time
import warnings
import zipfile
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import autoquad  # noqa: E402
from autoquad.errors import AutoquadWarning  # noqa: E402
from autoquad.batch import Result, _digest, _Journal, _Task, min_scaled_jacobian, run_batch  # noqa: E402
from autoquad.io import write  # noqa: E402
from autoquad.io._common import atomic_path, write_text  # noqa: E402
from autoquad.io import native  # noqa: E402
from autoquad.quality import corner_quality  # noqa: E402
from autoquad.readers import read_features  # noqa: E402
from autoquad.workers import Workers, can_fork  # noqa: E402

COUNTRIES = ROOT / "data" / "countries.geojson"
PARCELS = ROOT / "data" / "parcels.geojson"


def best(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times)


def _cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def batch_once(path: Path, jobs: int, options: dict):
    """(seconds, summary, CPU seconds of this process) of one batch."""
    with tempfile.TemporaryDirectory() as out:
        start, cpu = time.perf_counter(), _cpu()
        summary = run_batch([path], out, jobs=jobs, force=True, **options)
        return time.perf_counter() - start, summary, _cpu() - cpu


def plain_loop(features, options: dict) -> float:
    start = time.perf_counter()
    for f in features:
        try:
            autoquad.mesh(f, **options)
        except autoquad.AutoquadError:
            pass
    return time.perf_counter() - start


_SHARED: dict = {}  # the features and options of the two-process peer, inherited by its forked workers


def _plain_half(half: int) -> float:
    features, options = _SHARED["features"], _SHARED["options"]
    return plain_loop(features[half::2], options)


def two_plain_loops(features, options: dict, pool) -> float:
    """The plain loop in two processes at once, each on every other feature (largest first): what
    two cores give this minute, the floor of --jobs 2."""
    _SHARED.update(features=sorted(features, key=lambda f: -len(json.dumps(f.geometry))), options=options)
    start = time.perf_counter()
    list(pool.map(_plain_half, [0, 1]))
    return time.perf_counter() - start


def throughput(repeat: int, options: dict) -> None:
    """The peers and the two batches in turns, so that the machine's load weighs on all alike."""
    print(f"\nbatch, {options}, best of {repeat} taken in turns with the peers: the plain loop of "
          "autoquad.mesh, no files, in this process (peer 1) and in two forked processes at once (peer 2)")
    print(f"{'input':18s} {'features':>8s} {'ok':>4s} {'peer 1 /s':>9s} {'jobs 1 /s':>9s} {'of peer':>7s} "
          f"{'peer 2 /s':>9s} {'jobs 2 /s':>9s} {'of peer':>7s}")
    parent = {}
    for path in (COUNTRIES, PARCELS):
        features = read_features([path])
        peer = one = pair = two = parent[path.name] = float("inf")
        for _ in range(repeat):
            peer = min(peer, plain_loop(features, options))
            seconds, summary, _ = batch_once(path, 1, options)
            one = min(one, seconds)
            _SHARED.update(features=features, options=options)
            with ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("fork")) as pool:
                list(pool.map(abs, [0, 1]))  # both started before the clock
                pair = min(pair, two_plain_loops(features, options, pool))
            seconds, _, cpu = batch_once(path, 2, options)
            two, parent[path.name] = min(two, seconds), min(parent[path.name], cpu / len(features))
        n = len(features)
        print(f"{path.name:18s} {n:8d} {summary.counts()['ok']:4d} {n / peer:9.0f} {n / one:9.0f} {peer / one:7.2f} "
              f"{n / pair:9.0f} {n / two:9.0f} {pair / two:7.2f}")
    print("the parent's CPU per feature in the --jobs 2 batches: "
          + ", ".join(f"{name} {ms * 1e3:.2f} ms" for name, ms in parent.items()))


def zipfile_stored(mesh, path) -> None:
    """The .npz writer before: the same arrays stored through zipfile and np.lib.format.write_array,
    one entry at a time, in a temporary file of atomic_path."""
    with atomic_path(path) as tmp, open(tmp, "wb") as f:
        buffer = io.BytesIO()
        with zipfile.ZipFile(buffer, "w", zipfile.ZIP_STORED) as zf:
            for name, array in native._arrays(mesh).items():
                with zf.open(f"{name}.npy", "w", force_zip64=True) as entry:
                    np.lib.format.write_array(entry, array, allow_pickle=False)
        f.write(buffer.getbuffer())


def savez_level6(mesh, path) -> None:
    """The .npz writer before that: the same arrays through numpy's savez_compressed (zlib level 6)."""
    with atomic_path(path) as tmp, open(tmp, "wb") as f:
        np.savez_compressed(f, **native._arrays(mesh))


def per_feature(repeat: int, options: dict) -> None:
    """ms per feature of each step of a batch, in this process, on the countries."""
    features = read_features([COUNTRIES])
    domains, meshes, results = [], [], []
    for f in features:
        try:
            domains.append(autoquad.as_domain(f))
            meshes.append(autoquad.mesh(domains[-1], **options))
        except autoquad.AutoquadError:
            continue
        m = meshes[-1]
        results.append(Result(f.index, f.id, "ok", f.source, n_elements=m.n_cells, n_nodes=m.n_points,
                              min_scaled_jacobian=1.0, output=f"{f.id}.npz"))
    tasks = [_Task(f, options, 10**6, f"out/{f.id}.npz") for f in features]
    root = Path(tempfile.mkdtemp())

    def each(items, fn):
        return lambda: [fn(k, x) for k, x in enumerate(items)]

    def fresh(name):
        """A new empty folder for every repeat: a batch writes new files, not over old ones."""
        fresh.count = getattr(fresh, "count", 0) + 1
        folder = root / f"{name}{fresh.count}"
        folder.mkdir()
        return folder

    def writes(name, writer):
        return lambda: (lambda folder: [writer(m, folder / f"{k}.npz") for k, m in enumerate(meshes)])(fresh(name))

    def journal():
        log = _Journal(fresh("journal") / "done.jsonl")
        for r in results:
            log.add({"name": r.id, "key": "0" * 64, "bytes": 1000, "n_elements": r.n_elements,
                     "n_nodes": r.n_nodes, "min_scaled_jacobian": r.min_scaled_jacobian, "seconds": 0.001})
        log.close()

    steps = [
        ("read the GeoJSON (parent)", len(features), lambda: read_features([COUNTRIES])),
        ("digest of feature + options", len(features), each(features, lambda k, f: _digest(f, options, "npz"))),
        ("pickle task + result (both ways)", len(tasks), each(tasks, lambda k, t: pickle.loads(pickle.dumps(t)))),
        ("", len(results), each(results, lambda k, r: pickle.loads(pickle.dumps(r)))),
        ("validate (as_domain)", len(domains), each(features[: len(domains)], lambda k, f: _try_domain(f))),
        ("mesh, checked (autoquad.mesh)", len(domains), each(domains, lambda k, d: autoquad.mesh(d, **options))),
        ("min scaled Jacobian", len(meshes), each(meshes, lambda k, m: min_scaled_jacobian(m))),
        ("  before: corner_quality", len(meshes), each(meshes, lambda k, m: corner_quality(m.points[m.corners]))),
        ("write .npz (stored below 1 MiB)", len(meshes), writes("npz", write)),
        ("  before: zipfile entry by entry", len(meshes), writes("entries", zipfile_stored)),
        ("  before: savez_compressed", len(meshes), writes("z", savez_level6)),
        ("journal line (parent)", len(results), journal),
        ("  before: a marker file", len(meshes), writes("marker", lambda m, path: write_text(path.with_suffix(".json"), "{}"))),
    ]
    print(f"\nper feature, in this process, countries (ms, best of {repeat}); with workers the "
          "pickles and a round trip come on top")
    pickles = 0.0
    for label, n, fn in steps:
        ms = best(fn, repeat) * 1e3 / n
        if label.startswith("pickle"):
            pickles = ms
            continue
        if label == "":
            ms, label = ms + pickles, "pickle task + result (both ways)"
        print(f"  {label:38s} {ms:7.3f}")
    sizes = [sum(p.stat().st_size for p in next(root.glob(f"{name}*")).iterdir()) for name in ("npz", "z")]
    print(f"  .npz bytes: {sizes[0] / 1e6:.2f} MB stored, {sizes[1] / 1e6:.2f} MB at level 6")
    with tempfile.TemporaryDirectory() as out:
        summary = run_batch([COUNTRIES], out, **options)
        ms = best(lambda: autoquad.batch._write_summary(summary), repeat) * 1e3 / len(summary.results)
    print(f"  {'summary.json + summary.csv':38s} {ms:7.3f}")


def _try_domain(feature):
    try:
        return autoquad.as_domain(feature)
    except autoquad.AutoquadError:
        return None


def workers(repeat: int) -> None:
    """Start of two workers (until both have run an item), forked and fresh, and the round trip of
    a small item."""

    def start(how):
        def run():
            with Workers(2, "autoquad.batch:output_names", start=how) as pool:  # imports autoquad.batch
                list(pool.map({k: [] for k in range(2)}))
        return run

    forked = best(start("fork"), repeat) if can_fork() else float("nan")
    fresh = best(start("spawn"), repeat)
    n = 2000
    with Workers(2, "builtins:len") as pool:
        list(pool.map({k: b"x" for k in range(2)}))
        trip = best(lambda: list(pool.map({k: b"x" * 200 for k in range(n)})), repeat) / n
    print(f"\nworkers: two started and ready in {forked:.3f} s forked (the default here), {fresh:.2f} s as "
          f"fresh interpreters; a 200-byte item's round trip {trip * 1e3:.3f} ms (two workers)")


def rerun_and_interrupt(options: dict) -> None:
    with tempfile.TemporaryDirectory() as out:
        run_batch([PARCELS], out, jobs=2, **options)
        start = time.perf_counter()
        again = run_batch([PARCELS], out, jobs=2, **options)
        rerun = time.perf_counter() - start
        c = again.counts()
    print(f"rerun of a complete folder (parcels): {c['skipped']} skipped, {c['failed']} failed again in {rerun:.2f} s")
    with tempfile.TemporaryDirectory() as tmp:
        many = Path(tmp) / "many.geojson"
        feats = json.loads(PARCELS.read_text())["features"]
        many.write_text(json.dumps({"type": "FeatureCollection", "features": feats * 4}))
        args = [str(many), "--out", str(Path(tmp) / "out"), "--jobs", "2", "--quiet", "--kind", "quad9", "--divisions", "4"]
        code = "import signal, sys; signal.signal(signal.SIGINT, signal.default_int_handler); " \
               "from autoquad.cli import main; sys.exit(main(sys.argv[1:]))"
        proc = subprocess.Popen([sys.executable, "-c", code, "batch", *args], start_new_session=True,
                                stderr=subprocess.PIPE, text=True, env={**os.environ, "PYTHONPATH": str(ROOT)})
        journal = Path(tmp) / "out" / ".autoquad" / "done.jsonl"
        while proc.poll() is None and (not journal.exists() or journal.read_text().count("\n") < 100):
            time.sleep(0.01)
        if proc.poll() is None:  # a batch that ended first has nothing to interrupt
            os.killpg(proc.pid, signal.SIGINT)
        start = time.perf_counter()
        err = proc.communicate()[1]
        stop = time.perf_counter() - start
    print(f"Ctrl-C (SIGINT to the group) of a CLI batch: exit {proc.returncode} after {stop:.2f} s: {err.strip()}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--kind", default="quad4")
    parser.add_argument("--divisions", type=int, default=1)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    warnings.simplefilter("ignore", AutoquadWarning)  # the countries' merged near-duplicates, each run
    options = dict(kind=args.kind, divisions=args.divisions)
    throughput(args.repeat, options)
    throughput(args.repeat, {**options, "front": "split"})
    per_feature(args.repeat, options)
    workers(args.repeat)
    rerun_and_interrupt(options)


if __name__ == "__main__":
    main()
