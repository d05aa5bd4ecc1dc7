"""The API reference covers the package: every public module gets a page, every exported name
is defined in one of them, and the generator's pages name real objects."""

import importlib
import importlib.util
import inspect
import pkgutil
from pathlib import Path

import pytest

import pathstop

pytest.importorskip("mkdocs_gen_files")  # the docs extra

ROOT = Path(__file__).resolve().parent.parent
spec = importlib.util.spec_from_file_location("gen_reference", ROOT / "docs" / "gen_reference.py")
assert spec is not None and spec.loader is not None
gen_reference = importlib.util.module_from_spec(spec)
spec.loader.exec_module(gen_reference)


def _walked_public_modules() -> set[str]:
    found = {"pathstop"}
    for info in pkgutil.walk_packages(pathstop.__path__, "pathstop."):
        parts = info.name.split(".")
        if not any(p.startswith("_") for p in parts):
            found.add(info.name)
    return found


def test_every_public_module_gets_a_page():
    assert set(gen_reference.public_modules()) == _walked_public_modules()


def test_every_module_with_a_page_has_a_docstring():
    for name in gen_reference.public_modules():
        assert (importlib.import_module(name).__doc__ or "").strip(), name


def test_every_exported_name_is_defined_in_a_module_with_a_page():
    pages = set(gen_reference.public_modules())
    exports = gen_reference.top_level_exports()
    assert [name for name, _ in exports] == list(pathstop.__all__)
    for name, module in exports:
        assert module in pages, (name, module)
        obj = getattr(pathstop, name)
        if inspect.isclass(obj) or inspect.isfunction(obj):
            assert obj.__module__ == module, (name, obj.__module__, module)
            assert (obj.__doc__ or "").strip(), name


def test_a_module_added_to_the_package_would_get_a_page(tmp_path, monkeypatch):
    package = tmp_path / "src" / "pathstop"
    (package / "robots").mkdir(parents=True)
    for rel in ("__init__.py", "robots/__init__.py", "robots/urdf.py", "_private.py"):
        (package / rel).write_text('"""A module."""\n')
    monkeypatch.setattr(gen_reference, "SRC", tmp_path / "src")
    monkeypatch.setattr(gen_reference, "PACKAGE", package)
    assert gen_reference.public_modules() == ["pathstop", "pathstop.robots", "pathstop.robots.urdf"]
