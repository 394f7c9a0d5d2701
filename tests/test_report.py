"""autoquad.report: the summary's numbers, thresholds, the three formats, and the CLI."""

import base64
import dataclasses
import io
import json
import re

import matplotlib.image
import numpy as np
import pytest
import shapely
from quad_meshes import NINE_GON, grid

import autoquad
from autoquad.cli import main
from autoquad.errors import OptionError
from autoquad.mesh import Mesh
from autoquad.quality import METRICS, quality
from autoquad.report import (
    SCHEMA,
    SCHEMA_VERSION,
    Threshold,
    format_of,
    parse_threshold,
    render,
    summarize,
    to_json,
    write_report,
)

# quality.md's acceptable ranges, restated here so the report is checked against the reference
ACCEPTABLE = {
    "scaled_jacobian": (0.3, 1), "min_angle": (45, 90), "max_angle": (90, 135), "aspect_ratio": (1, 1.3),
    "edge_ratio": (1, 1.3), "skew": (0, 0.5), "taper": (0, 0.7), "stretch": (0.25, 1), "condition": (1, 4),
    "shape": (0.3, 1), "jacobian": (0, np.inf),
}


@pytest.fixture(scope="module")
def ninegon():
    return autoquad.mesh(NINE_GON, kind="quad9", divisions=2)


@pytest.fixture(scope="module")
def summary(ninegon):
    return summarize(ninegon)


def test_mesh_section(ninegon, summary):
    m = summary["mesh"]
    assert (m["kind"], m["nodes"], m["elements"]) == ("quad9", ninegon.n_points, ninegon.n_cells)
    assert m["boundary_edges"] == len(ninegon.boundary_edges)
    assert m["coarse_cells"] == autoquad.coarse_mesh(NINE_GON).n_cells
    polygon = shapely.Polygon(NINE_GON)
    assert m["area"] == pytest.approx(polygon.area, rel=1e-12)
    assert m["boundary_length"] == pytest.approx(polygon.length, rel=1e-12)
    assert m["bbox"] == pytest.approx(list(polygon.bounds))


def test_statistics_and_outside_counts(ninegon, summary):
    q = quality(ninegon)
    assert list(summary["metrics"]) == [m.name for m in METRICS]
    for name, (low, high) in ACCEPTABLE.items():
        row, values = summary["metrics"][name], q[name]
        assert row["min"] == values.min() and row["max"] == values.max()
        assert row["median"] == pytest.approx(np.median(values))
        assert row["mean"] == pytest.approx(values.mean())
        assert row["min"] <= row["p01"] <= row["median"]
        assert row["outside"] == int(((values < low) | (values > high)).sum()), name
    assert summary["metrics"]["area"]["outside"] == 0


def test_worst_elements(ninegon, summary):
    q = quality(ninegon)
    worst = summary["worst"]
    assert [w["rank"] for w in worst] == list(range(1, 11))
    ids = [w["element"] for w in worst]
    assert set(ids) == set(np.argsort(q.scaled_jacobian)[:10])
    assert [w["scaled_jacobian"] for w in worst] == sorted(w["scaled_jacobian"] for w in worst)
    first = worst[0]
    assert first["centroid"] == pytest.approx(ninegon.points[ninegon.corners[first["element"]]].mean(axis=0))
    assert first["coarse_cell"] == ninegon.coarse_cells[first["element"]]


def test_default_checks_pass_on_a_valid_mesh(summary):
    assert summary["passed"]
    assert [c["metric"] for c in summary["checks"]] == ["valid", "min_det_j"]
    assert summary["validity"]["invalid_elements"] == 0


def test_thresholds_pass_and_fail(ninegon):
    q = quality(ninegon)
    cut = float(np.median(q.scaled_jacobian))
    failing = summarize(ninegon, thresholds=[f"scaled_jacobian>={cut}"], quality=q)
    assert not failing["passed"]
    check = failing["checks"][-1]
    assert check["failing_elements"] == int((q.scaled_jacobian < cut).sum()) > 0
    passing = summarize(ninegon, thresholds=[Threshold("max_angle", high=180.0)], quality=q)
    assert passing["passed"] and passing["checks"][-1]["observed_max"] == q.max_angle.max()


