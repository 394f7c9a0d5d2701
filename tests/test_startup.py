"""Start-up: ``import autoquad`` and the ``mesh`` command load only what meshing needs (which
modules get imported is asserted, never a time; the times are in benchmarks/startup.py)."""

import json
import subprocess
import sys

import numpy as np
import pytest

from autoquad.graph import components

HEAVY = ("matplotlib", "scipy", "autoquad.batch", "autoquad.report", "autoquad.io", "multiprocessing",
         "concurrent.futures", "PIL")


def loaded_after(code: str) -> set[str]:
    """Top modules and autoquad submodules in sys.modules after running ``code`` in a fresh interpreter."""
    script = code + "\nimport json, sys\nprint(json.dumps(sorted(sys.modules)))"
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True).stdout
    return set(json.loads(out.splitlines()[-1]))


def test_import_loads_only_the_meshing_path():
    loaded = loaded_after("import autoquad")
    assert {"numpy", "shapely", "triangle", "autoquad.api", "autoquad.check"} <= loaded
    assert not loaded & set(HEAVY), sorted(loaded & set(HEAVY))


def test_lazy_names_load_on_first_use():
    loaded = loaded_after(
        "import autoquad\n"
        "assert callable(autoquad.mesh_many) and callable(autoquad.write_report)\n"
        "assert autoquad.io.write and 'write_report' in dir(autoquad)\n"
        "import autoquad.report, autoquad.plot\n"
        "assert callable(autoquad.plot) and callable(autoquad.quality)  # functions, not modules"
    )
    assert {"autoquad.batch", "autoquad.report", "autoquad.io"} <= loaded
    with pytest.raises(AttributeError, match="no attribute 'nonsense'"):
        import autoquad

        autoquad.nonsense  # noqa: B018


def test_mesh_command_loads_only_what_it_needs(tmp_path):
    source = tmp_path / "small.wkt"
    source.write_text("POLYGON ((0 0, 2 0, 2 1, 1 1, 1 2, 0 2, 0 0))")
    target = tmp_path / "m.npz"
    loaded = loaded_after(f"from autoquad.cli import main\nassert main(['mesh', {str(source)!r}, '-o', {str(target)!r}]) == 0")
    assert target.is_file() and "autoquad.io.native" in loaded
    assert not loaded & {"matplotlib", "scipy", "autoquad.batch", "autoquad.report", "autoquad.io.vtu", "multiprocessing"}


def reference_components(n, a, b):
    """Components by depth-first search, labelled by their smallest vertex, in order."""
    neighbours = [[] for _ in range(n)]
    for u, v in zip(a.tolist(), b.tolist()):
        neighbours[u].append(v)
        neighbours[v].append(u)
    label = [-1] * n
    count = 0
    for start in range(n):
        if label[start] >= 0:
            continue
        stack, label[start] = [start], count
        while stack:
            for w in neighbours[stack.pop()]:
                if label[w] < 0:
                    label[w] = count
                    stack.append(w)
        count += 1
    return count, np.array(label, dtype=np.int64)


def test_components_match_a_depth_first_search():
    rng = np.random.default_rng(7)
    for n, e in [(0, 0), (1, 0), (5, 0), (10, 3), (200, 150), (500, 499), (1000, 3000)]:
        a, b = rng.integers(0, max(n, 1), e), rng.integers(0, max(n, 1), e)
        count, label = components(n, a, b)
        want_count, want = reference_components(n, a, b)
        assert count == want_count and np.array_equal(label, want)


def test_components_of_a_long_shuffled_chain_take_few_rounds():
    order = np.random.default_rng(3).permutation(100_000)
    count, label = components(len(order), order[:-1], order[1:])
    assert count == 1 and not label.any()
