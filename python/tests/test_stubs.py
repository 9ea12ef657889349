"""The annotations name what the modules have (the package's own in `__init__.py`, the native
module's in its one stub file), and help() shows documentation for each of it."""

from __future__ import annotations

import ast
import inspect
import pydoc
import subprocess
import sys
from pathlib import Path

import lumen_rt as lumen
from lumen_rt import _lumen

PACKAGE = Path(lumen.__file__).parent


def stub_names(stub: Path, cls: str | None = None) -> set[str]:
    """The names a module's (or one of its classes') source declares to a type checker."""
    tree = ast.parse(stub.read_text())
    body = tree.body
    if cls is not None:
        body = next(n.body for n in tree.body if isinstance(n, ast.ClassDef) and n.name == cls)
    names = set()
    for node in body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            names.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            names.add(node.target.id)
        elif isinstance(node, ast.Assign):
            names.update(t.id for t in node.targets if isinstance(t, ast.Name))
        elif isinstance(node, ast.ImportFrom):
            names.update(a.asname or a.name for a in node.names)
        elif isinstance(node, ast.If) and ast.unparse(node.test) == "TYPE_CHECKING":
            names.update(a.asname or a.name for n in node.body if isinstance(n, ast.ImportFrom) for a in n.names)
    return names


def public(obj) -> set[str]:
    return {n for n in dir(obj) if not n.startswith("_")}


def test_the_installed_package_is_typed():
    assert (PACKAGE / "py.typed").exists()
    # One stub file, the native module's: the package's own code carries its annotations.
    assert not (PACKAGE / "__init__.pyi").exists() and (PACKAGE / "_lumen.pyi").exists()


def test_the_stubs_name_the_api():
    stub = PACKAGE / "__init__.py"
    assert set(lumen.__all__) <= stub_names(stub)
    for cls in ("Scene", "Material", "Materials", "Light", "Lights", "Camera"):
        real = public(getattr(lumen, cls)) - public(object)
        # Mapping and Sequence bring their own helpers (keys, index, ...), which need no stub.
        inherited = public(getattr(lumen, cls).__mro__[1]) if cls in ("Materials", "Lights") else set()
        assert real - inherited <= stub_names(stub, cls), cls
    assert "_repr_png_" in stub_names(stub, "Scene")
    native = PACKAGE / "_lumen.pyi"
    assert public(_lumen) - {"lumen"} <= stub_names(native)
    assert public(_lumen.Session) == stub_names(native, "Session")


def test_help_shows_the_api():
    text = pydoc.render_doc(lumen, renderer=pydoc.plaintext)
    for name in ("load", "Scene", "render_aovs", "add_mesh", "SceneError"):
        assert name in text
    for name in ("render", "render_aovs", "probe", "to_dict", "from_dict", "save", "add_mesh", "_repr_png_"):
        assert inspect.getdoc(getattr(lumen.Scene, name)), name
    for name in public(_lumen.Session):
        assert inspect.getdoc(getattr(_lumen.Session, name)), name
    assert "command line" in inspect.getdoc(lumen.SceneError)
    assert issubclass(lumen.SceneError, ValueError)


def test_a_type_checker_reads_the_package(tmp_path):
    # What a user's checker sees, from the installed package: the annotations of __init__.py
    # (no stub beside it) and the native module's stub. Fields are typed, unknown ones errors.
    script = tmp_path / "use.py"
    script.write_text(
        "import lumen_rt as lumen\n"
        "s = lumen.load('scene.ron')\n"
        "reveal_type(s.materials['m'].diffuse)\n"
        "reveal_type(s.lights[0].cutoff)\n"
        "reveal_type(s.camera.eye)\n"
        "reveal_type(s.render())\n"
        "reveal_type(lumen.AOVS)\n"
        "reveal_type(lumen.Inspector(s).generation)\n"
        "s.materials['m'].nonexistent\n"
    )
    run = subprocess.run(
        [sys.executable, "-m", "mypy", "--no-incremental", "--cache-dir", "cache", "use.py"],
        capture_output=True, text=True, cwd=tmp_path,
    )
    lines = [l.split(": ", 1)[1] for l in run.stdout.splitlines() if l.startswith("use.py:")]
    assert lines[:3] == [
        'note: Revealed type is "tuple[float, float, float]"',
        'note: Revealed type is "float"',
        'note: Revealed type is "tuple[float, float, float]"',
    ], run.stdout
    assert "32Bit" in lines[3] or "float32" in lines[3], run.stdout
    assert lines[4:] == [
        'note: Revealed type is "tuple[str, ...]"',
        'note: Revealed type is "int"',
        'error: "Material" has no attribute "nonexistent"  [attr-defined]',
    ], run.stdout
    assert run.returncode == 1, run.stdout
