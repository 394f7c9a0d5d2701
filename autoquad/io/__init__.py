"""Writing and reading meshes; the file suffix chooses the format.

    suffix   format                                   kinds
    .msh     Gmsh MSH 4.1 (version="2.2" for 2.2)     quad4 8 9 12 16 25
    .vtu     VTK XML unstructured grid                quad4 8 9 16 25
    .xdmf    XDMF 3 + HDF5 (dolfinx layout)           quad4 8 9 16
    .inp     Abaqus input (element="CPE8R", ...)      quad4 8 9
    .npz     autoquad numpy archive                   all, quad12 and quad17 included
    .json    autoquad JSON                            all

``write(mesh, path, **options)`` passes the options to the format's writer; every write goes to a
temporary file in the target directory and is renamed into place. ``read(path)`` reads .msh, .vtu,
.xdmf, .npz and .json back into a Mesh.

In memory, without a file: ``Mesh.to_meshio()``, ``Mesh.to_skfem()`` and ``Mesh.to_pyvista()``
(modules ``to_meshio``, ``to_skfem``, ``to_pyvista``; each imports its package on first use).
"""

from __future__ import annotations

import importlib
from pathlib import Path

from ..errors import FormatError
from ._common import HOLDS, formats_holding

__all__ = ["write", "read", "formats_holding", "WRITERS", "READERS", "convert"]


# suffix -> (module of autoquad.io, function); a format's module loads when it is first used
_WRITER_OF = {".msh": ("gmsh", "write"), ".vtu": ("vtu", "write"), ".xdmf": ("xdmf", "write"),
              ".inp": ("abaqus", "write"), ".npz": ("native", "write_npz"), ".json": ("native", "write_json")}
_READER_OF = {".msh": ("gmsh", "read"), ".vtu": ("vtu", "read"), ".xdmf": ("xdmf", "read"),
              ".npz": ("native", "read_npz"), ".json": ("native", "read_json")}


def _function(table: dict, suffix: str):
    module, name = table[suffix]
    return getattr(importlib.import_module(f".{module}", __name__), name)


WRITERS = tuple(HOLDS)
READERS = (".msh", ".vtu", ".xdmf", ".npz", ".json")


def _suffix(path, known, verb: str) -> str:
    suffix = Path(path).suffix.lower()
    if suffix not in known:
        raise FormatError(f"cannot {verb} {str(path)!r}: expected a suffix among {', '.join(known)}, got {suffix or 'none'!r}")
    return suffix


def write(mesh, path, **options) -> Path:
    """Write ``mesh`` to ``path`` in the format of its suffix; returns the path."""
    _function(_WRITER_OF, _suffix(path, WRITERS, "write"))(mesh, path, **options)
    return Path(path)


def read(path):
    """The Mesh stored in ``path`` (format from the suffix)."""
    suffix = _suffix(path, READERS, "read")
    if not Path(path).exists():
        raise FormatError(f"cannot read {str(path)!r}: no such file")
    return _function(_READER_OF, suffix)(path)


def convert(source, target, **options) -> Path:
    """Read ``source`` and write it to ``target`` (formats from the suffixes)."""
    return write(read(source), target, **options)
