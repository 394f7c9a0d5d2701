"""Gmsh MSH 4.1 and 2.2 (ASCII): cells, tagged line elements, physical groups per tag and region.

Layout written:
    one surface entity per region that holds cells, physical group = the region's name; cells are
    grouped by region, element tags keep autoquad's numbering (tag = cell + 1), all nodes sit in
    surface 1;
    one curve entity per (ring, input edge) and per (interface, border segment) holding its edges as
    line elements of the cells' order (line2/3/4/5 = Gmsh types 1/8/26/27), physical groups = its
    ring's tag and its edge name's tag, or its interface's tag ("a|b"; lines run with region a on
    their left). Tags have physical ids 1..T, regions T+1..T+R (a mesh without regions has one,
    "domain").
    MSH 2.2 has one physical tag per element, so a line with two tags is written twice (as Gmsh does).
    A ``$AutoquadBoundary`` section (ignored by Gmsh) keeps ring / edge numbers, region and interface
    data for exact round trips. Gmsh has no place for a CRS; a mesh with one gets an
    ``$AutoquadCRS`` section holding it as one JSON string (the MSH spec: "any section with an
    unrecognized header is simply ignored", so Gmsh and meshio read such files). Files from elsewhere: cells' physical surfaces become regions, lines
    on edges used by two cells are dropped (the interfaces follow from the regions).
"""

from __future__ import annotations

import json
import re

import numpy as np

from ..boundary import edge_chains, interface_pairs, tagged_edges
from ..elements import element
from ..errors import AutoquadError, FormatError
from ..mesh import Mesh
from ._common import GMSH_LINE, GMSH_QUAD, Tags, by_region, interior_edges, require_kind, row_format, rows, write_text

__all__ = ["write", "read"]

VERSIONS = ("4.1", "2.2")


def _curves(mesh):
    """Curve entity of each tagged edge (B+I,) (1-based) and (ring, segment) of each curve (C, 2)."""
    _, ring, segment = tagged_edges(mesh)
    pairs = np.stack([ring, segment], axis=1)
    if len(pairs) == 0:
        return np.zeros(0, dtype=np.int64), np.zeros((0, 2), dtype=np.int64)
    groups, curve = np.unique(pairs, axis=0, return_inverse=True)
    return curve.ravel() + 1, groups


def write(mesh, path, version: str = "4.1") -> None:
    """Write ``mesh`` as Gmsh MSH ``version`` ("4.1" or "2.2") to ``path``."""
    require_kind(mesh.kind, ".msh", " (Gmsh has no such element)")
    if str(version) not in VERSIONS:
        raise FormatError(f"Gmsh MSH version: expected one of {', '.join(VERSIONS)}, got {version!r}")
    tags = Tags(mesh)
    chains, _, _ = edge_chains(mesh)
    curve, groups = _curves(mesh)
    order, present, starts = by_region(mesh.regions)
    names = "".join(f'1 {i + 1} "{n}"\n' for i, n in enumerate(tags.names))
    names += "".join(f'2 {tags.region_ids[r]} "{tags.region_names[r]}"\n' for r in present.tolist())
    head = [
        "$MeshFormat", f"{version} 0 8", "$EndMeshFormat",
        "$PhysicalNames", str(len(tags.names) + len(present)), names.rstrip("\n"), "$EndPhysicalNames",
    ]
    surfaces = (order, present, starts)
    body = (_body41 if str(version) == "4.1" else _body22)(mesh, tags, chains, curve, len(groups), surfaces)
    extra = json.dumps(
        {
            "kind": mesh.kind,
            "ring_names": list(mesh.ring_names),
            "edge_names": [None if e is None else list(e) for e in mesh.edge_names],
            "curves": groups.tolist(),
            "region_names": list(mesh.region_names),
            "region_tags": tags.region_ids.tolist(),
            "interfaces": interface_pairs(mesh)[0].tolist(),
        }
    )
    tail = ["$AutoquadBoundary", extra, "$EndAutoquadBoundary"]
    tail += ["$AutoquadCRS", json.dumps(mesh.crs), "$EndAutoquadCRS", ""] if mesh.crs else [""]
    write_text(path, "\n".join(head) + "\n" + body + "\n".join(tail))


def _xyz(points):
    return np.column_stack([points, np.zeros(len(points))])


def _box(lo, hi) -> str:
    return "%.17g %.17g 0 %.17g %.17g 0" % (lo[0], lo[1], hi[0], hi[1])


