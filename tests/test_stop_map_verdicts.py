"""A stop map's verdicts (``clean``, the Annex-B worst cases) on data where every field differs.

Each stop of the synthetic map below is the worst of something different: one axis' stopping
time, another's distance, the robot's stopping time, the TCP distance; some are clean and some
are not, each for a different reason. A figure taken from the wrong stop or the wrong field
then gives a different number. ``measure_stop`` is checked on a stop worked out by hand.
"""

import math

import numpy as np
import pytest

import pathstop
from pathstop.annex_b import annex_b_summary
from pathstop.simulate import StopResult
from pathstop.status import StepInfo, StepStatus
from pathstop.stop_map import StopMap, measure_stop

STOPPED = pathstop.StopStatus.STOPPED
CYCLE_TIME = 0.0625  # dyadic, so that every time below is exact

# five stops of a three-axis robot, replayed at half speed: triggers 16, 40, .. are at
# s = 8, 20, .. along the program, program times 0.5, 1.25, 2.0, 2.75, 3.5 s
TRIGGERS = [16, 40, 64, 88, 112]
STATUS = [STOPPED, STOPPED, STOPPED, pathstop.StopStatus.INFEASIBLE, STOPPED]
MAX_ACC_RATIO = [1.0, 1.0001, 0.75, 0.5, 0.25]  # stop 1 is 1e-4 over the acceleration limit
MAX_JERK_RATIO = [1.0000005, 0.5, 0.25, 0.5, 1.0001]  # stop 4 over the jerk limit
CLEAN = [True, False, True, False, False]
AXIS_STOP_TIME = [
    [0.30, 0.10, 0.20],
    [0.50, 0.20, 0.15],  # axis 0's longest (not clean)
    [0.25, 0.35, 0.45],  # axis 2's longest (clean)
    [0.20, 0.60, 0.10],  # axis 1's longest (not clean), the robot's longest
    [0.40, 0.05, 0.35],
]
JOINT_DISTANCE = [
    [0.7, 0.9, 0.1],  # axis 1's longest (clean)
    [0.6, 0.2, 0.3],
    [0.8, 0.4, 0.2],  # axis 0's longest (clean)
    [0.5, 0.3, 0.6],
    [0.3, 0.5, 0.9],  # axis 2's longest (not clean)
]
TCP_DISTANCE = [0.12, 0.08, 0.10, 0.05, 0.15]  # stop 4 the longest, stop 0 the longest clean


def synthetic_map(
    override=0.5,
    triggers=TRIGGERS,
    status=STATUS,
    max_acc_ratio=MAX_ACC_RATIO,
    max_jerk_ratio=MAX_JERK_RATIO,
    axis_stop_time=AXIS_STOP_TIME,
    joint_distance=JOINT_DISTANCE,
    tcp_distance=TCP_DISTANCE,
):
    """A StopMap holding exactly these numbers, independent of any simulation."""
    axis_stop_time = np.array(axis_stop_time, dtype=float)
    joint_distance = np.array(joint_distance, dtype=float)
    n, n_axes = joint_distance.shape
    triggers = np.array(triggers, dtype=np.intp)
    stop_time = axis_stop_time.max(axis=1)
    limits = pathstop.Limits([1.0] * n_axes, [10.0] * n_axes, CYCLE_TIME)
    program = np.zeros((int(triggers.max()) + 2, n_axes))
    tcp = None if tcp_distance is None else np.array(tcp_distance, dtype=float)
    return StopMap(
        triggers=triggers,
        path_parameter=override * triggers,
        status=tuple(status),
        stop_steps=np.round(stop_time / CYCLE_TIME).astype(np.intp),
        stop_time=stop_time,
        axis_stop_time=axis_stop_time,
        joint_distance=joint_distance,
        joint_displacement=-joint_distance,
        trigger_position=np.zeros((n, n_axes)),
        stop_position=np.zeros((n, n_axes)),
        infeasible_steps=np.array([s is pathstop.StopStatus.INFEASIBLE for s in status], np.intp),
        max_acc_ratio=np.array(max_acc_ratio, dtype=float),
        max_jerk_ratio=np.array(max_jerk_ratio, dtype=float),
        max_path_deviation=np.zeros(n),
        max_tcp_deviation=None if tcp is None else np.zeros(n),
        tcp_distance=tcp,
        trigger_tcp=None if tcp is None else np.zeros((n, 3)),
        stop_tcp=None if tcp is None else np.zeros((n, 3)),
        speed_override=override,
        interpolation="cubic",
        method="ali",
        limits=limits,
        q_desired=program,
        desired_limits=pathstop.check_limits(program, limits),
    )


