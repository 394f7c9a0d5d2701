"""Gmsh MSH 4.1 and 2.2 (ASCII): cells, boundary line elements, physical groups per tag.

Layout written:
    one surface entity (tag 1) holding every node and cell, physical group ``domain``;
    one curve entity per (ring, input edge) holding its boundary edges as line elements of the
    cells' order (line2/3/4/5 = Gmsh types 1/8/26/27), physical groups = its ring's tag and its
    edge name's tag. Boundary tags have physical ids 1..T, the domain T+1.
    MSH 2.2 has one physical tag per element, so a line with two tags is written twice (as Gmsh does).
    A ``$AutoquadBoundary`` section (ignored by Gmsh) keeps ring / edge numbers for exact round trips.
"""

from __future__ import annotations

import json
import re

import numpy as np

from ..boundary import edge_chains
from ..elements import element
from ..errors import AutoquadError, FormatError
from ..mesh import Mesh
from ._common import GMSH_LINE, GMSH_QUAD, Tags, require_kind, row_format, rows, write_text

__all__ = ["write", "read"]

VERSIONS = ("4.1", "2.2")


def _curves(mesh):
    """Curve entity of each boundary edge (B,) (1-based) and (ring, segment) of each curve (C, 2)."""
    pairs = np.stack([mesh.boundary_ring, mesh.boundary_segment], axis=1)
    if len(pairs) == 0:
        return np.zeros(0, dtype=np.int64), np.zeros((0, 2), dtype=np.int64)
    groups, curve = np.unique(pairs, axis=0, return_inverse=True)
    return curve.ravel() + 1, groups


def write(mesh, path, version: str = "4.1", domain_name: str = "domain") -> None:
    """Write ``mesh`` as Gmsh MSH ``version`` ("4.1" or "2.2") to ``path``."""
    require_kind(mesh.kind, ".msh", " (Gmsh has no such element)")
    if str(version) not in VERSIONS:
        raise FormatError(f"Gmsh MSH version: expected one of {', '.join(VERSIONS)}, got {version!r}")
    tags = Tags(mesh, domain_name)
    chains, _, _ = edge_chains(mesh)
    curve, groups = _curves(mesh)
    names = "".join(f'1 {i + 1} "{n}"\n' for i, n in enumerate(tags.names))
    names += f'2 {tags.domain[1]} "{tags.domain[0]}"\n'
    head = [
        "$MeshFormat", f"{version} 0 8", "$EndMeshFormat",
        "$PhysicalNames", str(len(tags.names) + 1), names.rstrip("\n"), "$EndPhysicalNames",
    ]
    body = (_body41 if str(version) == "4.1" else _body22)(mesh, tags, chains, curve, len(groups))
    extra = json.dumps(
        {
            "kind": mesh.kind,
            "ring_names": list(mesh.ring_names),
            "edge_names": [None if e is None else list(e) for e in mesh.edge_names],
            "curves": groups.tolist(),
        }
    )
    tail = ["$AutoquadBoundary", extra, "$EndAutoquadBoundary", ""]
    write_text(path, "\n".join(head) + "\n" + body + "\n".join(tail))


def _xyz(points):
    return np.column_stack([points, np.zeros(len(points))])


def _box(lo, hi) -> str:
    return "%.17g %.17g 0 %.17g %.17g 0" % (lo[0], lo[1], hi[0], hi[1])