def _body41(mesh, tags, chains, curve, n_curves, surfaces) -> str:
    order_cells, present, cell_starts = surfaces
    n, m, b = mesh.n_points, mesh.n_cells, len(chains)
    out = ["$Entities", f"0 {n_curves} {max(len(present), 1)} 0"]
    order = np.argsort(curve, kind="stable")
    starts = np.searchsorted(curve[order], np.arange(1, n_curves + 2))
    xy = mesh.points[chains[order][:, :2]].reshape(-1, 4)  # per edge x0 y0 x1 y1
    for c in range(n_curves):
        seg = xy[starts[c] : starts[c + 1]]
        lo = np.minimum(seg[:, [0, 1]].min(0), seg[:, [2, 3]].min(0))
        hi = np.maximum(seg[:, [0, 1]].max(0), seg[:, [2, 3]].max(0))
        phys = np.flatnonzero(tags.member[order[starts[c]]]) + 1
        out.append(f"{c + 1} {_box(lo, hi)} {len(phys)} " + " ".join(map(str, phys)) + " 0")
    if len(present):
        corner_xy = mesh.points[mesh.corners[order_cells]]  # (M, 4, 2) grouped by region
        lo = np.minimum.reduceat(corner_xy.min(axis=1), cell_starts[:-1], axis=0)
        hi = np.maximum.reduceat(corner_xy.max(axis=1), cell_starts[:-1], axis=0)
        for s, r in enumerate(present.tolist()):
            out.append(f"{s + 1} {_box(lo[s], hi[s])} 1 {tags.region_ids[r]} 0")
    else:
        out.append(f"1 {_box(np.zeros(2), np.zeros(2))} 0 0")
    out += ["$EndEntities", "$Nodes", f"1 {n} 1 {n}", f"2 1 0 {n}", ""]
    text = "\n".join(out)
    text += rows("%d\n", np.arange(1, n + 1)[:, None])
    text += rows("%.17g %.17g %.17g\n", _xyz(mesh.points))
    k, p1 = mesh.cells.shape[1], chains.shape[1]
    blocks = []
    quads = np.column_stack([order_cells + 1, mesh.cells[order_cells] + 1])
    for s in range(len(present)):
        blocks.append(f"2 {s + 1} {GMSH_QUAD[mesh.kind]} {cell_starts[s + 1] - cell_starts[s]}\n")
        blocks.append(rows(row_format(["%d"] * (k + 1)), quads[cell_starts[s] : cell_starts[s + 1]]))
    line_type = GMSH_LINE[element(mesh.kind).order]
    ids = m + 1 + np.arange(b)
    lines = np.column_stack([ids, chains[order] + 1])
    for c in range(n_curves):
        blocks.append(f"1 {c + 1} {line_type} {starts[c + 1] - starts[c]}\n")
        blocks.append(rows(row_format(["%d"] * (p1 + 1)), lines[starts[c] : starts[c + 1]]))
    text += "$EndNodes\n$Elements\n" + f"{n_curves + len(present)} {m + b} 1 {m + b}\n" + "".join(blocks)
    return text + "$EndElements\n"


def _body22(mesh, tags, chains, curve, n_curves, surfaces) -> str:
    n, m = mesh.n_points, mesh.n_cells
    _, present, _ = surfaces
    surface = np.searchsorted(present, mesh.regions) + 1  # entity of each cell's region
    edge, tag = np.nonzero(tags.member)  # one line element per (edge, physical tag)
    ids = np.arange(1, m + len(edge) + 1)
    cells = np.column_stack(
        [ids[:m], np.full(m, GMSH_QUAD[mesh.kind]), np.full(m, 2), tags.cell_ids, surface, mesh.cells + 1]
    )
    e = len(edge)
    lines = np.column_stack(
        [ids[m:], np.full(e, GMSH_LINE[element(mesh.kind).order]), np.full(e, 2), tag + 1,
         curve[edge], chains[edge] + 1]
    )
    text = f"$Nodes\n{n}\n"
    text += rows("%d %.17g %.17g %.17g\n", np.column_stack([np.arange(1, n + 1), _xyz(mesh.points)]))
    text += f"$EndNodes\n$Elements\n{m + e}\n"
    text += rows(row_format(["%d"] * cells.shape[1]), cells)
    text += rows(row_format(["%d"] * lines.shape[1]), lines)
    return text + "$EndElements\n"


# ---------------------------------------------------------------- reading

