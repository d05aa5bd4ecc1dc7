"""Verdict details that no other test pinned down, against values worked out by hand."""

import numpy as np
import pytest

import pathstop
from pathstop import Limits, check_limits
from pathstop.bounds import lower_bound_steps_per_axis
from pathstop.simulate import StopStatus, simulate_stop
from pathstop.stop_map import measure_stop


def test_a_limit_check_at_the_first_rows_is_within_at_half_the_limit():
    report = check_limits(
        np.array([[0.0], [0.0], [0.0], [0.5]]), Limits.from_per_step([1.0], [1.0])
    )
    assert report.ok and report.acc_ratio.tolist() == [0.5]


def test_scaled_limits_multiply_acceleration_and_jerk_and_keep_the_cycle_time():
    scaled = Limits([2.0, 4.0], [10.0, 20.0], 0.0625).scaled(0.25)
    assert scaled.max_acceleration.tolist() == [0.5, 1.0]
    assert scaled.max_jerk.tolist() == [2.5, 5.0]
    assert scaled.cycle_time == 0.0625
    assert scaled.abar.tolist() == [2.0**-9, 2.0**-8]  # 0.5 * 0.0625**2, 1.0 * 0.0625**2
    assert scaled.jbar.tolist() == [2.5 * 2.0**-12, 5.0 * 2.0**-12]  # 2.5, 5.0 times 0.0625**3


def test_per_step_limits_default_to_a_cycle_of_2_to_the_minus_10_s_and_spread_a_scalar_jerk():
    limits = Limits.from_per_step([1.0, 2.0], 0.5)
    assert limits.cycle_time == 2.0**-10
    assert limits.max_acceleration.tolist() == [2.0**20, 2.0**21]
    assert limits.abar.tolist() == [1.0, 2.0]
    assert limits.jbar.tolist() == [0.5, 0.5]


def test_an_acceleration_of_exactly_abar_plus_jbar_before_the_trigger_is_accepted():
    # q = 0, 0, 0, 2: entering step 4, v = 2 and a = 2 = abar + jbar. The lowest accelerations
    # from a = 2 are 1, 0, -1, -1, -1 (sum -2 = -v after 5 steps, a(S) = 0), and 4 steps
    # reach only 1 + 0 - 1 - 1 = -1: the bound is 5 steps
    steps = lower_bound_steps_per_axis(
        [[0.0], [0.0], [0.0], [2.0], [2.0]], 4, Limits.from_per_step([1.0], [1.0])
    )
    assert steps.tolist() == [5]
    # between abar - jbar and abar + jbar is accepted too: a = 1.5 with abar = 1, jbar = 1
    steps = lower_bound_steps_per_axis(
        [[0.0], [0.0], [0.0], [1.5], [1.5]], 4, Limits.from_per_step([1.0], [1.0])
    )
    assert steps.shape == (1,)
    with pytest.raises(pathstop.InvalidInputError):
        lower_bound_steps_per_axis(
            [[0.0], [0.0], [0.0], [2.5], [2.5]], 4, Limits.from_per_step([1.0], [1.0])
        )


def test_an_axis_of_a_stop_that_did_not_stop_is_timed_to_the_last_simulated_row():
    # 1 rad/step up to the last sample, triggered there with nothing simulated after it: the
    # stop ends at its trigger (stop_index = trigger = 9) still moving; each axis' standstill
    # is clamped to that row, so every time is 0
    q = np.arange(10.0).reshape(-1, 1)
    result = simulate_stop(q, 9, Limits.from_per_step([1e-3], [1e-3]), extra_steps=0)
    assert result.status is StopStatus.NOT_STOPPED
    assert (result.trigger, result.stop_index) == (9, 9)
    row = measure_stop(result)
    assert row.stop_steps == 0
    assert row.axis_stop_time.tolist() == [0.0]


def test_a_hold_before_the_trigger_is_no_rebound_of_the_stop():
    # at rest for three samples, then 0.25 rad/step: the motion resumes after a zero velocity
    # before the trigger, which is not part of the stop
    q = np.concatenate([np.zeros(3), 0.25 * np.arange(1.0, 40.0)]).reshape(-1, 1)
    result = simulate_stop(q, 20, Limits.from_per_step([0.05], [0.01]))
    assert result.status is StopStatus.STOPPED
    report = result.check()
    assert report.rebound is False and report.ok


def test_a_start_index_that_is_a_bool_is_rejected():
    q = 0.01 * np.arange(30.0).reshape(-1, 1)
    stopper = pathstop.Stopper(Limits.from_per_step([1e-3], [1e-4]))
    for k in range(10):
        if k == 5:
            stopper.trigger()
        stopper.update(q[k])
    with pytest.raises(pathstop.InvalidInputError, match="integer"):
        stopper.revise_path(True, q[9:10])
