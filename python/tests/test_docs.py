"""docs/python.md's code runs as written, and python/examples/light_sweep.py makes its sheet.

``python python/tests/test_docs.py --write`` runs the page's code blocks in order and saves
the figure they draw as docs/images/python-walkthrough.png.
"""

from __future__ import annotations

import os
import re
import shutil
import struct
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PAGE = ROOT / "docs" / "python.md"
FIGURE = "python-walkthrough.png"


def blocks() -> list[str]:
    return re.findall(r"```python\n(.*?)```", PAGE.read_text(), flags=re.S)


def run_page(folder: Path) -> dict:
    """Runs every code block of the page in one namespace, in `folder` (with scenes/ in it)."""
    import matplotlib

    matplotlib.use("Agg")
    (folder / "scenes").symlink_to(ROOT / "scenes")
    cwd = os.getcwd()
    namespace: dict = {}
    try:
        os.chdir(folder)
        for code in blocks():
            exec(compile(code, str(PAGE), "exec"), namespace)
    finally:
        os.chdir(cwd)
    return namespace


def png_size(path: Path) -> tuple[int, int]:
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and data[12:16] == b"IHDR"
    return struct.unpack(">II", data[16:24])


def test_the_walkthrough_runs_and_draws_its_figure(tmp_path):
    ns = run_page(tmp_path)
    assert (tmp_path / FIGURE).exists()
    scene = ns["scene"]
    # The page's claims: edits and the sweep never rebuilt the geometry.
    assert scene.rebuilds["geometry"] == ns["before"]["geometry"]
    # One light edit, six sweep steps and the reset, each rebuilding the light list once.
    assert scene.rebuilds["lights"] == ns["before"]["lights"] + 1 + 6 + 1
    assert ns["img"].shape == (360, 640, 3) and ns["small"].shape == (180, 320, 3)
    assert "diffuse.L1" in ns["layers"]


def test_the_example_makes_a_contact_sheet(tmp_path):
    out = tmp_path / "sweep.png"
    script = ROOT / "python" / "examples" / "light_sweep.py"
    done = subprocess.run(
        [sys.executable, str(script), "-o", str(out), "--frames", "6", "--columns", "3", "--size", "96x54"],
        capture_output=True, text=True, check=True,
    )
    assert png_size(out) == (3 * 96 + 2 * 4, 2 * 54 + 4)
    assert "'geometry': 1" in done.stdout and "'lights': 6" in done.stdout


if __name__ == "__main__":
    if sys.argv[1:] != ["--write"]:
        sys.exit(__doc__)
    with tempfile.TemporaryDirectory() as tmp:
        run_page(Path(tmp))
        shutil.copy(Path(tmp) / FIGURE, ROOT / "docs" / "images" / FIGURE)
    print(f"wrote docs/images/{FIGURE}")
