"""Speed where users wait: start-up, the refiner and the check at a million elements, small meshes,
the size guard; each figure next to its peer measured in the same run.

    python benchmarks/pipeline.py [--sections startup refiner small guard] [--elements 1000000]
                                  [--small 10000] [--repeat 5] [--no-gmsh]

Wall times are the best of ``--repeat`` runs taken in turns with their peers (the machine is
shared: read the ratios). Start-up
runs fresh interpreters: ``import autoquad`` against ``import numpy, shapely, triangle`` (its core
dependencies) and ``import gmsh``; ``autoquad mesh small.wkt -o m.npz`` against the same import;
with byte-code caching on, as a user's Python has it (PYTHONDONTWRITEBYTECODE is dropped for
these runs: without it every run would compile autoquad's sources, but not the dependencies').
The refiner meshes the paper's nonconvex 9-gon (the default front's coarse quads) divided
n x n, about a million elements, with and without the check (the lattice proof; ``check(full=True)`` alongside),
against plain numpy writing a structured grid of as many quads; peak memory by tracemalloc.
Small meshes: the eight domains of benchmarks/quality_vs_gmsh.py at about ``--small`` quads with
``front="pair"``, the time outside the front stage (validation, counts, lattice, check) and Gmsh
(its all-quad Blossom mesher, as in quality_vs_gmsh.py) at the same count. The guard: how fast an
impossible request is refused.
"""

from __future__ import annotations

import argparse
import copy
import os
import shutil
import subprocess
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

import autoquad  # noqa: E402
from autoquad.api import coarse_mesh  # noqa: E402
from autoquad.lattice import lattice_mesh  # noqa: E402
from autoquad.sizing import coarse_spacing  # noqa: E402

NINEGON = [(0.25, 0), (0.75, 0.5), (0.75, 0), (1, 0.5), (0.875, 0.625), (0.75, 0.75), (0.75, 0.85), (0.5, 1),
           (0, 0.75), (0.25, 0.5)]
SMALL_WKT = "POLYGON ((0 0, 2 0, 2 1, 1 1, 1 2, 0 2, 0 0))"


def best(fn, repeat: int) -> float:
    """Best wall time in seconds of ``repeat`` calls of ``fn()``."""
    seconds = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        seconds.append(time.perf_counter() - start)
    return min(seconds)


def best_of_each(fns: dict, repeat: int) -> dict:
    """Best wall time in seconds of each of ``fns`` (name -> callable), run in turns ``repeat`` times,
    so that a change of load hits them alike."""
    seconds = {name: [] for name in fns}
    for _ in range(repeat):
        for name, fn in fns.items():
            start = time.perf_counter()
            fn()
            seconds[name].append(time.perf_counter() - start)
    return {name: min(s) for name, s in seconds.items()}


def peak_bytes(fn) -> int:
    tracemalloc.start()
    fn()
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return peak


def table(header: list[str], rows: list[list[str]]) -> None:
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    for row in rows:
        print("| " + " | ".join(row) + " |")
    print()


# --- start-up ---------------------------------------------------------------------------------


def startup(repeat: int) -> None:
    python = sys.executable
    script = Path(python).parent / "autoquad"
    cli = [str(script)] if script.is_file() else [python, "-m", "autoquad.cli"]
    tmp = Path(tempfile.mkdtemp())
    (tmp / "small.wkt").write_text(SMALL_WKT)
    commands = {
        "deps": [python, "-c", "import numpy, shapely, triangle"],
        "gmsh": [python, "-c", "import gmsh"],
        "import": [python, "-c", "import autoquad"],
        "cli": cli + ["mesh", str(tmp / "small.wkt"), "-o", str(tmp / "m.npz")],
    }
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}  # as users run it
    run = {name: lambda c=c: subprocess.run(c, check=True, capture_output=True, env=env) for name, c in commands.items()}
    for fn in run.values():
        fn()  # writes autoquad's __pycache__ (the dependencies' came with pip)
    t = best_of_each(run, repeat)
    shutil.rmtree(tmp)
    print(f"Start-up: fresh interpreters, best of {repeat} interleaved runs\n")
    table(
        ["what", "time s", "x deps", "target"],
        [
            ["`python -c 'import numpy, shapely, triangle'` (peer)", f"{t['deps']:.3f}", "1.00", ""],
            ["`python -c 'import gmsh'` (peer)", f"{t['gmsh']:.3f}", f"{t['gmsh'] / t['deps']:.2f}", ""],
            ["`python -c 'import autoquad'`", f"{t['import']:.3f}", f"{t['import'] / t['deps']:.2f}", "<= 1.5"],
            ["`autoquad mesh small.wkt -o m.npz`", f"{t['cli']:.3f}", f"{t['cli'] / t['deps']:.2f}", "<= 2.5"],
        ],
    )


