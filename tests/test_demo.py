"""`pathstop demo` end to end (short variant), the summary's keys, the figures, and honesty."""

import json
import sys

import numpy as np
import pytest

import pathstop
from pathstop.cli import main
from pathstop.demo import DEMO_METHODS, FIGURES, run_demo, stop_metrics
from pathstop.kinematics import tcp_deviation
from pathstop.scenarios import blended_lin

METRIC_KEYS = {
    "stop_steps",
    "max_acc_ratio",
    "max_jerk_ratio",
    "max_joint_deviation",
    "max_tcp_deviation_mm",
    "final_tcp_deviation_mm",
    "rebound",
    "trigger",
}
SHORT_METHODS = ("dpi", "ali-paper")


@pytest.fixture(scope="module")
def short_demo(tmp_path_factory):
    """The demo through the command line, with two of the three methods (the short variant)."""
    out = tmp_path_factory.mktemp("demo")
    code = main(["demo", "--out", str(out), "--methods", *SHORT_METHODS])
    return code, out


def test_demo_runs_end_to_end_and_writes_summary_and_figures(short_demo):
    code, out = short_demo
    assert code == 0
    summary = json.loads((out / "summary.json").read_text())
    assert set(summary["experiments"]) == {"blend", "sine"}
    for name in ("blend", "sine"):
        assert set(summary["experiments"][name]) == set(SHORT_METHODS)
        for metrics in summary["experiments"][name].values():
            assert METRIC_KEYS <= set(metrics)
            assert isinstance(metrics["rebound"], bool)
            assert metrics["trigger"] == summary["scenarios"][name]["trigger"]
    for key, name in FIGURES.items():
        png = out / name
        assert summary["figures"][key] == name
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert png.stat().st_size > 20_000  # a drawn figure, not an empty canvas


def test_summary_has_every_method_and_the_required_keys():
    summary = run_demo(None, figures=False)
    for name in ("blend", "sine"):
        assert list(summary["experiments"][name]) == list(DEMO_METHODS)
        for metrics in summary["experiments"][name].values():
            assert METRIC_KEYS <= set(metrics)
    json.dumps(summary)  # serialisable as it is


def test_metrics_are_those_of_the_stop():
    scenario = blended_lin()
    result = pathstop.simulate_stop(scenario.q, scenario.trigger, scenario.limits, method="dpi")
    metrics = stop_metrics(scenario, result)
    report = pathstop.check_limits(result.q, scenario.limits, start=scenario.trigger)
    assert metrics["stop_steps"] == result.stop_index - scenario.trigger
    assert metrics["max_acc_ratio"] == report.max_acc_ratio
    assert metrics["max_jerk_ratio"] == report.max_jerk_ratio
    # TCP deviation over the whole stop, recomputed point by point against the desired TCP path
    tcp = scenario.robot.tcp_positions(result.q[scenario.trigger :])
    desired = scenario.robot.tcp_positions(scenario.q)
    brute = [
        min(
            np.linalg.norm(
                p - (a + np.clip(np.dot(p - a, b - a) / np.dot(b - a, b - a), 0, 1) * (b - a))
            )
            for a, b in zip(desired[:-1], desired[1:])
        )
        for p in tcp
    ]
    assert metrics["max_tcp_deviation_mm"] == pytest.approx(1e3 * max(brute), rel=1e-9)
    assert metrics["final_tcp_deviation_mm"] == pytest.approx(1e3 * brute[-1], rel=1e-9)
    np.testing.assert_allclose(
        tcp_deviation(scenario.robot, result.q[scenario.trigger :], scenario.q),
        brute,
        rtol=1e-9,
        atol=1e-15,
    )


def test_the_paper_phenomenon_dpi_leaves_the_blend_and_ali_does_not(short_demo):
    summary = json.loads((short_demo[1] / "summary.json").read_text())
    blend = summary["experiments"]["blend"]
    # ALI commands lie on the joint polyline; its TCP image is within the chord sag of the
    # 4 mm-spaced TCP samples (well below 0.01 mm); DPI cuts the corner (paper: almost 5 mm).
    assert blend["ali-paper"]["max_tcp_deviation_mm"] < 0.01
    assert blend["dpi"]["final_tcp_deviation_mm"] > 0.1


def test_table_is_printed(capsys):
    assert main(["demo", "--no-figures", "--methods", "dpi"]) == 0
    printed = capsys.readouterr().out
    assert "blend" in printed and "sine" in printed and "dpi" in printed
    assert "desired trajectory uses at most" in printed


def test_plotting_without_matplotlib_names_the_extra(monkeypatch, tmp_path):
    from pathstop import plotting

    scenario = blended_lin()
    result = pathstop.simulate_stop(scenario.q, scenario.trigger, scenario.limits, method="dpi")
    for name in [m for m in sys.modules if m == "matplotlib" or m.startswith("matplotlib.")]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    with pytest.raises(pathstop.MissingExtraError, match=r"pathstop\[plot\]"):
        plotting.plot_tcp_stop(scenario, {"dpi": result}, tmp_path / "x.png", "title")


def test_speed_and_separation_stays_on_the_path_within_the_limits():
    from pathstop.speed_demo import run_separation, separation_metrics

    run = run_separation()
    metrics = separation_metrics(run)
    ali = metrics["ali"]
    assert ali["max_acc_ratio"] <= 1.0 + 1e-6 and ali["max_jerk_ratio"] <= 1.0 + 1e-6
    assert ali["max_tcp_deviation_mm"] < 0.05  # the curve through the samples vs the polyline
    assert None not in ali["cycles_to_targets"]  # 30 %, standstill, full speed: each reached
    assert ali["ends_at_program_end"]
    speed = run.speed["ali"]
    slow, stop, resume = (k for k, _ in run.events)
    reached = slow + ali["cycles_to_targets"][0]
    assert np.all(speed[reached:stop] == 0.3)
    assert np.all(np.diff(speed[slow : reached + 1]) <= 0.0)  # down to 30 % without undershoot
    if "ruckig-sync" in metrics:
        assert metrics["ruckig-sync"]["max_tcp_deviation_mm"] > 10 * ali["max_tcp_deviation_mm"]
