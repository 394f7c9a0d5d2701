"""The record every reader returns: one feature's geometry with its id, properties and origin."""

from __future__ import annotations

import hashlib
import json
import pickle
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import shapely

from ..errors import AutoquadError

__all__ = ["Feature"]


@dataclass(frozen=True)
class Feature:
    """One feature read from an input.

    index       position in the list read (0-based; over all inputs for read_features)
    id          the feature's id (GeoJSON ``id`` or ``properties.id``, a vector file's ``id``
                column or fid, the stem of a file holding one geometry), or None
    source      where it was read, for summaries: ``path`` or ``path#n`` (n-th feature of the file)
    geometry    a shapely geometry when parsed, else the input still to be parsed, in any form
                read_geometry takes (a GeoJSON geometry mapping, WKT text, WKB bytes, ...);
                None for a null geometry
    properties  the feature's properties
    error       the error met reading this feature (then geometry is None); reading its geometry
                raises it
    where       how messages about the geometry name it, e.g. ``x.geojson.features[3].geometry``
                (then ``...geometry.coordinates[0][2]``); None: the default of its form
    crs         the CRS the input declares for its coordinates (a GeoJSON ``crs`` member, a vector
                file's or GeoDataFrame's CRS) as :func:`autoquad.crs.normalise` keeps it, or None
    """

    index: int
    id: str | None
    source: str
    geometry: Any
    properties: dict = field(default_factory=dict)
    error: AutoquadError | None = None
    where: str | None = None
    crs: str | None = None

    def digest(self) -> str:
        """sha256 (hex) of the feature's geometry, properties (they may name rings and edges, so
        they shape the output) and CRS (if any); the same feature read the same way always gives
        the same digest. A GeoJSON mapping counts as its pickle (binary floats: a twentieth of the
        time of JSON text), so its members' order counts too, and so does which of its strings
        are one object (as a reader shares them): an equal mapping built otherwise may digest
        differently, and is then meshed again rather than skipped."""
        raw = self.geometry
        if isinstance(raw, bytes):
            data = raw
        elif isinstance(raw, str):
            data = raw.encode()
        elif raw is None or isinstance(raw, dict):
            data = pickle.dumps(raw, protocol=5)
        elif isinstance(raw, shapely.Geometry):
            data = shapely.to_wkb(raw)
        else:
            data = np.asarray(raw, dtype=float).tobytes()
        properties = json.dumps(self.properties, sort_keys=True, default=str).encode()
        crs = b"" if self.crs is None else self.crs.encode()
        return hashlib.sha256(hashlib.sha256(data).digest() + properties + crs).hexdigest()


def read(feature: Feature, where: str | None = None) -> list[Feature]:
    """A Feature reads as itself."""
    return [feature]
