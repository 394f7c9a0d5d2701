"""Batch meshing: many polygons, one result per polygon, on local processes or a Dask cluster.

    mesh_many(geometries, **options)   -> [Result]        meshes in memory, one per geometry
    run_batch(inputs, out, **options)  -> BatchSummary    one file per feature + summary.json/.csv

Guarantees:

- One bad feature never stops a batch: every failure (autoquad errors, unexpected exceptions,
  a worker process dying in native code) becomes that feature's ``failed`` result.
- Outputs are written atomically (a temporary file in the output folder, then ``os.replace``).
  After each output, a done-marker ``OUT/.autoquad/<name>.json`` records the digest of the
  feature and its options; a rerun skips features whose marker matches and whose output exists
  with the recorded size, and redoes every other feature. The marker of a feature is removed
  before it is redone, and a feature that fails keeps no output, so a run killed at any moment
  and started again ends with the outputs of an uninterrupted run.
- Results depend only on the feature and its options, never on ``jobs`` or scheduling.

Worker crashes: tasks go out in small chunks, at most ``2 * jobs`` at a time. When a worker dies
(``BrokenProcessPool``), the chunks that were in flight are rerun one feature at a time through a
single worker; the feature in flight at a crash gets one more try alone in a fresh process and is
then marked failed with a :class:`WorkerCrashError`. Every other feature still gets its result.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import multiprocessing
import os
import pickle
import re
import time
import warnings
from collections import deque
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Callable

import numpy as np

from .api import mesh as mesh_geometry
from .errors import AutoquadError, AutoquadWarning, ElementLimitError, FormatError, OptionError
from .geometry import as_domain
from .io import formats_holding, write
from .mesh import Mesh
from .prepare import SUMMARY_FIELDS as PREPARE_FIELDS
from .prepare import summary as prepared_summary
from .quality import corner_quality
from .readers import Feature, read, read_features
from .readers.frames import is_frame

__all__ = [
    "BatchSummary",
    "ElementLimitError",
    "Result",
    "WorkerCrashError",
    "mesh_many",
    "min_scaled_jacobian",
    "run_batch",
]

DEFAULT_MAX_ELEMENTS = 1_000_000
INPUT_OPTIONS = ("tolerance", "repair", "simplify")
MESH_OPTIONS = ("kind", "divisions", "size", "front", "min_angle", "max_area", "smooth", "check", "crs", "to_crs", *INPUT_OPTIONS)
PROPERTY_OPTIONS = ("kind", "divisions", "size", "min_angle", "max_area")
FORMATS = ("npz", "msh", "vtu", "json")
MARKERS = ".autoquad"
SUMMARY_FIELDS = (
    "index", "id", "source", "output", "status", "error_type", "error",
    "n_elements", "n_nodes", "min_scaled_jacobian", "seconds", *PREPARE_FIELDS,
)


class WorkerCrashError(AutoquadError):
    """The worker process died (e.g. a crash in native code) while meshing this feature."""


# ---------------------------------------------------------------------------------------------
# one feature


def min_scaled_jacobian(mesh: Mesh) -> float:
    """Smallest Verdict scaled Jacobian over the elements of ``mesh`` (NaN for no elements)."""
    if mesh.n_cells == 0:
        return float("nan")
    return float(corner_quality(mesh.points[mesh.corners])["scaled_jacobian"].min())


def _mesh_feature(geometry, options: dict, max_elements: int) -> Mesh:
    """autoquad.mesh(geometry, **options), refused (ElementLimitError) when its plan has more than
    ``max_elements`` elements."""
    return mesh_geometry(geometry, **options, max_elements=max_elements)


def _options_from(properties: dict, base: dict, where: str) -> dict:
    """``base`` overridden by the recognised options among a feature's ``properties``."""
    options = dict(base)
    for name in PROPERTY_OPTIONS:
        value = properties.get(name)
        if value is None:
            continue
        if name == "kind" and not isinstance(value, str):
            raise OptionError(f"{where}: property kind: expected a string such as 'quad9', got {value!r}")
        if name == "divisions":
            if isinstance(value, list) and len(value) == 2 and all(isinstance(v, int) for v in value):
                value = tuple(value)
            elif not isinstance(value, int) or isinstance(value, bool):
                raise OptionError(f"{where}: property divisions: expected an integer or [m, n], got {value!r}")
        if name in ("size", "min_angle", "max_area") and not (isinstance(value, (int, float)) and not isinstance(value, bool)):
            raise OptionError(f"{where}: property {name}: expected a number, got {value!r}")
        options[name] = value
    return options


