"""More verdict details, each against values worked out by hand (one-axis final stop first)."""

import math
import os

import numpy as np
import pytest

import pathstop
from pathstop import Limits
from pathstop.annex_b import AnnexBRow, AnnexBSummary, OverrideWorstCase, annex_b_summary
from pathstop.bounds import _feasible, axis_stop_steps
from pathstop.checks import has_rebound, path_deviation, standstill_index
from pathstop.final_stop import (
    final_stop_steps,
    reduced_acceleration_limit,
    reduced_acceleration_limits,
)
from pathstop.simulate import StopStatus, simulate_stop
from pathstop.status import ActiveConstraint, ConstraintKind, StepFlags, StepInfo, StepStatus
from pathstop.stop_map import _check_workers, _chunk_size, measure_stop, stop_map
from pathstop.stopper import _plain_reach, rounding_margins


def test_the_one_axis_limit_of_eq_9_with_kappa_two():
    # |v| / jbar = 6: kappa = 2 (6 <= 3 * 2 / 2 = 3 fails, 6 > 4 * 3 / 2 = 6 fails);
    # (9): 6 / 3 + 2 / 2 * 1 = 3; (10): max(3, |-1| - 1 = 0) = 3
    assert reduced_acceleration_limit(6.0, -1.0, 10.0, 1.0) == 3.0
    # the same ratio with jbar = 2: 12 / 3 + 2 / 2 * 2 = 6
    assert reduced_acceleration_limit(12.0, 0.0, 10.0, 2.0) == 6.0


def test_the_one_axis_limit_takes_the_magnitudes_of_velocity_and_acceleration():
    # v = -6: (9) gives 3 as for +6; |a| - jbar = 5.5 - 1 = 4.5 > 3: (10) gives 4.5
    assert reduced_acceleration_limit(-6.0, -5.5, 10.0, 1.0) == 4.5
    assert reduced_acceleration_limit(-6.0, 5.5, 10.0, 1.0) == 4.5


def test_the_one_axis_limit_equal_to_abar_is_reduced_and_then_raised_by_eq_10():
    # (9) gives 12 / 3 + 2 = 6 = abar: kept as (9), not replaced; (10): max(6, 9 - 2 = 7) = 7
    assert reduced_acceleration_limit(12.0, 9.0, 6.0, 2.0) == 7.0
    assert reduced_acceleration_limits([12.0, 0.0], [9.0, 0.0], [6.0, 6.0], [2.0, 2.0]) == [
        7.0,
        2.0,
    ]


def test_the_one_axis_limit_with_kappa_one_and_a_small_jerk():
    # |v| / jbar = 0.75 / 0.25 = 3: kappa = 1; (9): 0.75 / 2 + 1 / 2 * 0.25 = 0.5
    assert reduced_acceleration_limit(0.75, 0.0, 5.0, 0.25) == 0.5
    # |v| / jbar = 3 with jbar = 1: (9) gives 3 / 2 + 1 / 2 = 2
    assert reduced_acceleration_limit(3.0, 0.0, 5.0, 1.0) == 2.0


def test_the_one_axis_limit_is_abar_before_the_ramp():
    # (9) = 100 / 14 + 13 / 2 > 2 for kappa = 13 (91 < 100 <= 105): abar
    assert reduced_acceleration_limit(100.0, 0.0, 2.0, 1.0) == 2.0
    # |v| / jbar = 1 and 0.5: kappa = 0; v = 0: kappa = -1; abar in all three
    assert reduced_acceleration_limit(1.0, 0.9, 2.0, 1.0) == 2.0
    assert reduced_acceleration_limit(0.5, 0.0, 2.0, 1.0) == 2.0
    assert reduced_acceleration_limit(0.0, 0.0, 2.0, 1.0) == 2.0


