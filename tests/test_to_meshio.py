"""Proof by meshio (and Gmsh, scikit-fem) of Mesh.to_meshio(): meshio's own writers and readers
carry the cells, nodes and boundary tags through every format that holds them."""

import numpy as np
import pytest

import autoquad
from autoquad.boundary import tag_table
from autoquad.errors import FormatError
from autoquad.io.to_meshio import MESHIO_LINE, MESHIO_TYPE
from io_meshes import lshape, ninegon
from region_meshes import layers

meshio = pytest.importorskip("meshio")

KINDS = sorted(MESHIO_TYPE)


def rows(array) -> list:
    return sorted(map(tuple, np.asarray(array).tolist()))


def tagged_lines(data, name):
    """Line cells of cell set ``name`` of a meshio.Mesh, every block concatenated."""
    return np.concatenate([b.data[idx] for b, idx in zip(data.cells, data.cell_sets[name]) if len(idx)])


def our_ids(back, m) -> np.ndarray:
    """(N,) autoquad node id of each node of ``back`` (a writer may renumber nodes; the cells and
    their order stay), after checking that every node sits where ours does."""
    ours = np.full(len(back.points), -1)
    ours[back.cells_dict[MESHIO_TYPE[m.kind]].ravel()] = m.cells.ravel()
    assert (ours >= 0).all() and np.allclose(back.points[:, :2], m.points[ours])
    return ours


def finest_edges(m, name):
    """Chains of the boundary edges whose most specific tag is ``name`` (edge name, else ring)."""
    table = tag_table(m)
    return m.boundary(name).edges[table.finest[m.boundary(name).index] == table.names.index(name)]


@pytest.mark.parametrize("kind", KINDS)
def test_in_memory_arrays_and_tags(kind):
    m = lshape(kind, 2)
    data = m.to_meshio()
    assert np.array_equal(data.points, m.points)
    quads, *lines = data.cells
    assert quads.type == MESHIO_TYPE[kind] and {b.type for b in lines} == {MESHIO_LINE[m.order]}
    assert np.array_equal(quads.data, m.cells)
    assert sum(len(b.data) for b in lines) == len(m.boundary_edges)
    for name in m.boundary_names:
        assert rows(tagged_lines(data, name)) == rows(m.boundary(name).edges)
    assert np.array_equal(data.cell_sets["domain"][0], np.arange(m.n_cells))
    ids = {name: int(v[0]) for name, v in data.field_data.items()}
    assert ids == {**{n: i + 1 for i, n in enumerate(m.boundary_names)}, "domain": len(m.boundary_names) + 1}
    physical = data.cell_data["gmsh:physical"]
    assert (physical[0] == ids["domain"]).all()
    # one block per most specific tag, its physical tag: every named edge of "outer" has its name
    for block, tag in zip(lines, physical[1:]):
        (name,) = {m.boundary_names[t - 1] for t in tag}
        assert rows(block.data) == rows(finest_edges(m, name))
    assert not len(finest_edges(m, "outer")) and len(finest_edges(m, "hole-0")) == len(m.boundary("hole-0"))
    assert np.array_equal(data.cell_data["coarse_cell"][0], m.coarse_cells)


@pytest.mark.parametrize("kind", KINDS)
def test_meshio_gmsh41_round_trip(tmp_path, kind):
    m = lshape(kind, 2)
    path = tmp_path / "m.msh"
    meshio.write(path, m.to_meshio(), file_format="gmsh")
    back = meshio.read(path)
    ours = our_ids(back, m)  # meshio writes the nodes entity by entity
    assert np.array_equal(ours[back.cells_dict[MESHIO_TYPE[kind]]], m.cells)
    # meshio's Gmsh 4.1 writer keeps one physical tag per entity: each edge's most specific tag
    for name in m.boundary_names:
        got = [b.data[idx] for b, idx in zip(back.cells, back.cell_sets[name]) if len(idx)]
        assert rows(ours[np.concatenate(got)] if got else np.zeros((0, m.order + 1))) == rows(finest_edges(m, name))
    assert np.array_equal(back.cell_data_dict["coarse_cell"][MESHIO_TYPE[kind]], m.coarse_cells)


@pytest.mark.parametrize("kind", KINDS)
def test_meshio_gmsh22_round_trip(tmp_path, kind):
    m = ninegon(kind, 2)
    data = m.to_meshio()
    # meshio 5.3.5 cannot read back ElementData of several blocks from MSH 2.2: tags only
    data.cell_data = {k: v for k, v in data.cell_data.items() if k.startswith("gmsh:")}
    meshio.write(tmp_path / "m.msh", data, file_format="gmsh22", binary=True)
    back = meshio.read(tmp_path / "m.msh")
    assert np.array_equal(back.cells_dict[MESHIO_TYPE[kind]], m.cells)
    line = MESHIO_LINE[m.order]
    assert rows(back.cells_dict[line]) == rows(m.boundary("outer").edges)
    assert (back.cell_data_dict["gmsh:physical"][line] == back.field_data["outer"][0]).all()


