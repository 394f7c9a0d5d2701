"""Command line: ``autoquad mesh INPUT -o OUT.npz --kind quad9 --divisions 4``.

Subcommands register themselves in ``COMMANDS`` (name -> (add_arguments, run)); ``main(argv)``
returns the exit code: 0 on success, 1 when a check or threshold fails, 2 on bad input.
"""

from __future__ import annotations

import argparse
import sys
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


def _add_mesh(p: argparse.ArgumentParser) -> None:
    p.add_argument("input", help="polygon: .geojson / .json / .wkt file, or WKT / GeoJSON text")
    p.add_argument(
        "-o", "--output", type=Path, required=True,
        help="mesh file; the suffix chooses the format: .msh .vtu .xdmf .inp .npz .json",
    )
    p.add_argument("--kind", default="quad4", choices=list(autoquad.KINDS), help="element kind")
    p.add_argument("--divisions", type=_divisions, default=1, help="N or M,N divisions per coarse quad")
    p.add_argument("--min-angle", type=float, default=30.0, help="minimum triangle angle, degrees")
    p.add_argument("--max-area", type=float, default=None, help="maximum triangle area of the front")
    _add_output_options(p)


def _run_mesh(args, out) -> int:
    mesh = autoquad.mesh(
        args.input, kind=args.kind, divisions=args.divisions, min_angle=args.min_angle, max_area=args.max_area
    )
    _write(mesh, args.output, args)
    print(f"{args.output}: {mesh.n_cells} {mesh.kind} elements, {mesh.n_points} nodes", file=out)
    return 0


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


COMMANDS = {
    "mesh": (_add_mesh, _run_mesh, "mesh a polygon"),
    "convert": (_add_convert, _run_convert, "convert a mesh file to another format"),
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