def test_eq_7_at_the_boundaries_of_eq_6():
    # kappa is the smallest integer with |v| / jbar <= (kappa + 2)(kappa + 1) / 2
    assert [final_stop_steps(v, 1.0) for v in (0.0, 0.5, 1.0, 1.5, 3.0, 3.5, 6.0, 6.5)] == [
        -1,
        0,
        0,
        1,
        1,
        2,
        2,
        3,
    ]
    assert final_stop_steps(-10.0, 1.0) == 3  # 6 < 10 <= 10
    assert final_stop_steps(10.0, 2.0) == 2  # ratio 5: 3 < 5 <= 6


def _summary():
    rows = (
        AnnexBRow(1.0, 1, 0.25, 3, 1.5, 0.1, 4, 2.0, True, False, 0.2, 0.05),
        AnnexBRow(1.0, 0, 0.5, 5, 2.5, 0.2, 6, 3.0, False, True, math.nan, math.nan),
    )
    overall = (
        OverrideWorstCase(1.0, 10, 2, 0.3, 1.25, 0.1, 2.5, 0.28, 0.2),
        OverrideWorstCase(0.5, 4, 0, 0.125, 3.0, math.nan, math.nan, 0.125, math.nan),
    )
    return AnnexBSummary(rows, overall)


def test_the_annex_b_table_marks_unclean_worst_cases_and_converts_units():
    lines = _summary().to_text().splitlines()
    # override in %, axis 1-based, times [s], distance [rad] then [deg] (0.1 rad = 5.73 deg,
    # 0.05 rad = 2.86 deg, 0.2 rad = 11.46 deg), * after the value whose stop was not clean
    assert lines[2].split() == [
        "100%",
        "A2",
        "0.250",
        "1.500",
        "0.1000*",
        "5.73",
        "2.000",
        "0.200",
        "2.86",
    ]
    assert lines[3].split() == [
        "100%",
        "A1",
        "0.500*",
        "2.500",
        "0.2000",
        "11.46",
        "3.000",
        "nan",
        "nan",
    ]
    # TCP distance in mm (0.1 m = 100.0 mm, 0.2 m = 200.0 mm); '-' without kinematics
    assert lines[5].split() == [
        "100%",
        "10",
        "2",
        "0.300",
        "1.250",
        "100.0",
        "2.500",
        "0.280",
        "200.0",
    ]
    assert lines[6].split() == ["50%", "4", "0", "0.125", "3.000", "-", "-", "0.125", "-"]


def _ramp_map(**options):
    # 0.01 rad/step on one axis, 12 samples
    q = 0.01 * np.arange(12.0).reshape(-1, 1)
    return stop_map(q, Limits.from_per_step([1e-3], [1e-4]), workers=1, **options)


def test_a_stop_map_is_read_only_and_keeps_its_options():
    result = _ramp_map(triggers=[2, 11], extra_steps=0)
    assert result.triggers.tolist() == [2, 11]  # 11 = the last sample is a valid trigger
    for array in (result.q_desired, result.triggers, result.path_parameter, result.stop_steps):
        assert not array.flags.writeable
    assert result.stop_steps.dtype == np.intp and result.infeasible_steps.dtype == np.intp
    assert result.trigger_tcp is None and result.stop_tcp is None and result.tcp_distance is None
    # the program starts at 0.01 rad/step from rest: a = j = 0.01 at step 1 (10 abar, 100 jbar),
    # j = -0.01 at step 2
    assert result.desired_limits.acc_ratio.tolist() == pytest.approx([10.0])
    assert result.desired_limits.jerk_ratio.tolist() == pytest.approx([100.0])
    assert result.desired_limits.violating_steps.tolist() == [1, 2]
    assert result.interpolation == "cubic"


def test_a_stop_map_takes_a_single_trigger_and_integral_floats():
    assert _ramp_map(triggers=3).triggers.tolist() == [3]
    assert _ramp_map(triggers=np.array([2.0, 3.0])).triggers.tolist() == [2, 3]
    with pytest.raises(pathstop.InvalidInputError):
        _ramp_map(triggers=[2.5])
    with pytest.raises(pathstop.InvalidInputError):
        _ramp_map(triggers=[12])