# --- refiner and check at a million elements ----------------------------------------------------


def uncached(mesh):
    """A copy of ``mesh`` without its cached edge table: each timed check sorts the edges afresh."""
    fresh = copy.copy(mesh)
    fresh.__dict__.pop("edge_table", None)
    return fresh


def numpy_grid(n: int):
    """The peer: an n x n structured quad grid of the unit square in plain numpy."""
    x = np.linspace(0.0, 1.0, n + 1)
    points = np.stack(np.meshgrid(x, x), axis=-1).reshape(-1, 2)
    ids = np.arange((n + 1) ** 2).reshape(n + 1, n + 1)
    cells = np.stack([ids[:-1, :-1], ids[:-1, 1:], ids[1:, 1:], ids[1:, :-1]], axis=-1).reshape(-1, 4)
    return points, cells


def refiner(elements: int, repeat: int) -> None:
    coarse = autoquad.plan(NINEGON).coarse  # the default front's coarse quads
    n = int(round(np.sqrt(elements / coarse.n_cells)))
    side = int(round(np.sqrt(elements)))
    rows = []
    grid = best(lambda: numpy_grid(side), repeat)
    points, cells = numpy_grid(side)
    out = points.nbytes + cells.nbytes
    rows.append(["numpy structured grid (peer)", f"{len(cells):,}", f"{grid:.3f}", "", f"{peak_bytes(lambda: numpy_grid(side)) / out:.2f}", ""])
    for kind, target in (("quad4", 2.0), ("quad9", 2.5)):
        fine = lattice_mesh(coarse, n, n, kind)
        out = fine.points.nbytes + fine.cells.nbytes
        t = best_of_each({
            "build": lambda: lattice_mesh(coarse, n, n, kind),
            "unchecked": lambda: autoquad.mesh(NINEGON, kind=kind, divisions=n, check=False),
            "checked": lambda: autoquad.mesh(NINEGON, kind=kind, divisions=n),
            "proof": lambda: autoquad.check(uncached(fine)),
        }, repeat)
        build, unchecked, checked, proof = t["build"], t["unchecked"], t["checked"], t["proof"]
        full = best(lambda: autoquad.check(uncached(fine), full=True), max(1, repeat // 2))
        peak = peak_bytes(lambda: autoquad.mesh(NINEGON, kind=kind, divisions=n))
        rows += [
            [f"refine + upgrade {kind}", f"{fine.n_cells:,}", f"{build:.3f}", f"{build / grid:.1f} x grid", "", ""],
            [f"`autoquad.mesh` {kind}, check=False", f"{fine.n_cells:,}", f"{unchecked:.3f}", "1.00", "", ""],
            [f"`autoquad.mesh` {kind}, checked (default)", f"{fine.n_cells:,}", f"{checked:.3f}", f"{checked / unchecked:.2f}",
             f"{peak / out:.2f}", f"<= {target}"],
            [f"`check` {kind} (lattice proof)", f"{fine.n_cells:,}", f"{proof:.3f}", f"{proof / unchecked:.2f}", "", ""],
            [f"`check(full=True)` {kind}", f"{fine.n_cells:,}", f"{full:.3f}", f"{full / unchecked:.2f}", "", ""],
        ]
    print(f"Refiner and check: the 9-gon's {coarse.n_cells} coarse quads (default front) divided {n} x {n}, best of {repeat}\n")
    table(["what", "elements", "time s", "x unchecked", "peak / out", "target"], rows)


# --- small meshes -------------------------------------------------------------------------------


def small(target: int, repeat: int, gmsh: bool) -> None:
    from quality_vs_gmsh import DOMAINS, run_gmsh

    rows, ratios = [], []
    for name, make in DOMAINS.items():
        poly = make()
        size = float(np.sqrt(poly.area / target))
        domain = autoquad.as_domain(poly)
        spacing = coarse_spacing(domain, size)
        plan = autoquad.plan(domain, size=size, front="pair")
        t = best_of_each({
            "total": lambda: autoquad.mesh(poly, size=size, front="pair"),
            "validate": lambda: autoquad.as_domain(poly),
            "front": lambda: coarse_mesh(domain, front="pair", spacing=spacing, smooth=True),
            "build": lambda: plan.build(check=False),
            "checked build": lambda: plan.build(),  # a new mesh each time: nothing cached
        }, repeat)
        total, validate, front, build = t["total"], t["validate"], t["front"], t["build"]
        check = t["checked build"] - build
        elements = plan.size[0]
        row = [name, f"{elements:,}", f"{1e3 * total:.1f}", f"{1e3 * front:.1f}", f"{1e3 * (total - front):.1f}",
               f"{1e3 * validate:.2f}", f"{1e3 * build:.1f}", f"{1e3 * check:.1f}"]
        if gmsh:
            _, quads, seconds, _ = run_gmsh(poly, elements)
            ratios.append(seconds / total)
            row += [f"{len(quads):,}", f"{1e3 * seconds:.0f}", f"{seconds / total:.0f}"]
        rows.append(row)
    header = ["domain", "elements", "checked ms", "front ms", "outside the front ms", "validation ms", "lattice ms", "check ms"]
    if gmsh:
        header += ["Gmsh quads", "Gmsh ms", "Gmsh / autoquad"]
    print(f"Small meshes: polygon to checked mesh at size sqrt(area / {target:,}), front=\"pair\", best of {repeat}\n")
    table(header, rows)
    if ratios:
        print(f"Gmsh / autoquad: geometric mean {np.exp(np.mean(np.log(ratios))):.1f}, lowest {min(ratios):.1f}\n")


# --- the size guard -----------------------------------------------------------------------------


def guard(repeat: int) -> None:
    square = "POLYGON ((0 0, 1 0, 1 1, 0 1, 0 0))"

    def refuse():
        try:
            autoquad.mesh(square, kind="quad25", divisions=100000)
        except autoquad.errors.ElementLimitError as exc:
            return exc
        raise AssertionError("not refused")

    seconds = best(refuse, repeat)
    exc = refuse()
    with tempfile.TemporaryDirectory() as tmp:
        run = subprocess.run([sys.executable, "-m", "autoquad.cli", "mesh", square, "--kind", "quad25", "--divisions",
                              "100000", "-o", str(Path(tmp) / "m.npz")], capture_output=True, text=True)
    print("Size guard: `autoquad.mesh(square, kind=\"quad25\", divisions=100000)`\n")
    table(
        ["what", "result"],
        [
            ["refused in", f"{1e3 * seconds:.1f} ms, ElementLimitError, {exc.elements:,} elements, {exc.nbytes / 2**40:.1f} TiB peak"],
            ["CLI exit code, stderr lines", f"{run.returncode}, {len(run.stderr.splitlines())} ('Traceback' in it: {'Traceback' in run.stderr})"],
        ],
    )


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sections", nargs="+", default=["startup", "refiner", "small", "guard"],
                        choices=["startup", "refiner", "small", "guard"])
    parser.add_argument("--elements", type=int, default=1_000_000)
    parser.add_argument("--small", type=int, default=10_000)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--no-gmsh", action="store_true", help="skip Gmsh in the small-mesh table")
    args = parser.parse_args(argv)
    autoquad.mesh(NINEGON, divisions=2)  # warm up imports and caches
    if "startup" in args.sections:
        startup(max(args.repeat, 7))
    if "refiner" in args.sections:
        refiner(args.elements, args.repeat)
    if "small" in args.sections:
        small(args.small, args.repeat, not args.no_gmsh)
    if "guard" in args.sections:
        guard(args.repeat)


if __name__ == "__main__":
    main()
