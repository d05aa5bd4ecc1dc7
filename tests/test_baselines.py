"""Baselines: classic velocity scaling [1], time scaling and the Ruckig stops."""

import sys

import numpy as np
import pytest

import pathstop
from pathstop import corpus
from pathstop.baselines import (
    BASELINES,
    ClassicScaling,
    TimeScaling,
    make_baseline,
    simulate_baseline,
)
from pathstop.stopper import DEFAULT_MARGIN
from trajectories import blended_corner, corner_limits, straight_line


@pytest.fixture(scope="module")
def corpus_cases():
    return corpus.generate(120, seed=2)


# ------------------------------------------------------------------------------------------------
# classic scaling


_LINE_ABAR = np.array([1.0, 4.0])  # per step: axis 0 is the critical one on the line below
_LINE_TRIGGER = 50


def _line_stop(baseline: str, speed: float):
    """A baseline's stop on a line moving ``speed`` abar_0 per step on axis 0, and its velocity."""
    limits = pathstop.Limits.from_per_step(_LINE_ABAR, _LINE_ABAR / 5.0)
    q = straight_line([1.0, 0.5], speed, n_samples=200)
    result = simulate_baseline(q, _LINE_TRIGGER, limits, baseline)
    return result, pathstop.backward_differences(result.q)[0]


def test_classic_on_a_line_brakes_at_the_acceleration_limit_of_the_critical_axis():
    # per-step units: axis 0 moves 10.5 abar_0 per step and is the critical one
    abar, trigger = _LINE_ABAR, _LINE_TRIGGER
    result, v = _line_stop("classic", 10.5)
    # by hand: v = 9.5, 8.5, ..., 0.5 (ten steps at -abar, less the relative margin), then 0
    # (|v| < abar: alpha = 0), then standstill one step later: stop steps 11
    braking = abar[0] * (1.0 - DEFAULT_MARGIN)
    expected = 10.5 - braking * np.arange(1, 11)
    np.testing.assert_allclose(v[trigger : trigger + 10, 0], expected, rtol=0, atol=1e-12)
    assert v[trigger + 10 :, 0].tolist() == [0.0, 0.0]
    assert result.stop_steps == 11
    assert result.status is pathstop.StopStatus.STOPPED
    report = result.check()
    assert report.limits.max_acc_ratio <= 1.0 + 1e-6
    assert report.limits.max_jerk_ratio > 1.0  # no jerk limit, by design
    assert report.max_path_deviation <= 1e-12
    assert not report.rebound


def test_classic_stays_within_the_acceleration_limit_on_the_corpus(corpus_cases):
    for case in corpus_cases:
        result = simulate_baseline(case.q_desired, case.trigger, case.limits, "classic")
        assert result.status is pathstop.StopStatus.STOPPED, case.name
        report = pathstop.check_limits(result.q, case.limits, start=case.trigger)
        assert report.max_acc_ratio <= 1.0 + 1e-6, case.name
        if case.family == "line":
            deviation = pathstop.path_deviation(result.q[case.trigger :], case.q_desired)
            assert deviation.max() <= 1e-9, case.name


def test_classic_cuts_the_corner_like_dpi():
    q = blended_corner()
    trigger = 150
    classic = simulate_baseline(q, trigger, corner_limits(), "classic").check()
    assert classic.max_path_deviation > 1e-4  # classic scaling cuts the blend's corner


def test_classic_is_causal_and_offline_equals_online():
    q = blended_corner()
    trigger = 170
    limits = corner_limits()
    offline = simulate_baseline(q, trigger, limits, "classic")
    online = ClassicScaling(limits)
    rows = []
    for k in range(offline.q.shape[0]):
        if k == trigger:
            online.trigger()
        rows.append(online.update(q[k]))
    np.testing.assert_array_equal(np.array(rows), offline.q)
    assert online.state is pathstop.StopperState.STOPPED
    # later samples do not change earlier commands
    changed = q.copy()
    changed[trigger + 20 :] += 0.1
    other = simulate_baseline(changed, trigger, limits, "classic")
    np.testing.assert_array_equal(other.q[: trigger + 20], offline.q[: trigger + 20])


# ------------------------------------------------------------------------------------------------
# time scaling


def test_time_scaling_on_a_line_ramps_its_factor_down_at_the_acceleration_limit():
    # per-step units: axis 0 moves 10 abar_0 per step, so the factor falls by 1/10 per step
    trigger = _LINE_TRIGGER
    result, v = _line_stop("time-scaling", 10.0)
    # the speed along the line is 10 f: 9, 8, ..., 0 (the curve through a line's samples is
    # the line, at its own timing), then held
    np.testing.assert_allclose(v[trigger : trigger + 10, 0], 10.0 - np.arange(1, 11), atol=1e-9)
    assert result.stop_steps == 10
    assert result.status is pathstop.StopStatus.STOPPED
    report = result.check()
    np.testing.assert_allclose(report.limits.acc_ratio[0], 1.0, atol=1e-9)
    assert report.limits.jerk_ratio[0] == pytest.approx(5.0, abs=1e-9)  # jerk is not looked at
    assert report.max_path_deviation < 1e-9 and not report.rebound