_SECTION = re.compile(r"^\$(\w+)\s*\n(.*?)^\$End\1\s*$", re.S | re.M)
_QUAD_KIND = {t: kind for kind, t in GMSH_QUAD.items()}
_LINE_TYPES = set(GMSH_LINE.values())


def read(path) -> Mesh:
    """A Mesh from a Gmsh MSH 4.1 or 2.2 ASCII file (one quad type; lines become the boundary)."""
    try:
        return _read(path)
    except AutoquadError:
        raise
    except (ValueError, IndexError, KeyError) as exc:
        raise FormatError(f"{path}: malformed Gmsh file ({type(exc).__name__}: {exc})") from None


def _read(path) -> Mesh:
    text = open(path, encoding="utf-8", errors="replace").read()
    sections = {name: body for name, body in _SECTION.findall(text)}
    if "MeshFormat" not in sections:
        raise FormatError(f"{path}: expected a Gmsh MSH file ($MeshFormat section), found none")
    version, binary = sections["MeshFormat"].split()[:2]
    if binary != "0" or version not in VERSIONS:
        raise FormatError(f"{path}: expected ASCII MSH 4.1 or 2.2, got version {version}, binary={binary}")
    phys = {}
    if "PhysicalNames" in sections:
        for line in sections["PhysicalNames"].splitlines()[1:]:
            dim, tag, name = line.split(maxsplit=2)
            phys[int(dim), int(tag)] = name.strip().strip('"')
    tags, points, elements = (_read41 if version == "4.1" else _read22)(sections, path)
    order = np.argsort(tags)
    points = points[order]

    def index(node_tags):
        pos = np.searchsorted(tags[order], node_tags)
        if (pos >= len(tags)).any() or (tags[order][np.minimum(pos, len(tags) - 1)] != node_tags).any():
            raise FormatError(f"{path}: an element refers to a node tag that is not in $Nodes")
        return pos

    quads = [e for e in elements if e[0] in _QUAD_KIND]
    if len({e[0] for e in quads}) != 1:
        found = sorted({e[0] for e in elements})
        raise FormatError(f"{path}: expected cells of one Gmsh quad type {sorted(_QUAD_KIND)}, found types {found}")
    kind = _QUAD_KIND[quads[0][0]]
    cell_order = np.argsort(np.concatenate([e[4] for e in quads]), kind="stable")  # by element tag
    cells = index(np.concatenate([e[3] for e in quads])[cell_order])
    cell_phys = np.concatenate([e[2] for e in quads])[cell_order]
    extra = json.loads(sections["AutoquadBoundary"]) if "AutoquadBoundary" in sections else None
    regions = _regions(cell_phys, phys, extra)
    crs = json.loads(sections["AutoquadCRS"]) if "AutoquadCRS" in sections else None
    lines = [e for e in elements if e[0] in _LINE_TYPES]
    if not lines:
        return Mesh(points[:, :2], cells, kind, regions=regions[0], region_names=regions[1], crs=crs)
    entity = np.concatenate([e[1] for e in lines])
    physical = np.concatenate([e[2] for e in lines])
    nodes = np.concatenate([e[3][:, :2] for e in lines])
    nodes, first = np.unique(nodes, axis=0, return_index=True)  # MSH 2.2 repeats multi-tag lines
    entity, physical = entity[first], physical[first]
    keep = np.argsort(first)
    nodes, entity, physical = index(nodes[keep]), entity[keep], physical[keep]
    if extra is not None:
        curves = np.asarray(extra["curves"], dtype=np.int64).reshape(-1, 2)
        ring, segment = curves[entity - 1, 0], curves[entity - 1, 1]
        ring_names = tuple(extra["ring_names"])
        edge_names = tuple(None if e is None else tuple(e) for e in extra["edge_names"])
        pairs = np.asarray(extra.get("interfaces", []), dtype=np.int64).reshape(-1, 2)
        inner = ring >= len(ring_names)
        interfaces = dict(
            interface_edges=nodes[inner], interface_regions=pairs[ring[inner] - len(ring_names)],
            interface_segment=segment[inner],
        )
        nodes, ring, segment = nodes[~inner], ring[~inner], segment[~inner]
    else:
        outer = ~interior_edges(cells, nodes, len(points))  # lines inside: interfaces, from the regions
        nodes, physical = nodes[outer], physical[outer]
        groups, ring = np.unique(physical, return_inverse=True)
        segment = np.full(len(ring), -1)
        ring_names = tuple(phys.get((1, int(g)), f"physical-{g}") for g in groups)
        edge_names, interfaces = (), {}
    return Mesh(points[:, :2], cells, kind, nodes, ring.ravel(), segment, ring_names, edge_names,
                regions=regions[0], region_names=regions[1], **interfaces, crs=crs)