def test_a_stop_map_of_two_samples_is_measured():
    result = stop_map([[0.0], [0.0]], Limits.from_per_step([1.0], [1.0]), workers=1)
    assert result.triggers.tolist() == [1]


def test_a_stop_map_replays_with_the_chosen_interpolation():
    # at half speed, linear interpolation of 0, 0, 1, 1 gives the midpoint 0.5 between and no
    # overshoot (the cubic one dips below 0 and rises above 1)
    q = [[0.0], [0.0], [1.0], [1.0]]
    result = stop_map(
        q,
        Limits.from_per_step([1.0], [1.0]),
        triggers=[1],
        speed_override=0.5,
        interpolation="linear",
        workers=1,
    )
    assert result.q_desired.ravel().tolist() == [0.0, 0.0, 0.0, 0.5, 1.0, 1.0, 1.0]
    assert result.interpolation == "linear"


def test_a_stop_map_checks_its_stopper_options_and_extra_steps():
    for bad in ({"final_stop": "yes"}, {"margin": -0.5}, {"extra_steps": 10**9 + 1}):
        with pytest.raises(pathstop.InvalidInputError):
            _ramp_map(triggers=[2], **bad)
    assert _ramp_map(triggers=[2], extra_steps=10**9 - 1).triggers.tolist() == [2]


def test_stop_map_workers_and_chunks():
    assert _check_workers(None) == (os.cpu_count() or 1)
    assert _check_workers(3) == 3
    with pytest.raises(pathstop.InvalidInputError):
        _check_workers(True)
    # about 16 chunks per worker, 1 to 200 triggers each
    assert _chunk_size(1, 1) == 1
    assert _chunk_size(17, 1) == 2  # ceil(17 / 16)
    assert _chunk_size(320, 2) == 10  # ceil(320 / 32)
    assert _chunk_size(10**6, 1) == 200


def test_the_path_deviation_of_one_axis_and_of_a_single_sample():
    # 1-D desired samples are one axis: 0.5 lies on the segment 0..1, 2.0 is 1 beyond its end
    assert path_deviation([0.5, 2.0], [0.0, 1.0]).tolist() == [0.0, 1.0]
    # one desired sample: the distance to it, |(4, 6) - (1, 2)| = 5
    assert path_deviation([[4.0, 6.0]], [[1.0, 2.0]]).tolist() == [5.0]


def test_a_turn_against_the_previous_velocity_is_a_rebound_only_if_consecutive():
    # velocities (1, 0), (1, 1), (-0.5, 1): each turns less than 90 degrees from the one
    # before (dot products 1 and 0.5), although the last is against the first
    q = [[0.0, 0.0], [1.0, 0.0], [2.0, 1.0], [1.5, 2.0]]
    assert has_rebound(q) is False
    # two velocities only, 1 then -1: a reversal
    assert has_rebound([[0.0], [1.0], [0.0]]) is True


def test_a_trajectory_at_rest_is_at_standstill_from_its_start():
    assert standstill_index([[1.0], [1.0], [1.0]]) == 0


def test_per_step_limits_need_one_jerk_per_axis():
    with pytest.raises(pathstop.InvalidInputError):
        Limits.from_per_step([1.0, 2.0], [0.5, 0.5, 0.5])


def test_one_axis_bound_checks_its_limits():
    for abar, jbar in ((0.0, 1.0), (1.0, 0.0), (-1.0, 1.0)):
        with pytest.raises(pathstop.InvalidInputError, match="positive"):
            axis_stop_steps(1.0, 0.0, abar, jbar)
    # a = abar + jbar is accepted: from v = 2, a = 2 the lowest accelerations are 1, 0, -1,
    # -1, -1 (sum -2 after 5 steps, a = 0 at the end); 4 steps reach only -1
    steps = axis_stop_steps(2.0, 2.0, 1.0, 1.0)
    assert steps == 5 and isinstance(steps, int)