# ---------------------------------------------------------------------------------------------
# results and tasks


@dataclass
class Result:
    """The outcome of one feature.

    status               "ok", "failed" or "skipped" (output already complete from an earlier run)
    mesh                 the Mesh (mesh_many only; None in run_batch, where it went to ``output``)
    error                the exception of a failed feature
    seconds              meshing time (including the estimate and the checks)
    outline, crs         the meshed domain (shapely MultiPolygon) and its CRS, for
                         :func:`autoquad.frames.to_geodataframe` (None unless meshed in this run)
    prepared             what preparing the input changed: merged (vertices), repaired,
                         simplified, area_change (autoquad.prepare.summary); None if it failed first
    """

    index: int
    id: str | None
    status: str
    source: str = ""
    mesh: Mesh | None = None
    error: Exception | None = None
    n_elements: int | None = None
    n_nodes: int | None = None
    min_scaled_jacobian: float | None = None
    seconds: float = 0.0
    output: str | None = None
    outline: object = None
    crs: str | None = None
    prepared: dict | None = None

    @property
    def ok(self) -> bool:
        return self.status in ("ok", "skipped")

    def row(self) -> dict:
        """A summary row (plain values) of this result."""
        return {
            "index": self.index, "id": self.id, "source": self.source, "output": self.output,
            "status": self.status,
            "error_type": type(self.error).__name__ if self.error is not None else None,
            "error": str(self.error) if self.error is not None else None,
            "n_elements": self.n_elements, "n_nodes": self.n_nodes,
            "min_scaled_jacobian": self.min_scaled_jacobian, "seconds": round(self.seconds, 6),
            **{k: (self.prepared or {}).get(k) for k in PREPARE_FIELDS},
        }


@dataclass(frozen=True)
class _Task:
    feature: Feature
    options: dict
    max_elements: int
    path: str | None = None  # output file (run_batch); None keeps the mesh in the result (mesh_many)


def _portable(exc: BaseException) -> Exception:
    """``exc`` if it survives pickling (to come back from a worker), else an AutoquadError copy."""
    try:
        pickle.loads(pickle.dumps(exc))
        return exc
    except Exception:
        return AutoquadError(f"{type(exc).__name__}: {exc}")


def _run_task(task: _Task) -> Result:
    feat = task.feature
    result = Result(feat.index, feat.id, "failed", feat.source)
    if feat.error is not None:
        result.error = feat.error
        return result
    start = time.perf_counter()
    try:
        if task.path is not None:
            _require_format(task.options.get("kind", "quad4"), Path(task.path).suffix)
        with warnings.catch_warnings():  # what preparing changed goes into the summary
            warnings.simplefilter("ignore", AutoquadWarning)
            domain = as_domain(feat, **{k: task.options[k] for k in INPUT_OPTIONS if k in task.options})
        result.prepared = prepared_summary(domain.changes)
        made = _mesh_feature(domain, task.options, task.max_elements)
        result.seconds = time.perf_counter() - start
        result.n_elements, result.n_nodes = made.n_cells, made.n_points
        result.min_scaled_jacobian = min_scaled_jacobian(made)
        result.outline, result.crs = made.domain, made.crs
        if task.path is not None:
            write(made, task.path)
            result.output = Path(task.path).name
        else:
            result.mesh = made
        result.status = "ok"
    except Exception as exc:  # one bad feature never stops the batch
        result.seconds = time.perf_counter() - start
        result.error = _portable(exc)
    return result


def _run_chunk(tasks: list[_Task]) -> list[Result]:
    return [_run_task(t) for t in tasks]


# ---------------------------------------------------------------------------------------------
# writing


def _require_format(kind: str, suffix: str) -> None:
    holding = formats_holding(kind)
    if suffix not in holding:
        raise FormatError(f"format {suffix[1:]}: cannot hold {kind} elements; formats that can: {', '.join(holding)}")


def _write_text_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)


def _sanitise(name: str) -> str:
    clean = re.sub(r"[^A-Za-z0-9._-]+", "_", name).strip("._")
    return clean[:80]