def test_time_scaling_stays_on_the_curve_ali_runs_on_and_matches_offline():
    q, trigger, limits = blended_corner(), 60, corner_limits()
    offline = simulate_baseline(q, trigger, limits, "time-scaling")
    ali = pathstop.simulate_stop(q, trigger, limits, method="ali")
    assert offline.status is pathstop.StopStatus.STOPPED
    # on the C2 curve through the samples: no farther from their polyline than ali's commands
    assert offline.check().max_path_deviation <= 1.01 * max(ali.check().max_path_deviation, 1e-12)
    online = TimeScaling(limits)
    rows = [online.update(row) for row in q[:trigger]]
    online.trigger()
    for k in range(trigger, q.shape[0]):
        rows.append(online.update(q[k]))
        if online.state is pathstop.StopperState.STOPPED:
            break
    np.testing.assert_array_equal(np.array(rows), offline.q)


def test_time_scaling_keeps_the_samples_from_the_command_on():
    q, trigger, limits = blended_corner(), 60, corner_limits()
    stopper = TimeScaling(limits)
    stopper.follow(q[:trigger])
    for k in range(trigger, q.shape[0]):
        stopper.update(q[k])  # following: a bounded window
    assert len(stopper._path.samples) < 300
    stopper.trigger()
    for _ in range(5000):
        stopper.update(q[-1])
    assert stopper.state is pathstop.StopperState.STOPPED
    ahead = stopper._path.newest - int(stopper._tau)
    assert ahead <= len(stopper._path.samples) <= ahead + 300  # what a resume runs over


def test_time_scaling_changes_speed_and_resumes_at_the_ramp_rate():
    q, trigger, limits = blended_corner(), 60, corner_limits()
    stopper = TimeScaling(limits)
    stopper.follow(q[:trigger])
    stopper.set_speed(0.5)
    speeds = []
    for k in range(trigger, trigger + 400):
        if k == trigger + 150:
            stopper.set_speed(0.0)
        if k == trigger + 250:
            stopper.set_speed(1.0)
        stopper.update(q[min(k, q.shape[0] - 1)])
        speeds.append(stopper.speed)
    rate = stopper._rate
    steps = np.abs(np.diff(speeds))
    assert steps.max() <= rate + 1e-15
    assert speeds[140] == 0.5 and speeds[240] == 0.0 and speeds[-1] == 1.0


def test_bad_baseline_name_lists_the_choices():
    with pytest.raises(pathstop.InvalidInputError, match="ruckig-sync"):
        make_baseline("ruckig", corner_limits())
    with pytest.raises(pathstop.InvalidInputError, match="limits"):
        ClassicScaling("limits")
    assert BASELINES == ("classic", "time-scaling", "ruckig-per-axis", "ruckig-sync")


def test_missing_ruckig_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "ruckig", None)
    with pytest.raises(pathstop.MissingExtraError, match=r"pathstop\[bench\]"):
        make_baseline("ruckig-sync", corner_limits())


# ------------------------------------------------------------------------------------------------
# Ruckig


def test_ruckig_per_axis_never_beats_the_discrete_bound_by_more_than_a_step(corpus_cases):
    pytest.importorskip("ruckig")
    for case in corpus_cases:
        result = simulate_baseline(case.q_desired, case.trigger, case.limits, "ruckig-per-axis")
        assert result.status is pathstop.StopStatus.STOPPED, case.name
        bound = pathstop.lower_bound_steps(case.q_desired, case.trigger, case.limits)
        assert result.stop_steps >= bound - 1, case.name
        # Ruckig's sampled trajectory, started from the cubic through the history, within limits
        assert pathstop.check_limits(result.q, case.limits, start=case.trigger).ok, case.name


def test_ruckig_sync_stops_all_axes_together_and_per_axis_does_not():
    pytest.importorskip("ruckig")
    q = blended_corner()
    limits = corner_limits()
    trigger = 200  # inside the blend: both axes move, at different speeds

    def last_motion(result):
        v, _, _ = pathstop.backward_differences(result.q)
        return [int(np.flatnonzero(np.abs(v[:, i]) > 1e-12)[-1]) for i in range(2)]

    synced = simulate_baseline(q, trigger, limits, "ruckig-sync")
    per_axis = simulate_baseline(q, trigger, limits, "ruckig-per-axis")
    first, second = last_motion(synced)
    assert abs(first - second) <= 1
    first, second = last_motion(per_axis)
    assert abs(first - second) > 1
    assert abs(synced.stop_steps - per_axis.stop_steps) <= 1  # the slowest axis decides both
    for result in (synced, per_axis):
        report = result.check()
        assert report.limits.ok
        assert report.max_path_deviation > 1e-4  # neither follows the blend