def test_an_inverted_element_fails_the_default_checks():
    mesh = grid(3, 2)
    cells = mesh.cells.copy()
    cells[4] = cells[4, ::-1]  # clockwise
    bad = summarize(Mesh(mesh.points, cells))
    assert not bad["passed"]
    assert bad["validity"]["invalid_ids"] == [4]
    assert bad["validity"]["nonpositive_det_j"] == 1


def test_parse_threshold():
    assert parse_threshold("scaled_jacobian>=0.3") == Threshold("scaled_jacobian", low=0.3)
    assert parse_threshold("area > 0") == Threshold("area", low=0.0, strict=True)
    assert parse_threshold("max_angle<=150") == Threshold("max_angle", high=150.0)
    with pytest.raises(OptionError, match="METRIC>=VALUE.*'warp>=1'"):
        parse_threshold("warp>=1")
    with pytest.raises(OptionError, match="got 'scaled_jacobian=0.3'"):
        parse_threshold("scaled_jacobian=0.3")


def test_json_is_strict_and_versioned(summary):
    text = to_json(summary)
    data = json.loads(text, parse_constant=lambda c: pytest.fail(f"non-standard JSON constant {c}"))
    assert (data["schema"], data["schema_version"]) == (SCHEMA, SCHEMA_VERSION) == ("autoquad-quality-report", 1)
    assert data == json.loads(json.dumps(summary))
    assert set(data) == {"schema", "schema_version", "generator", "source", "passed", "mesh", "validity", "metrics", "worst", "checks",
                         "regions", "interfaces"}
    assert set(data["metrics"]["scaled_jacobian"]) == {
        "label", "unit", "acceptable", "min", "p01", "median", "mean", "max", "outside", "outside_fraction"
    }


def test_json_holds_verdicts_infinities_and_nan_as_null():
    # a good square and an element whose four corners coincide: Verdict's aspect ratio is 0 / 0,
    # which its fmax clamp turns into -1e30; its edge ratio is "infinite", 1e30
    points = [(0, 0), (1, 0), (1, 1), (0, 1), (5, 5), (5, 5), (5, 5), (5, 5)]
    mesh = Mesh(points, [[0, 1, 2, 3], [4, 5, 6, 7]])
    q = quality(mesh)
    data = json.loads(to_json(summarize(mesh, quality=q)))
    assert data["metrics"]["aspect_ratio"]["min"] == -1e30 and data["metrics"]["aspect_ratio"]["outside"] == 1
    assert data["metrics"]["edge_ratio"]["max"] == 1e30
    assert not data["passed"] and data["validity"]["invalid_ids"] == [1]
    # a statistic that is not a number is written as null, and NaN counts as outside
    q_nan = dataclasses.replace(q, skew=np.array([0.0, np.nan]))
    data = json.loads(to_json(summarize(mesh, quality=q_nan)))
    assert data["metrics"]["skew"]["outside"] == 1
    assert data["metrics"]["skew"]["max"] == 0.0  # NaN left out of the statistics
    all_nan = dataclasses.replace(q, skew=np.array([np.nan, np.nan]))
    assert json.loads(to_json(summarize(mesh, quality=all_nan)))["metrics"]["skew"]["median"] is None


def test_markdown(summary):
    text = render(summary, "md")
    assert text.startswith("# autoquad quality report: quad9 mesh")
    assert "**PASS**" in text
    assert "| scaled Jacobian | [0.3, 1] |" in text
    assert len(re.findall(r"^\| \d+ \| \d+ \|", text, flags=re.M)) == 10  # the worst-elements rows


