"""Multi-region coarse meshes built by hand (manual mode), for the region tests.

- ``layers``: a strip of three layers (``rock``, ``clay``, ``sand``) with wavy, non-straight
  interfaces, coarse quads in a 4 x 6 grid;
- ``parcels``: a grid of parcels (one region per block of 2 x 2 coarse quads), so four regions meet
  at inner points and every parcel has up to four neighbours;
- ``voronoi``: the pipeline's own coarse mesh of a real polygon with holes (earcut's "boxy" of
  data/parcels.geojson) cut into regions by the nearest of a few seed points (a Voronoi partition
  made of quads);
- ``plate``: a plate of ``steel`` with a ``rubber`` inclusion (the coarse quads near the centre).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import shapely

import autoquad

DATA = Path(__file__).resolve().parents[1] / "data"


def _grid(nx: int, ny: int, x1: float, y1: float, wave: float = 0.0):
    """Points (N, 2) and CCW quads (nx ny, 4) of a grid on [0, x1] x [0, y1], inner rows waved."""
    i, j = np.meshgrid(np.arange(nx + 1), np.arange(ny + 1), indexing="ij")
    x, y = x1 * i / nx, y1 * j / ny
    inner = (j > 0) & (j < ny)
    y = y + inner * wave * np.sin(2 * np.pi * x / x1 + j)
    points = np.stack([x.ravel(), y.ravel()], axis=1)
    ids = np.arange(len(points)).reshape(nx + 1, ny + 1)
    quads = np.stack([ids[:-1, :-1], ids[1:, :-1], ids[1:, 1:], ids[:-1, 1:]], axis=-1)
    return points, quads  # quads (nx, ny, 4)


def layers() -> autoquad.Mesh:
    points, quads = _grid(4, 6, 4.0, 3.0, wave=0.12)
    row = np.broadcast_to(np.arange(6), (4, 6))
    domain = shapely.box(0, 0, 4, 3)
    return autoquad.Mesh(points, quads.reshape(-1, 4), regions=(row // 2).ravel(),
                         region_names=("rock", "clay", "sand"), domain=domain)


def parcels(nx: int = 3, ny: int = 2) -> autoquad.Mesh:
    points, quads = _grid(2 * nx, 2 * ny, 3.0 * nx, 2.0 * ny)
    i, j = np.meshgrid(np.arange(2 * nx), np.arange(2 * ny), indexing="ij")
    region = (i // 2) * ny + j // 2
    names = tuple(f"parcel-{k}" for k in range(nx * ny))
    return autoquad.Mesh(points, quads.reshape(-1, 4), regions=region.ravel(), region_names=names,
                         domain=shapely.box(0, 0, 3.0 * nx, 2.0 * ny))


def boxy() -> dict:
    """earcut's "boxy" (46 vertices, four holes) from data/parcels.geojson, as a GeoJSON feature."""
    features = json.loads((DATA / "parcels.geojson").read_text())["features"]
    return next(f for f in features if f["properties"]["id"] == "earcut-boxy")


def voronoi(polygon=None, seeds: int = 6, seed: int = 1) -> autoquad.Mesh:
    """The coarse mesh of ``polygon`` (default earcut's boxy) with regions by nearest seed point."""
    coarse = autoquad.coarse_mesh(polygon if polygon is not None else boxy())
    centre = coarse.points[coarse.corners].mean(axis=1)
    rng = np.random.default_rng(seed)
    picks = centre[rng.choice(len(centre), size=seeds, replace=False)]
    nearest = np.argmin(((centre[:, None, :] - picks[None]) ** 2).sum(axis=2), axis=1)
    used, region = np.unique(nearest, return_inverse=True)
    return coarse.replace(regions=region.ravel(), region_names=tuple(f"cell-{k}" for k in used))


def plate() -> autoquad.Mesh:
    points, quads = _grid(6, 6, 6.0, 6.0)
    quads = quads.reshape(-1, 4)
    centre = points[quads].mean(axis=1)
    inside = np.hypot(*(centre - 3.0).T) < 1.5
    return autoquad.Mesh(points, quads, regions=inside.astype(int), region_names=("steel", "rubber"),
                         domain=shapely.box(0, 0, 6, 6))


MESHES = {"layers": layers, "parcels": parcels, "voronoi": voronoi, "plate": plate}
