"""Abaqus input (.inp): nodes, elements of a user-chosen keyword, node / element sets and surfaces.

Abaqus numbers quad nodes like Gmsh (corners counter-clockwise, then the mid-side nodes 5 on 1-2,
6 on 2-3, 7 on 3-4, 8 on 4-1, then the centre), so cells are written unchanged. Face Sk of an
element is its edge from corner k to corner k+1 (k = 1..4), i.e. autoquad's local edge k-1.

Elements are written in one ``*ELEMENT`` block per region, ``ELSET=<region label>`` (``domain``
for a mesh without regions); element numbers stay autoquad's (cell + 1). Per boundary or interface
tag (its label made Abaqus-safe: letters, digits, underscores, starting with a letter):
    *NSET  <LABEL>              every node on the tag (higher-order nodes included)
    *ELSET <LABEL>_S1 .. _S4    the elements with a face on the tag, by face
    *SURFACE NAME=<LABEL>       TYPE=ELEMENT, built from those element sets
An interface's faces are those of its first region's elements (the region on the edges' left).
``** tag`` comment lines map labels back to tag and region names.
"""

from __future__ import annotations

import re

import numpy as np

from ..boundary import edge_chains
from ..errors import FormatError
from ._common import Tags, by_region, require_kind, row_format, rows, write_text

__all__ = ["write", "nodes_of_keyword", "DEFAULT_ELEMENT"]

DEFAULT_ELEMENT = {"quad4": "CPS4", "quad8": "CPS8"}
_KEYWORD = re.compile(r"^(CPS|CPEG|CPE|CGAX|CAX|DC2D|DCAX|AC2D|ACAX|M3D|DS|S|R3D)(\d+)([A-Z0-9]*)$")
PER_LINE = 16


def nodes_of_keyword(keyword: str) -> int:
    """Node count of a 2-D/shell quadrilateral Abaqus element keyword (CPS4R -> 4, CAX8 -> 8)."""
    match = _KEYWORD.match(keyword.upper())
    if not match:
        raise FormatError(
            f"Abaqus element keyword {keyword!r}: expected a plane, axisymmetric, membrane or shell "
            "quadrilateral keyword such as CPS4, CPE4R, CPS8, CPE8R, CAX8, M3D9R, S9R5"
        )
    return int(match.group(2))


def _labels(names) -> list[str]:
    """Abaqus-safe, case-insensitively unique labels for ``names``."""
    out, seen = [], set()
    for name in names:
        label = re.sub(r"[^A-Za-z0-9_]", "_", name)
        label = label if label[:1].isalpha() else "T_" + label
        base, i = label, 1
        while label.upper() in seen:
            label, i = f"{base}_{i}", i + 1
        seen.add(label.upper())
        out.append(label)
    return out


def _id_lines(ids: np.ndarray) -> str:
    """Ids 1-based, PER_LINE to a line, comma separated."""
    ids = np.asarray(ids) + 1
    full = len(ids) // PER_LINE * PER_LINE
    text = rows(row_format(["%d,"] * (PER_LINE - 1) + ["%d"]), ids[:full].reshape(-1, PER_LINE))
    rest = ids[full:]
    return text + (", ".join(map(str, rest.tolist())) + "\n" if len(rest) else "")


def write(mesh, path, element: str | None = None) -> None:
    """Write ``mesh`` to ``path`` as Abaqus .inp with element keyword ``element`` (e.g. "CPE8R")."""
    require_kind(mesh.kind, ".inp", " (Abaqus has no such quadrilateral)")
    keyword = (element or DEFAULT_ELEMENT.get(mesh.kind, "")).upper()
    if not keyword:
        raise FormatError(
            f"Abaqus: {mesh.kind} has no default element keyword; pass element=, e.g. M3D9R or S9R5"
        )
    n = nodes_of_keyword(keyword)
    if n != mesh.cells.shape[1]:
        raise FormatError(
            f"Abaqus element {keyword} has {n} nodes, but {mesh.kind} cells have {mesh.cells.shape[1]}; "
            f"choose a {mesh.cells.shape[1]}-node keyword"
        )
    tags = Tags(mesh)
    all_names = [*tags.names, *tags.region_names]
    labels = _labels(all_names)
    chains, cell, local = edge_chains(mesh)
    k = mesh.cells.shape[1]
    out = [
        "*HEADING",
        f"autoquad mesh: {mesh.kind}, {mesh.n_points} nodes, {mesh.n_cells} elements",
        *(f"** tag {label} = {name}" for label, name in zip(labels, all_names)),
        "*NODE",
        rows("%d, %.17g, %.17g\n", np.column_stack([np.arange(1, mesh.n_points + 1), mesh.points])).rstrip("\n"),
    ]
    order, present, starts = by_region(mesh.regions)
    elements = np.column_stack([order + 1, mesh.cells[order] + 1])
    for s, r in enumerate(present.tolist()):
        out += [
            f"*ELEMENT, TYPE={keyword}, ELSET={labels[len(tags.names) + r]}",
            rows(row_format(["%d,"] * k + ["%d"]), elements[starts[s] : starts[s + 1]]).rstrip("\n"),
        ]
    for t, label in enumerate(labels[: len(tags.names)]):
        on = tags.member[:, t]
        out += [f"*NSET, NSET={label}", _id_lines(np.unique(chains[on])).rstrip("\n")]
        faces = []
        for face in range(4):
            elems = np.unique(cell[on & (local == face)])
            if len(elems):
                faces.append(f"{label}_S{face + 1}, S{face + 1}")
                out += [f"*ELSET, ELSET={label}_S{face + 1}", _id_lines(elems).rstrip("\n")]
        out += [f"*SURFACE, TYPE=ELEMENT, NAME={label}", *faces]
    write_text(path, "\n".join(out) + "\n")
