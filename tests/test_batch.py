"""Batch meshing: every feature accounted for, atomic resumable outputs, jobs/Dask independence."""

import csv
import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import shapely
from shapely.geometry import mapping, shape

import autoquad
import autoquad.readers
from autoquad import batch
from autoquad.batch import ElementLimitError, WorkerCrashError, mesh_many, min_scaled_jacobian, output_names, run_batch
from autoquad.readers import Feature, read_features
from autoquad.cli import main
from autoquad.mesh import Mesh
from conftest import DOMAINS, star

ROOT = Path(__file__).resolve().parents[1]
PARCELS = ROOT / "data" / "parcels.geojson"


def load_parcels():
    return json.loads(PARCELS.read_text())["features"]


def write_collection(path, features):
    path.write_text(json.dumps({"type": "FeatureCollection", "features": features}))
    return path


def feature(fid, geom, **props):
    return {"type": "Feature", "id": fid, "properties": props, "geometry": mapping(geom)}


def made_up(n):
    """n small distinct polygons: stars, rotated rectangles with holes."""
    out = []
    for k in range(n):
        if k % 2:
            geom = shapely.affinity.translate(star(5 + k % 7, 0.4 + 0.01 * (k % 10)), k, 0)
        else:
            outer = shapely.affinity.rotate(shapely.box(0, 0, 3 + k % 5, 2), 7 * k)
            geom = outer.difference(outer.centroid.buffer(0.5, 4))
        out.append(feature(f"p{k}", geom))
    return out


def small_parcels(summary, max_elements=3000):
    """Parcels that failed or made at most ``max_elements`` quad4 in ``summary`` (quick to redo finely)."""
    small = {r.id for r in summary.results if r.status == "failed" or r.n_elements <= max_elements}
    return [f for f in load_parcels() if f["properties"]["id"] in small]


def read_back(path):
    return autoquad.io.read(path)


def outputs(folder):
    """{file name: {array name: array}} of every mesh file in ``folder``."""
    return {p.name: dict(np.load(p)) for p in sorted(Path(folder).glob("*.npz"))}


def assert_same_outputs(a, b):
    out_a, out_b = outputs(a), outputs(b)
    assert sorted(out_a) == sorted(out_b)
    for name in out_a:
        assert out_a[name].keys() == out_b[name].keys()
        for key in out_a[name]:
            np.testing.assert_array_equal(out_a[name][key], out_b[name][key], err_msg=f"{name}:{key}")


def comparable_rows(folder):
    """Summary rows without the run-dependent columns (status ok/skipped, time)."""
    rows = json.loads((Path(folder) / "summary.json").read_text())["features"]
    return [
        {k: v for k, v in r.items() if k not in ("seconds", "status", "source")} | {"done": r["status"] != "failed"}
        for r in rows
    ]


# --- estimate and quality --------------------------------------------------------------------


def test_element_limit_follows_size():
    fine = mesh_many([DOMAINS["ninegon"]], jobs=1, size=0.002, front="pair", max_elements=50_000)[0]
    assert fine.status == "failed" and isinstance(fine.error, ElementLimitError)
    assert "size 0.002" in str(fine.error)
    coarse = mesh_many([DOMAINS["ninegon"]], jobs=1, size=0.05, front="pair", max_elements=50_000)[0]
    assert coarse.status == "ok" and coarse.n_elements < 50_000


@pytest.mark.parametrize(
    "corners, expected",
    [
        ([(0, 0), (1, 0), (1, 1), (0, 1)], 1.0),
        ([(0, 0), (1, 0), (1.5, 0.866025), (0.5, 0.866025)], 0.866025),  # quality.md rhombus
        ([(0, 0), (2, 0), (1.5, 1), (0.5, 1)], 0.894427),  # quality.md trapezoid
        ([(0, 0), (2, 0), (0.5, 0.5), (0, 2)], -0.8),  # quality.md dart
    ],
)
def test_min_scaled_jacobian_known_values(corners, expected):
    assert min_scaled_jacobian(Mesh(np.array(corners, float), [[0, 1, 2, 3]])) == pytest.approx(expected, abs=1e-6)


