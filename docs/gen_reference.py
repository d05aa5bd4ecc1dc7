"""Generate the API reference pages of the docs site from the package itself.

Run by the ``gen-files`` plugin of ``mkdocs build`` (``mkdocs.yml``). Every public module of
``pathstop`` (a module or package whose dotted name has no part starting with ``_``) gets a page
``reference/<dotted name>.md`` with its mkdocstrings directive, and ``reference/SUMMARY.md``
(read by the ``literate-nav`` plugin) lists them, so a module added to the package gets a page
without editing this script or ``mkdocs.yml``. The index page lists every name of
``pathstop.__all__`` with a link to where it is documented.
"""

from __future__ import annotations

import ast
from pathlib import Path

import mkdocs_gen_files

SRC = Path(__file__).resolve().parent.parent / "src"
PACKAGE = SRC / "pathstop"


def public_modules() -> list[str]:
    """Dotted names of the public modules and packages of ``pathstop``, sorted."""
    names = []
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = list(path.relative_to(SRC).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        if parts[-1] == "__main__" or any(p.startswith("_") for p in parts):
            continue
        names.append(".".join(parts))
    return sorted(names)


def _module_file(module: str) -> Path:
    """The source file of a module or package of ``pathstop``."""
    base = SRC.joinpath(*module.split("."))
    return base / "__init__.py" if base.is_dir() else base.with_suffix(".py")


def defining_module(module: str, name: str) -> str:
    """The module that defines ``name``, following ``from X import name`` from ``module``."""
    tree = ast.parse(_module_file(module).read_text(encoding="utf-8"))
    for node in tree.body:
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("pathstop"):
            for alias in node.names:
                if (alias.asname or alias.name) == name:
                    submodule = f"{node.module}.{alias.name}"
                    if _module_file(submodule).is_file():  # ``from pathstop import bags``
                        return submodule
                    return defining_module(node.module, alias.name)
    return module


def top_level_exports() -> list[tuple[str, str]]:
    """``(name, module that defines it)`` for every name of ``pathstop.__all__``."""
    tree = ast.parse((PACKAGE / "__init__.py").read_text(encoding="utf-8"))
    exported: list[str] = []
    for node in tree.body:
        if isinstance(node, ast.Assign) and any(
            isinstance(t, ast.Name) and t.id == "__all__" for t in node.targets
        ):
            exported = list(ast.literal_eval(node.value))
    return [(name, defining_module("pathstop", name)) for name in exported]


def module_page(name: str) -> str:
    """The Markdown of one module's reference page."""
    return f"# `{name}`\n\n::: {name}\n"


def index_page(exports: list[tuple[str, str]]) -> str:
    """The reference's first page: the top-level names and where each is documented."""
    lines = [
        "# API reference",
        "",
        "Everything a user needs is importable from `pathstop` itself. The pages of this",
        "section are generated from the docstrings of the package (numpydoc style), one page",
        "per public module; the table lists the names of `pathstop.__all__` and the module",
        "that defines each.",
        "",
        "::: pathstop",
        "    options:",
        "      members: false",
        "      show_root_heading: false",
        "      show_root_toc_entry: false",
        "",
        "| name | defined in |",
        "|---|---|",
    ]
    for name, module in exports:
        target = f"{module}.{name}" if module != "pathstop" else f"pathstop.{name}"
        if module == f"pathstop.{name}":  # a submodule exported by name: its own page
            target = module
        if name == "__version__":
            lines.append("| `__version__` | [`pathstop`](pathstop.md) |")
            continue
        lines.append(f"| [`{name}`][{target}] | [`{module}`]({module}.md) |")
    return "\n".join(lines) + "\n"


def main() -> None:
    """Write the pages and the navigation of the reference."""
    nav = mkdocs_gen_files.Nav()
    nav["Overview"] = "index.md"
    for name in public_modules():
        parts = name.split(".")
        nav[tuple(parts)] = f"{name}.md"
        with mkdocs_gen_files.open(f"reference/{name}.md", "w") as page:
            page.write(module_page(name))
        mkdocs_gen_files.set_edit_path(f"reference/{name}.md", "../gen_reference.py")
    with mkdocs_gen_files.open("reference/index.md", "w") as page:
        page.write(index_page(top_level_exports()))
    with mkdocs_gen_files.open("reference/SUMMARY.md", "w") as summary:
        summary.writelines(nav.build_literate_nav())


if __name__ in {"<run_path>", "__main__"}:  # run by mkdocs-gen-files; importable by tests
    main()
