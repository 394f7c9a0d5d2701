"""Batch meshing: many polygons, one result per polygon, in this process, on workers or on Dask.

    mesh_many(geometries, **options)   -> [Result]        meshes in memory, one per geometry
    run_batch(inputs, out, **options)  -> BatchSummary    one file per feature + summary.json/.csv

Guarantees:

- One bad feature never stops a batch: every failure (autoquad errors, unexpected exceptions,
  a worker process dying in native code) becomes that feature's ``failed`` result.
- ``jobs=1`` (the default; 0 too) meshes in this process; ``jobs=N`` (N >= 2) on N worker processes of
  :mod:`autoquad.workers`, started once per call (forked, warm at once, where that is safe) and
  warm for every feature; they never run the caller's ``__main__``, so a plain script needs no
  ``if __name__ == "__main__":`` guard.
- Outputs are written atomically (a temporary file in the output folder, then ``os.replace``).
  Once an output is written, the run appends a line to its journal ``OUT/.autoquad/done.jsonl``
  (output name, digest of the feature, its options and the format, the output's size, the
  counts); a rerun skips a feature whose last line has its digest and whose output exists with
  that size, and redoes every other one. A feature that fails keeps no output, so a run killed at
  any moment and started again ends with the outputs of an uninterrupted run (outputs depend only
  on the feature and its options, so one rewritten but not yet journalled is still right). A run
  that ends rewrites the journal with its own features only.
- Ctrl-C (SIGINT) stops a run at once: the workers are killed, temporary files removed, and
  :class:`BatchInterrupted` (a KeyboardInterrupt) says how many features are done; no summary is
  written, and the same call again resumes.
- One run at a time per output folder: ``OUT/.autoquad/lock`` is held (``flock``) for the whole
  run, and a second run refuses with :class:`BatchLockedError` naming the first one's process id.
  The operating system releases the lock when its holder ends, however it ends, so the lock of a
  killed run is taken over by the next one.
- Results depend only on the feature and its options, never on ``jobs`` or scheduling.

Worker crashes: the feature a worker was running when it died gets one more try, alone in a
fresh worker, and is then marked failed with a :class:`WorkerCrashError`; every other feature
still gets its result (:mod:`autoquad.workers`).
"""

from __future__ import annotations

import contextlib
import csv
import hashlib
import io
import json
import os
import pickle
import re
import time
import warnings
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Callable

import numpy as np

from .api import mesh as mesh_geometry
from .errors import AutoquadError, AutoquadWarning, ElementLimitError, FormatError, InputError, OptionError
from .geometry import as_domain
from .io import formats_holding, write
from .io._common import write_text
from .mesh import Mesh
from .prepare import SUMMARY_FIELDS as PREPARE_FIELDS
from .prepare import summary as prepared_summary
from .quality import scaled_jacobian
from .readers import Feature, read, read_features
from .readers.frames import is_frame
from .workers import Workers