def test_memory_guard_refuses_above_the_limit_and_names_both():
    geom = DOMAINS["l-shape-hole"]
    exact = autoquad.mesh(geom, kind="quad9", divisions=5).n_cells
    at = mesh_many([geom, geom], jobs=1, kind="quad9", divisions=5, max_elements=exact)
    assert [r.status for r in at] == ["ok", "ok"]
    (over,) = mesh_many([geom], jobs=1, kind="quad9", divisions=5, max_elements=exact - 1)
    assert over.status == "failed" and isinstance(over.error, ElementLimitError)
    assert f"{exact:,} elements" in str(over.error) and f"at most {exact - 1:,}" in str(over.error)


# --- mesh_many -------------------------------------------------------------------------------


class Crash:
    """A 'geometry' that kills the worker process when autoquad reads it."""

    @property
    def __geo_interface__(self):
        os._exit(9)


def test_mesh_many_results_per_item_in_order():
    items = [DOMAINS["ninegon"], "POLYGON ((0 0, 1 1, 1 0, 0 1, 0 0))", None, DOMAINS["star40"], shapely.Point(0, 0)]
    results = mesh_many(items, jobs=1, kind="quad8", divisions=2)
    assert [r.index for r in results] == list(range(5))
    assert [r.status for r in results] == ["ok", "failed", "failed", "ok", "failed"]
    for r in results:
        assert (r.mesh is not None) == (r.status == "ok") and (r.error is None) == (r.status == "ok")
        assert r.error is None or isinstance(r.error, autoquad.AutoquadError)
    assert results[0].mesh.kind == "quad8" and results[0].n_elements == results[0].mesh.n_cells
    assert 0 < results[0].min_scaled_jacobian <= 1


def test_mesh_many_same_meshes_in_process_and_in_workers():
    items = [DOMAINS[k] for k in sorted(DOMAINS)]
    here = mesh_many(items, jobs=1, kind="quad9", divisions=2)
    there = mesh_many(items, jobs=2, kind="quad9", divisions=2)
    for a, b in zip(here, there):
        np.testing.assert_array_equal(a.mesh.points, b.mesh.points)
        np.testing.assert_array_equal(a.mesh.cells, b.mesh.cells)


def test_a_crashing_worker_fails_only_its_feature():
    items = [DOMAINS["ninegon"], Crash(), DOMAINS["hexagon"], DOMAINS["triangle"], Crash(), DOMAINS["star40"]]
    results = mesh_many(items, jobs=2)
    assert [r.status for r in results] == ["ok", "failed", "ok", "ok", "failed", "ok"]
    assert isinstance(results[1].error, WorkerCrashError) and isinstance(results[4].error, WorkerCrashError)
    assert "died" in str(results[1].error)


def test_progress_is_reported_once_per_item():
    seen = []
    mesh_many([DOMAINS["ninegon"], None, DOMAINS["hexagon"]], jobs=1, progress=lambda d, t, r: seen.append((d, t, r.index)))
    assert [(d, t) for d, t, _ in seen] == [(1, 3), (2, 3), (3, 3)] and sorted(i for *_, i in seen) == [0, 1, 2]


def test_bad_options_are_refused_up_front():
    for jobs in (-1, 1.5, True):
        with pytest.raises(autoquad.errors.OptionError, match="jobs: expected an integer >= 0"):
            mesh_many([DOMAINS["ninegon"]], jobs=jobs)
    with pytest.raises(autoquad.errors.OptionError, match="colour"):
        mesh_many([DOMAINS["ninegon"]], colour="red")


# --- reading inputs --------------------------------------------------------------------------


