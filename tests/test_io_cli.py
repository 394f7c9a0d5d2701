"""CLI: the -o suffix chooses the format; `autoquad convert IN OUT` converts between formats."""

import numpy as np
import pytest

import autoquad.io as aio
from autoquad.cli import main
from conftest import L_SHAPE_WITH_HOLE


@pytest.mark.parametrize("suffix", [".msh", ".vtu", ".xdmf", ".npz", ".json"])
def test_mesh_output_suffix_chooses_the_format(tmp_path, suffix, capsys):
    out = tmp_path / f"m{suffix}"
    assert main(["mesh", L_SHAPE_WITH_HOLE.wkt, "--kind", "quad9", "--divisions", "2", "-o", str(out)]) == 0
    back = aio.read(out)
    assert back.kind == "quad9" and back.ring_names == ("outer", "hole-0")
    assert f"m{suffix}: {back.n_cells} quad9 elements" in capsys.readouterr().out


def test_mesh_to_abaqus_with_a_keyword_and_gmsh_22(tmp_path):
    inp, msh = tmp_path / "m.inp", tmp_path / "m.msh"
    assert main(["mesh", L_SHAPE_WITH_HOLE.wkt, "--kind", "quad8", "-o", str(inp), "--element", "CAX8R"]) == 0
    assert "TYPE=CAX8R" in inp.read_text()
    assert main(["mesh", L_SHAPE_WITH_HOLE.wkt, "-o", str(msh), "--msh-version", "2.2"]) == 0
    assert msh.read_text().startswith("$MeshFormat\n2.2 0 8")


def test_convert_round_trip(tmp_path):
    npz, msh, back = tmp_path / "a.npz", tmp_path / "b.msh", tmp_path / "c.json"
    assert main(["mesh", L_SHAPE_WITH_HOLE.wkt, "--kind", "quad16", "--divisions", "2", "-o", str(npz)]) == 0
    assert main(["convert", str(npz), str(msh)]) == 0
    assert main(["convert", str(msh), str(back)]) == 0
    a, c = aio.read(npz), aio.read(back)
    assert np.array_equal(a.points, c.points) and np.array_equal(a.cells, c.cells)


def test_refused_kind_exits_2_with_the_reason(tmp_path, capsys):
    code = main(["mesh", L_SHAPE_WITH_HOLE.wkt, "--kind", "quad17", "-o", str(tmp_path / "m.vtu")])
    assert code == 2
    err = capsys.readouterr().err
    assert "FormatError" in err and "write quad17 to one of .npz, .json" in err
    assert not (tmp_path / "m.vtu").exists()
