"""The version has one source: ``pyproject.toml``; ``pathstop.__version__`` reads it."""

import re
from importlib.metadata import version
from pathlib import Path

import pathstop

ROOT = Path(__file__).resolve().parent.parent


def test_version_of_the_package_is_the_one_of_pyproject():
    pyproject = (ROOT / "pyproject.toml").read_text()
    declared = re.search(r'^version = "([^"]+)"', pyproject, re.M)
    assert declared is not None
    assert pathstop.__version__ == declared.group(1) == version("pathstop")


def test_the_changelog_has_a_section_for_this_version():
    text = (ROOT / "CHANGELOG.md").read_text()
    assert re.search(rf"^## \[{re.escape(pathstop.__version__)}\] - \d{{4}}-\d\d-\d\d$", text, re.M)