# ---------------------------------------------------------------------------------------------
# clean


def test_clean_needs_standstill_and_both_ratios_within_the_tolerance():
    assert synthetic_map().clean.tolist() == CLEAN


@pytest.mark.parametrize(
    ("acc", "jerk", "clean"),
    [
        pytest.param(1.0, 1.0, True, id="at-both-limits"),
        pytest.param(1.0 + 0.5e-6, 1.0 + 0.5e-6, True, id="within-the-tolerance"),
        pytest.param(1.0 + 2e-6, 0.5, False, id="acceleration-2e-6-over"),
        pytest.param(0.5, 1.0 + 2e-6, False, id="jerk-2e-6-over"),
        pytest.param(1.0 + 1e-4, 0.5, False, id="acceleration-1e-4-over"),
        pytest.param(0.5, 1.0 + 1e-4, False, id="jerk-1e-4-over"),
        pytest.param(1.5, 2.0, False, id="far-over"),
    ],
)
def test_clean_reads_each_limit_ratio(acc, jerk, clean):
    one = synthetic_map(
        triggers=[16],
        status=[STOPPED],
        max_acc_ratio=[acc],
        max_jerk_ratio=[jerk],
        axis_stop_time=[[0.25, 0.25, 0.25]],
        joint_distance=[[0.1, 0.1, 0.1]],
        tcp_distance=None,
    )
    assert one.clean.tolist() == [clean]


@pytest.mark.parametrize("status", [s for s in pathstop.StopStatus if s is not STOPPED])
def test_a_stop_that_did_not_end_stopped_is_never_clean(status):
    one = synthetic_map(
        triggers=[16],
        status=[status],
        max_acc_ratio=[0.5],
        max_jerk_ratio=[0.5],
        axis_stop_time=[[0.25, 0.25, 0.25]],
        joint_distance=[[0.1, 0.1, 0.1]],
        tcp_distance=None,
    )
    assert one.clean.tolist() == [False]


def test_map_times_and_counts():
    stop_map = synthetic_map()
    assert stop_map.n_triggers == 5 and stop_map.n_axes == 3
    assert stop_map.trigger_time.tolist() == [1.0, 2.5, 4.0, 5.5, 7.0]
    assert stop_map.program_time.tolist() == [0.5, 1.25, 2.0, 2.75, 3.5]
    assert stop_map.status_counts() == {"stopped": 4, "infeasible": 1}


# ---------------------------------------------------------------------------------------------
# Annex-B figures

# per axis: (max time, its trigger, its program time, max distance, its trigger, its program
# time, time stop clean, distance stop clean, max clean time, max clean distance)
EXPECTED_ROWS = {
    0: (0.50, 40, 1.25, 0.8, 64, 2.0, False, True, 0.30, 0.8),
    1: (0.60, 88, 2.75, 0.9, 16, 0.5, False, True, 0.35, 0.9),
    2: (0.45, 64, 2.0, 0.9, 112, 3.5, True, False, 0.45, 0.2),
}


def _row_numbers(row):
    return (
        row.max_stop_time,
        row.stop_time_trigger,
        row.stop_time_program_time,
        row.max_distance,
        row.distance_trigger,
        row.distance_program_time,
        row.stop_time_clean,
        row.distance_clean,
        row.max_clean_stop_time,
        row.max_clean_distance,
    )


@pytest.mark.parametrize("axis", [0, 1, 2])
def test_annex_b_row_of_each_axis_takes_each_figure_from_its_own_stop(axis):
    summary = annex_b_summary(synthetic_map())
    row = summary.rows[axis]
    assert (row.speed_override, row.axis) == (0.5, axis)
    assert _row_numbers(row) == EXPECTED_ROWS[axis]


