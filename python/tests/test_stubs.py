"""The type stubs name what the modules have, and help() shows documentation for each of it."""

from __future__ import annotations

import ast
import inspect
import pydoc
from pathlib import Path

import lumen_rt as lumen
from lumen_rt import _lumen

PACKAGE = Path(lumen.__file__).parent


def stub_names(stub: Path, cls: str | None = None) -> set[str]:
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
    return names


def public(obj) -> set[str]:
    return {n for n in dir(obj) if not n.startswith("_")}


def test_the_installed_package_is_typed():
    assert (PACKAGE / "py.typed").exists()
    assert (PACKAGE / "__init__.pyi").exists() and (PACKAGE / "_lumen.pyi").exists()


def test_the_stubs_name_the_api():
    stub = PACKAGE / "__init__.pyi"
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
