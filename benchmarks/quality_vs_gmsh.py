"""autoquad against Gmsh: element quality and wall time on the same domains and element counts.

    python benchmarks/quality_vs_gmsh.py [--targets 10000 100000] [--domains ninegon star40 ...]
                                         [--outlines bronx water-huge] [--outline-target 100000]

For every domain and target count, autoquad runs its whole default pipeline (polygon -> pair
front -> smoothing -> chord counts for ``size`` -> lattice -> check) with a size chosen to land
near the target; Gmsh (the ``gmsh`` package: Mesh.Algorithm 8 Frontal-Delaunay for quads, RecombineAll,
Mesh.RecombinationAlgorithm 1 Blossom, Mesh.SubdivisionAlgorithm 1 all-quad; Blossom full-quad,
algorithm 3, refuses domains whose boundary divisions are odd) gets a mesh size calibrated on a run at a tenth
of the count so that its element count lands near autoquad's. Both meshes are scored by the one
function :func:`corner_metrics` over their corner arrays.

autoquad's time is the best of three runs; Gmsh's the best of three where one run takes under a
second, else one run (model building, meshing and reading the mesh back; calibration runs are not
timed). The spread column is autoquad's slowest over its fastest run: how noisy the machine was.

Long real outlines (the Bronx, 5,804 vertices; earcut's water-huge, its largest valid part): the
default mesh (divisions 1) with the pair and the split front (time per element, their ratio), and
the mesh at a size h set for ``--outline-target`` elements beside Gmsh at the same h (no count
calibration: a densely digitised outline forces both meshers' counts above area / h^2).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np
import shapely
from shapely.geometry import Polygon

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import autoquad  # noqa: E402


def _star(n_tips: int = 20, r_in: float = 0.45, r_out: float = 1.0) -> Polygon:
    t = np.arange(2 * n_tips) * np.pi / n_tips
    r = np.where(np.arange(2 * n_tips) % 2 == 0, r_out, r_in)
    return Polygon(np.column_stack([r * np.cos(t), r * np.sin(t)]))


def _earcut(name: str) -> Polygon:
    """An earcut fixture from data/earcut; invalid ones are repaired (largest valid part)."""
    rings = json.loads((ROOT / "data" / "earcut" / name).read_text())
    poly = Polygon(rings[0], [r for r in rings[1:] if len(r) >= 3])  # drop 1- and 2-point "holes"
    if poly.is_valid:
        return poly
    fixed = shapely.make_valid(poly)
    parts = [g for part in shapely.get_parts(fixed) for g in shapely.get_parts(part) if g.geom_type == "Polygon"]
    return max(parts, key=lambda g: g.area)


def _bronx() -> Polygon:
    from autoquad.geometry import as_domain

    return as_domain(ROOT / "data" / "bronx-main.wkt").polygon.geoms[0]


OUTLINES = {"bronx": _bronx, "water-huge": lambda: _earcut("water-huge.json")}

DOMAINS = {
    "quadrilateral": lambda: Polygon([(0, 0), (10, 0), (8, 7), (0, 10)]),
    "triangle": lambda: Polygon([(-0.5, 0), (0.5, 0), (0, np.sqrt(3) / 2)]),
    "hexagon": lambda: Polygon(
        [(0, 0.25), (0.05, 0.125), (0.1, 0), (0.7, 0.2), (1, 0.5), (0.75, 0.85), (0.5, 1), (0.25, 0.625)]
    ),
    "ninegon": lambda: Polygon(
        [(0.25, 0), (0.75, 0.5), (0.75, 0), (1, 0.5), (0.875, 0.625), (0.75, 0.75), (0.75, 0.85), (0.5, 1),
         (0, 0.75), (0.25, 0.5)]
    ),
    "l-shape-hole": lambda: Polygon(
        [(0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)], [[(0.25, 0.25), (0.75, 0.25), (0.75, 0.75), (0.25, 0.75)]]
    ),
    "star40": _star,
    "building": lambda: _earcut("building.json"),
    "water2": lambda: _earcut("water2.json"),
}


def corner_metrics(points: np.ndarray, corners: np.ndarray) -> dict:
    """Quality of quads ``corners`` (M, 4) over ``points`` (N, 2), orientation-blind as Verdict.

    Scaled Jacobian per element: min over corners of (L_{k-1} x L_k) / (|L_{k-1}| |L_k|), the
    sign taken against the element's own orientation; corner angles in degrees (reflex > 180).
    """
    p = points[corners]
    after = p[:, [1, 2, 3, 0]] - p
    before = p - p[:, [3, 0, 1, 2]]
    cross = before[..., 0] * after[..., 1] - before[..., 1] * after[..., 0]
    sign = np.sign(np.sum(p[..., 0] * p[:, [1, 2, 3, 0], 1] - p[..., 1] * p[:, [1, 2, 3, 0], 0], axis=1))
    cross = cross * np.where(sign == 0, 1.0, sign)[:, None]
    dot = -(before * after).sum(axis=2)
    norm = np.linalg.norm(after, axis=2) * np.linalg.norm(before, axis=2)
    sj = (cross / norm).min(axis=1)
    angle = np.degrees(np.arctan2(cross, dot)) % 360.0
    return {
        "elements": len(corners),
        "sj_min": float(sj.min()),
        "sj_p1": float(np.percentile(sj, 1)),
        "sj_median": float(np.median(sj)),
        "angle_min": float(angle.min()),
        "angle_max": float(angle.max()),
        "share_45_135": float(((angle >= 45.0) & (angle <= 135.0)).all(axis=1).mean()),
    }


def domain_min_angle(poly: Polygon) -> float:
    """Smallest interior corner angle of the domain, degrees (holes measured on the domain side)."""
    poly = shapely.geometry.polygon.orient(poly, 1.0)
    worst = 360.0
    for ring in [poly.exterior, *poly.interiors]:
        v = np.asarray(ring.coords)[:-1, :2]
        to_next, to_prev = np.roll(v, -1, axis=0) - v, np.roll(v, 1, axis=0) - v
        cross = to_next[:, 0] * to_prev[:, 1] - to_next[:, 1] * to_prev[:, 0]
        dot = (to_next * to_prev).sum(axis=1)
        worst = min(worst, float((np.degrees(np.arctan2(cross, dot)) % 360.0).min()))
    return worst


def _best_time(fn, repeat: int = 3):
    """(last result, best wall time in seconds of ``repeat`` runs, slowest / fastest)."""
    seconds = []
    for _ in range(repeat):
        start = time.perf_counter()
        result = fn()
        seconds.append(time.perf_counter() - start)
    return result, min(seconds), max(seconds) / min(seconds)


def run_autoquad(poly: Polygon, target: int):
    """(mesh, best seconds, best seconds without the final check, spread) near ``target`` elements.

    The size starts at sqrt(area / target) and is rescaled (up to five times) until the element
    count is within 10 % of the target, else the closest try is kept (chord counts are whole
    numbers and the lattice pitch snaps to the domain, so counts move in steps).
    """
    size, tries = np.sqrt(poly.area / target), []
    for _ in range(5):
        count = autoquad.mesh(poly, size=size, check=False).n_cells
        tries.append((abs(count - target), size))
        if abs(count - target) <= 0.1 * target:
            break
        size *= np.sqrt(count / target) * (1.0 + 0.03 * len(tries))  # nudge off a step
    size = min(tries)[1]
    mesh, seconds, spread = _best_time(lambda: autoquad.mesh(poly, size=size))
    _, unchecked, _ = _best_time(lambda: autoquad.mesh(poly, size=size, check=False))
    return mesh, seconds, unchecked, spread


def gmsh_quads(poly: Polygon, size: float):
    """(points (N, 2), quads (M, 4), seconds, triangles left) from Gmsh's all-quad Blossom mesher."""
    import gmsh

    gmsh.initialize(interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add("domain")
        start = time.perf_counter()
        loops = []
        for ring in [poly.exterior, *poly.interiors]:
            xy = np.asarray(ring.coords)[:-1, :2]
            pts = [gmsh.model.geo.addPoint(x, y, 0.0, size) for x, y in xy]
            lines = [gmsh.model.geo.addLine(pts[i], pts[(i + 1) % len(pts)]) for i in range(len(pts))]
            loops.append(gmsh.model.geo.addCurveLoop(lines))
        gmsh.model.geo.addPlaneSurface(loops)
        gmsh.model.geo.synchronize()
        gmsh.option.setNumber("Mesh.Algorithm", 8)
        gmsh.option.setNumber("Mesh.RecombineAll", 1)
        gmsh.option.setNumber("Mesh.RecombinationAlgorithm", 1)
        gmsh.option.setNumber("Mesh.SubdivisionAlgorithm", 1)
        gmsh.model.mesh.generate(2)
        tags, coords, _ = gmsh.model.mesh.getNodes()
        types, _, nodes = gmsh.model.mesh.getElements(2)
        seconds = time.perf_counter() - start
    finally:
        gmsh.finalize()
    points = np.zeros((int(tags.max()) + 1, 2))
    points[tags.astype(np.int64)] = coords.reshape(-1, 3)[:, :2]
    by_type = {int(t): n.astype(np.int64) for t, n in zip(types, nodes)}
    quads = by_type.get(3, np.empty(0, dtype=np.int64)).reshape(-1, 4)
    return points, quads, seconds, len(by_type.get(2, [])) // 3


def run_gmsh(poly: Polygon, count: int):
    """Gmsh at about ``count`` quads: the size is calibrated on a run at a tenth of the count,
    then again (up to four times) on full runs that land more than 5 % off; the closest is kept."""
    trial = np.sqrt(10.0 * poly.area / count)
    _, quads, _, _ = gmsh_quads(poly, trial)
    size = trial * np.sqrt(len(quads) / count)
    tries = [(gmsh_quads(poly, size), size)]
    for _ in range(4):
        made = len(tries[-1][0][1])
        if abs(made - count) <= 0.05 * count:
            break
        size *= np.sqrt(made / count) * (1.0 + 0.03 * (len(tries) % 2))  # nudge off a step
        tries.append((gmsh_quads(poly, size), size))
    result, size = min(tries, key=lambda t: abs(len(t[0][1]) - count))
    if result[2] < 1.0:  # short runs: best of three, as for autoquad
        result = min([result, gmsh_quads(poly, size), gmsh_quads(poly, size)], key=lambda r: r[2])
    return result


TARGETS = [
    ("sj_median", ">=", 0.0),
    ("share_45_135", ">=", 0.0),
    ("sj_p1", ">=", -0.02),
]


def verdict(aq: dict, gm: dict, corner: float, ratio: float) -> list[str]:
    """Names of the issue's targets this row misses."""
    missed = [name for name, _, slack in TARGETS if aq[name] < gm[name] + slack - 1e-12]
    if aq["angle_min"] < min(gm["angle_min"], corner) - 1e-9:
        missed.append("angle_min")
    if ratio < 50.0:
        missed.append("speed")
    return missed


def _row(cells) -> str:
    return "| " + " | ".join(str(c) for c in cells) + " |"


def domain_table(names, targets) -> None:
    """The eight domains at each target count: autoquad's default beside Gmsh at its count."""
    header = [
        "domain", "target", "elements aq / gmsh", "time aq / gmsh (ms)", "ratio", "aq check (ms)", "spread",
        "SJ min aq / gmsh", "SJ 1% aq / gmsh", "SJ median aq / gmsh", "angle min aq / gmsh (domain)",
        "angle max aq / gmsh", "in [45,135] aq / gmsh", "missed",
    ]
    print(_row(header))
    print("|" + "---|" * len(header))
    for name in names:
        poly = DOMAINS[name]()
        corner = domain_min_angle(poly)
        for target in targets:
            mesh, t_aq, t_unchecked, spread = run_autoquad(poly, target)
            aq = corner_metrics(mesh.points, mesh.corners)
            g_points, g_quads, t_gm, left = run_gmsh(poly, mesh.n_cells)
            gm = corner_metrics(g_points, g_quads)
            ratio = t_gm / t_aq
            tri = f" (+{left} tri)" if left else ""
            print(_row([
                name, f"{target:.0e}", f"{aq['elements']} / {gm['elements']}{tri}", f"{1e3 * t_aq:.1f} / {1e3 * t_gm:.0f}",
                f"{ratio:.0f}x", f"{1e3 * (t_aq - t_unchecked):.0f}", f"{spread:.2f}",
                f"{aq['sj_min']:.3f} / {gm['sj_min']:.3f}", f"{aq['sj_p1']:.3f} / {gm['sj_p1']:.3f}",
                f"{aq['sj_median']:.5f} / {gm['sj_median']:.5f}",
                f"{aq['angle_min']:.1f} / {gm['angle_min']:.1f} ({corner:.1f})",
                f"{aq['angle_max']:.1f} / {gm['angle_max']:.1f}",
                f"{aq['share_45_135']:.4f} / {gm['share_45_135']:.4f}", ", ".join(verdict(aq, gm, corner, ratio)) or "-",
            ]), flush=True)


def outline_tables(names, target: int, gmsh: bool = True) -> None:
    """Long real outlines: the default mesh with both fronts, then (``gmsh``) autoquad and Gmsh at
    one size (Gmsh takes about 12 minutes on the Bronx)."""
    header = ["outline", "vertices", "front", "elements", "time (ms)", "us / element", "spread"]
    print(_row(header))
    print("|" + "---|" * len(header))
    polys = {name: OUTLINES[name]() for name in names}
    for name, poly in polys.items():
        vertices = sum(len(r.coords) - 1 for r in [poly.exterior, *poly.interiors])
        per = {}
        for front in ("pair", "split"):
            mesh, seconds, spread = _best_time(lambda: autoquad.mesh(poly, front=front))
            per[front] = seconds / mesh.n_cells
            print(_row([name, vertices, front, mesh.n_cells, f"{1e3 * seconds:.0f}", f"{1e6 * per[front]:.1f}", f"{spread:.2f}"]))
        print(_row([name, vertices, "pair / split per element", "", "", f"{per['pair'] / per['split']:.2f}x", ""]), flush=True)
    if not gmsh:
        return
    print()
    header = [
        "outline", "size h", "elements aq / gmsh", "time aq / gmsh (ms)", "aq us / element", "SJ min aq / gmsh",
        "SJ 1% aq / gmsh", "SJ median aq / gmsh", "angle min aq / gmsh (domain)", "in [45,135] aq / gmsh",
    ]
    print(_row(header))
    print("|" + "---|" * len(header))
    for name, poly in polys.items():
        size = float(np.sqrt(poly.area / target))
        mesh, t_aq, _ = _best_time(lambda: autoquad.mesh(poly, size=size))
        aq = corner_metrics(mesh.points, mesh.corners)
        g_points, g_quads, t_gm, left = gmsh_quads(poly, size)
        gm = corner_metrics(g_points, g_quads)
        tri = f" (+{left} tri)" if left else ""
        print(_row([
            name, f"{size:.4g}", f"{aq['elements']} / {gm['elements']}{tri}", f"{1e3 * t_aq:.0f} / {1e3 * t_gm:.0f}",
            f"{1e6 * t_aq / mesh.n_cells:.1f}", f"{aq['sj_min']:.3f} / {gm['sj_min']:.3f}",
            f"{aq['sj_p1']:.3f} / {gm['sj_p1']:.3f}", f"{aq['sj_median']:.5f} / {gm['sj_median']:.5f}",
            f"{aq['angle_min']:.1f} / {gm['angle_min']:.1f} ({domain_min_angle(poly):.1f})",
            f"{aq['share_45_135']:.4f} / {gm['share_45_135']:.4f}",
        ]), flush=True)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--targets", type=int, nargs="+", default=[10_000, 100_000])
    parser.add_argument("--domains", nargs="*", default=list(DOMAINS), choices=list(DOMAINS))
    parser.add_argument("--outlines", nargs="*", default=list(OUTLINES), choices=list(OUTLINES))
    parser.add_argument("--outline-target", type=int, default=100_000)
    parser.add_argument("--no-outline-gmsh", action="store_true", help="skip Gmsh on the long outlines")
    args = parser.parse_args(argv)
    autoquad.mesh(DOMAINS["ninegon"](), size=0.05)  # warm-up: imports, caches
    load = os.getloadavg()[0]
    if args.domains:
        domain_table(args.domains, args.targets)
        print()
    if args.outlines:
        outline_tables(args.outlines, args.outline_target, gmsh=not args.no_outline_gmsh)
    print(f"\nload average (1 min) at start {load:.1f}, at end {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    return 0


if __name__ == "__main__":
    sys.exit(main())
