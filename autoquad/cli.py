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
    p.add_argument("--report", type=Path, help="quality report file (.json, .md or .html)")
    p.add_argument("--plot", type=Path, help="picture of the mesh (.png, .svg or .pdf)")
    _add_thresholds(p)


def _run_mesh(args, out) -> int:
    mesh = autoquad.mesh(
        args.input, kind=args.kind, divisions=args.divisions, min_angle=args.min_angle, max_area=args.max_area
    )
    _write(mesh, args.output)
    print(f"{args.output}: {mesh.n_cells} {mesh.kind} elements, {mesh.n_points} nodes", file=out)
    if args.plot:
        from .plot import plot

        plot(mesh, args.plot)
        print(f"{args.plot}: picture", file=out)
    if args.report or args.fail_below is not None or args.threshold:
        return _report(mesh, args, args.report, None, out)
    return 0


def _add_thresholds(p: argparse.ArgumentParser) -> None:
    p.add_argument("--fail-below", type=float, metavar="SJ", help="fail (exit 1) if any scaled Jacobian is below SJ")
    p.add_argument(
        "--threshold", action="append", default=[], metavar="CHECK",
        help="extra check, e.g. 'max_angle<=150' or 'min_angle>=20' (repeatable); exit 1 if it fails",
    )


def _load_mesh_or_input(source: str):
    """A Mesh from an .npz / mesh .json written by `autoquad mesh -o`, else mesh the polygon input."""
    path = Path(source)
    if path.suffix == ".npz" and path.is_file():
        try:
            with np.load(path) as data:
                extra = {"coarse_cells": data["coarse_cells"]} if "coarse_cells" in data else {}
                return autoquad.Mesh(data["points"], data["cells"], kind=str(data["kind"]), **extra)
        except (KeyError, OSError, ValueError) as exc:
            if isinstance(exc, autoquad.AutoquadError):
                raise
            raise autoquad.errors.FormatError(f"{path}: expected an autoquad .npz mesh (points, cells, kind): {exc}") from None
    if path.suffix == ".json" and path.is_file():
        data = json.loads(path.read_text())
        if isinstance(data, dict) and {"points", "cells"} <= data.keys():
            return autoquad.Mesh(data["points"], data["cells"], kind=data.get("kind"))
    return autoquad.mesh(source)


def _report(mesh, args, path, fmt, out) -> int:
    from .report import format_of, render, summarize
    from .quality import quality

    checks = list(args.threshold)
    if args.fail_below is not None:
        checks.append(f"scaled_jacobian>={args.fail_below!r}")
    q = quality(mesh)
    summary = summarize(mesh, thresholds=checks, quality=q, source=str(getattr(args, "input", "")) or None)
    text = render(summary, fmt or (format_of(path) if path else "md"), mesh=mesh, quality=q)
    if path:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
    else:
        out.write(text)
    verdict = "PASS" if summary["passed"] else "FAIL"
    failed = [c["name"] for c in summary["checks"] if not c["passed"]]
    if path:
        print(f"{path}: quality report, {verdict}" + (f" ({'; '.join(failed)})" if failed else ""), file=out)
    elif failed:
        print(f"autoquad: quality checks failed: {'; '.join(failed)}", file=sys.stderr)
    return 0 if summary["passed"] else 1


def _add_report(p: argparse.ArgumentParser) -> None:
    p.add_argument("input", help="an .npz mesh from `autoquad mesh -o`, or a polygon input (meshed with defaults)")
    p.add_argument("--format", choices=["json", "md", "html"], help="default: from -o's suffix, else md")
    p.add_argument("-o", "--output", type=Path, help="report file (default: standard output)")
    _add_thresholds(p)


def _run_report(args, out) -> int:
    return _report(_load_mesh_or_input(args.input), args, args.output, args.format, out)


COMMANDS = {
    "mesh": (_add_mesh, _run_mesh, "mesh a polygon"),
    "report": (_add_report, _run_report, "quality report of a mesh or polygon; exit 1 if a check fails"),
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
