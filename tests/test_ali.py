"""The robust ALI on the blended corner of FINDINGS.md, where the paper's ALI fails."""

import numpy as np
import pytest

import pathstop
from pathstop.methods.ali import Ali
from pathstop.path import DesiredPath
from trajectories import blended_corner, corner_limits

TRIGGERS = range(130, 380, 25)


@pytest.fixture(scope="module")
def corner():
    return blended_corner(speed=0.004, blend_steps=125, n_samples=500), corner_limits()


def test_paper_ali_fails_inside_the_blend(corner):
    q, limits = corner
    worst = max(
        pathstop.simulate_stop(q, t, limits, method="ali-paper").check().limits.worst_ratio
        for t in TRIGGERS
    )
    assert worst > 10.0  # FINDINGS.md point 2: jumps of many times the limits


def test_robust_ali_stays_within_limits_on_the_path_and_stops(corner):
    q, limits = corner
    for trigger in TRIGGERS:
        result = pathstop.simulate_stop(q, trigger, limits, method="ali")
        report = result.check()
        assert result.status is pathstop.StopStatus.STOPPED, trigger
        assert report.limits.ok, (trigger, report.limits.worst_ratio)
        assert not report.rebound
        assert np.all(np.diff(result.s) >= 0.0)


def test_commands_lie_on_the_curve_through_the_samples(corner):
    q, limits = corner
    trigger = 230
    result = pathstop.simulate_stop(q, trigger, limits, method="ali")
    path = DesiredPath(2)
    for row in q:
        path.append(row.tolist())
    curve = Ali()
    on_curve = np.array([curve._point(path, s) for s in result.s[trigger:]])
    np.testing.assert_array_equal(on_curve, result.q[trigger:])
    # and no farther from the sample polyline than the curve itself is
    dense = np.array(
        [curve._point(path, s) for s in np.linspace(trigger - 1, q.shape[0] - 2, 4000)]
    )
    curve_gap = pathstop.path_deviation(dense, q).max()
    assert pathstop.path_deviation(result.q[trigger:], q).max() <= curve_gap + 1e-12


def test_stop_time_on_straight_lines_against_the_per_axis_bound():
    # a fixed, seeded sample of straight lines in 1-6 axes: within the limits, never faster than
    # the bound, and within twice it (the stop time itself is a benchmark figure: issue 5 asks
    # median <= 1.05; ali measures about 1.07 on lines, benchmarks/RESULTS.md)
    from lp_bound import lp_stop_steps

    rng = np.random.default_rng(7)
    ratios = []
    for _ in range(30):
        n = int(rng.integers(1, 7))
        abar = rng.uniform(1e-5, 1e-3, n)
        jbar = abar / rng.uniform(1, 25)
        direction = rng.uniform(-1, 1, n)
        direction /= np.abs(direction).max()
        speed = rng.uniform(0.05, 1) * 40 * np.min(abar / np.maximum(np.abs(direction), 1e-9))
        trigger = int(rng.integers(3, 60))
        q = np.outer(speed * np.arange(trigger + 500), direction)
        limits = pathstop.Limits.from_per_step(abar, jbar, 0.004)
        result = pathstop.simulate_stop(q, trigger, limits, method="ali")
        assert result.check().ok
        bound = max(
            lp_stop_steps(q[trigger - 3 : trigger, i], abar[i] * (1 - 1e-6), jbar[i] * (1 - 1e-6))
            for i in range(n)
        )
        ratios.append(result.stop_steps / bound)
    assert min(ratios) >= 1.0
    assert max(ratios) <= 2.0