def _regions(cell_phys: np.ndarray, phys: dict, extra) -> tuple:
    """(regions (M,) or None, region names) from the cells' physical surface tags."""
    if extra is not None and "region_tags" in extra:
        known = np.asarray(extra["region_tags"], dtype=np.int64)
        order = np.argsort(known)
        pos = np.minimum(np.searchsorted(known[order], cell_phys), len(known) - 1)
        if (known[order][pos] == cell_phys).all():
            return order[pos], tuple(extra["region_names"])
    groups, regions = np.unique(cell_phys, return_inverse=True)
    if len(groups) <= 1 and (2, int(groups[0]) if len(groups) else 0) not in phys:
        return None, ()
    return regions.ravel(), tuple(phys.get((2, int(g)), f"physical-{g}") for g in groups)


def _read41(sections, path):
    """Node tags (N,), coordinates (N, 3), element blocks (type, entity (n,), physical (n,), nodes,
    element tags (n,))."""
    physical = {}
    ent = sections.get("Entities", "").split("\n")
    if ent and ent[0].strip():
        counts = [int(v) for v in ent[0].split()[:3]]
        start = 1 + counts[0]
        for dim, count in ((1, counts[1]), (2, counts[2])):
            for line in ent[start : start + count]:
                v = line.split()
                physical[dim, int(v[0])] = int(v[8]) if int(v[7]) > 0 else 0
            start += count
    tok = np.array(sections["Nodes"].split(), dtype=np.float64)
    n_blocks, pos = int(tok[0]), 4
    node_tags, coords = [], []
    for _ in range(n_blocks):
        parametric, count = int(tok[pos + 2]), int(tok[pos + 3])
        if parametric:
            raise FormatError(f"{path}: parametric node blocks are not supported")
        pos += 4
        node_tags.append(tok[pos : pos + count].astype(np.int64))
        coords.append(tok[pos + count : pos + 4 * count].reshape(count, 3))
        pos += 4 * count
    tok = np.array(sections["Elements"].split(), dtype=np.int64)
    n_blocks, pos, blocks = int(tok[0]), 4, []
    for _ in range(n_blocks):
        dim, entity, etype, count = (int(v) for v in tok[pos : pos + 4])
        width = 1 + _nodes_of_type(etype, path)
        data = tok[pos + 4 : pos + 4 + count * width].reshape(count, width)
        phys = physical.get((dim, entity), 0)
        blocks.append((etype, np.full(count, entity), np.full(count, phys), data[:, 1:], data[:, 0]))
        pos += 4 + count * width
    return np.concatenate(node_tags), np.concatenate(coords), blocks


def _read22(sections, path):
    lines = np.array(sections["Nodes"].split(), dtype=np.float64)
    n = int(lines[0])
    nodes = lines[1 : 1 + 4 * n].reshape(n, 4)
    body = sections["Elements"].split("\n", 1)[1]
    rows_ = np.array(body.split("\n"))
    rows_ = rows_[np.char.str_len(np.char.strip(rows_)) > 0]
    widths = np.char.count(np.char.strip(rows_), " ") + 1
    tok = np.array(" ".join(rows_.tolist()).split(), dtype=np.int64)
    start = np.concatenate([[0], np.cumsum(widths)[:-1]])
    etype, ntags = tok[start + 1], tok[start + 2]
    blocks = []
    for t in np.unique(etype):
        s = start[etype == t]
        nodes_at = (s + 3 + ntags[etype == t])[:, None] + np.arange(_nodes_of_type(int(t), path))
        n_tags = ntags[etype == t]
        entity = np.where(n_tags > 1, tok[np.minimum(s + 4, len(tok) - 1)], 0)
        blocks.append((int(t), entity, np.where(n_tags > 0, tok[s + 3], 0), tok[nodes_at], tok[s]))
    return nodes[:, 0].astype(np.int64), nodes[:, 1:], blocks


def _nodes_of_type(etype: int, path) -> int:
    known = {**{t: element(k).n_nodes for k, t in GMSH_QUAD.items()}, **{t: p + 1 for p, t in GMSH_LINE.items()}, 15: 1}
    if etype not in known:
        raise FormatError(f"{path}: element type {etype} is not a quadrilateral, line or point of autoquad")
    return known[etype]
