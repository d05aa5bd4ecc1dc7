"""Every ```python block of the docs pages and of the README runs.

The blocks of one page run in order in one namespace, as a reader would paste them, in a
temporary directory (so that files they write go nowhere). A block fenced as ``python`` is a
promise that it runs; text that is not meant to run is fenced as ``text``, ``console`` or
``json``. Examples keep their settings small, so that all of them take seconds.
"""

import os
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
BLOCK = re.compile(r"^```python\n(.*?)^```", re.M | re.S)


def python_blocks(text: str) -> list[str]:
    """The ```python blocks of a Markdown text, in order."""
    return [m.group(1) for m in BLOCK.finditer(text)]


def test_the_extractor_finds_blocks_and_only_python_ones():
    text = "a\n```python\nx = 1\n```\n```text\nnot code\n```\n```python\ny = x + 1\n```\n"
    assert python_blocks(text) == ["x = 1\n", "y = x + 1\n"]


def test_the_readme_and_the_getting_started_page_have_examples():
    assert python_blocks((ROOT / "README.md").read_text())
    assert python_blocks((ROOT / "docs" / "getting-started.md").read_text())


@pytest.mark.parametrize(
    "page", [p for p in PAGES if python_blocks(p.read_text())], ids=lambda p: p.name
)
def test_the_examples_of_a_page_run(page, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    namespace: dict[str, object] = {"__name__": "__docs__"}
    for number, block in enumerate(python_blocks(page.read_text()), start=1):
        code = compile(block, f"{page.name}, python block {number}", "exec")
        exec(code, namespace)  # noqa: S102 - the docs' own examples
    assert os.getcwd() == str(tmp_path)