__all__ = [
    "BatchInterrupted",
    "BatchLockedError",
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
STATE = ".autoquad"  # the folder of the journal and the lock, inside the output folder
JOURNAL = "done.jsonl"
SUMMARIES = ("summary.json", "summary.csv")
SUMMARY_FIELDS = (
    "index", "id", "source", "output", "status", "error_type", "error",
    "n_elements", "n_nodes", "min_scaled_jacobian", "seconds", *PREPARE_FIELDS,
)


class WorkerCrashError(AutoquadError):
    """The worker process died (e.g. a crash in native code) while meshing this feature."""


class BatchLockedError(AutoquadError):
    """Another batch is writing into the same output folder (its process id is in the message)."""


class BatchInterrupted(KeyboardInterrupt):
    """A run_batch stopped by Ctrl-C (SIGINT): ``done`` of ``total`` features have their result."""

    def __init__(self, done: int, total: int):
        super().__init__(f"interrupted: {done} of {total} features done, {total - done} left")
        self.done, self.total = done, total

    @property
    def left(self) -> int:
        return self.total - self.done


# ---------------------------------------------------------------------------------------------
# one feature


def min_scaled_jacobian(mesh: Mesh) -> float:
    """Smallest Verdict scaled Jacobian over the elements of ``mesh`` (NaN for no elements)."""
    if mesh.n_cells == 0:
        return float("nan")
    return float(scaled_jacobian(mesh.points[mesh.corners]).min())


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
    key                  run_batch: the digest of the feature, its options and the format, which
                         the journal records for the output (None for a failed feature, and in
                         mesh_many)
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
    key: str | None = None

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
    format: str | None = None  # run_batch: the output's format, part of its digest


def _portable(exc: BaseException) -> Exception:
    """``exc`` if it survives pickling (to come back from a worker), else an AutoquadError copy."""
    try:
        pickle.loads(pickle.dumps(exc))
        return exc
    except Exception:
        return AutoquadError(f"{type(exc).__name__}: {exc}")


def _run_task(task: _Task) -> Result:
    """Mesh one feature; in run_batch also write its output."""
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
            result.key = _digest(feat, task.options, task.format)
        else:
            result.mesh = made
        result.status = "ok"
    except Exception as exc:  # one bad feature never stops the batch
        result.seconds = time.perf_counter() - start
        result.error = _portable(exc)
        _forget(task)
    return result


def _forget(task: _Task) -> None:
    """Remove the output of a failed feature (left by an earlier run with other options)."""
    if task.path is not None:
        Path(task.path).unlink(missing_ok=True)


def _run_chunk(tasks: list[_Task]) -> list[Result]:
    return [_run_task(t) for t in tasks]


# ---------------------------------------------------------------------------------------------
# writing


def _require_format(kind: str, suffix: str) -> None:
    holding = formats_holding(kind)
    if suffix not in holding:
        raise FormatError(f"format {suffix[1:]}: cannot hold {kind} elements; formats that can: {', '.join(holding)}")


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


def _lost(task: _Task, why: str | None) -> Result:
    """The failed result of a task whose worker died on it (``why`` None) or that could not reach one."""
    feat = task.feature
    where = feat.source or f"feature {feat.index}"
    if why is None:
        error = WorkerCrashError(
            f"{where}: the worker process died while meshing this feature "
            "(a crash in native code or the system killing it, e.g. out of memory)"
        )
    else:
        error = InputError(f"{where}: expected a feature a worker process can mesh, got one that {why}; what cannot travel between processes meshes with jobs=1")
    _forget(task)
    return Result(feat.index, feat.id, "failed", feat.source, error=error)


TARGET = "autoquad.batch:_run_task"


def _run_workers(tasks: list[_Task], pool: Workers, emit) -> None:
    by_index = {task.feature.index: task for task in tasks}
    for index, status, value in pool.map(by_index):
        emit(value if status == "ok" else _lost(by_index[index], value))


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
                    emit(_lost(chunk[0], None))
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


def _execute(tasks: list[_Task], jobs: int, dask, emit, pool: Workers | None = None) -> None:
    """Run ``tasks``: on Dask, in this process (jobs 0 or 1), or on ``pool`` (else a new one)."""
    if dask is not None:
        _run_dask(tasks, dask, jobs, emit)
    elif jobs <= 1 or not tasks:
        for task in tasks:
            emit(_run_task(task))
    elif pool is not None:
        _run_workers(tasks, pool, emit)
    else:
        with Workers(min(jobs, len(tasks)), TARGET) as pool:
            _run_workers(tasks, pool, emit)


def _check_jobs(jobs) -> int:
    if not isinstance(jobs, int) or isinstance(jobs, bool) or jobs < 0:
        raise OptionError(f"jobs: expected an integer >= 0 (0 or 1: in this process), got {jobs!r}")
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
    jobs          1 (or 0): in this process; N >= 2: on N worker processes (autoquad.workers),
                  where a crash in native code fails only its geometry; no ``__main__`` guard needed
    max_elements  refuse a geometry whose estimated mesh has more elements (ElementLimitError)
    dask          a Dask scheduler address or distributed.Client to run on instead of processes
    progress      called as progress(done, total, result) after each result
    options       kind, divisions, size, front, min_angle, max_area, smooth, check, crs, to_crs (as
                  for autoquad.mesh; crs overrides each feature's own), and the input options
                  tolerance, repair, simplify; what preparing changed is in each Result's
                  ``prepared`` (merged, repaired, simplified, area_change: summary columns), not warned

    With workers, each geometry travels as a pickle: an instance of a class defined in the
    calling script travels to forked workers (Linux, a caller running no other thread) but not to
    fresh interpreters (it would need the script's ``__main__``), where it fails with an
    InputError that says to use jobs=1.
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


class _Journal:
    """The journal ``OUT/.autoquad/done.jsonl``: one JSON line per output written, the last line of
    a name counting; a line cut short by a killed run is ignored."""

    def __init__(self, path: Path):
        self.path = path
        self.lines: dict[str, dict] = {}
        try:
            text = path.read_text(encoding="utf-8")
        except (FileNotFoundError, UnicodeDecodeError):
            text = ""
        for line in text.splitlines():
            try:
                entry = json.loads(line)
                self.lines[entry["name"]] = entry
            except (ValueError, KeyError, TypeError):
                continue
        self._cut = not text.endswith("\n") and bool(text)  # the last line is cut short
        self._file = None

    def complete(self, name: str, key: str, output: Path) -> dict | None:
        """The line of ``name`` if it has ``key`` and ``output`` exists with the size it records."""
        entry = self.lines.get(name)
        try:
            return entry if entry["key"] == key and output.stat().st_size == entry["bytes"] else None
        except (OSError, KeyError, TypeError):
            return None

    def add(self, entry: dict) -> None:
        """Append ``entry`` (flushed: it survives the process being killed)."""
        if self._file is None:
            self._file = open(self.path, "a", encoding="utf-8")
            if self._cut:
                self._file.write("\n")
        self.lines[entry["name"]] = entry
        self._file.write(json.dumps(entry) + "\n")
        self._file.flush()

    def close(self, keep=None) -> None:
        """Close; with ``keep`` (names), rewrite the journal with their lines alone."""
        if self._file is not None:
            self._file.close()
            self._file = None
        if keep is not None:
            write_text(self.path, "".join(json.dumps(self.lines[n]) + "\n" for n in keep if n in self.lines))


def _clean_temporaries(out: Path) -> None:
    """Remove temporary files left by a run that was killed while writing."""
    for folder in (out, out / STATE):
        for tmp in folder.glob(".*.tmp"):
            tmp.unlink(missing_ok=True)


def _lock_holder(path: Path) -> str:
    """The process id recorded in the lock file (its holder writes it just after locking)."""
    for _ in range(20):
        text = path.read_text(encoding="utf-8").strip()
        if text:
            return text
        time.sleep(0.005)
    return "unknown"


@contextlib.contextmanager
def _locked(out: Path):
    """Hold ``OUT/.autoquad/lock`` (an exclusive flock, released by the operating system when this
    process ends, however it ends); BatchLockedError when another process holds it. Without
    fcntl (Windows) the folder is not locked."""
    try:
        import fcntl
    except ImportError:
        yield
        return
    path = out / STATE / "lock"
    fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise BatchLockedError(
                f"{out}: expected an output folder no other batch is writing to, got one locked by "
                f"process {_lock_holder(path)} ({path}); wait for that batch to end or stop it, or "
                "choose another output folder"
            ) from None
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode())
        yield
    finally:
        os.close(fd)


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
    Raises BatchLockedError when another run is writing into ``out``, and BatchInterrupted on
    Ctrl-C (the features done so far keep their outputs; the same call resumes).
    """
    if format not in FORMATS:
        raise FormatError(f"format: expected one of {', '.join(FORMATS)}, got {format!r}")
    jobs = _check_jobs(jobs)
    base = _mesh_options(options)
    out = Path(out)
    (out / STATE).mkdir(parents=True, exist_ok=True)
    with _locked(out), contextlib.ExitStack() as stack:
        # workers start first, so that they boot while this process reads and plans
        pool = stack.enter_context(Workers(jobs, TARGET)) if jobs > 1 and dask is None else None
        _clean_temporaries(out)
        journal = _Journal(out / STATE / JOURNAL)
        feats: list[Feature] = []
        results: dict[int, Result] = {}
        try:
            feats = read(inputs) if is_frame(inputs) else read_features(inputs, layer=layer)
            names = output_names(feats)
            todo = _plan_run(feats, names, out, base, format, force, properties, max_elements, journal, results)
            done_before = len(results)

            def emit(r: Result) -> None:
                if r.status == "ok":
                    journal.add({
                        "name": names[r.index], "key": r.key,
                        "bytes": (out / r.output).stat().st_size, "n_elements": r.n_elements,
                        "n_nodes": r.n_nodes, "min_scaled_jacobian": r.min_scaled_jacobian, "seconds": r.seconds,
                        "prepared": r.prepared,
                    })
                results[r.index] = r
                if progress is not None:
                    progress(len(results) - done_before, len(todo), r)

            for name in SUMMARIES:  # a summary exists only for a run that ended
                (out / name).unlink(missing_ok=True)
            _execute(todo, jobs, dask, emit, pool)
        except BaseException as stop:
            stack.close()  # the workers are killed before their temporary files are removed
            journal.close()
            _clean_temporaries(out)
            if isinstance(stop, KeyboardInterrupt):
                raise BatchInterrupted(len(results), len(feats)) from None
            raise
        journal.close(keep=[names[f.index] for f in feats if results[f.index].ok])
        summary = BatchSummary(
            [results[f.index] for f in feats], out,
            {**base, "format": format, "properties": properties, "max_elements": max_elements},
        )
        _write_summary(summary)
    return summary


def _plan_run(feats, names, out: Path, base: dict, fmt: str, force: bool, properties: bool, max_elements: int,
              journal: _Journal, results: dict) -> list[_Task]:
    """The tasks of the features to (re)do; the rows of the others (complete, or with bad
    properties) go into ``results``. Digests are computed here only for the features the journal
    has a line for; the others' where their outputs are written (in the workers, at once)."""
    todo: list[_Task] = []
    for feat, name in zip(feats, names):
        task = _Task(feat, base, max_elements, str(out / f"{name}.{fmt}"), fmt)
        try:
            opts = _options_from(feat.properties, base, feat.source) if properties else base
        except OptionError as exc:
            _forget(task)
            results[feat.index] = Result(feat.index, feat.id, "failed", feat.source, error=exc)
            continue
        line = None
        if not force and name in journal.lines:
            line = journal.complete(name, _digest(feat, opts, fmt), Path(task.path))
        if line is not None:
            results[feat.index] = Result(
                feat.index, feat.id, "skipped", feat.source, n_elements=line["n_elements"],
                n_nodes=line["n_nodes"], min_scaled_jacobian=line["min_scaled_jacobian"],
                seconds=line["seconds"], output=Path(task.path).name, prepared=line.get("prepared"), key=line["key"],
            )
            continue
        todo.append(replace(task, options=opts))
    return todo


def _write_summary(summary: BatchSummary) -> None:
    data = summary.as_dict()
    write_text(summary.out / "summary.json", json.dumps(data, indent=1, default=str))
    text = io.StringIO()
    writer = csv.DictWriter(text, fieldnames=SUMMARY_FIELDS, lineterminator="\n")
    writer.writeheader()
    writer.writerows(data["features"])
    write_text(summary.out / "summary.csv", text.getvalue())