def test_folder_of_geojson_and_wkt_with_a_broken_file(tmp_path):
    (tmp_path / "a.wkt").write_text("POLYGON ((0 0, 3 0, 3 2, 0 2, 0 0))")
    write_collection(tmp_path / "b.geojson", made_up(3))
    (tmp_path / "c.geojson").write_text('{"type": "FeatureCollection", "features": [')
    (tmp_path / "notes.txt").write_text("ignored")
    feats = read_features([tmp_path])
    assert [f.index for f in feats] == [0, 1, 2, 3, 4]
    assert [f.id for f in feats] == ["a", "p0", "p1", "p2", "c"]
    assert isinstance(feats[4].error, autoquad.errors.ParseError) and "line 1" in str(feats[4].error)


def test_missing_input_is_an_input_error(tmp_path):
    with pytest.raises(autoquad.errors.InputError, match="does not exist"):
        read_features([tmp_path / "nope.geojson"])


def test_vector_file_through_pyogrio(tmp_path):
    pyogrio = pytest.importorskip("pyogrio")
    polys = [shapely.box(0, 0, 1, 1), DOMAINS["l-shape-hole"]]
    path = tmp_path / "parts.gpkg"
    pyogrio.raw.write(
        str(path), geometry=np.array(shapely.to_wkb(polys), dtype=object), field_data=[np.array(["sq", "ell"])],
        fields=["id"], geometry_type="Polygon", crs="EPSG:3857", driver="GPKG",
    )
    summary = run_batch([path], tmp_path / "out", jobs=1, kind="quad9")
    assert [r.id for r in summary.results] == ["sq", "ell"] and summary.exit_code == 0
    assert read_back(tmp_path / "out" / "ell.npz").n_cells == summary.results[1].n_elements


def test_output_names_are_safe_and_unique():
    ids = ["a/b", "a_b", "A_B", None, "..", "x" * 200, None]
    names = output_names([Feature(k, i, "", None) for k, i in enumerate(ids)])
    assert len({n.lower() for n in names}) == len(names)
    assert all(n and "/" not in n and not n.startswith(".") and len(n) <= 90 for n in names)
    assert names[0] == "a_b" and names[3] == "feature-00003"


# --- run_batch on the real-world collection -----------------------------------------------------


@pytest.fixture(scope="module")
def parcels_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("parcels")
    return run_batch([PARCELS], out, jobs=2), out


def test_parcels_every_feature_ends_ok_or_with_a_clear_error(parcels_run):
    summary, out = parcels_run
    feats = load_parcels()
    rows = json.loads((out / "summary.json").read_text())["features"]
    with open(out / "summary.csv", newline="") as f:
        csv_rows = list(csv.DictReader(f))
    assert len(rows) == len(csv_rows) == len(feats) >= 300
    assert [r["id"] for r in rows] == [f["properties"]["id"] for f in feats]
    known = {name for name in dir(autoquad.errors)} | {"WorkerCrashError", "ElementLimitError"}
    for row in rows:
        assert row["status"] in ("ok", "failed")
        if row["status"] == "failed":
            assert row["error_type"] in known and row["error"], row
            err = getattr(autoquad.errors, row["error_type"], None) or getattr(batch, row["error_type"])
            assert issubclass(err, autoquad.AutoquadError)
    counts = summary.counts()
    assert counts["ok"] >= 250 and counts["failed"] >= 50  # real polygons mesh, invalid ones are refused


def test_parcels_every_geos_valid_polygon_meshes_and_invalid_ones_are_told_to_repair(parcels_run):
    summary, _ = parcels_run
    rows = {r.id: r for r in summary.results}
    seen = 0
    for f in load_parcels():
        geometry = f["geometry"]
        if not (geometry and geometry["type"] in ("Polygon", "MultiPolygon") and f["properties"]["id"].startswith("geos-")):
            continue
        try:
            geom = autoquad.readers.read_geometry(f)[0]
        except autoquad.errors.InputError:
            continue
        r = rows[f["properties"]["id"]]
        if not geom.is_valid:
            assert r.status == "failed" and "repair=True" in str(r.error), r.id
        elif geom.area > 1e-8 * max(geom.bounds[2] - geom.bounds[0], geom.bounds[3] - geom.bounds[1]) * geom.length:
            assert r.status == "ok", (r.id, r.error)
            seen += 1
    assert seen >= 250