def output_names(features) -> list[str]:
    """One unique, file-system-safe stem per feature, from its id (else ``feature-<index>``)."""
    used: set[str] = set()
    names = []
    for feat in features:
        base = (_sanitise(feat.id) if feat.id is not None else "") or f"feature-{feat.index:05d}"
        name, k = (base if base.lower() not in used else f"{base}-{feat.index}"), 1
        while name.lower() in used:
            name, k = f"{base}-{feat.index}-{k}", k + 1
        used.add(name.lower())
        names.append(name)
    return names


# ---------------------------------------------------------------------------------------------
# executors: each calls emit(result) once per task, in any order


def _chunks(tasks: list[_Task], size: int) -> list[list[_Task]]:
    return [tasks[k : k + size] for k in range(0, len(tasks), size)]


def _chunk_size(n_tasks: int, jobs: int) -> int:
    """Small enough that a crash costs little and work spreads evenly; 1 to 8 tasks per chunk."""
    return int(np.clip(n_tasks // (16 * max(jobs, 1)), 1, 8))


def _context():
    if "forkserver" in multiprocessing.get_all_start_methods():
        ctx = multiprocessing.get_context("forkserver")
        ctx.set_forkserver_preload(["autoquad.batch"])
        return ctx
    return multiprocessing.get_context("spawn")


def _pool_pass(queue: deque, workers: int, window: int, emit) -> list[list[_Task]]:
    """Run chunks from ``queue`` until it is empty or a worker dies; returns the chunks in flight then."""
    pool = ProcessPoolExecutor(workers, mp_context=_context())
    try:
        inflight: dict = {}
        while queue or inflight:
            while queue and len(inflight) < window:
                chunk = queue.popleft()
                inflight[pool.submit(_run_chunk, chunk)] = chunk
            done, _ = wait(inflight, return_when=FIRST_COMPLETED)
            broken = False
            for future in done:
                if isinstance(future.exception(), BrokenProcessPool):
                    broken = True
                    continue
                del inflight[future]
                for r in future.result():
                    emit(r)
            if broken:
                return list(inflight.values())
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
    return []


def _crashed(task: _Task) -> Result:
    feat = task.feature
    error = WorkerCrashError(
        f"{feat.source or f'feature {feat.index}'}: the worker process died while meshing this feature "
        "(a crash in native code or the system killing it, e.g. out of memory)"
    )
    return Result(feat.index, feat.id, "failed", feat.source, error=error)


def _run_processes(tasks: list[_Task], jobs: int, emit) -> None:
    """Chunks on ``jobs`` processes; after a crash, the chunks in flight go one task at a time
    through a single worker, and the task in flight at a crash gets one more try, alone in a
    fresh process, before it is marked failed."""
    queue = deque(_chunks(tasks, _chunk_size(len(tasks), jobs)))
    while queue:
        suspects = deque([task] for chunk in _pool_pass(queue, jobs, 2 * jobs, emit) for task in chunk)
        while suspects:
            for culprit in _pool_pass(suspects, 1, 1, emit):
                if _pool_pass(deque([culprit]), 1, 1, emit):
                    emit(_crashed(culprit[0]))


def _run_dask(tasks: list[_Task], address, jobs: int, emit) -> None:
    """Run on a Dask cluster (``address`` or a distributed.Client); a failed chunk is split up."""
    try:
        from distributed import Client, as_completed
    except ImportError:
        raise OptionError("dask: expected the optional distributed package (pip install autoquad[dask])") from None
    try:
        client = address if isinstance(address, Client) else Client(address)
    except (OSError, ValueError, TypeError) as exc:
        raise OptionError(f"dask: expected a reachable scheduler address, got {address!r}: {exc}") from None
    try:
        chunks = _chunks(tasks, _chunk_size(len(tasks), max(jobs, len(client.nthreads()))))
        futures = {client.submit(_run_chunk, c, pure=False): c for c in chunks}
        pending = as_completed(list(futures))
        for future in pending:
            chunk = futures.pop(future)
            try:
                results = future.result()
            except Exception:  # a worker died (KilledWorker) or the task could not run
                if len(chunk) == 1:
                    emit(_crashed(chunk[0]))
                    continue
                for task in chunk:
                    retry = client.submit(_run_chunk, [task], pure=False)
                    futures[retry] = [task]
                    pending.add(retry)
                continue
            for r in results:
                emit(r)
    finally:
        if client is not address:
            client.close()


def _execute(tasks: list[_Task], jobs: int, dask, emit) -> None:
    if dask is not None:
        _run_dask(tasks, dask, jobs, emit)
    elif jobs == 0:
        for task in tasks:
            emit(_run_task(task))
    else:
        _run_processes(tasks, jobs, emit)


def _check_jobs(jobs) -> int:
    if not isinstance(jobs, int) or isinstance(jobs, bool) or jobs < 0:
        raise OptionError(f"jobs: expected an integer >= 0 (0 = in this process), got {jobs!r}")
    return jobs


def _mesh_options(options: dict) -> dict:
    unknown = sorted(set(options) - set(MESH_OPTIONS))
    if unknown:
        raise OptionError(f"options: expected some of {', '.join(MESH_OPTIONS)}, got {', '.join(unknown)}")
    return {k: v for k, v in options.items() if v is not None}


# ---------------------------------------------------------------------------------------------
# public API


def mesh_many(
    geometries,
    *,
    jobs: int = 1,
    max_elements: int = DEFAULT_MAX_ELEMENTS,
    dask=None,
    progress: Callable[[int, int, Result], None] | None = None,
    **options,
) -> list[Result]:
    """Mesh every geometry; one :class:`Result` per geometry, in input order, never raising for one.

    geometries    shapely geometries, WKT text, GeoJSON geometry mappings, (n, 2) vertex arrays,
                  or autoquad.readers.Feature objects; or a GeoDataFrame / GeoSeries (one feature
                  per row, its index label as the id, the frame's CRS as the input CRS)
    jobs          worker processes (0 = in this process, unprotected against native crashes)
    max_elements  refuse a geometry whose estimated mesh has more elements (ElementLimitError)
    dask          a Dask scheduler address or distributed.Client to run on instead of processes
    progress      called as progress(done, total, result) after each result
    options       kind, divisions, size, front, min_angle, max_area, smooth, check, crs, to_crs (as
                  for autoquad.mesh; crs overrides each feature's own), and the input options
                  tolerance, repair, simplify; what preparing changed is in each Result's
                  ``prepared`` (merged, repaired, simplified, area_change: summary columns), not warned

    Worker processes start through multiprocessing's forkserver: a script calling this with
    jobs >= 1 needs the usual ``if __name__ == "__main__":`` guard.
    """
    jobs = _check_jobs(jobs)
    options = _mesh_options(options)
    if is_frame(geometries):
        geometries = read(geometries)
    feats = [
        replace(g, index=k) if isinstance(g, Feature) else Feature(k, None, f"geometry {k}", g)
        for k, g in enumerate(geometries)
    ]
    tasks = [_Task(f, options, max_elements) for f in feats]
    results: dict[int, Result] = {}

    def emit(r: Result) -> None:
        results[r.index] = r
        if progress is not None:
            progress(len(results), len(tasks), r)

    _execute(tasks, jobs, dask, emit)
    return [results[f.index] for f in feats]


@dataclass
class BatchSummary:
    """Rows (one per input feature, by index) of a run_batch call, and where they were written."""

    results: list[Result]
    out: Path
    options: dict = field(default_factory=dict)

    def counts(self) -> dict[str, int]:
        keys = ("ok", "skipped", "failed")
        return {k: sum(r.status == k for r in self.results) for k in keys}

    @property
    def exit_code(self) -> int:
        """0 when every feature is ok or skipped, 1 when any failed."""
        return 0 if all(r.ok for r in self.results) else 1

    def as_dict(self) -> dict:
        from . import __version__

        return {
            "autoquad": __version__, "out": str(self.out), "options": self.options,
            "counts": self.counts(), "features": [r.row() for r in self.results],
        }


def _digest(feat: Feature, options: dict, fmt: str) -> str:
    from . import __version__

    key = json.dumps({"geometry": feat.digest(), "options": options, "format": fmt, "autoquad": __version__},
                     sort_keys=True, default=str)
    return hashlib.sha256(key.encode()).hexdigest()


def _load_marker(path: Path, key: str, output: Path) -> dict | None:
    """The done-marker at ``path`` if it matches ``key`` and ``output`` exists with its size."""
    try:
        marker = json.loads(path.read_text(encoding="utf-8"))
        complete = marker["key"] == key and output.stat().st_size == marker["bytes"]
    except (OSError, ValueError, KeyError, TypeError):
        return None
    return marker if complete else None


def _clean_temporaries(out: Path) -> None:
    """Remove temporary files left by a run that was killed while writing."""
    for folder in (out, out / MARKERS):
        for tmp in folder.glob(".*.tmp"):
            tmp.unlink(missing_ok=True)


def run_batch(
    inputs,
    out,
    *,
    format: str = "npz",
    force: bool = False,
    jobs: int = 1,
    properties: bool = False,
    max_elements: int = DEFAULT_MAX_ELEMENTS,
    dask=None,
    progress: Callable[[int, int, Result], None] | None = None,
    layer: str | None = None,
    **options,
) -> BatchSummary:
    """Mesh every feature of ``inputs`` into ``out`` (one file each) plus summary.json / summary.csv.

    inputs      paths: GeoJSON files, folders of .geojson / .wkt files, vector files (pyogrio),
                drawings; or a GeoDataFrame / GeoSeries (one feature per row)
    format      file format of each mesh: npz, msh, vtu or json (written by autoquad.io.write)
    force       redo every feature, even those complete from an earlier run (a feature is complete
                when its geometry, properties, options and format are unchanged; the element limit
                alone does not count: a mesh already made is kept)
    properties  take kind, divisions, size, min_angle, max_area from each feature's properties
    layer       mesh only this layer of each drawing (DXF); an input without it fails alone
    jobs, max_elements, dask, progress, options: as for :func:`mesh_many`; with ``dask``, the
    workers write into ``out``, which must be on a file system they share.

    Returns the summary (also written); progress(done, to_do, result) counts this run's features.
    """
    if format not in FORMATS:
        raise FormatError(f"format: expected one of {', '.join(FORMATS)}, got {format!r}")
    jobs = _check_jobs(jobs)
    base = _mesh_options(options)
    out = Path(out)
    feats = read(inputs) if is_frame(inputs) else read_features(inputs, layer=layer)
    names = output_names(feats)
    (out / MARKERS).mkdir(parents=True, exist_ok=True)
    _clean_temporaries(out)

    results: dict[int, Result] = {}
    todo: list[_Task] = []
    keys: dict[int, str] = {}
    paths: dict[int, Path] = {}
    for feat, name in zip(feats, names):
        path, marker_path = out / f"{name}.{format}", out / MARKERS / f"{name}.json"
        paths[feat.index] = path
        try:
            opts = _options_from(feat.properties, base, feat.source) if properties else base
        except OptionError as exc:
            marker_path.unlink(missing_ok=True)
            path.unlink(missing_ok=True)
            results[feat.index] = Result(feat.index, feat.id, "failed", feat.source, error=exc)
            continue
        keys[feat.index] = key = _digest(feat, opts, format)
        marker = None if force else _load_marker(marker_path, key, path)
        if marker is not None:
            results[feat.index] = Result(
                feat.index, feat.id, "skipped", feat.source, n_elements=marker["n_elements"],
                n_nodes=marker["n_nodes"], min_scaled_jacobian=marker["min_scaled_jacobian"],
                seconds=marker["seconds"], output=path.name, prepared=marker.get("prepared"),
            )
            continue
        marker_path.unlink(missing_ok=True)
        todo.append(_Task(feat, opts, max_elements, str(path)))

    done_before = len(results)

    def emit(r: Result) -> None:
        """Record a result: a done-marker after an ok output; a failed feature keeps no output."""
        path = paths[r.index]
        if r.status == "ok":
            marker = {
                "key": keys[r.index], "output": r.output, "bytes": path.stat().st_size,
                "n_elements": r.n_elements, "n_nodes": r.n_nodes,
                "min_scaled_jacobian": r.min_scaled_jacobian, "seconds": r.seconds, "prepared": r.prepared,
            }
            _write_text_atomic(out / MARKERS / f"{path.stem}.json", json.dumps(marker))
        else:
            path.unlink(missing_ok=True)  # left by an earlier run with other options
        results[r.index] = r
        if progress is not None:
            progress(len(results) - done_before, len(todo), r)

    _execute(todo, jobs, dask, emit)
    summary = BatchSummary(
        [results[f.index] for f in feats], out,
        {**base, "format": format, "properties": properties, "max_elements": max_elements},
    )
    _write_summary(summary)
    return summary


def _write_summary(summary: BatchSummary) -> None:
    data = summary.as_dict()
    _write_text_atomic(summary.out / "summary.json", json.dumps(data, indent=1, default=str))
    text = io.StringIO()
    writer = csv.DictWriter(text, fieldnames=SUMMARY_FIELDS, lineterminator="\n")
    writer.writeheader()
    writer.writerows(data["features"])
    _write_text_atomic(summary.out / "summary.csv", text.getvalue())