def test_html_is_self_contained(ninegon, summary):
    text = render(summary, "html", mesh=ninegon)
    assert text.startswith("<!DOCTYPE html>")
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:|//)""", text)
    assert "<script" not in text
    images = re.findall(r'src="data:image/png;base64,([A-Za-z0-9+/=]+)"', text)
    assert len(images) == 2
    for data in images:
        picture = matplotlib.image.imread(io.BytesIO(base64.b64decode(data)), format="png")[..., :3]
        assert picture.std() > 0.05 and (picture < 0.9).any(axis=-1).mean() > 0.02
    assert text.count("<tr") >= 9 + 3 + 15 + 10
    with pytest.raises(OptionError, match="needs the mesh"):
        render(summary, "html")


def test_write_report_picks_the_format_from_the_suffix(tmp_path, ninegon):
    for suffix, marker in [(".json", '"schema"'), (".md", "# autoquad"), (".html", "<!DOCTYPE html>")]:
        write_report(ninegon, tmp_path / f"r{suffix}")
        assert marker in (tmp_path / f"r{suffix}").read_text()
    with pytest.raises(OptionError, match=r"\.html.*r\.txt"):
        format_of(tmp_path / "r.txt")


# ---- CLI --------------------------------------------------------------------------------------------


@pytest.fixture
def npz(tmp_path, ninegon):
    path = tmp_path / "m.npz"
    np.savez(path, points=ninegon.points, cells=ninegon.cells, kind=np.array(ninegon.kind))
    return path


def test_cli_report_exit_codes(npz, capsys):
    sj_min = quality(autoquad.mesh(NINE_GON, kind="quad9", divisions=2)).scaled_jacobian.min()
    assert main(["report", str(npz), "--format", "json", "--fail-below", str(sj_min - 0.01)]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["passed"] and data["mesh"]["kind"] == "quad9"
    assert main(["report", str(npz), "--fail-below", str(sj_min + 0.01)]) == 1
    captured = capsys.readouterr()
    assert "**FAIL" in captured.out and "scaled_jacobian >=" in captured.err
    assert main(["report", str(npz), "--threshold", "max_angle<=1"]) == 1


def test_cli_report_to_files(npz, tmp_path, capsys):
    assert main(["report", str(npz), "-o", str(tmp_path / "r.html")]) == 0
    assert (tmp_path / "r.html").read_text().startswith("<!DOCTYPE html>")
    assert "PASS" in capsys.readouterr().out
    assert main(["report", str(npz), "--format", "md", "-o", str(tmp_path / "r.txt")]) == 0
    assert (tmp_path / "r.txt").read_text().startswith("# autoquad quality report")


def test_cli_report_bad_inputs(tmp_path, capsys):
    broken = tmp_path / "broken.npz"
    np.savez(broken, points=np.zeros((3, 2)))
    assert main(["report", str(broken)]) == 2
    assert "expected an autoquad .npz mesh" in capsys.readouterr().err
    assert main(["report", str(tmp_path / "missing.npz"), "--threshold", "warp>1"]) == 2


def test_cli_mesh_writes_report_and_plot(tmp_path, capsys):
    polygon = tmp_path / "ninegon.geojson"
    polygon.write_text(json.dumps(shapely.geometry.mapping(shapely.Polygon(NINE_GON))))
    report, picture = tmp_path / "out" / "r.json", tmp_path / "out" / "m.png"
    args = ["mesh", str(polygon), "-o", str(tmp_path / "m.npz"), "--kind", "quad8", "--report", str(report), "--plot", str(picture)]
    assert main(args) == 0
    assert json.loads(report.read_text())["mesh"]["kind"] == "quad8"
    assert picture.stat().st_size > 5_000
    assert main([*args, "--fail-below", "0.99"]) == 1
    # the mesh file written by `autoquad mesh` reports the same mesh, coarse quads and all
    assert main(["report", str(tmp_path / "m.npz"), "-o", str(tmp_path / "again.json")]) == 0
    again = json.loads((tmp_path / "again.json").read_text())
    first = json.loads(report.read_text())
    assert again["mesh"] == first["mesh"] and again["metrics"] == first["metrics"]
    assert main(["report", str(polygon), "--format", "json"]) == 0
    assert '"kind": "quad4"' in capsys.readouterr().out