def test_parcels_outputs_pass_the_checks_when_read_back(parcels_run):
    summary, out = parcels_run
    geometry = {f["properties"]["id"]: f["geometry"] for f in load_parcels()}
    ok = [r for r in summary.results if r.status == "ok"]
    assert len(list(out.glob("*.npz"))) == len(ok)
    for r in ok:
        m = read_back(out / r.output)
        assert (m.n_cells, m.n_points) == (r.n_elements, r.n_nodes)
        autoquad.check(m, shape(geometry[r.id]))


def test_rerun_skips_complete_outputs_and_redoes_changed_ones(tmp_path):
    feats = made_up(6)
    src = write_collection(tmp_path / "in.geojson", feats)
    first = run_batch([src], tmp_path / "out", jobs=1, kind="quad9")
    stamp = {p.name: p.stat().st_mtime_ns for p in (tmp_path / "out").glob("*.npz")}
    again = run_batch([src], tmp_path / "out", jobs=1, kind="quad9")
    assert [r.status for r in again.results] == ["skipped"] * 6
    assert [r.n_nodes for r in again.results] == [r.n_nodes for r in first.results]
    assert [r.key for r in again.results] == [r.key for r in first.results] and len({r.key for r in first.results}) == 6
    assert stamp == {p.name: p.stat().st_mtime_ns for p in (tmp_path / "out").glob("*.npz")}
    feats[2]["geometry"] = mapping(shapely.box(0, 0, 1, 5))
    write_collection(src, feats)
    changed = run_batch([src], tmp_path / "out", jobs=1, kind="quad9")
    assert [r.status for r in changed.results] == ["skipped", "skipped", "ok", "skipped", "skipped", "skipped"]
    feats[4]["properties"] = {"ring_names": ["shell", "the hole"]}  # names the boundary tags
    write_collection(src, feats)
    renamed = run_batch([src], tmp_path / "out", jobs=1, kind="quad9")
    assert [r.status for r in renamed.results].count("ok") == 1 and renamed.results[4].status == "ok"
    assert read_back(tmp_path / "out" / "p4.npz").ring_names == ("shell", "the hole")
    other_kind = run_batch([src], tmp_path / "out", jobs=1, kind="quad4")
    assert [r.status for r in other_kind.results] == ["ok"] * 6
    (tmp_path / "out" / "p1.npz").write_bytes(b"truncated")
    forced = run_batch([src], tmp_path / "out", jobs=1, kind="quad4")
    assert [r.status for r in forced.results].count("ok") == 1
    assert run_batch([src], tmp_path / "out", jobs=1, kind="quad4", force=True).counts()["ok"] == 6
    refused = run_batch([src], tmp_path / "out", jobs=1, kind="quad4", max_elements=1, force=True)
    assert refused.counts()["failed"] == 6 and not list((tmp_path / "out").glob("*.npz"))


def test_results_do_not_depend_on_jobs(tmp_path, parcels_run):
    feats = small_parcels(parcels_run[0])[::3][:80]
    src = write_collection(tmp_path / "in.geojson", feats)
    seen = {1: [], 2: []}  # what progress callbacks see of each result's outline
    one = run_batch([src], tmp_path / "one", jobs=1, kind="quad9", divisions=2,
                    progress=lambda d, t, r: seen[1].append(type(r.outline)))
    two = run_batch([src], tmp_path / "two", jobs=2, kind="quad9", divisions=2,
                    progress=lambda d, t, r: seen[2].append(type(r.outline)))
    assert sorted(map(str, seen[1])) == sorted(map(str, seen[2]))
    assert set(seen[2]) <= {type(None), shapely.MultiPolygon}
    assert 0 < one.counts()["ok"] < len(feats) and two.counts() == one.counts()
    assert comparable_rows(tmp_path / "one") == comparable_rows(tmp_path / "two")
    assert_same_outputs(tmp_path / "one", tmp_path / "two")
    for a, b in zip(one.results, two.results):  # outlines came back from the workers as geometries
        assert (a.outline is None) == (b.outline is None) == (a.status == "failed")
        assert a.outline is None or (isinstance(b.outline, shapely.Geometry) and a.outline.equals_exact(b.outline, 0))
        assert a.key == b.key and (a.key is None) == (a.status == "failed")


