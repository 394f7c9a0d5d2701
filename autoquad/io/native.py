"""autoquad's own formats, holding every kind (quad12 and quad17 too) and every boundary array.

``.npz`` (numpy, no pickles: ``np.load(path)`` works without allow_pickle):
    points (N, 2) float64, cells (M, k) int64, kind () str, boundary_edges (B, 2),
    boundary_ring (B,), boundary_segment (B,), coarse_cells (M,), ring_names (R,) str,
    edge_names () str (JSON: per ring a list of names or null), domain () str (WKT, "" if none),
    regions (M,), region_names (G,) str, interface_edges (I, 2), interface_regions (I, 2),
    interface_segment (I,), crs () str (as Mesh.crs keeps it, "" if unknown), format () str
    "autoquad-mesh", version () int.
``.json``: one object with the same keys; arrays as nested lists. Files written before regions
existed read as one region "domain", files without ``crs`` with an unknown CRS.
"""

from __future__ import annotations

import json
import struct
import zipfile
import zlib

import numpy as np

from ..errors import FormatError
from ..mesh import Mesh
from ._common import atomic_path, write_bytes, write_text

__all__ = ["write_npz", "read_npz", "write_json", "read_json"]

FORMAT, VERSION = "autoquad-mesh", 1
ARRAYS = ("points", "cells", "boundary_edges", "boundary_ring", "boundary_segment", "coarse_cells")
REGION_ARRAYS = ("regions", "interface_edges", "interface_regions", "interface_segment")
COMPRESS_FROM = 1 << 20
"""Bytes above which .npz archives are deflated: zlib level 1 writes a million quad4 in a fifth of the
time of numpy's savez_compressed (level 6) for 4 % more bytes, and below a megabyte zlib's set-up
for every array costs more time than the bytes it saves are worth (0.5 ms stored against 2.6 ms)."""


def _record(mesh) -> dict:
    import shapely

    domain = getattr(mesh.domain, "polygon", mesh.domain)  # a Domain or a shapely geometry
    return {
        "format": FORMAT,
        "version": VERSION,
        "kind": mesh.kind,
        **{name: getattr(mesh, name) for name in (*ARRAYS, *REGION_ARRAYS)},
        "ring_names": list(mesh.ring_names),
        "region_names": list(mesh.region_names),
        "edge_names": [None if e is None else list(e) for e in mesh.edge_names],
        "domain": "" if domain is None else shapely.to_wkt(domain, rounding_precision=-1),
        "crs": mesh.crs or "",
    }


def _mesh(record: dict, path) -> Mesh:
    import shapely

    if record.get("format") != FORMAT:
        raise FormatError(f"{path}: expected an autoquad mesh (format {FORMAT!r}), got {record.get('format')!r}")
    missing = [k for k in ("kind", *ARRAYS, "ring_names", "edge_names") if k not in record]
    if missing:
        raise FormatError(f"{path}: missing entries {', '.join(missing)}")
    return Mesh(
        points=np.asarray(record["points"], dtype=np.float64).reshape(-1, 2),
        cells=np.asarray(record["cells"], dtype=np.int64).reshape(len(record["coarse_cells"]), -1),
        kind=str(record["kind"]),
        boundary_edges=np.asarray(record["boundary_edges"], dtype=np.int64).reshape(-1, 2),
        boundary_ring=np.asarray(record["boundary_ring"], dtype=np.int64),
        boundary_segment=np.asarray(record["boundary_segment"], dtype=np.int64),
        ring_names=tuple(record["ring_names"]),
        edge_names=tuple(None if e is None else tuple(e) for e in record["edge_names"]),
        coarse_cells=np.asarray(record["coarse_cells"], dtype=np.int64),
        domain=shapely.from_wkt(record["domain"]) if record.get("domain") else None,
        **_region_fields(record),
        crs=str(record.get("crs") or "") or None,
    )


def _region_fields(record: dict) -> dict:
    """Mesh keyword arguments for the region arrays present in ``record`` (none in older files)."""
    if "regions" not in record:
        return {}
    fields = dict(regions=np.asarray(record["regions"], dtype=np.int64),
                  region_names=tuple(str(n) for n in record.get("region_names", ())))
    if "interface_edges" in record:
        fields.update(
            interface_edges=np.asarray(record["interface_edges"], dtype=np.int64).reshape(-1, 2),
            interface_regions=np.asarray(record["interface_regions"], dtype=np.int64).reshape(-1, 2),
            interface_segment=np.asarray(record["interface_segment"], dtype=np.int64),
        )
    return fields


