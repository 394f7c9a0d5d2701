"""Proof by Gmsh: it opens every .msh autoquad writes and sees the same mesh, groups and valid elements."""

import numpy as np
import pytest

import autoquad
import autoquad.io as aio
from autoquad.errors import FormatError
from autoquad.boundary import tag_table
from autoquad.io._common import GMSH_LINE, GMSH_QUAD
from io_meshes import lshape, ninegon

gmsh = pytest.importorskip("gmsh")


def load(session, path):
    session.clear()
    session.open(str(path))
    tags, xyz, _ = session.model.mesh.getNodes()
    coords = np.empty((int(tags.max()) + 1, 3))
    coords[tags.astype(int)] = xyz.reshape(-1, 3)
    return tags, coords


def corner_crosses(coords, nodes):
    """(M, 4) z of (P_i - P_{i-1}) x (P_{i+1} - P_i) at each corner, from Gmsh's own coordinates."""
    p = coords[nodes[:, :4]][..., :2]
    edge = np.roll(p, -1, axis=1) - p
    prev = np.roll(edge, 1, axis=1)
    return prev[..., 0] * edge[..., 1] - prev[..., 1] * edge[..., 0]


MESHES = {"lshape": lshape, "ninegon": ninegon}


@pytest.mark.parametrize("kind", sorted(GMSH_QUAD))
@pytest.mark.parametrize("version", ["4.1", "2.2"])
@pytest.mark.parametrize("domain", sorted(MESHES))
def test_gmsh_sees_the_mesh(session, tmp_path, kind, version, domain):
    m = MESHES[domain](kind, 2)
    path = aio.write(m, tmp_path / "m.msh", version=version)
    tags, coords = load(session, path)
    assert len(tags) == m.n_points
    assert np.allclose(coords[1 : m.n_points + 1, :2], m.points)

    types, _, nodes = session.model.mesh.getElements(2)
    assert types.tolist() == [GMSH_QUAD[kind]]
    cells = nodes[0].reshape(m.n_cells, -1).astype(int)
    assert np.array_equal(cells - 1, m.cells)
    assert (corner_crosses(coords, cells) > 0).all()  # counter-clockwise and convex, seen in Gmsh's data
    elements = session.model.mesh.getElements(2)[1][0]
    min_det = session.model.mesh.getElementQualities(elements, "minDetJac")
    assert (min_det > 0).all()

    table = tag_table(m)
    member = table.member()
    line_type = GMSH_LINE[m.order]
    groups = {session.model.getPhysicalName(d, t): (d, t) for d, t in session.model.getPhysicalGroups()}
    assert set(groups) == {*m.boundary_names, "domain"}
    for name in m.boundary_names:
        dim, tag = groups[name]
        assert dim == 1
        lines = []
        for entity in session.model.getEntitiesForPhysicalGroup(dim, tag):
            etypes, _, enodes = session.model.mesh.getElements(1, entity)
            assert etypes.tolist() == [line_type]
            lines.append(enodes[0].reshape(-1, m.order + 1).astype(int) - 1)
        lines = np.concatenate(lines)
        if version == "2.2":  # MSH 2.2: a line in two groups is stored twice in its entity
            lines = np.unique(lines, axis=0)
        expected = m.boundary(name).edges
        assert sorted(map(tuple, lines.tolist())) == sorted(map(tuple, expected.tolist()))
    domain_entities = session.model.getEntitiesForPhysicalGroup(*groups["domain"])
    assert len(domain_entities) == 1
    n_lines = sum(len(t) for t in session.model.mesh.getElements(1)[1])
    assert n_lines == (len(m.boundary_edges) if version == "4.1" else int(member.sum()))


@pytest.mark.parametrize("version", ["4.1", "2.2"])
def test_reads_a_quad9_mesh_made_by_gmsh(session, tmp_path, version):
    """A file Gmsh writes itself (nodes on point / curve / surface entities, physical lines)."""
    session.clear()
    session.model.add("plate")
    surface = session.model.occ.addRectangle(0, 0, 0, 2, 1)
    session.model.occ.synchronize()
    session.model.addPhysicalGroup(2, [surface], name="plate")
    curves = [c for _, c in session.model.getBoundary([(2, surface)], oriented=False)]
    session.model.addPhysicalGroup(1, curves[:1], name="bottom")
    session.model.addPhysicalGroup(1, curves[1:], name="rest")
    session.option.setNumber("Mesh.RecombineAll", 1)
    session.option.setNumber("Mesh.MeshSizeMax", 0.3)
    session.model.mesh.generate(2)
    session.model.mesh.setOrder(2)
    session.option.setNumber("Mesh.MshFileVersion", float(version))
    session.write(str(tmp_path / "plate.msh"))
    session.option.setNumber("Mesh.MshFileVersion", 4.1)
    m = aio.read(tmp_path / "plate.msh")
    assert m.kind == "quad9" and m.ring_names == ("bottom", "rest")
    autoquad.check(m)
    assert np.allclose(m.points[m.boundary("bottom").nodes, 1], 0)
    assert len(m.boundary("bottom")) + len(m.boundary("rest")) == len(m.boundary_edges)


def test_malformed_gmsh_file_is_a_format_error(tmp_path):
    path = tmp_path / "bad.msh"
    path.write_text("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 3 1 3\n2 1 0 3\n1\n2\n$EndNodes\n")
    with pytest.raises(FormatError, match="malformed Gmsh file"):
        aio.read(path)
