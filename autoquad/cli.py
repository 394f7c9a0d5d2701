"""Command line: ``autoquad mesh INPUT -o OUT.npz --kind quad9 --divisions 4``.

Subcommands register themselves in ``COMMANDS`` (name -> (add_arguments, run)); ``main(argv)``
returns the exit code: 0 on success, 1 when a check or threshold fails, 2 on bad input, 130 when
``batch`` is interrupted (Ctrl-C).
"""

from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path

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


def _write(mesh, path: Path, args=None) -> None:
    """Write ``mesh`` in the format of ``path``'s suffix (autoquad.io), with the output options."""
    import autoquad.io

    options = {}
    if getattr(args, "element", None) and path.suffix == ".inp":
        options["element"] = args.element
    if getattr(args, "msh_version", None) and path.suffix == ".msh":
        options["version"] = args.msh_version
    path.parent.mkdir(parents=True, exist_ok=True)
    autoquad.io.write(mesh, path, **options)


def _add_output_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--element", help="Abaqus element keyword for .inp output, e.g. CPS4, CPE8R, CAX8")
    p.add_argument("--msh-version", choices=["4.1", "2.2"], help="Gmsh MSH version for .msh output")


def _add_meshing_options(p: argparse.ArgumentParser) -> None:
    """The options of autoquad.mesh, shared by ``mesh`` and ``batch``."""
    p.add_argument("--kind", default="quad4", choices=list(autoquad.KINDS), help="element kind")
    how = p.add_mutually_exclusive_group()
    how.add_argument("--divisions", type=_divisions, default=None, help="N or M,N divisions per coarse quad (default 1)")
    how.add_argument("--size", type=float, default=None, help="target element edge length (instead of --divisions)")
    p.add_argument(
        "--front", default="pair", choices=["pair", "split"],
        help="coarse decomposition: pair (default; triangles matched into near-square quads) or split "
        "(the paper's: every triangle into three quads)",
    )
    p.add_argument("--min-angle", type=float, default=30.0, help="minimum triangle angle, degrees")
    p.add_argument("--max-area", type=float, default=None, help="maximum triangle area of the front")
    _add_input_options(p)


def _add_input_options(p: argparse.ArgumentParser) -> None:
    """How the input is read and prepared: its CRS, the CRS to project to, the drawing layer;
    near-duplicates merged, repair and simplification (autoquad.prepare)."""
    from .prepare import TOLERANCE

    p.add_argument("--crs", default=None, help="CRS of the input coordinates, e.g. EPSG:4326 (default: the input's own)")
    p.add_argument("--to-crs", default=None, metavar="CRS",
                   help="project the polygon to this CRS first, e.g. EPSG:32632 or utm (needs pyproj)")
    p.add_argument("--layer", default=None, help="the layer of a DXF drawing to mesh")
    p.add_argument("--tolerance", type=float, default=TOLERANCE, metavar="REL",
                   help=f"merge vertices closer than REL x the part's extent (default {TOLERANCE:g}; 0: none)")
    p.add_argument("--repair", action="store_true", help="repair invalid input with shapely.make_valid")
    p.add_argument("--simplify", type=float, default=None, metavar="TOL",
                   help="simplify the outline to TOL, in the input's units (topology preserved)")


def _prepare_options(args) -> dict:
    return {name: getattr(args, name) for name in ("tolerance", "repair", "simplify")}


def _meshing_options(args) -> dict:
    names = ("kind", "divisions", "size", "front", "min_angle", "max_area", "crs", "to_crs")
    return {**{name: getattr(args, name) for name in names}, **_prepare_options(args)}