@pytest.mark.parametrize("kind", ["quad4", "quad8", "quad9"])  # meshio's VTU writer has no quad16/25
def test_meshio_vtu_round_trip(tmp_path, kind):
    m = lshape(kind, 2)
    data = m.to_meshio()
    meshio.write(tmp_path / "m.vtu", data)
    back = meshio.read(tmp_path / "m.vtu")
    assert np.allclose(back.points[:, :2], m.points) and np.allclose(back.points[:, 2], 0)
    assert np.array_equal(back.cells_dict[MESHIO_TYPE[kind]], m.cells)
    physical = back.cell_data_dict["gmsh:physical"][MESHIO_LINE[m.order]]
    hole = data.field_data["hole-0"][0]  # VTU keeps no field data
    assert rows(back.cells_dict[MESHIO_LINE[m.order]][physical == hole]) == rows(m.boundary("hole-0").edges)


def test_meshio_xdmf_round_trip(tmp_path):  # meshio's XDMF writer mixes quad and line, not line3
    m = lshape("quad4", 3)
    meshio.write(tmp_path / "m.xdmf", m.to_meshio())
    back = meshio.read(tmp_path / "m.xdmf")
    assert np.array_equal(back.cells_dict["quad"], m.cells)
    assert np.array_equal(back.cell_data_dict["coarse_cell"]["quad"], m.coarse_cells)


@pytest.mark.parametrize("kind", ["quad9", "quad25"])
def test_gmsh_reads_the_file_meshio_writes(tmp_path, kind):
    gmsh = pytest.importorskip("gmsh")
    m = lshape(kind, 2)
    path = tmp_path / "m.msh"
    meshio.write(path, m.to_meshio(), file_format="gmsh")
    gmsh.initialize(["-noenv"], readConfigFiles=False, interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.open(str(path))
        groups = {gmsh.model.getPhysicalName(d, t): (d, t) for d, t in gmsh.model.getPhysicalGroups()}
        finest = {name for name in m.boundary_names if len(finest_edges(m, name))}
        assert set(groups) == {*finest, "domain"}
        assert groups["domain"][0] == 2 and groups["hole-0"][0] == 1
        elements = gmsh.model.mesh.getElements(2)[1][0]
        assert len(elements) == m.n_cells
        assert (gmsh.model.mesh.getElementQualities(elements, "minDetJac") > 0).all()
        nodes = gmsh.model.mesh.getNodesForPhysicalGroup(*groups["hole-0"])[0]
        assert np.array_equal(np.sort(nodes.astype(int) - 1), m.boundary("hole-0").nodes)
    finally:
        gmsh.finalize()


def test_skfem_reads_the_tags_from_meshio_as_to_skfem_gives_them():
    """scikit-fem's from_meshio reads cell sets of 2-node lines (not line3): quad4 only."""
    pytest.importorskip("skfem")
    from skfem.io.meshio import from_meshio

    m = lshape("quad4", 2)
    theirs = from_meshio(m.to_meshio())
    ours = m.to_skfem()
    assert set(theirs.boundaries) == set(ours.boundaries) == set(m.boundary_names)
    for name in m.boundary_names:
        assert np.array_equal(np.sort(np.asarray(theirs.boundaries[name])), np.sort(ours.boundaries[name]))
    assert np.array_equal(theirs.subdomains["domain"], np.arange(m.n_cells))


@pytest.mark.parametrize("kind", ["quad12", "quad17"])
def test_kinds_meshio_cannot_hold_are_refused(kind):
    with pytest.raises(FormatError, match=rf"meshio has no {kind} cell: it holds quad4, quad8, quad9, quad16, quad25"):
        lshape(kind, 1).to_meshio()


def test_a_mesh_of_bare_arrays_keeps_its_one_tag():
    m = autoquad.Mesh([(0, 0), (1, 0), (2, 0), (0, 1), (1, 1), (2, 1)], [[0, 1, 4, 3], [1, 2, 5, 4]])
    data = m.to_meshio()
    assert rows(tagged_lines(data, "boundary")) == rows(m.boundary_edges)
    assert len(data.cells[1].data) == 6


@pytest.mark.parametrize("kind", ["quad4", "quad9"])
def test_regions_are_blocks_cell_sets_and_physical_surfaces(tmp_path, kind):
    m = autoquad.upgrade(autoquad.refine(layers(), divisions=2), kind)
    data = m.to_meshio()
    quads = [b for b in data.cells if b.type == MESHIO_TYPE[kind]]
    assert len(quads) == 3
    for r, name in enumerate(m.region_names):
        picked = np.concatenate([b.data[idx] for b, idx in zip(data.cells, data.cell_sets[name]) if len(idx)])
        assert rows(picked) == rows(m.cells[m.regions == r])
        assert data.field_data[name][1] == 2
    for name in m.interface_names:
        assert rows(tagged_lines(data, name)) == rows(m.boundary(name).edges)
        assert data.field_data[name][1] == 1
    region = np.concatenate([v for b, v in zip(data.cells, data.cell_data["region"]) if b.type == MESHIO_TYPE[kind]])
    assert np.array_equal(np.sort(region), np.sort(m.regions))
    path = tmp_path / "m.msh"
    meshio.write(path, data, file_format="gmsh")
    back = meshio.read(path)
    ours = our_ids(back, m.replace(cells=np.concatenate([b.data for b in quads])))
    for r, name in enumerate(m.region_names):
        got = np.concatenate([b.data[idx] for b, idx in zip(back.cells, back.cell_sets[name]) if len(idx)])
        assert rows(ours[got]) == rows(m.cells[m.regions == r])
    assert rows(ours[tagged_lines(back, "rock|clay")]) == rows(m.boundary("rock|clay").edges)