def test_properties_set_options_per_feature(tmp_path):
    feats = [
        feature("a", shapely.box(0, 0, 2, 1), kind="quad16", divisions=2),
        feature("b", shapely.box(0, 0, 2, 1)),
        feature("c", shapely.box(0, 0, 2, 1), divisions="many"),
    ]
    src = write_collection(tmp_path / "in.geojson", feats)
    summary = run_batch([src], tmp_path / "out", jobs=1, properties=True, kind="quad9")
    a, b, c = summary.results
    assert read_back(tmp_path / "out" / "a.npz").kind == "quad16" and read_back(tmp_path / "out" / "b.npz").kind == "quad9"
    assert a.n_elements == 4 * b.n_elements
    assert c.status == "failed" and isinstance(c.error, autoquad.errors.OptionError) and "divisions" in str(c.error)
    plain = run_batch([src], tmp_path / "plain", jobs=1, kind="quad9")
    assert [r.status for r in plain.results] == ["ok"] * 3


# --- command line ----------------------------------------------------------------------------


def test_cli_batch_exit_codes_and_json(tmp_path, capsys):
    good = write_collection(tmp_path / "good.geojson", made_up(4))
    assert main(["batch", str(good), "--out", str(tmp_path / "g"), "--kind", "quad8", "--jobs", "1"]) == 0
    assert "4 features: 4 ok, 0 skipped, 0 failed" in capsys.readouterr().out
    bad = write_collection(tmp_path / "bad.geojson", made_up(2) + [feature("bow", shapely.Polygon([(0, 0), (1, 1), (1, 0), (0, 1)]))])
    assert main(["batch", str(bad), "--out", str(tmp_path / "b"), "--json", "--jobs", "1"]) == 1
    data = json.loads(capsys.readouterr().out)
    assert data["counts"] == {"ok": 2, "skipped": 0, "failed": 1}
    assert data["features"][2]["error_type"] and "bow" == data["features"][2]["id"]
    assert main(["batch", str(good), "--out", str(tmp_path / "g"), "--quiet", "--jobs", "1"]) == 0
    assert capsys.readouterr().out == ""
    assert main(["batch", str(tmp_path / "missing.geojson"), "--out", str(tmp_path / "m")]) == 2


def test_cli_max_elements(tmp_path, capsys):
    src = write_collection(tmp_path / "in.geojson", made_up(2))
    args = ["batch", str(src), "--out", str(tmp_path / "o"), "--divisions", "6", "--max-elements", "100", "--json", "--jobs", "1"]
    assert main(args) == 1
    rows = json.loads(capsys.readouterr().out)["features"]
    assert {r["error_type"] for r in rows} == {"ElementLimitError"}
    assert all("max_elements" in r["error"] for r in rows)


RUN_CLI = (
    # a batch as a terminal runs it: Python's own SIGINT handler, whatever the test runner inherited
    "import signal, sys; signal.signal(signal.SIGINT, signal.default_int_handler); "
    "from autoquad.cli import main; sys.exit(main(sys.argv[1:]))"
)


def start_batch(args):
    """``autoquad batch ARGS`` in a subprocess leading a process group of its own (as a shell job)."""
    return subprocess.Popen(
        [sys.executable, "-c", RUN_CLI, "batch", *args], env={**os.environ, "PYTHONPATH": str(ROOT)},
        start_new_session=True, stderr=subprocess.PIPE, text=True,
    )


