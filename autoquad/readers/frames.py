"""GeoDataFrames and GeoSeries (geopandas), read as they are: one feature per row.

Registered by type name, so geopandas is never imported unless the user passes one. Each row is a
Feature: its index label as the id (``str(label)``), its shapely geometry as it is (a missing one
null), the other columns as properties (missing values None, numpy scalars as Python values), the
frame's CRS as ``crs``. Messages name a row ``GeoDataFrame.loc[label]``.
"""

from __future__ import annotations

from ..crs import normalise
from ..errors import InputError
from .feature import Feature

__all__ = ["TYPES", "is_frame", "read"]

TYPES = ("geopandas.geodataframe.GeoDataFrame", "geopandas.geoseries.GeoSeries")


def is_frame(obj) -> bool:
    """Whether ``obj`` is a GeoDataFrame or GeoSeries (without importing geopandas)."""
    return any(f"{cls.__module__}.{cls.__qualname__}" in TYPES for cls in type(obj).__mro__)


def read(frame, where: str | None = None) -> list[Feature]:
    """One Feature per row of a GeoDataFrame or GeoSeries, in row order."""
    import pandas as pd

    name = where or type(frame).__name__
    crs = normalise(frame.crs, f"{name}.crs")
    if isinstance(frame, pd.Series):
        geometries, records = list(frame), [{} for _ in range(len(frame))]
    else:
        try:
            column = frame.geometry.name
        except AttributeError:
            raise InputError(f"{name}: expected a GeoDataFrame with an active geometry column, got none set") from None
        geometries = list(frame[column])
        records = frame.drop(columns=column).to_dict("records")
    out = []
    for k, (label, geometry, record) in enumerate(zip(frame.index, geometries, records)):
        at = f"{name}.loc[{label!r}]"
        geometry = None if geometry is None or pd.isna(geometry) else geometry
        props = {str(key): _plain(value) for key, value in record.items()}
        out.append(Feature(k, str(label), at, geometry, props, where=at, crs=crs))
    return out


def _plain(value):
    """A JSON-friendly Python value: missing values (NaN, NA, NaT) None, numpy scalars unwrapped."""
    import pandas as pd

    if pd.api.types.is_scalar(value) and pd.isna(value):
        return None
    return value.item() if hasattr(value, "item") and getattr(value, "ndim", None) == 0 else value