def test_rounding_margins_in_units_in_the_last_place():
    # 16 ulp(2 max(|q|, 1)) / limit: ulp(2) = 2**-51, ulp(6) = 2**-50, over 2**-6
    assert rounding_margins([0.5, -3.0], [2.0**-6, 2.0**-6], 2.0**-45) == [2.0**-41, 2.0**-40]
    assert rounding_margins([0.5, -3.0], [2.0**-6, 2.0**-6], 2.0**-30) == [2.0**-30, 2.0**-30]


def test_the_reach_of_the_plain_margin_is_a_power_of_two():
    # 16 ulp(2 x) / 2**-6 <= 2**-20 holds up to x = 2**21: ulp(2**22) = 2**-30
    assert _plain_reach(2.0**-6, 2.0**-20) == 2.0**21
    # 16 ulp(2) / 2**-27 = 2**-20 is the margin itself; 2**-30 rounds more coarsely
    assert _plain_reach(2.0**-27, 2.0**-20) == 1.0
    assert _plain_reach(2.0**-30, 2.0**-20) == -1.0
    # capped at 2**1000
    assert _plain_reach(2.0**1000, 1.0) == 2.0**1000


def test_a_stop_that_did_not_stop_ends_at_its_last_simulated_row():
    # 1 rad/step, triggered at the last sample 9 with nothing simulated after it: step 9 brakes
    # with the jerk limit, a = -1e-3, so q(9) = 8 + 1 - 0.001 = 8.999
    q = np.arange(10.0).reshape(-1, 1)
    row = measure_stop(simulate_stop(q, 9, Limits.from_per_step([1e-3], [1e-3]), extra_steps=0))
    assert row.stop_position.tolist() == pytest.approx([8.999])
    assert row.joint_displacement.tolist() == pytest.approx([0.999])
    assert row.trigger_position.tolist() == [8.0]
    # no kinematics: the TCP positions are three nan
    assert row.trigger_tcp.shape == (3,) and row.stop_tcp.shape == (3,)
    assert math.isnan(row.tcp_distance)


def _stops_at_the_end(**options):
    # 0.01 rad/step on one axis, triggered at its last sample 39
    q = 0.01 * np.arange(40.0).reshape(-1, 1)
    return stop_map(q, Limits.from_per_step([1e-3], [1e-4]), triggers=[39], workers=1, **options)


def test_a_stop_map_passes_its_options_to_every_stop():
    # from v = 0.01 at a = 0 to rest at a = 0 with abar = 1e-3, jbar = 1e-4 takes at least 20
    # steps (10 of rising and 10 of falling deceleration remove 10 * 1e-3 = 0.01)
    plain = _stops_at_the_end()
    assert plain.stop_steps[0] >= 20 and plain.max_jerk_ratio[0] <= 1.0
    # without the final stop the braking reaches v = 0 at a != 0 sooner, the jerk limit broken
    rough = _stops_at_the_end(final_stop=False)
    assert rough.stop_steps[0] < 20 and rough.max_jerk_ratio[0] > 1.0
    # a margin of 1e-3 keeps the acceleration below 0.999 abar (the default 1e-7 does not)
    assert plain.max_acc_ratio[0] > 0.999
    assert _stops_at_the_end(margin=1e-3).max_acc_ratio[0] <= 0.999
    # nothing is simulated after the last sample without extra steps
    cut = _stops_at_the_end(extra_steps=0)
    assert cut.status == (StopStatus.NOT_STOPPED,) and cut.stop_steps.tolist() == [0]


