"""Project hygiene: no file names a folder of one machine; shared material is cited relatively."""

import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
ROOT_FOLDERS = ("work", "home", "root", "Users", "mnt", "tmp")  # top folders of one machine
MACHINE_PATH = re.compile(r"(?<![\w.])/(?:" + "|".join(ROOT_FOLDERS) + r")/[\w.-]+")


def _tracked_text_files() -> list[Path]:
    try:
        out = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("not a git checkout: the tracked files are unknown")
    files = [ROOT / name for name in out.splitlines()]
    return [f for f in files if f.is_file() and f.suffix not in {".png", ".npz", ".h5"} and f.stat().st_size < 4_000_000]


def test_no_machine_paths_in_tracked_files():
    hits = []
    for path in _tracked_text_files():
        text = path.read_text(encoding="utf-8", errors="ignore")
        hits += [f"{path.relative_to(ROOT)}: {m.group(0)}" for m in MACHINE_PATH.finditer(text)]
    assert not hits, "machine paths (refer to ../shared/... instead):\n" + "\n".join(hits[:20])


def test_the_pattern_finds_a_machine_path():
    assert MACHINE_PATH.search("see " + "/".join(["", ROOT_FOLDERS[0], "shared", "seed", "paper.txt"]))  # built: this file is tracked too
    assert not MACHINE_PATH.search("see ../shared/seed/ and https://example.org" + "/".join(["", ROOT_FOLDERS[0], "x"]))
