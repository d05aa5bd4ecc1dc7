import math

import numpy as np
import pytest

import pathstop
from pathstop import InvalidInputError, StepStatus, StopperState
from trajectories import blended_corner, corner_limits, straight_line

METHODS = ("dpi", "ali-paper", "ali")


def run_online(q_desired, trigger, limits, method, n_extra=200, final_stop=True):
    stopper = pathstop.Stopper(limits, method=method, final_stop=final_stop)
    rows, infos = [], []
    for k in range(q_desired.shape[0] + n_extra):
        if k == trigger:
            stopper.trigger()
        rows.append(stopper.update(q_desired[min(k, q_desired.shape[0] - 1)]))
        infos.append(stopper.last_step)
        if stopper.state is StopperState.STOPPED:
            break
    return np.array(rows), infos


@pytest.mark.parametrize("method", METHODS)
def test_offline_equals_online_bit_for_bit(method):
    q = blended_corner()
    limits = corner_limits()
    for trigger in (3, 150, 200, 260):
        online, _ = run_online(q, trigger, limits, method)
        offline = pathstop.simulate_stop(q, trigger, limits, method=method)
        assert offline.q.shape == online.shape
        assert np.array_equal(offline.q, online)


@pytest.mark.parametrize("method", METHODS)
def test_command_depends_only_on_received_samples(method):
    q = blended_corner()
    limits = corner_limits()
    trigger = 180
    base = pathstop.simulate_stop(q, trigger, limits, method=method)
    for cut in (trigger, trigger + 5, trigger + 20):
        changed = q.copy()
        changed[cut + 1 :] += np.random.default_rng(cut).normal(0, 1e-3, changed[cut + 1 :].shape)
        other = pathstop.simulate_stop(changed, trigger, limits, method=method)
        n = min(cut + 1, base.q.shape[0], other.q.shape[0])
        assert np.array_equal(base.q[:n], other.q[:n])


def test_follow_in_bulk_equals_update_per_sample():
    q = blended_corner()
    limits = corner_limits()
    a = pathstop.Stopper(limits)
    b = pathstop.Stopper(limits)
    for row in q[:150]:
        a.update(row)
    b.follow(q[:100])
    b.follow(q[100:150])
    for stopper in (a, b):
        stopper.trigger()
    for row in q[150:300]:
        assert np.array_equal(a.update(row), b.update(row))
        assert a.last_step == b.last_step


def test_states_and_step_diagnostics():
    limits = corner_limits()
    q = straight_line([0.6, 0.8], 0.004)
    stopper = pathstop.Stopper(limits, method="ali")
    assert stopper.last_step is None and stopper.state is StopperState.FOLLOWING
    for row in q[:10]:
        out = stopper.update(row)
        assert np.array_equal(out, row)
        assert stopper.last_step.status is StepStatus.FOLLOWING
    stopper.trigger()
    assert stopper.state is StopperState.FOLLOWING  # the next update is the first braking step
    stopper.update(q[10])
    assert stopper.state is StopperState.BRAKING
    info = stopper.last_step
    assert info.status is StepStatus.BRAKING and info.feasible and info.iterations >= 1
    assert info.active is not None and info.active.kind is pathstop.ConstraintKind.JERK
    assert 9.0 < info.s < 10.0
    for row in q[11:200]:
        stopper.update(row)
    assert stopper.state is StopperState.STOPPED
    held = stopper.update(q[200])
    assert stopper.last_step.status is StepStatus.STOPPED
    assert np.array_equal(held, stopper.update(q[201]))


def test_dpi_reports_no_path_parameter():
    q = straight_line([1.0], 0.004)
    result = pathstop.simulate_stop(q, 20, pathstop.Limits([5.0], [50.0], 0.004), method="dpi")
    assert np.all(result.s[:20] == np.arange(20))
    assert np.all(np.isnan(result.s[20:]))


def test_invalid_sample_while_following_starts_a_stop_and_is_ignored():
    limits = corner_limits()
    q = straight_line([0.6, 0.8], 0.004)
    stopper = pathstop.Stopper(limits)
    for row in q[:20]:
        stopper.update(row)
    out = stopper.update(np.array([np.nan, 1.0]))
    assert stopper.last_step.status is StepStatus.INVALID_SAMPLE
    assert stopper.state is StopperState.BRAKING
    assert np.all(np.isfinite(out))
    out = stopper.update(np.zeros(3))  # wrong shape while braking: ignored
    assert stopper.last_step.status is StepStatus.INVALID_SAMPLE
    assert np.all(np.isfinite(out))


def test_an_ignored_sample_is_replaced_by_the_quadratic_through_the_last_three():
    # a parabola with dyadic coefficients: the quadratic continuation is exact in floats, so
    # the stop does not notice the fault (bit for bit)
    limits = pathstop.Limits([5.0, 5.0], [50.0, 50.0], cycle_time=0.004)
    k = np.arange(400, dtype=float)
    q = np.stack([2.0**-8 * k, 2.0**-8 * k - 2.0**-18 * k * k], axis=1)
    clean = pathstop.simulate_stop(q, 200, limits, method="ali")
    stopper = pathstop.Stopper(limits, method="ali")
    stopper.follow(q[:199])
    rows, statuses = [], []
    for m in range(199, 400):
        if m == 200:
            stopper.trigger()
        sample = q[m] if m != 204 else np.array([np.nan, 0.0])
        rows.append(stopper.update(sample))
        statuses.append(stopper.last_step.status)
        if stopper.state is StopperState.STOPPED:
            break
    assert statuses[204 - 199] is StepStatus.INVALID_SAMPLE
    assert StepStatus.OFF_PATH not in statuses and StepStatus.INFEASIBLE not in statuses
    q_c = np.concatenate([q[:199], np.array(rows)])
    assert pathstop.check_limits(q_c, limits, start=200).ok
    assert q_c.tobytes() == clean.q.tobytes()