def test_a_stop_map_reports_its_progress_per_chunk():
    # 39 triggers in one process: ceil(39 / 16) = 3 per chunk, 13 chunks
    done = []
    q = 0.01 * np.arange(40.0).reshape(-1, 1)
    stop_map(q, Limits.from_per_step([1e-3], [1e-4]), workers=1, progress=done.append)
    assert done == [3] * 13


def test_annex_b_axes_must_be_integers_not_bools():
    q = 0.01 * np.arange(12.0).reshape(-1, 1)
    one = stop_map(q, Limits.from_per_step([1e-3], [1e-4]), triggers=[2], workers=1)
    with pytest.raises(pathstop.InvalidInputError, match="integers"):
        annex_b_summary(one, axes=[True])
    assert [row.axis for row in annex_b_summary(one, axes=[0]).rows] == [0]


def test_a_standstill_right_at_the_trigger_needs_one_jerk_step_to_a_zero_acceleration():
    # no braking steps: v0 = 0 and a jerk of at most jbar brings a0 back to 0
    assert _feasible(0.0, 1.0, 1.0, 1.0, 0) is True
    assert _feasible(0.0, 1.5, 1.0, 1.0, 0) is False  # 1.5 > jbar, though < abar + jbar
    assert _feasible(0.0, 1.0, 1.0, 0.5, 0) is False
    assert _feasible(0.5, 0.0, 1.0, 1.0, 0) is False
    # one step from a0 = 2 jbar: a1 = jbar at the jerk limit, and v0 = -1 is removed by a1 = 1
    assert _feasible(-1.0, 2.0, 2.0, 1.0, 1) is True


def test_step_infos_of_following_braking_an_invalid_sample_and_the_path_end():
    # 0.01 rad/step downwards from 1 rad; braking at the jerk limit 1e-4 from k = 5 on:
    # a = -1e-4 (k - 4), v = 0.01 - 1e-4 (1 + 2 + ... + (k - 4)), s = position / 0.01 samples
    q = 1.0 - 0.01 * np.arange(20.0).reshape(-1, 1)
    stopper = pathstop.Stopper(Limits.from_per_step([1e-3], [1e-4]))
    stopper.follow(q[:1])
    assert stopper.last_step == StepInfo(0, 0.0, StepStatus.FOLLOWING)
    stopper.follow(q[1:5])
    assert stopper.last_step == StepInfo(4, 4.0, StepStatus.FOLLOWING)
    assert (stopper.k, stopper.s) == (4, 4.0)
    stopper.trigger()
    expected_s = {5: 4.99, 6: 5.96, 7: 6.90, 8: 7.80, 9: 8.65, 10: 9.44, 11: 10.16}
    for k in range(5, 12):
        # k = 9: a non-finite sample; after sample 10 the path ends (end_path), at s = 10
        if k == 11:
            stopper.end_path()
        stopper.update([math.nan] if k == 9 else q[min(k, 10)])
        info = stopper.last_step
        status = {9: StepStatus.INVALID_SAMPLE, 11: StepStatus.PATH_END}.get(k, StepStatus.BRAKING)
        assert (info.k, info.status) == (k, status)
        assert info.s == pytest.approx(expected_s[k], abs=1e-6)
        assert info.active == ActiveConstraint(0, ConstraintKind.JERK)
        assert type(info.iterations) is int and info.iterations > 0 and info.feasible is True


def test_a_simulated_stop_follows_the_program_before_its_trigger_and_is_read_only():
    # trigger 5: samples 0 to 4 followed, step 5 brakes with a = -1e-4: 0.05 - 1e-4 = 0.0499
    q = 0.01 * np.arange(12.0).reshape(-1, 1)
    result = simulate_stop(q, 5, Limits.from_per_step([1e-3], [1e-4]), extra_steps=0)
    assert result.q[3:6].ravel().tolist() == pytest.approx([0.03, 0.04, 0.0499])
    assert result.s[3:6].tolist() == pytest.approx([3.0, 4.0, 4.99])
    assert not result.q.flags.writeable and not result.s.flags.writeable
    with pytest.raises(pathstop.InvalidInputError):
        simulate_stop(q, 2, Limits.from_per_step([1e-3], [1e-4]), extra_steps=10**9 + 1)
    # two samples are enough
    two = simulate_stop([[0.0], [0.0]], 1, Limits.from_per_step([1.0], [1.0]))
    assert two.status is StopStatus.STOPPED