def _body41(mesh, tags, chains, curve, n_curves) -> str:
    n, m, b = mesh.n_points, mesh.n_cells, len(chains)
    out = ["$Entities", f"0 {n_curves} 1 0"]
    order = np.argsort(curve, kind="stable")
    starts = np.searchsorted(curve[order], np.arange(1, n_curves + 2))
    xy = mesh.points[chains[order][:, :2]].reshape(-1, 4)  # per edge x0 y0 x1 y1
    for c in range(n_curves):
        seg = xy[starts[c] : starts[c + 1]]
        lo = np.minimum(seg[:, [0, 1]].min(0), seg[:, [2, 3]].min(0))
        hi = np.maximum(seg[:, [0, 1]].max(0), seg[:, [2, 3]].max(0))
        phys = np.flatnonzero(tags.member[order[starts[c]]]) + 1
        out.append(f"{c + 1} {_box(lo, hi)} {len(phys)} " + " ".join(map(str, phys)) + " 0")
    out += [f"1 {_box(mesh.points.min(0), mesh.points.max(0))} 1 {tags.domain[1]} 0", "$EndEntities"]
    out += ["$Nodes", f"1 {n} 1 {n}", f"2 1 0 {n}", ""]
    text = "\n".join(out)
    text += rows("%d\n", np.arange(1, n + 1)[:, None])
    text += rows("%.17g %.17g %.17g\n", _xyz(mesh.points))
    k, p1 = mesh.cells.shape[1], chains.shape[1]
    blocks = [f"2 1 {GMSH_QUAD[mesh.kind]} {m}\n"]
    blocks.append(rows(row_format(["%d"] * (k + 1)), np.column_stack([np.arange(1, m + 1), mesh.cells + 1])))
    line_type = GMSH_LINE[element(mesh.kind).order]
    ids = m + 1 + np.arange(b)
    lines = np.column_stack([ids, chains[order] + 1])
    for c in range(n_curves):
        blocks.append(f"1 {c + 1} {line_type} {starts[c + 1] - starts[c]}\n")
        blocks.append(rows(row_format(["%d"] * (p1 + 1)), lines[starts[c] : starts[c + 1]]))
    text += "$EndNodes\n$Elements\n" + f"{n_curves + 1} {m + b} 1 {m + b}\n" + "".join(blocks)
    return text + "$EndElements\n"


def _body22(mesh, tags, chains, curve, n_curves) -> str:
    n, m = mesh.n_points, mesh.n_cells
    edge, tag = np.nonzero(tags.member)  # one line element per (edge, physical tag)
    ids = np.arange(1, m + len(edge) + 1)
    cells = np.column_stack(
        [ids[:m], np.full(m, GMSH_QUAD[mesh.kind]), np.full(m, 2), np.full(m, tags.domain[1]),
         np.ones(m, dtype=np.int64), mesh.cells + 1]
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
            phys[int(tag)] = name.strip().strip('"')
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
    cells = index(np.concatenate([e[3] for e in quads]))
    lines = [e for e in elements if e[0] in _LINE_TYPES]
    extra = json.loads(sections["AutoquadBoundary"]) if "AutoquadBoundary" in sections else None
    if not lines:
        return Mesh(points[:, :2], cells, kind)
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
    else:
        groups, ring = np.unique(physical, return_inverse=True)
        segment = np.full(len(ring), -1)
        ring_names = tuple(phys.get(int(g), f"physical-{g}") for g in groups)
        edge_names = ()
    return Mesh(points[:, :2], cells, kind, nodes, ring, segment, ring_names, edge_names)


def _read41(sections, path):
    """Node tags (N,), coordinates (N, 3), element blocks (type, entity (n,), physical (n,), nodes)."""
    physical = {}
    ent = sections.get("Entities", "").split("\n")
    if ent and ent[0].strip():
        n_pts, n_curves = (int(v) for v in ent[0].split()[:2])
        for line in ent[1 + n_pts : 1 + n_pts + n_curves]:
            v = line.split()
            physical[int(v[0])] = int(v[8]) if int(v[7]) > 0 else 0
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
        phys = physical.get(entity, 0) if dim == 1 else 0
        blocks.append((etype, np.full(count, entity), np.full(count, phys), data[:, 1:]))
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
        blocks.append((int(t), entity, np.where(n_tags > 0, tok[s + 3], 0), tok[nodes_at]))
    return nodes[:, 0].astype(np.int64), nodes[:, 1:], blocks


def _nodes_of_type(etype: int, path) -> int:
    known = {**{t: element(k).n_nodes for k, t in GMSH_QUAD.items()}, **{t: p + 1 for p, t in GMSH_LINE.items()}, 15: 1}
    if etype not in known:
        raise FormatError(f"{path}: element type {etype} is not a quadrilateral, line or point of autoquad")
    return known[etype]