def _add_mesh(p: argparse.ArgumentParser) -> None:
    p.add_argument("input", help="polygon: .geojson / .json / .wkt / .dxf / .svg file, or WKT / GeoJSON text")
    p.add_argument(
        "-o", "--output", type=Path, required=True,
        help="mesh file; the suffix chooses the format: .msh .vtu .xdmf .inp .npz .json",
    )
    _add_meshing_options(p)
    p.add_argument(
        "--max-elements", type=int, default=None, metavar="N",
        help="refuse a mesh of more elements (default: what fits in a quarter of this machine's memory)",
    )
    p.add_argument(
        "--regions", action="store_true",
        help="mesh every feature of INPUT (a FeatureCollection, vector layer, .poly file, ...) as a region of one "
        "conforming mesh: shared borders meshed once, interfaces tagged 'a|b'",
    )
    p.add_argument("--snap", type=float, default=None, metavar="TOL",
                   help="with --regions: join borders that nearly match, within TOL (input units)")
    _add_output_options(p)
    p.add_argument("--report", type=Path, help="quality report file (.json, .md or .html)")
    p.add_argument("--plot", type=Path, help="picture of the mesh (.png, .svg or .pdf)")
    p.add_argument("--plot-color-by", metavar="METRIC", help="colour the picture by a metric, e.g. scaled_jacobian")
    p.add_argument("--plot-explode", type=float, default=0.0, metavar="F",
                   help="push the coarse quads apart by F (e.g. 0.2), as in the paper's Figs. 4-5")
    _add_thresholds(p)


def _run_mesh(args, out) -> int:
    mesh = autoquad.mesh(
        args.input, **_meshing_options(args), layer=args.layer, max_elements=args.max_elements, regions=args.regions,
        snap=args.snap,
    )
    _write(mesh, args.output, args)
    regions = f", {len(mesh.region_names)} regions, {len(mesh.interface_names)} interfaces" if args.regions else ""
    print(f"{args.output}: {mesh.n_cells} {mesh.kind} elements, {mesh.n_points} nodes{regions}", file=out)
    if args.plot:
        autoquad.plot(mesh, args.plot, color_by=args.plot_color_by, explode=args.plot_explode)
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


def _load_mesh_or_input(source: str, **reading):
    """A Mesh from a mesh file (autoquad.io formats; also a bare .npz of points, cells, kind),
    else the polygon input meshed with the defaults (``reading``: crs, to_crs, layer and the
    input options tolerance, repair, simplify)."""
    import json

    import numpy as np

    import autoquad.io

    path = Path(source)
    suffix = path.suffix.lower()
    if path.is_file() and suffix == ".npz":
        try:
            with np.load(path, allow_pickle=False) as data:
                if "format" not in data.files:
                    return autoquad.Mesh(data["points"], data["cells"], kind=str(data["kind"]))
        except (KeyError, OSError, ValueError) as exc:
            if isinstance(exc, autoquad.AutoquadError):
                raise
            raise autoquad.errors.FormatError(f"{path}: expected an autoquad .npz mesh (points, cells, kind): {exc}") from None
    if path.is_file() and suffix == ".json":
        data = json.loads(path.read_text())
        if not (isinstance(data, dict) and "cells" in data):
            return autoquad.mesh(source, **reading)
    if path.is_file() and suffix in autoquad.io.READERS:
        return autoquad.io.read(path)
    return autoquad.mesh(source, **reading)


def _report(mesh, args, path, fmt, out) -> int:
    from .report import format_of, render, summarize

    checks = list(args.threshold)
    if args.fail_below is not None:
        checks.append(f"scaled_jacobian>={args.fail_below!r}")
    q = autoquad.quality(mesh)
    summary = summarize(mesh, thresholds=checks, quality=q, source=str(getattr(args, "input", "")) or None)
    text = render(summary, fmt or (format_of(path) if path else "md"), mesh=mesh, quality=q)
    if path:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
    else:
        out.write(text)
    failed = [c["name"] for c in summary["checks"] if not c["passed"]]
    if path:
        verdict = "FAIL (" + "; ".join(failed) + ")" if failed else "PASS"
        print(f"{path}: quality report, {verdict}", file=out)
    elif failed:
        print(f"autoquad: quality checks failed: {'; '.join(failed)}", file=sys.stderr)
    return 0 if summary["passed"] else 1


def _add_report(p: argparse.ArgumentParser) -> None:
    p.add_argument("input", help="a mesh file (.npz .json .msh .vtu .xdmf) or a polygon input (meshed with defaults)")
    p.add_argument("--format", choices=["json", "md", "html"], help="default: from -o's suffix, else md")
    p.add_argument("-o", "--output", type=Path, help="report file (default: standard output)")
    _add_thresholds(p)
    _add_input_options(p)


