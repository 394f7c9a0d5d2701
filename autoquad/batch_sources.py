"""Batch inputs: GeoJSON files, folders of .geojson / .wkt files, any vector file pyogrio reads.

Every input feature becomes one :class:`Feature`, in a fixed order (inputs in the order given,
folder entries sorted by name, features in file order). A file that cannot be read becomes one
Feature carrying the error, so that it still gets its row in the batch summary.
"""

from __future__ import annotations

import hashlib
import json
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import shapely
import shapely.geometry

from .errors import AutoquadError, EmptyGeometryError, InputError, ParseError
from .geometry import Domain, as_domain

__all__ = ["Feature", "read_features", "to_domain", "output_names"]

GEOJSON_SUFFIXES = (".geojson", ".json")
FOLDER_SUFFIXES = (*GEOJSON_SUFFIXES, ".wkt")


@dataclass(frozen=True)
class Feature:
    """One input feature of a batch.

    index       position in the batch (0-based, over all inputs)
    id          the feature's id (GeoJSON ``id`` or ``properties.id``; a .wkt file's stem), or None
    source      where it was read: ``path`` or ``path#n`` (n-th feature of the file)
    geometry    a GeoJSON geometry mapping, WKT text, WKB bytes, or anything autoquad.mesh takes
    properties  the feature's properties
    error       the read error when the feature could not be read (then geometry is None)
    """

    index: int
    id: str | None
    source: str
    geometry: Any
    properties: dict = field(default_factory=dict)
    error: AutoquadError | None = None

    def digest(self) -> str:
        """sha256 (hex) of the feature's geometry and properties (properties may name rings and
        edges, so they shape the output); the same feature always gives the same digest."""
        raw = self.geometry
        if isinstance(raw, bytes):
            data = raw
        elif isinstance(raw, str):
            data = raw.encode()
        elif raw is None or isinstance(raw, dict):
            data = json.dumps(raw, sort_keys=True, separators=(",", ":")).encode()
        elif isinstance(raw, shapely.Geometry):
            data = shapely.to_wkb(raw)
        else:
            data = np.asarray(raw, dtype=float).tobytes()
        properties = json.dumps(self.properties, sort_keys=True, default=str).encode()
        return hashlib.sha256(hashlib.sha256(data).digest() + properties).hexdigest()


def to_domain(raw, properties: dict | None = None) -> Domain:
    """The validated Domain of a Feature's geometry (WKB bytes, or anything as_domain reads).

    ``properties`` may name rings and edges (``ring_names``, ``edge_names``) as for as_domain.
    """
    if raw is None:
        raise EmptyGeometryError("expected a geometry, got none (null)")
    if isinstance(raw, bytes):
        try:
            raw = shapely.from_wkb(raw)
        except shapely.errors.ShapelyError as exc:
            raise ParseError(f"expected a WKB geometry, got bytes that do not parse: {exc}") from None
    return as_domain(raw, properties=properties)


def _feature_id(feature: dict):
    fid = feature.get("id")
    if fid is None:
        fid = (feature.get("properties") or {}).get("id")
    return None if fid is None else str(fid)


def _read_geojson(path: Path, start: int) -> list[Feature]:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise ParseError(f"{path}: expected GeoJSON, got invalid JSON at line {exc.lineno} column {exc.colno}: {exc.msg}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ParseError(f"{path}: cannot read: {exc}") from None
    kind = data.get("type") if isinstance(data, dict) else None
    if kind == "FeatureCollection":
        features = data.get("features")
        if not isinstance(features, list):
            raise ParseError(f"{path}: expected a 'features' list in the FeatureCollection, got {type(features).__name__}")
    elif kind == "Feature":
        features = [data]
    elif isinstance(kind, str):
        features = [{"type": "Feature", "geometry": data, "properties": {}}]
    else:
        raise ParseError(f"{path}: expected a GeoJSON object with a 'type', got {type(data).__name__}")
    out = []
    for k, feat in enumerate(features):
        where = f"{path}#{k}"
        if not isinstance(feat, dict) or feat.get("type") != "Feature":
            err = ParseError(f"{where}: expected a GeoJSON Feature, got {str(feat)[:60]!r}")
            out.append(Feature(start + k, None, where, None, {}, err))
            continue
        props = feat.get("properties") or {}
        out.append(Feature(start + k, _feature_id(feat), where, feat.get("geometry"), dict(props)))
    return out


def _read_wkt(path: Path, start: int) -> list[Feature]:
    try:
        text = path.read_text(encoding="utf-8").strip()
    except (OSError, UnicodeDecodeError) as exc:
        raise ParseError(f"{path}: cannot read: {exc}") from None
    return [Feature(start, path.stem, str(path), text)]


def _read_vector(path: Path, start: int) -> list[Feature]:
    try:
        from pyogrio.raw import read
    except ImportError:
        raise InputError(
            f"{path}: expected a .geojson, .json or .wkt file or a folder of them; other vector "
            "formats need the optional pyogrio package (pip install autoquad[gis])"
        ) from None
    try:
        meta, fids, wkb, columns = read(str(path), return_fids=True)
    except Exception as exc:  # pyogrio raises its own DataSourceError, DataLayerError, ...
        raise ParseError(f"{path}: cannot read as a vector file: {type(exc).__name__}: {exc}") from None
    names = list(meta["fields"])
    out = []
    for k in range(len(wkb)):
        props = {name: _plain(col[k]) for name, col in zip(names, columns)}
        fid = props.get("id", fids[k])
        out.append(Feature(start + k, str(fid), f"{path}#{k}", None if wkb[k] is None else bytes(wkb[k]), props))
    return out


def _plain(value):
    """A JSON-friendly Python value from a numpy scalar."""
    return value.item() if hasattr(value, "item") else value


def _read_file(path: Path, start: int) -> list[Feature]:
    if path.suffix.lower() in GEOJSON_SUFFIXES:
        return _read_geojson(path, start)
    if path.suffix.lower() == ".wkt":
        return _read_wkt(path, start)
    return _read_vector(path, start)


def read_features(inputs) -> list[Feature]:
    """Every feature of ``inputs`` (paths of files or folders), numbered in order.

    Raises InputError for an input that does not exist; a file that exists but cannot be read
    gives one Feature with ``error`` set.
    """
    features: list[Feature] = []
    for item in inputs:
        path = Path(item)
        if path.is_dir():
            files = sorted(p for p in path.iterdir() if p.suffix.lower() in FOLDER_SUFFIXES and p.is_file())
        elif path.exists():
            files = [path]
        else:
            raise InputError(f"input: expected a file or folder, got {str(path)!r}, which does not exist")
        for file in files:
            try:
                features.extend(_read_file(file, len(features)))
            except ParseError as exc:
                features.append(Feature(len(features), file.stem, str(file), None, {}, exc))
    return features


def _sanitise(name: str) -> str:
    clean = re.sub(r"[^A-Za-z0-9._-]+", "_", name).strip("._")
    return clean[:80]


def output_names(features) -> list[str]:
    """One unique, file-system-safe stem per feature, from its id (else ``feature-<index>``)."""
    used: set[str] = set()
    names = []
    for feat in features:
        base = (_sanitise(feat.id) if feat.id is not None else "") or f"feature-{feat.index:05d}"
        name, k = (base if base.lower() not in used else f"{base}-{feat.index}"), 1
        while name.lower() in used:
            name, k = f"{base}-{feat.index}-{k}", k + 1
        used.add(name.lower())
        names.append(name)
    return names
