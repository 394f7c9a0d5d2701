"""Command line: ``autoquad mesh INPUT -o OUT.npz --kind quad9 --divisions 4``.

Subcommands register themselves in ``COMMANDS`` (name -> (add_arguments, run)); ``main(argv)``
returns the exit code: 0 on success, 1 when a check or threshold fails, 2 on bad input.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

import autoquad

__all__ = ["main"]


def _divisions(text: str):
    parts = text.replace("x", ",").split(",")
    try:
        values = [int(p) for p in parts]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected N or M,N (e.g. 4 or 4,2), got {text!r}") from None
    if len(values) == 1:
        return values[0]
    if len(values) == 2:
        return tuple(values)
    raise argparse.ArgumentTypeError(f"expected N or M,N, got {text!r}")


def _write(mesh, path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.suffix == ".npz":
        np.savez(path, points=mesh.points, cells=mesh.cells, kind=np.array(mesh.kind))
    elif path.suffix == ".json":
        path.write_text(json.dumps({"kind": mesh.kind, "points": mesh.points.tolist(), "cells": mesh.cells.tolist()}))
    else:
        raise autoquad.errors.FormatError(f"output: expected a .npz or .json path, got {path.name!r}")


def _add_mesh(p: argparse.ArgumentParser) -> None:
    p.add_argument("input", help="polygon: .geojson / .json / .wkt file, or WKT / GeoJSON text")
    p.add_argument("-o", "--output", type=Path, required=True, help="mesh file (.npz or .json)")
    p.add_argument("--kind", default="quad4", choices=list(autoquad.KINDS), help="element kind")
    p.add_argument("--divisions", type=_divisions, default=1, help="N or M,N divisions per coarse quad")
    p.add_argument("--min-angle", type=float, default=30.0, help="minimum triangle angle, degrees")
    p.add_argument("--max-area", type=float, default=None, help="maximum triangle area of the front")


def _run_mesh(args, out) -> int:
    mesh = autoquad.mesh(
        args.input, kind=args.kind, divisions=args.divisions, min_angle=args.min_angle, max_area=args.max_area
    )
    _write(mesh, args.output)
    print(f"{args.output}: {mesh.n_cells} {mesh.kind} elements, {mesh.n_points} nodes", file=out)
    return 0


def _add_batch(p: argparse.ArgumentParser) -> None:
    from .batch import DEFAULT_MAX_ELEMENTS, FORMATS

    p.add_argument("inputs", nargs="+", metavar="INPUT", help="GeoJSON file, folder of .geojson/.wkt files, vector file")
    p.add_argument("--out", type=Path, required=True, help="output folder (one mesh per feature, summary.json/.csv)")
    p.add_argument("--format", default="npz", choices=FORMATS, help="mesh file format")
    p.add_argument("--kind", default="quad4", choices=list(autoquad.KINDS), help="element kind")
    p.add_argument("--divisions", type=_divisions, default=1, help="N or M,N divisions per coarse quad")
    p.add_argument("--min-angle", type=float, default=30.0, help="minimum triangle angle, degrees")
    p.add_argument("--max-area", type=float, default=None, help="maximum triangle area of the front")
    p.add_argument("--jobs", type=int, default=1, help="worker processes (0: in this process)")
    p.add_argument("--force", action="store_true", help="redo features whose outputs are complete")
    p.add_argument("--properties", action="store_true", help="take kind/divisions/min_angle/max_area from feature properties")
    p.add_argument("--max-elements", type=int, default=DEFAULT_MAX_ELEMENTS, help="refuse features estimated above this")
    p.add_argument("--dask", metavar="ADDRESS", default=None, help="run on the Dask scheduler at ADDRESS")
    quiet = p.add_mutually_exclusive_group()
    quiet.add_argument("--quiet", action="store_true", help="print nothing but errors")
    quiet.add_argument("--json", action="store_true", help="print the summary as JSON")


def _progress_bar(stream):
    """A progress(done, total, result) callback drawing one line on ``stream``."""

    def draw(done: int, total: int, result) -> None:
        width = 30
        filled = width * done // max(total, 1)
        stream.write(f"\r[{'#' * filled}{'.' * (width - filled)}] {done}/{total} {result.status:<7}")
        if done == total:
            stream.write("\n")
        stream.flush()

    return draw


def _run_batch(args, out) -> int:
    from .batch import run_batch

    show = not (args.quiet or args.json) and sys.stderr.isatty()
    summary = run_batch(
        args.inputs, args.out, format=args.format, force=args.force, jobs=args.jobs,
        properties=args.properties, max_elements=args.max_elements, dask=args.dask,
        progress=_progress_bar(sys.stderr) if show else None,
        kind=args.kind, divisions=args.divisions, min_angle=args.min_angle, max_area=args.max_area,
    )
    if args.json:
        json.dump(summary.as_dict(), out, default=str)
        out.write("\n")
    elif not args.quiet:
        counts = summary.counts()
        print(
            f"{len(summary.results)} features: {counts['ok']} ok, {counts['skipped']} skipped, "
            f"{counts['failed']} failed -> {args.out / 'summary.csv'}",
            file=out,
        )
    return summary.exit_code


COMMANDS = {
    "mesh": (_add_mesh, _run_mesh, "mesh a polygon"),
    "batch": (_add_batch, _run_batch, "mesh every feature of GeoJSON / WKT / vector files into a folder"),
}


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="autoquad", description=autoquad.__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"autoquad {autoquad.__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    for name, (add, _, help_) in COMMANDS.items():
        add(sub.add_parser(name, help=help_))
    return parser


def main(argv=None) -> int:
    """Run the command line with ``argv`` (default ``sys.argv[1:]``); returns the exit code."""
    parser = _parser()
    args = parser.parse_args(argv)
    try:
        return COMMANDS[args.command][1](args, sys.stdout)
    except autoquad.errors.MeshError as exc:
        print(f"autoquad: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 1
    except autoquad.AutoquadError as exc:
        print(f"autoquad: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