def _run_report(args, out) -> int:
    mesh = _load_mesh_or_input(args.input, crs=args.crs, to_crs=args.to_crs, layer=args.layer, **_prepare_options(args))
    return _report(mesh, args, args.output, args.format, out)


def _add_convert(p: argparse.ArgumentParser) -> None:
    p.add_argument("input", type=Path, help="mesh file: .msh .vtu .xdmf .npz .json")
    p.add_argument("output", type=Path, help="mesh file: .msh .vtu .xdmf .inp .npz .json")
    _add_output_options(p)


def _run_convert(args, out) -> int:
    import autoquad.io

    mesh = autoquad.io.read(args.input)
    _write(mesh, args.output, args)
    print(f"{args.output}: {mesh.n_cells} {mesh.kind} elements, {mesh.n_points} nodes", file=out)
    return 0


def _add_batch(p: argparse.ArgumentParser) -> None:
    from .batch import DEFAULT_MAX_ELEMENTS, FORMATS

    p.add_argument("inputs", nargs="+", metavar="INPUT", help="GeoJSON file, folder of .geojson/.wkt files, vector file")
    p.add_argument("--out", type=Path, required=True, help="output folder (one mesh per feature, summary.json/.csv)")
    p.add_argument("--format", default="npz", choices=FORMATS, help="mesh file format")
    _add_meshing_options(p)
    p.add_argument("--jobs", type=int, default=1, help="processes meshing at once (1: this one; 2 or more: workers)")
    p.add_argument("--force", action="store_true", help="redo features whose outputs are complete")
    p.add_argument("--properties", action="store_true", help="take kind/divisions/size/min_angle/max_area from feature properties")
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
    import json

    from .batch import BatchInterrupted, run_batch

    show = not (args.quiet or args.json) and sys.stderr.isatty()
    try:
        summary = run_batch(
            args.inputs, args.out, format=args.format, force=args.force, jobs=args.jobs,
            properties=args.properties, max_elements=args.max_elements, dask=args.dask,
            progress=_progress_bar(sys.stderr) if show else None, layer=args.layer,
            **_meshing_options(args),
        )
    except BatchInterrupted as stop:
        if show:
            sys.stderr.write("\n")  # below the progress bar
        print(f"autoquad: {stop}; run the same command to resume", file=sys.stderr)
        return 130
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
    "convert": (_add_convert, _run_convert, "convert a mesh file to another format"),
    "report": (_add_report, _run_report, "quality report of a mesh or polygon; exit 1 if a check fails"),
    "batch": (_add_batch, _run_batch, "mesh every feature of GeoJSON / WKT / vector files into a folder"),
}


def _parser(command: str | None = None) -> argparse.ArgumentParser:
    """The parser; with ``command``, only that subcommand's options are built (and imported)."""
    parser = argparse.ArgumentParser(prog="autoquad", description=autoquad.__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"autoquad {autoquad.__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    for name, (add, _, help_) in COMMANDS.items():
        p = sub.add_parser(name, help=help_)
        if command in (None, name):
            add(p)
    return parser


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """Warnings as ``autoquad: RepairWarning: ...`` on standard error (no source lines)."""
    print(f"autoquad: {category.__name__}: {message}", file=sys.stderr)


def main(argv=None) -> int:
    """Run the command line with ``argv`` (default ``sys.argv[1:]``); returns the exit code."""
    argv = sys.argv[1:] if argv is None else list(argv)
    command = next((a for a in argv if not a.startswith("-")), None)
    args = _parser(command if command in COMMANDS else None).parse_args(argv)
    try:
        with warnings.catch_warnings():
            warnings.showwarning = _show_warning
            return COMMANDS[args.command][1](args, sys.stdout)
    except autoquad.errors.MeshError as exc:
        print(f"autoquad: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 1
    except autoquad.AutoquadError as exc:
        print(f"autoquad: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