def test_a_simulated_stop_keeps_its_margin_below_the_limits():
    # stopping from 0.01 rad/step at the last sample reaches the acceleration limit 1e-3 but
    # for the margin: above 0.999e-3 with the default 1e-7, not above with a margin of 1e-3
    q = 0.01 * np.arange(12.0).reshape(-1, 1)
    limits = Limits.from_per_step([1e-3], [1e-4])
    for margin, above in ((1e-7, True), (1e-3, False)):
        stop = simulate_stop(q, 11, limits, margin=margin).q[10:, 0]
        acc = np.abs(stop[2:] - 2.0 * stop[1:-1] + stop[:-2]).max()
        assert bool(acc > 0.999e-3) is above


def test_limits_spread_a_scalar_over_the_axes_of_the_other_limit():
    limits = Limits(2.0, [10.0, 20.0, 30.0], 0.05)
    assert limits.max_acceleration.tolist() == [2.0, 2.0, 2.0]
    limits = Limits([1.0, 2.0], 5.0, 0.05)
    assert limits.max_jerk.tolist() == [5.0, 5.0]


def test_a_new_stopper_keeps_its_options_and_has_no_path_parameter_yet():
    stopper = pathstop.Stopper(Limits.from_per_step([1e-3], [1e-4]), margin=0.0)
    assert stopper.method == "ali" and stopper.margin == 0.0
    assert stopper.last_step is None and math.isnan(stopper.s)


def test_a_stopper_reads_a_big_endian_float64_sample():
    stopper = pathstop.Stopper(Limits.from_per_step([1e-3], [1e-4]))
    assert stopper.update(np.array([0.5], dtype=">f8")).tolist() == [0.5]
    assert stopper.last_step == StepInfo(0, 0.0, StepStatus.FOLLOWING)


def test_updates_while_following_and_after_the_standstill():
    # 0.01 rad/step, trigger at k = 3: a = -1e-4 (k - 2) at the jerk limit, then the final stop
    q = 0.01 * np.arange(60.0).reshape(-1, 1)
    stopper = pathstop.Stopper(Limits.from_per_step([1e-3], [1e-4]))
    # the desired starts from rest at 0.01 rad/step: a = 0.01 = 10 abar at sample 1, and
    # j = 0.01 and -0.01 = 100 jbar at samples 1 and 2
    for k, ratio in enumerate((0.0, 100.0, 100.0)):
        stopper.update(q[k])
        info = stopper.last_step
        assert info[:6] == StepInfo(k, float(k), StepStatus.FOLLOWING)[:6]
        assert info.path_distance == 0.0 and info.desired_ratio == pytest.approx(ratio)
        over = StepFlags.DESIRED_OVER_LIMITS if ratio else StepFlags.NONE
        assert info.flags == over
        assert stopper.s == float(k)
    stopper.trigger()
    k = 3
    while stopper.state is not pathstop.StopperState.STOPPED:
        stopper.update(q[k])
        info = stopper.last_step
        assert type(info.iterations) is int and info.iterations > 0
        k += 1
    held = stopper.last_step.s
    for later in (k, k + 1):  # at standstill: the same command, the same path parameter
        stopper_q = stopper.update(q[later])
        info = stopper.last_step
        assert info[:6] == StepInfo(later, held, StepStatus.STOPPED)[:6]
        # the desired moves on at 0.01 rad/step: its differences only round
        assert info.flags == StepFlags.NONE and info.desired_ratio < 1e-9
        assert stopper_q.tolist() == pytest.approx([0.01 * held])