@pytest.mark.parametrize(
    "bad",
    [
        pytest.param("12", id="string"),
        pytest.param(b"12", id="bytes"),
        pytest.param(np.array([True, False]), id="bool-array"),
        pytest.param([True, 1.0], id="bool-entry"),
        pytest.param(np.array(["1", "2"]), id="string-array"),
        pytest.param(np.array([1 + 0j, 2]), id="complex-array"),
        pytest.param([1 + 0j, 2.0], id="complex-entry"),
        pytest.param({"a": 1, "b": 2}, id="dict"),
    ],
)
def test_samples_that_are_not_real_numbers_are_ignored_and_reported(bad):
    stopper = pathstop.Stopper(corner_limits())
    stopper.update([0.0, 0.0])
    out = stopper.update(bad)
    assert stopper.last_step.status is StepStatus.INVALID_SAMPLE
    assert out.tolist() == [0.0, 0.0]


@pytest.mark.parametrize(
    "good", [(1, 2), np.array([1, 2], dtype=np.int32), [np.float32(1.0), 2], [np.int64(1), 2.0]]
)
def test_integer_and_float_samples_are_accepted(good):
    stopper = pathstop.Stopper(corner_limits())
    assert stopper.update(good).tolist() == [1.0, 2.0]
    assert stopper.last_step.status is StepStatus.FOLLOWING


def test_bad_arguments_raise_typed_errors():
    limits = corner_limits()
    with pytest.raises(InvalidInputError, match=r"unknown method 'foo'; available: 'dpi'"):
        pathstop.Stopper(limits, method="foo")
    with pytest.raises(InvalidInputError, match="limits must be a pathstop.Limits"):
        pathstop.Stopper([1.0, 2.0])
    with pytest.raises(InvalidInputError, match="margin"):
        pathstop.Stopper(limits, margin=-1.0)
    q = straight_line([0.6, 0.8], 0.004, n_samples=50)
    with pytest.raises(InvalidInputError, match=r"trigger must lie in \[1, 49\], got 50"):
        pathstop.simulate_stop(q, 50, limits)
    with pytest.raises(InvalidInputError, match="trigger must lie in"):
        pathstop.simulate_stop(q, 0, limits)
    with pytest.raises(InvalidInputError, match="trigger must be an integer"):
        pathstop.simulate_stop(q, 2.5, limits)
    bad = q.copy()
    bad[7, 1] = np.inf
    with pytest.raises(
        InvalidInputError, match="q_desired must be finite: sample 7, axis 1 is inf"
    ):
        pathstop.simulate_stop(bad, 10, limits)
    with pytest.raises(InvalidInputError, match=r"q_desired must have shape \(N, 2\)"):
        pathstop.simulate_stop(q[:, :1], 10, limits)
    with pytest.raises(InvalidInputError, match="first sample"):
        pathstop.Stopper(limits).update([math.nan, 0.0])


def test_final_stop_false_reproduces_the_rebound_of_fig_8():
    limits = pathstop.Limits([5.0, 5.0], [50.0, 50.0], cycle_time=0.004)
    q = straight_line([0.6, 0.8], 0.004)
    with_stop = pathstop.simulate_stop(q, 100, limits, method="dpi", final_stop=True)
    without = pathstop.simulate_stop(q, 100, limits, method="dpi", final_stop=False)
    assert with_stop.check().ok
    # without Section II-B, v = 0 is reached with a != 0 and the jerk limit cannot hold the stop
    report = without.check()
    assert not report.limits.ok and report.limits.max_jerk_ratio > 10
    v, _, _ = pathstop.backward_differences(without.q)
    first_zero = np.flatnonzero(np.all(np.abs(v[100:]) < 1e-12, axis=1))[0] + 100
    v2, _, _ = pathstop.backward_differences(with_stop.q)
    first_zero_with = np.flatnonzero(np.all(np.abs(v2[100:]) < 1e-12, axis=1))[0] + 100
    assert first_zero < first_zero_with  # v = 0 one step earlier (the paper: "one step")


@pytest.mark.parametrize("method", METHODS)
def test_results_do_not_depend_on_how_many_old_samples_were_dropped(method):
    # long enough that the sample window is trimmed (in batches of 256) before and during the stop
    k = np.arange(3000, dtype=float)
    q = np.stack([0.002 * k + 0.05 * np.sin(0.01 * k), 0.03 * np.cos(0.013 * k)], axis=1)
    limits = pathstop.Limits([5.0, 5.0], [50.0, 50.0], cycle_time=0.004)
    for trigger in (1200, 2600):
        offline = pathstop.simulate_stop(q, trigger, limits, method=method)
        online, _ = run_online(q, trigger, limits, method)
        assert np.array_equal(offline.q, online)