def journalled(folder):
    """Names of the outputs in the journal of ``folder`` (complete lines only)."""
    try:
        lines = (Path(folder) / ".autoquad" / "done.jsonl").read_text().split("\n")[:-1]
    except FileNotFoundError:
        return set()
    return {json.loads(line)["name"] for line in lines}


def wait_for_outputs(proc, folder, at_least):
    """Wait until the journal of ``folder`` has ``at_least`` outputs, with ``proc`` still running."""
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None and len(journalled(folder)) < at_least:
        time.sleep(0.01)
    assert proc.poll() is None, f"the batch ended before it could be stopped: {proc.stderr.read()}"


def test_ctrl_c_lock_and_kill_then_the_rerun_gives_the_uninterrupted_outputs(tmp_path, capsys):
    total = 200
    src = write_collection(tmp_path / "in.geojson", made_up(total))
    out = tmp_path / "stopped"
    args = [str(src), "--kind", "quad8", "--front", "split", "--quiet"]  # the cheaper front: many runs
    first = start_batch([*args, "--out", str(out), "--jobs", "2"])
    wait_for_outputs(first, out, 20)
    # a second batch on the same folder refuses, naming the first one's process id
    assert main(["batch", *args, "--out", str(out)]) == 2
    assert f"locked by process {first.pid}" in capsys.readouterr().err
    # Ctrl-C: the whole process group gets SIGINT; one line, exit 130, nothing half-written
    os.killpg(first.pid, signal.SIGINT)  # how fast it stops is benchmarks/batch.py's to measure
    err = first.communicate(timeout=60)[1]
    assert first.returncode == 130, (first.returncode, err)
    line = re.fullmatch(
        r"autoquad: interrupted: (\d+) of 200 features done, (\d+) left; run the same command to resume\n", err
    )
    assert line, err
    done, left = int(line[1]), int(line[2])
    assert 20 <= done < total and done + left == total
    assert len(journalled(out)) in (done, done + 1)  # one may be journalled just before the stop
    assert not list(out.glob(".*.tmp")) + list(out.glob(".autoquad/.*.tmp")) and not (out / "summary.json").exists()
    # a run killed outright leaves its lock file behind, with its (now dead) process id
    second = start_batch([*args, "--out", str(out), "--jobs", "2"])
    wait_for_outputs(second, out, len(journalled(out)) + 20)
    os.killpg(second.pid, signal.SIGKILL)
    second.wait()
    second.stderr.close()
    before = journalled(out)
    assert (out / ".autoquad" / "lock").read_text().strip() == str(second.pid) and len(before) < total
    # ... which the next run takes over (in this process); it skips what is done and does the rest
    assert main(["batch", *args, "--out", str(out)]) == 0
    rows = json.loads((out / "summary.json").read_text())["features"]
    assert {Path(r["output"]).stem for r in rows if r["status"] == "skipped"} == before
    assert {r["status"] for r in rows} == {"ok", "skipped"} and len(rows) == total
    assert len(journalled(out)) == total
    assert main(["batch", *args, "--out", str(tmp_path / "whole")]) == 0
    assert_same_outputs(out, tmp_path / "whole")
    assert comparable_rows(out) == comparable_rows(tmp_path / "whole")


def test_interrupt_in_process_removes_temporaries_and_the_rerun_resumes(tmp_path):
    src = write_collection(tmp_path / "in.geojson", made_up(12))
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "summary.json").write_text("{}")  # of an earlier run, stale once this one starts
    seen = []

    def stop_after_three(done, total, result):
        seen.append(result.index)
        if done == 3:
            raise KeyboardInterrupt

    with pytest.raises(batch.BatchInterrupted) as stop:
        run_batch([src], tmp_path / "out", kind="quad8", progress=stop_after_three)
    assert (stop.value.done, stop.value.left, stop.value.total) == (3, 9, 12) and isinstance(stop.value, KeyboardInterrupt)
    assert str(stop.value) == "interrupted: 3 of 12 features done, 9 left"
    assert not list((tmp_path / "out").glob(".*.tmp")) and not (tmp_path / "out" / "summary.json").exists()
    again = run_batch([src], tmp_path / "out", kind="quad8")
    assert [r.status for r in again.results] == ["skipped"] * 3 + ["ok"] * 9 and seen == [0, 1, 2]


