"""The command line, run in-process through main(argv)."""

import json

import numpy as np
import pytest

from autoquad.cli import main

SQUARE = "POLYGON ((0 0, 2 0, 2 1, 0 1, 0 0))"


@pytest.fixture
def polygon_file(tmp_path):
    import shapely

    path = tmp_path / "l.json"
    ring = [[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2], [0, 0]]
    path.write_text(json.dumps(shapely.geometry.mapping(shapely.Polygon(ring))))
    return path


def test_mesh_npz(tmp_path, polygon_file, capsys):
    out = tmp_path / "m.npz"
    assert main(["mesh", str(polygon_file), "-o", str(out), "--kind", "quad9", "--divisions", "4"]) == 0
    data = np.load(out)
    assert str(data["kind"]) == "quad9"
    assert data["cells"].shape[1] == 9 and data["points"].shape[1] == 2
    assert "quad9 elements" in capsys.readouterr().out


def test_mesh_json(tmp_path, polygon_file):
    out = tmp_path / "m.json"
    assert main(["mesh", str(polygon_file), "-o", str(out), "--kind", "quad17"]) == 0
    data = json.loads(out.read_text())
    assert data["kind"] == "quad17" and len(data["cells"][0]) == 17


def test_bad_input_exit_code_2(tmp_path, capsys):
    assert main(["mesh", "POLYGON ((0 0, 1 1, 1 0, 0 1, 0 0))", "-o", str(tmp_path / "x.npz")]) == 2
    assert "autoquad:" in capsys.readouterr().err


def test_bad_divisions_is_a_usage_error():
    with pytest.raises(SystemExit) as info:
        main(["mesh", SQUARE, "-o", "x.npz", "--divisions", "a,b"])
    assert info.value.code == 2