def test_annex_b_overall_worst_case_of_the_robot():
    (worst,) = annex_b_summary(synthetic_map()).overall
    assert worst.speed_override == 0.5
    assert (worst.n_stops, worst.n_not_clean) == (5, 3)
    # robot stop times (0.30, 0.50, 0.45, 0.60, 0.40): the longest is stop 3 at 2.75 s
    assert (worst.max_stop_time, worst.stop_time_program_time) == (0.60, 2.75)
    assert worst.max_clean_stop_time == 0.45
    # the longest TCP distance is stop 4, at 3.5 s; of the clean stops, stop 0's
    assert (worst.max_tcp_distance, worst.tcp_distance_program_time) == (0.15, 3.5)
    assert worst.max_clean_tcp_distance == 0.12


def test_annex_b_keeps_the_order_of_the_maps_and_reads_each_its_own():
    # the same stops at full speed with axis 0 now longest at stop 4: program times double
    times = [list(row) for row in AXIS_STOP_TIME]
    times[4][0] = 0.55
    fast = synthetic_map(override=1.0, axis_stop_time=times, tcp_distance=None)
    summary = annex_b_summary([synthetic_map(), fast], axes=[0])
    assert [(r.speed_override, r.axis) for r in summary.rows] == [(0.5, 0), (1.0, 0)]
    assert _row_numbers(summary.rows[0]) == EXPECTED_ROWS[0]
    assert _row_numbers(summary.rows[1]) == (
        0.55,
        112,
        7.0,
        0.8,
        64,
        4.0,
        False,
        True,
        0.30,
        0.8,
    )
    slow_all, fast_all = summary.overall
    assert fast_all.speed_override == 1.0
    assert (fast_all.max_stop_time, fast_all.stop_time_program_time) == (0.60, 5.5)
    assert math.isnan(fast_all.max_tcp_distance) and math.isnan(fast_all.tcp_distance_program_time)
    assert math.isnan(fast_all.max_clean_tcp_distance)
    assert slow_all.max_tcp_distance == 0.15


def test_annex_b_ties_go_to_the_first_trigger():
    tied = synthetic_map(
        triggers=[16, 40, 64],
        status=[STOPPED] * 3,
        max_acc_ratio=[0.5] * 3,
        max_jerk_ratio=[0.5] * 3,
        axis_stop_time=[[0.25, 0.5, 0.5], [0.5, 0.5, 0.25], [0.5, 0.25, 0.25]],
        joint_distance=[[0.1, 0.3, 0.3], [0.3, 0.3, 0.1], [0.3, 0.1, 0.2]],
        tcp_distance=None,
    )
    rows = annex_b_summary(tied).rows
    assert [r.stop_time_trigger for r in rows] == [40, 16, 16]
    assert [r.distance_trigger for r in rows] == [40, 16, 16]


def test_annex_b_csv_and_text_carry_each_figure_in_its_column():
    summary = annex_b_summary(synthetic_map())
    header, *lines = summary.to_csv().splitlines()
    cells = dict(zip(header.split(","), lines[0].split(",")))
    assert cells["axis"] == "A1"
    assert float(cells["max_stop_time [s]"]) == 0.5
    assert cells["stop_time_trigger"] == "40"
    assert float(cells["stop_time_program_time [s]"]) == 1.25
    assert float(cells["max_distance [rad]"]) == 0.8
    assert float(cells["max_distance [deg]"]) == math.degrees(0.8)
    assert cells["distance_trigger"] == "64"
    assert float(cells["distance_program_time [s]"]) == 2.0
    assert (cells["stop_time_clean"], cells["distance_clean"]) == ("false", "true")
    assert float(cells["max_clean_stop_time [s]"]) == 0.3
    assert float(cells["max_clean_distance [rad]"]) == 0.8
    text_rows = [line for line in summary.to_text().splitlines() if " A1 " in f" {line} "]
    (a1,) = text_rows
    # the worst time is flagged as not clean, the worst distance is not flagged
    assert "0.500*" in a1 and "0.8000 " in a1 and "0.8000*" not in a1
    assert "1.250" in a1 and "2.000" in a1


# ---------------------------------------------------------------------------------------------
# one stop reduced to its numbers, by hand


class _PlaneTcp:
    """TCP = (q0, q1, 0): distances are those of the joint path in the plane."""

    def tcp_positions(self, q):
        q = np.asarray(q, dtype=float)
        return np.column_stack([q[:, 0], q[:, 1], np.zeros(len(q))])


