"""Without the robots or rosbags extra the package imports and says which extra to install."""

import subprocess
import sys

import pytest

import pathstop
from pathstop.bags import read_bag_program
from pathstop.robots import from_urdf


def test_without_pinocchio_the_extra_is_named(monkeypatch):
    monkeypatch.setitem(sys.modules, "pinocchio", None)
    with pytest.raises(pathstop.MissingExtraError, match=r"pip install pathstop\[robots\]"):
        from_urdf("any.urdf", "tool0")


def test_without_rosbags_the_extra_is_named(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "rosbags", None)
    monkeypatch.setitem(sys.modules, "rosbags.highlevel", None)
    with pytest.raises(pathstop.MissingExtraError, match=r"pip install pathstop\[rosbags\]"):
        read_bag_program(tmp_path, "/plan")


def test_importing_pathstop_imports_neither_extra():
    code = (
        "import sys, pathstop, pathstop.robots, pathstop.bags, pathstop.cli_map; "
        "print(sorted(m for m in ('pinocchio', 'rosbags') if m in sys.modules))"
    )
    printed = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert printed.returncode == 0, printed.stderr
    assert printed.stdout.strip() == "[]"
