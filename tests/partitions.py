"""Real partitions built here, for the collection tests (each a list of polygons or a FeatureCollection).

- ``voronoi``: the Voronoi cells of random points in the unit square, clipped to it (shapely);
- ``parcels``: a grid of parcels whose rows are split differently, so that parcel corners lie
  inside their neighbours' edges (T-junctions);
- ``boroughs``: New York's boroughs (data/nybb.geojson) near the Bronx, Manhattan and Queens,
  cut by a grid and simplified (GEOS coverage simplification keeps shared borders shared):
  real coastlines, land borders and grid lines, MultiPolygons;
- ``continent``: the countries of one continent (data/countries.geojson): South America's 13
  share their borders vertex for vertex, Africa's 51 only nearly (vertices 1e-13 degrees off the
  neighbour's border, near-duplicates in Somalia);
- ``jittered``: a partition with every region's vertices moved independently by up to ``amount``
  (borders that nearly match: gaps and overlaps of that size).
"""

from __future__ import annotations

import json
from functools import lru_cache
from pathlib import Path

import numpy as np
import shapely
from shapely.geometry import mapping, shape

DATA = Path(__file__).resolve().parents[1] / "data"


def voronoi(n: int = 20, seed: int = 0) -> list:
    rng = np.random.default_rng(seed)
    square = shapely.box(0, 0, 1, 1)
    cells = shapely.get_parts(shapely.voronoi_polygons(shapely.multipoints(rng.uniform(0, 1, (n, 2))), extend_to=square))
    return [c for c in shapely.intersection(cells, square) if not c.is_empty]


def parcels() -> list:
    """Row 0: two parcels 2 wide; row 1: three parcels of widths 1, 2, 1 (their corners at x = 1
    and 3 lie inside row 0's edges, row 0's corner at x = 2 inside row 1's middle parcel's edge)."""
    row0 = [shapely.box(0, 0, 2, 1), shapely.box(2, 0, 4, 1)]
    row1 = [shapely.box(0, 1, 1, 2), shapely.box(1, 1, 3, 2), shapely.box(3, 1, 4, 2)]
    return row0 + row1


def collection(polygons, names=None, **properties) -> dict:
    """A GeoJSON FeatureCollection of ``polygons`` with ids ``names`` (if given)."""
    features = []
    for k, poly in enumerate(polygons):
        feature = {"type": "Feature", "properties": dict(properties), "geometry": mapping(poly)}
        if names is not None:
            feature["id"] = names[k]
        features.append(feature)
    return {"type": "FeatureCollection", "features": features}


@lru_cache(maxsize=1)
def _boroughs():
    data = json.loads((DATA / "nybb.geojson").read_text())
    return [(f["properties"]["BoroName"], shape(f["geometry"])) for f in data["features"]]


def boroughs(n: int = 3, tolerance: float = 400.0) -> dict:
    """The boroughs in [995000, 1025000] x [215000, 245000] (feet) cut by an n x n grid."""
    x0, y0, size = 995000.0, 215000.0, 30000.0 / n
    pieces, names = [], []
    for i in range(n):
        for j in range(n):
            cell = shapely.box(x0 + size * i, y0 + size * j, x0 + size * (i + 1), y0 + size * (j + 1))
            for name, borough in _boroughs():
                piece = shapely.clip_by_rect(borough, *cell.bounds)
                polys = [g for g in shapely.get_parts(piece) if g.geom_type == "Polygon" and g.area > 1.0]
                if polys:
                    pieces.append(shapely.MultiPolygon(polys))
                    names.append(f"{name}-{i}{j}")
    simple = shapely.coverage_simplify(np.array(pieces), tolerance)
    return collection(simple, names)


def continent(name: str) -> dict:
    data = json.loads((DATA / "countries.geojson").read_text())
    return {"type": "FeatureCollection", "features": [f for f in data["features"] if f["properties"]["continent"] == name]}


def south_america() -> dict:
    return continent("South America")


def jittered(polygons, amount: float, seed: int = 5) -> list:
    """Every polygon's vertices moved independently by up to ``amount`` in x and y."""
    rng = np.random.default_rng(seed)

    def ring(r):
        xy = np.asarray(r.coords)[:-1]
        return xy + rng.uniform(-amount, amount, xy.shape)

    def polygon(p):
        return shapely.Polygon(ring(p.exterior), [ring(h) for h in p.interiors])

    return [shapely.MultiPolygon([polygon(p) for p in shapely.get_parts(g)]) if g.geom_type == "MultiPolygon"
            else polygon(g) for g in polygons]
