"""The benchmark runner: its measures equal the library's, it runs end to end, adapters work."""

import json
import sys
import types

import numpy as np
import pytest
from benchmarks import cases as bench_cases
from benchmarks import run
from benchmarks.evaluate import polyline_distance

import pathstop


def test_polyline_distance_equals_path_deviation():
    rng = np.random.default_rng(0)
    for n_axes in (1, 3, 6):
        polyline = np.cumsum(rng.normal(size=(60, n_axes)), axis=0)
        polyline[10] = polyline[9]  # a zero-length segment
        points = polyline[5:40] + rng.normal(scale=0.3, size=(35, n_axes))
        np.testing.assert_allclose(
            polyline_distance(points, polyline),
            pathstop.path_deviation(points, polyline),
            rtol=1e-12,
            atol=1e-14,
        )
    one = np.zeros((1, 2))
    np.testing.assert_allclose(polyline_distance(np.ones((2, 2)), one), [2**0.5] * 2)


def test_benchmark_runs_end_to_end(tmp_path):
    assert (
        run.main(["--cases", "12", "--timing-stops", "2", "--jobs", "1", "--out", str(tmp_path)])
        == 0
    )
    data = json.loads((tmp_path / "results.json").read_text())
    methods = set(data["methods"])
    assert {"ali", "ali-paper", "dpi", "classic"} <= methods
    assert set(data["summary"]["corpus"]) == methods
    assert sum(s["stops"] for s in data["summary"]["corpus"].values()) == 12 * len(methods)
    assert "ali" in data["timing"]["per_method"]
    text = (tmp_path / "RESULTS.md").read_text()
    assert "## Targets" in text and "## The paper's methods on the corpus" in text
    assert "## Targets of `ali` on the corpus" in text and data["targets_ali"]
    assert (tmp_path / "stop_time_ratio.png").stat().st_size > 0
    assert (tmp_path / "path_deviation.png").stat().st_size > 0


def test_scenarios_are_skipped_with_a_note_when_missing(monkeypatch):
    monkeypatch.setitem(sys.modules, "pathstop.scenarios", None)
    found, notes = bench_cases.scenario_cases()
    assert found == [] and "not importable" in notes[0]


def test_scenarios_are_included_when_importable(monkeypatch):
    limits = pathstop.Limits([5.0, 5.0], [50.0, 50.0], cycle_time=0.004)
    t = np.arange(300) * 0.004
    q = np.stack([0.1 * t**2, 0.05 * t**2], axis=1)
    module = types.ModuleType("pathstop.scenarios")
    module.blended_lin = lambda: types.SimpleNamespace(q_desired=q, limits=limits, triggers=[50])
    module.sine_overlay = lambda: (q, limits)
    monkeypatch.setitem(sys.modules, "pathstop.scenarios", module)
    found, notes = bench_cases.scenario_cases()
    names = [c.name for c in found]
    assert "blended_lin@50" in names  # its own trigger, and eight spread along the motion
    assert sum(name.startswith("blended_lin@") for name in names) == 9
    assert sum(name.startswith("sine_overlay@") for name in names) == 8
    assert any("evenly spaced" in note for note in notes)


def test_tcp_adapter(monkeypatch):
    monkeypatch.setitem(sys.modules, "pathstop.kinematics", None)
    tcp, note = bench_cases.tcp_function()
    assert tcp is None and "skipped" in note

    class FakeRobot:
        def tcp_positions(self, q):
            return np.asarray(q)[:, :3]

    module = types.ModuleType("pathstop.kinematics")
    module.KR16 = FakeRobot
    monkeypatch.setitem(sys.modules, "pathstop.kinematics", module)
    tcp, _ = bench_cases.tcp_function()
    assert tcp is not None
    np.testing.assert_array_equal(tcp(np.ones((4, 6))), np.ones((4, 3)))


@pytest.mark.parametrize("value", [None, float("nan")])
def test_format_of_missing_values(value):
    from benchmarks.report import fmt

    assert fmt(value) == "–"


def test_benchmark_without_ruckig_says_so_and_runs_the_rest(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "ruckig", None)
    argv = ["--cases", "6", "--timing-stops", "1", "--jobs", "1", "--no-plots"]
    assert run.main([*argv, "--out", str(tmp_path)]) == 0
    data = json.loads((tmp_path / "results.json").read_text())
    assert not any("ruckig" in m for m in data["methods"])
    assert any("Ruckig is not installed" in note for note in data["notes"])
    assert "classic" in data["summary"]["corpus"]


def test_timing_harness_times_every_braking_step_and_nothing_else():
    from benchmarks import timing

    corpus = [c for c in bench_cases.corpus_cases(60, 0) if c.q_desired.shape[1] == 6]
    triggers = set()
    for case in corpus[:6]:
        timed = timing._time_online(pathstop.Stopper(case.limits, method="ali"), case)
        offline = pathstop.simulate_stop(case.q_desired, case.trigger, case.limits, method="ali")
        # one sample per cycle from the trigger to the cycle that reaches standstill
        assert len(timed) == offline.stop_index - case.trigger + 1
        assert all(t > 0 for t in timed)
        triggers.add(case.trigger > timing._FOLLOW_CYCLES)
    assert triggers == {True, False}  # both the follow() shortcut and update()-only histories
