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
