"""The examples run as a user would run them, with fast settings."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

import pathstop

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def load(name):
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def needs(*modules):
    for module in modules:
        pytest.importorskip(module)
    if importlib.util.find_spec("cmeel") is None:
        pytest.skip("example-robot-data (the `examples` extra) is not installed")


def test_ur5_stop_map_from_a_bag(tmp_path, capsys):
    needs("pinocchio", "rosbags")
    example = load("ur5_stop_map_from_bag")
    stop_map = example.main(["--out", str(tmp_path), "--every", "7", "--workers", "1"])
    printed = capsys.readouterr().out
    n_cycles = int(np.ceil(2.35 / 0.008 - 1e-9)) + 1
    assert f"plan of {n_cycles} cycles" in printed
    assert stop_map.n_triggers == len(range(1, n_cycles, 7))
    assert np.all(stop_map.clean)
    assert stop_map.tcp_distance.max() > 0.01
    assert (tmp_path / "ur5_map.csv").read_text().count("\n") == stop_map.n_triggers + 1
    assert (tmp_path / "ur5_plan" / "metadata.yaml").is_file()


def test_panda_online_loop(capsys):
    needs("pinocchio")
    example = load("panda_online_loop")
    result = example.main(["--cycles", "1200", "--trigger", "400"])
    printed = capsys.readouterr().out
    assert result.status is pathstop.StopStatus.STOPPED
    report = result.check()
    assert report.ok and report.max_path_deviation < 1e-6
    assert "within limits: True" in printed and "rebound: False" in printed