def test_an_error_in_a_two_worker_batch_leaves_no_temporary_file(tmp_path):
    """The caller's callback fails on the first result while the other worker is still writing
    its (large) mesh: the workers are stopped and its temporary file removed."""
    boxes = [feature(f"b{k}", shapely.box(0, 0, 1 + 0.01 * k, 1)) for k in range(4)]
    src = write_collection(tmp_path / "in.geojson", boxes)

    def fail(done, total, result):
        raise RuntimeError("the caller's progress callback failed")

    for trial in range(3):  # 160,000 quad9 a feature: a write takes tens of milliseconds
        out = tmp_path / f"out{trial}"
        with pytest.raises(RuntimeError, match="progress callback failed"):
            run_batch([src], out, kind="quad9", divisions=20, jobs=2, progress=fail)
        assert not list(out.glob(".*.tmp")) + list(out.glob(".autoquad/.*.tmp"))


SCRIPT = """\
import threading
import time

import autoquad
import shapely


class Drawn:  # a class of this script's __main__
    __geo_interface__ = {"type": "Polygon", "coordinates": [[[0, 0], [2, 0], [2, 1], [0, 1], [0, 0]]]}


with open("top-level-runs.txt", "a") as log:
    log.write("ran\\n")
if THREAD:  # a caller running another thread: its workers are fresh interpreters, not forks
    threading.Thread(target=time.sleep, args=(60,), daemon=True).start()
items = [shapely.box(0, 0, 2, 1), "POLYGON ((0 0, 1 1, 1 0, 0 1, 0 0))", Drawn()]
for r in autoquad.mesh_many(items, jobs=JOBS, kind="quad8"):
    print(r.status, r.n_elements if r.error is None else type(r.error).__name__, r.error)
"""