def _hand_stop():
    # trigger 3; axis 0 slows to standstill at row 8, axis 1 turns back and rests from row 4
    q = np.array(
        [
            [-0.5, 0.0],  # q_c(trigger - 3): the jerk of the first braking step reads it
            [0.0, 0.0],
            [1.0, 0.5],  # q_c(trigger - 1)
            [2.0, 1.0],
            [2.75, 0.875],
            [3.25, 0.875],
            [3.5, 0.875],
            [3.5, 0.875],
            [3.5, 0.875],  # standstill: rows 6, 7, 8 equal
        ]
    )
    # axis 0: v = 0 .5 1 1 .75 .5 .25 0 0, a = 0 .5 .5 0 -.25 -.25 -.25 -.25 0,
    #         j = 0 .5 0 -.5 -.25 0 0 0 .25
    # axis 1: v = 0 0 .5 .5 -.125 0 0 0 0, a = 0 0 .5 0 -.625 .125 0 0 0,
    #         j = 0 0 .5 -.5 -.625 .75 -.125 0 0
    limits = pathstop.Limits.from_per_step([0.25, 1.25], [0.25, 1.5], CYCLE_TIME)
    steps = (
        StepInfo(3, 2.5, StepStatus.INFEASIBLE, feasible=False),
        StepInfo(4, 2.75, StepStatus.BRAKING),
        StepInfo(5, 3.0, StepStatus.BRAKING),
        StepInfo(6, 3.25, StepStatus.BRAKING),
        StepInfo(7, 3.25, StepStatus.BRAKING),
        StepInfo(8, 3.25, StepStatus.STOPPED),
    )
    s = np.array([0.0, 1.0, 2.0, 2.5, 2.75, 3.0, 3.25, 3.25, 3.25])
    return StopResult(q, s, 3, 8, pathstop.StopStatus.INFEASIBLE, q, limits, steps)


def test_measure_stop_of_a_stop_worked_out_by_hand():
    measures = measure_stop(_hand_stop(), _PlaneTcp())
    assert measures.trigger == 3 and measures.status is pathstop.StopStatus.INFEASIBLE
    assert measures.stop_steps == 5 and measures.stop_time == 5 * CYCLE_TIME
    assert measures.infeasible_steps == 1
    # axis 0 changes last at row 6, axis 1 at row 4: standstill two rows later, 8 and 6
    assert measures.axis_stop_time.tolist() == [5 * CYCLE_TIME, 3 * CYCLE_TIME]
    assert measures.trigger_position.tolist() == [1.0, 0.5]
    assert measures.stop_position.tolist() == [3.5, 0.875]
    assert measures.joint_distance.tolist() == [2.5, 0.625]  # axis 1: 0.5 out, 0.125 back
    assert measures.joint_displacement.tolist() == [2.5, 0.375]
    # from row 3 on: |a| peaks at 0.25 on axis 0 (0.25 / 0.25 = 1; the 0.5 of row 2 is
    # before the trigger) and 0.625 on axis 1 (/ 1.25 = 0.5); |j| at 0.5 on axis 0 in row 3
    # (/ 0.25 = 2, from rows 0 to 3) and 0.75 on axis 1 (/ 1.5 = 0.5)
    assert measures.max_acc_ratio == 1.0
    assert measures.max_jerk_ratio == 2.0
    # TCP path from row 2: (1, .5) -> (2, 1) -> (2.75, .875) -> (3.25, .875) -> (3.5, .875)
    expected_tcp = math.sqrt(1.0 + 0.25) + math.sqrt(0.5625 + 0.015625) + 0.5 + 0.25
    assert measures.tcp_distance == pytest.approx(expected_tcp, rel=1e-15)
    assert measures.trigger_tcp.tolist() == [1.0, 0.5, 0.0]
    assert measures.stop_tcp.tolist() == [3.5, 0.875, 0.0]


def test_the_hand_stop_checks_as_worked_out():
    report = _hand_stop().check()
    assert report.limits.acc_ratio.tolist() == [1.0, 0.5]
    assert report.limits.jerk_ratio.tolist() == [2.0, 0.5]
    # only row 3 exceeds a limit (axis 0's jerk); axis 0's acceleration is at its limit
    assert report.limits.violating_steps.tolist() == [3]
    # axis 1 turns back at row 4, but v = (.75, -.125) after (1, .5) has a positive dot product
    assert not report.rebound
    assert report.max_path_deviation == 0.0  # q_desired is q itself here
