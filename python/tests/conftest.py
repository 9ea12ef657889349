"""Shared fixtures: the real ``lumen`` binary, its output files, and independent readers.

Every expected value in these tests is what the command line itself writes (EXR values read by
the OpenEXR package, PNG bytes, the probe's JSON), never what the package computes.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import OpenEXR
import pytest

ROOT = Path(__file__).resolve().parents[2]
SCENES = ROOT / "scenes"
SHOWCASE = SCENES / "showcase.ron"


def lumen_bin() -> Path:
    """The ``lumen`` binary: ``$LUMEN_BIN``, else the workspace's debug or release build."""
    env = os.environ.get("LUMEN_BIN")
    if env:
        return Path(env)
    for profile in ("debug", "release"):
        candidate = ROOT / "target" / profile / "lumen"
        if candidate.exists():
            return candidate
    found = shutil.which("lumen")
    if found:
        return Path(found)
    pytest.fail("no lumen binary: build it (cargo build) or set LUMEN_BIN")


def run_lumen(*args: object, cwd: Path | None = None, check: bool = True) -> subprocess.CompletedProcess:
    """Runs ``lumen ARGS`` and returns the finished process (text output)."""
    cmd = [str(lumen_bin()), *map(str, args)]
    done = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
    if check and done.returncode != 0:
        raise AssertionError(f"{' '.join(cmd)} failed ({done.returncode}):\n{done.stderr}")
    return done


def read_exr(path: Path) -> np.ndarray:
    """The RGB values of an EXR file, float32 (H, W, 3), as the OpenEXR library reads them."""
    with OpenEXR.File(str(path)) as f:
        return np.array(f.channels()["RGB"].pixels, dtype=np.float32)


def same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    """Whether two float32 arrays hold the same bits (so -0.0 and NaNs count exactly)."""
    a = np.ascontiguousarray(a, dtype=np.float32)
    b = np.ascontiguousarray(b, dtype=np.float32)
    return a.shape == b.shape and np.array_equal(a.view(np.uint32), b.view(np.uint32))


def cli_exr(tmp: Path, scene: Path, *flags: object, name: str = "out") -> np.ndarray:
    """``lumen render SCENE -o OUT.exr FLAGS`` read back."""
    out = tmp / f"{name}.exr"
    run_lumen("render", scene, "-o", out, "--quiet", *flags)
    return read_exr(out)


@pytest.fixture(scope="session")
def showcase_exr(tmp_path_factory) -> np.ndarray:
    """The showcase as ``lumen render`` writes it with no options."""
    return cli_exr(tmp_path_factory.mktemp("cli"), SHOWCASE)


@pytest.fixture()
def python() -> str:
    """The interpreter running the tests (for child processes)."""
    return sys.executable