@pytest.mark.parametrize("jobs, thread", [(1, False), (2, False), (2, True)])
def test_a_plain_script_without_main_guard(tmp_path, jobs, thread):
    (tmp_path / "plain.py").write_text(SCRIPT.replace("JOBS", str(jobs)).replace("THREAD", str(thread)))
    run = subprocess.run([sys.executable, "plain.py"], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert run.returncode == 0 and "bootstrapping" not in run.stderr, run.stderr
    assert (tmp_path / "top-level-runs.txt").read_text() == "ran\n"  # workers never run the script
    rows = [line.split(" ", 2) for line in run.stdout.splitlines()]
    quads = str(autoquad.mesh(shapely.box(0, 0, 2, 1), kind="quad8").n_cells)
    assert [r[:2] for r in rows[:2]] == [["ok", quads], ["failed", "SelfIntersectionError"]]
    if jobs == 1 or (not thread and sys.platform.startswith("linux")):  # here, or in forks holding its class
        assert rows[2][:2] == ["ok", quads]
    else:  # it cannot be unpickled without the script: a clear error, not a dead worker
        assert rows[2][:2] == ["failed", "InputError"] and "jobs=1" in rows[2][2] and "Drawn" in rows[2][2]


def test_countries_every_outline_gets_a_row(tmp_path):
    summary = run_batch([ROOT / "data" / "countries.geojson"], tmp_path / "out", front="split")
    rows = json.loads((tmp_path / "out" / "summary.json").read_text())["features"]
    assert len(rows) == len(summary.results) == 177 and len({r["id"] for r in rows}) == 177
    # all of them: the near-duplicate vertices (1e-13 degrees apart) of three are merged
    assert summary.counts() == {"ok": 177, "skipped": 0, "failed": 0}
    assert {r["status"] for r in rows} == {"ok"} and len(list((tmp_path / "out").glob("*.npz"))) == 177


def test_dask_local_cluster_gives_the_same_outputs(tmp_path, parcels_run):
    distributed = pytest.importorskip("distributed")
    dask = pytest.importorskip("dask")
    feats = small_parcels(parcels_run[0])[1::9][:24] + made_up(4)
    src = write_collection(tmp_path / "in.geojson", feats)
    here = run_batch([src], tmp_path / "here", jobs=1, kind="quad8", divisions=2)
    quick_failure = dask.config.set({"distributed.scheduler.allowed-failures": 0})  # no retries of a crash
    with quick_failure, distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        assert main(["batch", str(src), "--out", str(tmp_path / "dask"), "--kind", "quad8", "--divisions", "2",
                     "--dask", cluster.scheduler_address, "--quiet"]) == here.exit_code
        crashed = mesh_many([DOMAINS["ninegon"], Crash(), DOMAINS["hexagon"]], dask=cluster.scheduler_address)
    assert [r.status for r in crashed] == ["ok", "failed", "ok"] and isinstance(crashed[1].error, WorkerCrashError)
    assert 0 < here.counts()["ok"] < len(feats)
    assert comparable_rows(tmp_path / "here") == comparable_rows(tmp_path / "dask")
    assert_same_outputs(tmp_path / "here", tmp_path / "dask")


@pytest.mark.parametrize("fmt", ["msh", "vtu", "json"])
def test_other_formats_read_back_the_same_mesh(tmp_path, fmt):
    src = write_collection(tmp_path / "in.geojson", made_up(2))
    summary = run_batch([src], tmp_path / "out", jobs=1, format=fmt, kind="quad9")
    assert summary.exit_code == 0
    assert run_batch([src], tmp_path / "npz", jobs=1, kind="quad9").exit_code == 0
    for r in summary.results:
        m, ref = read_back(tmp_path / "out" / r.output), read_back(tmp_path / "npz" / f"{r.id}.npz")
        assert r.output == f"{r.id}.{fmt}" and m.kind == "quad9"
        np.testing.assert_allclose(m.points, ref.points)
        np.testing.assert_array_equal(m.cells, ref.cells)


def test_a_kind_the_format_cannot_hold_fails_before_meshing(tmp_path):
    src = write_collection(tmp_path / "in.geojson", made_up(2))
    summary = run_batch([src], tmp_path / "out", jobs=1, format="msh", kind="quad17")
    assert [type(r.error).__name__ for r in summary.results] == ["FormatError", "FormatError"]
    assert "quad17" in str(summary.results[0].error) and ".npz" in str(summary.results[0].error)
    assert not list((tmp_path / "out").glob("*.msh"))
    with pytest.raises(autoquad.errors.FormatError, match="xyz"):
        run_batch([src], tmp_path / "out", format="xyz")


def test_progress_bar_draws_one_line_and_ends_it():
    import io

    from autoquad.cli import _progress_bar

    stream = io.StringIO()
    draw = _progress_bar(stream)
    results = mesh_many([DOMAINS["ninegon"], None], jobs=1, progress=draw)
    text = stream.getvalue()
    assert text.count("\r") == 2 and text.endswith("\n") and "2/2" in text
    assert [r.status for r in results] == ["ok", "failed"] and "failed" in text.splitlines()[-1]


def test_a_journal_line_cut_short_is_ignored_and_the_next_run_appends_whole_lines(tmp_path):
    src = write_collection(tmp_path / "in.geojson", made_up(3))
    run_batch([src], tmp_path / "out", kind="quad8")
    journal = tmp_path / "out" / ".autoquad" / "done.jsonl"
    lines = journal.read_text().splitlines()
    assert len(lines) == 3 and [json.loads(line)["name"] for line in lines] == ["p0", "p1", "p2"]
    journal.write_text(lines[0] + "\n" + lines[1] + "\n" + lines[2][:20])  # a run killed while appending
    again = run_batch([src], tmp_path / "out", kind="quad8")
    assert [r.status for r in again.results] == ["skipped", "skipped", "ok"]
    assert [json.loads(line)["name"] for line in journal.read_text().splitlines()] == ["p0", "p1", "p2"]
