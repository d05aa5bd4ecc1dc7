"""Baselines: classic velocity scaling [1] and the Ruckig stops."""

import sys

import numpy as np
import pytest

import pathstop
from pathstop import corpus
from pathstop.baselines import BASELINES, ClassicScaling, make_baseline, simulate_baseline
from pathstop.stopper import DEFAULT_MARGIN
from trajectories import blended_corner, corner_limits, straight_line


@pytest.fixture(scope="module")
def corpus_cases():
    return corpus.generate(120, seed=2)


# ------------------------------------------------------------------------------------------------
# classic scaling


def test_classic_on_a_line_brakes_at_the_acceleration_limit_of_the_critical_axis():
    # per-step units: axis 0 moves 10.5 abar_0 per step and is the critical one
    abar = np.array([1.0, 4.0])
    limits = pathstop.Limits.from_per_step(abar, abar / 5.0)
    q = straight_line([1.0, 0.5], 10.5, n_samples=200)
    trigger = 50
    result = simulate_baseline(q, trigger, limits, "classic")
    v, a, _ = pathstop.backward_differences(result.q)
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


def test_bad_baseline_name_lists_the_choices():
    with pytest.raises(pathstop.InvalidInputError, match="ruckig-sync"):
        make_baseline("ruckig", corner_limits())
    with pytest.raises(pathstop.InvalidInputError, match="limits"):
        ClassicScaling("limits")
    assert BASELINES == ("classic", "ruckig-per-axis", "ruckig-sync")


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
