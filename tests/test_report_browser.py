"""The HTML report in a real headless browser (Debian's chromium): loads cleanly, renders its pictures.

Skipped only when chromium is missing outside CI; in CI (the CI environment variable set) a missing
chromium fails the test, since `.ci/run` installs it.
"""

import os
import shutil
import subprocess

import matplotlib.image
import numpy as np
import pytest
from quad_meshes import NINE_GON

import autoquad
from autoquad.report import write_report

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
FLAGS = [
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
]


def chromium(tmp_path, *args):
    if CHROMIUM is None:
        if os.environ.get("CI"):
            pytest.fail("chromium is not installed (CI must have it: .ci/run installs it)")
        pytest.skip("chromium is not installed (not in CI)")
    profile = tmp_path / "profile"
    return subprocess.run(
        [CHROMIUM, *FLAGS, f"--user-data-dir={profile}", *args],
        capture_output=True, text=True, timeout=120, check=False,
    )


def test_html_report_loads_and_renders_in_chromium(tmp_path):
    mesh = autoquad.mesh(NINE_GON, kind="quad9", divisions=3)
    page = tmp_path / "report.html"
    summary = write_report(mesh, page, thresholds=["scaled_jacobian>=0.2"])
    url = page.as_uri()

    dom = chromium(tmp_path, "--dump-dom", url)
    assert dom.returncode == 0, dom.stderr[-2000:]
    assert "autoquad quality report: quad9 mesh" in dom.stdout
    assert dom.stdout.count('src="data:image/png;base64,') == 2
    assert ("PASS" if summary["passed"] else "FAIL") in dom.stdout

    shot = tmp_path / "shot.png"
    run = chromium(tmp_path, f"--screenshot={shot}", "--window-size=1200,2000", "--enable-logging=stderr", "--v=0", url)
    assert run.returncode == 0, run.stderr[-2000:]
    # console messages (JS errors) and failed loads would be logged here
    console = [line for line in run.stderr.splitlines() if "CONSOLE" in line or "net::ERR" in line]
    assert console == []

    image = matplotlib.image.imread(shot)[..., :3]
    assert image.shape[:2] == (2000, 1200)
    assert (image < 0.9).any(axis=-1).mean() > 0.05  # not a blank page
    # the pictures rendered: the red-yellow-green mesh colouring shows up as saturated pixels,
    # which the page's text and tables (dark grey on white / light blue) never have
    saturation = image.max(axis=-1) - image.min(axis=-1)
    assert (saturation > 0.35).mean() > 0.02
    assert np.unique((image[::10, ::10] * 15).round(), axis=0).shape[0] > 20
