"""Batch results as a GeoDataFrame (optional geopandas: ``pip install autoquad[geo]``).

    to_geodataframe(results)   -> geopandas.GeoDataFrame, one row per feature

Rows are in input order, indexed by the feature's position (``index``); columns are those of
``summary.csv`` (id, source, output, status, error_type, error, n_elements, n_nodes,
min_scaled_jacobian, seconds) and ``geometry``, the outline of the meshed domain in the mesh's
CRS (after ``to_crs``), which is the frame's CRS. Failed features, and features skipped by a rerun
of :func:`autoquad.batch.run_batch`, have no outline (None). For a GeoDataFrame input,
``frame.set_axis(gdf.index)`` gives the rows the input's labels.
"""

from __future__ import annotations

from .errors import OptionError
from .extras import require

__all__ = ["to_geodataframe"]


def to_geodataframe(results, crs=None):
    """A GeoDataFrame of ``results`` (a list of :class:`autoquad.batch.Result` or a BatchSummary).

    crs  the frame's CRS; default the one CRS of the meshed features (OptionError if they differ)
    """
    geopandas = require("geopandas", "to_geodataframe")
    results = list(getattr(results, "results", results))
    if crs is None:
        found = sorted({r.crs for r in results if r.crs is not None})
        if len(found) > 1:
            raise OptionError(
                f"to_geodataframe: expected results in one CRS, got {', '.join(found)}; mesh them with one "
                "to_crs, or pass crs="
            )
        crs = found[0] if found else None
    rows = [r.row() for r in results]
    frame = geopandas.GeoDataFrame(
        rows, columns=list(rows[0]) if rows else None, geometry=[r.outline for r in results], crs=crs
    )
    return frame.set_index("index") if rows else frame