def write_npz(mesh, path) -> None:
    """Write ``mesh`` to ``path`` as a numpy .npz archive (see the module docstring): stored when
    its arrays hold at most COMPRESS_FROM bytes (made in memory by :func:`_stored`, written at
    once), else deflated with zlib level 1."""
    arrays = _arrays(mesh)
    if sum(a.nbytes for a in arrays.values()) <= COMPRESS_FROM:
        write_bytes(path, _stored([(f"{name}.npy", _npy(array)) for name, array in arrays.items()]))
        return
    with atomic_path(path) as tmp, open(tmp, "wb") as f:
        with zipfile.ZipFile(f, "w", zipfile.ZIP_DEFLATED, compresslevel=1) as zf:
            for name, array in arrays.items():
                with zf.open(f"{name}.npy", "w", force_zip64=True) as entry:
                    np.lib.format.write_array(entry, array, allow_pickle=False)


def _arrays(mesh) -> dict[str, np.ndarray]:
    """The arrays of the .npz archive of ``mesh``, by name."""
    record = _record(mesh)
    record["ring_names"] = np.array(record["ring_names"], dtype=str)
    record["region_names"] = np.array(record["region_names"], dtype=str)
    record["edge_names"] = json.dumps(record["edge_names"])
    return {k: np.asarray(v) for k, v in record.items()}


def _npy(array: np.ndarray) -> bytes:
    """The .npy file of ``array`` (format 1.0, header padded to 64 bytes): the bytes
    ``np.lib.format.write_array`` writes, in one call instead of a dozen writes."""
    array = array if array.flags.c_contiguous else array.copy()
    header = f"{{'descr': {np.lib.format.dtype_to_descr(array.dtype)!r}, 'fortran_order': False, 'shape': {array.shape!r}, }}"
    header += " " * (63 - (len(header) + 10) % 64) + "\n"
    return b"\x93NUMPY\x01\x00" + struct.pack("<H", len(header)) + header.encode("latin1") + array.tobytes()


def _stored(files: list[tuple[str, bytes]]) -> bytes:
    """A zip archive of ``files`` (name, data), stored (no compression), dated 1980-01-01 (so the
    same mesh always gives the same bytes), below 4 GiB: the local headers and data, then the
    central directory and its end record (PKWARE APPNOTE 4.3)."""
    parts, central, offset = [], [], 0
    for name, data in files:
        encoded, crc, size = name.encode(), zlib.crc32(data), len(data)
        local = struct.pack("<4s5H3L2H", b"PK\x03\x04", 20, 0, 0, 0, 33, crc, size, size, len(encoded), 0)
        central.append(struct.pack("<4s6H3L5H2L", b"PK\x01\x02", 3 << 8 | 20, 20, 0, 0, 0, 33, crc, size, size,
                                   len(encoded), 0, 0, 0, 0, 0o644 << 16, offset) + encoded)
        parts += (local, encoded, data)
        offset += len(local) + len(encoded) + size
    directory = b"".join(central)
    end = struct.pack("<4s4H2LH", b"PK\x05\x06", 0, 0, len(files), len(files), len(directory), offset, 0)
    return b"".join(parts) + directory + end


def read_npz(path) -> Mesh:
    """The Mesh stored in an autoquad .npz file."""
    try:
        with np.load(path, allow_pickle=False) as data:
            record = {k: data[k] for k in data.files}
    except (OSError, ValueError) as exc:
        raise FormatError(f"{path}: cannot read as .npz ({exc})") from None
    for key in ("format", "kind", "domain", "edge_names", "crs"):
        if key in record:
            record[key] = str(record[key])
    record["edge_names"] = json.loads(record.get("edge_names", "[]"))
    record["ring_names"] = [str(n) for n in record.get("ring_names", [])]
    return _mesh(record, path)


def write_json(mesh, path) -> None:
    """Write ``mesh`` to ``path`` as JSON (see the module docstring)."""
    record = {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in _record(mesh).items()}
    write_text(path, json.dumps(record, separators=(",", ":")))


def read_json(path) -> Mesh:
    """The Mesh stored in an autoquad .json file."""
    try:
        with open(path, encoding="utf-8") as f:
            record = json.load(f)
    except json.JSONDecodeError as exc:
        raise FormatError(f"{path}: invalid JSON at line {exc.lineno}, column {exc.colno}: {exc.msg}") from None
    if not isinstance(record, dict):
        raise FormatError(f"{path}: expected a JSON object, got {type(record).__name__}")
    return _mesh(record, path)
