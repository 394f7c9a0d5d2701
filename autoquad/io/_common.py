"""Helpers shared by the format modules: capabilities, refusals, atomic writes, tag and region ids, text rows."""

from __future__ import annotations

import contextlib
import itertools
import os
from pathlib import Path

import numpy as np

from ..boundary import tag_table
from ..elements import KINDS
from ..errors import FormatError

ALL_KINDS = frozenset(KINDS)

#: suffix -> (format name, kinds it can hold)
HOLDS: dict[str, tuple[str, frozenset]] = {
    ".msh": ("Gmsh MSH", frozenset({"quad4", "quad8", "quad9", "quad12", "quad16", "quad25"})),
    ".vtu": ("VTK XML", frozenset({"quad4", "quad8", "quad9", "quad16", "quad25"})),
    ".xdmf": ("XDMF", frozenset({"quad4", "quad8", "quad9", "quad16"})),
    ".inp": ("Abaqus", frozenset({"quad4", "quad8", "quad9"})),
    ".npz": ("autoquad npz", ALL_KINDS),
    ".json": ("autoquad json", ALL_KINDS),
}

#: Gmsh line element type of order p (line2, line3, line4, line5)
GMSH_LINE = {1: 1, 2: 8, 3: 26, 4: 27}
#: Gmsh quadrilateral element type of each kind
GMSH_QUAD = {"quad4": 3, "quad8": 16, "quad9": 10, "quad12": 39, "quad16": 36, "quad25": 37}

#: VTK node order from Gmsh order: vtk_cells = gmsh_cells[:, VTK_PERM[kind]] (elements.md)
VTK_PERM = {
    "quad4": np.arange(4),
    "quad8": np.arange(8),
    "quad9": np.arange(9),
    "quad16": np.array([0, 1, 2, 3, 4, 5, 6, 7, 9, 8, 11, 10, 12, 13, 15, 14]),
    "quad25": np.array(
        [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 12, 11, 10, 15, 14, 13, 16, 20, 17, 23, 24, 21, 19, 22, 18]
    ),
}


def formats_holding(kind: str) -> list[str]:
    """Suffixes of the formats that can hold ``kind``."""
    return [suffix for suffix, (_, kinds) in HOLDS.items() if kind in kinds]


def require_kind(kind: str, suffix: str, why: str = "") -> None:
    """Raise FormatError if the format of ``suffix`` cannot hold ``kind``."""
    name, kinds = HOLDS[suffix]
    if kind not in kinds:
        raise FormatError(
            f"{name} ({suffix}) cannot hold {kind}{why}: it holds {', '.join(sorted(kinds))}; "
            f"write {kind} to one of {', '.join(formats_holding(kind))}"
        )


_TEMPORARIES = itertools.count()


def _create(path: Path) -> tuple[int, Path]:
    """A new empty file ``.<name>.<pid>-<k>.tmp`` beside ``path``, open for writing, made as a plain
    ``open(path, "w")`` would make it (0666 minus the umask, applied by the system); (fd, path)."""
    while True:
        tmp = path.with_name(f".{path.name}.{os.getpid()}-{next(_TEMPORARIES)}.tmp")
        try:
            return os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666), tmp
        except FileExistsError:  # left by a killed process that had this process id
            continue


@contextlib.contextmanager
def atomic_path(path):
    """Yield a temporary path in the directory of ``path``; on success rename it to ``path``.

    The file gets the permissions a plain ``open(path, "w")`` would give (0666 minus the umask).
    """
    path = Path(path)
    fd, tmp = _create(path)
    os.close(fd)
    try:
        yield tmp
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_bytes(path, data) -> None:
    """Write ``data`` (bytes-like) to ``path`` atomically: one temporary file created, written and
    renamed (three system calls fewer than :func:`atomic_path` and a writer of its own)."""
    path = Path(path)
    fd, tmp = _create(path)
    try:
        with open(fd, "wb") as f:
            f.write(data)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_text(path, text: str) -> None:
    """Write ``text`` to ``path`` atomically."""
    write_bytes(path, text.encode("utf-8"))


def rows(fmt: str, array) -> str:
    """Text of ``array`` (n, k) with one line ``fmt`` (k fields, ending in newline) per row."""
    array = np.asarray(array)
    if array.size == 0:
        return ""
    return (fmt * len(array)) % tuple(array.ravel().tolist())


def row_format(fields: list[str]) -> str:
    return " ".join(fields) + "\n"


class Tags:
    """Integer ids of the edge tags (1..T) and of the regions (T+1..T+R) for the writers.

    names         (T,) tag names (rings, edge names, interfaces), id of names[i] is i + 1
    finest        (B+I,) id of each tagged edge's most specific tag (edge name, else ring or interface)
    member        (B+I, T) bool: tagged edge b carries tag id t + 1
    region_names  (R,) region names, id of region r is T + 1 + r
    cell_ids      (M,) int32: region id of every cell
    """

    def __init__(self, mesh):
        table = tag_table(mesh)
        for name in [*table.names, *mesh.region_names]:
            if not name or any(c in name for c in '"\n\r'):
                raise FormatError(f"tag name {name!r}: expected a non-empty name without quotes or newlines")
        clash = sorted(set(mesh.region_names) & set(table.names))
        if clash:
            raise FormatError(
                f"region names {clash} are also boundary tags; expected distinct names "
                "(rename with mesh.replace(region_names=...) or ring_names=...)"
            )
        self.names = table.names
        self.finest = table.finest + 1
        self.member = table.member()
        self.region_names = tuple(mesh.region_names)
        self.region_ids = len(table.names) + 1 + np.arange(len(self.region_names))
        self.cell_ids = self.region_ids[mesh.regions].astype(np.int32)

    def point_tags(self, n_points: int, chains: np.ndarray) -> np.ndarray:
        """(N,) int32: smallest finest-tag id of the tagged edges through each node, 0 elsewhere."""
        out = np.full(n_points, np.iinfo(np.int32).max, dtype=np.int32)
        np.minimum.at(out, chains.ravel(), np.repeat(self.finest, chains.shape[1]).astype(np.int32))
        out[out == np.iinfo(np.int32).max] = 0
        return out

    def as_dict(self) -> dict[str, int]:
        """{name: id} of every tag and region."""
        return {**{n: i + 1 for i, n in enumerate(self.names)},
                **{n: int(i) for n, i in zip(self.region_names, self.region_ids)}}


def by_region(regions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Cells grouped by region: order (M,) (stable), the regions present (S,) and group starts (S+1,)."""
    order = np.argsort(regions, kind="stable")
    present, starts = np.unique(regions[order], return_index=True)
    return order, present, np.append(starts, len(order))


def interior_edges(cells: np.ndarray, edges: np.ndarray, n_points: int) -> np.ndarray:
    """(E,) bool: corner edges ``edges`` (E, 2) used by two of the quads ``cells`` (M, >=4)."""
    from ..mesh import directed_slots

    corners = np.asarray(cells)[:, :4]
    return directed_slots(corners, edges, n_points)[1] & directed_slots(corners, edges[:, ::-1], n_points)[1]


def cell_tags(mesh) -> dict[str, np.ndarray]:
    """Per-element integer tags the in-memory conversions carry as cell data: {name: (M,) int64}.

    ``region`` (index into ``mesh.region_names``) and ``coarse_cell`` (the coarse quad each
    element was made from); a per-element tag added here reaches meshio and PyVista alike.
    """
    return {"region": np.asarray(mesh.regions, dtype=np.int64), "coarse_cell": np.asarray(mesh.coarse_cells, dtype=np.int64)}
