"""The checkers users judge results by, against numbers worked out by hand.

Every expected value below is written out (differences of small dyadic numbers, exact in
floats), never computed with the project's own functions: a checker that is wrong in the same
way as a helper of the test would otherwise pass unseen. The definitions are those of
docs/definitions.md: backward differences in steps, samples before the first equal to the
first, and a limit violated when ``|a(k)| > abar (1 + 1e-6)`` or ``|j(k)| > jbar (1 + 1e-6)``.
"""

import numpy as np
import pytest

import pathstop
from pathstop.checks import (
    RELATIVE_TOLERANCE,
    backward_differences,
    check_limits,
    has_rebound,
    path_deviation,
    standstill_index,
)

# ---------------------------------------------------------------------------------------------
# backward differences

# two axes; row k of v, a, j is the difference ending at sample k, and the samples before
# sample 0 equal it (so row 0 is zero and row 1 sees the whole first step)
HAND_Q = [[1.0, 5.0], [3.0, 5.0], [6.0, 4.0], [10.0, 4.0], [10.0, 4.0], [10.0, 4.5]]
HAND_V = [[0.0, 0.0], [2.0, 0.0], [3.0, -1.0], [4.0, 0.0], [0.0, 0.0], [0.0, 0.5]]
HAND_A = [[0.0, 0.0], [2.0, 0.0], [1.0, -1.0], [1.0, 1.0], [-4.0, 0.0], [0.0, 0.5]]
HAND_J = [[0.0, 0.0], [2.0, 0.0], [-1.0, -1.0], [0.0, 2.0], [-5.0, -1.0], [4.0, 0.5]]


def test_backward_differences_match_a_hand_table_row_for_row():
    v, a, j = backward_differences(HAND_Q)
    assert v.tolist() == HAND_V
    assert a.tolist() == HAND_A
    assert j.tolist() == HAND_J


def test_backward_differences_at_the_first_rows_repeat_the_first_sample():
    # samples before the first equal it: a trajectory that moves from its first sample on
    # has all of its first step in row 1 of v, a and j, and nothing in row 0
    v, a, j = backward_differences([[5.0], [6.0], [6.0]])
    assert v[:, 0].tolist() == [0.0, 1.0, 0.0]
    assert a[:, 0].tolist() == [0.0, 1.0, -1.0]
    assert j[:, 0].tolist() == [0.0, 1.0, -2.0]
    v, a, j = backward_differences([[2.0]])
    assert (v.tolist(), a.tolist(), j.tolist()) == ([[0.0]], [[0.0]], [[0.0]])


def test_a_step_after_a_hold_is_an_acceleration_in_its_own_row():
    # q = 0, 0, 0, 1.5: v, a and j all jump at row 3, the sample that moved
    v, a, j = backward_differences([[0.0], [0.0], [0.0], [1.5]])
    assert v[:, 0].tolist() == [0.0, 0.0, 0.0, 1.5]
    assert a[:, 0].tolist() == [0.0, 0.0, 0.0, 1.5]
    assert j[:, 0].tolist() == [0.0, 0.0, 0.0, 1.5]
    report = check_limits([[0.0], [0.0], [0.0], [1.5]], pathstop.Limits.from_per_step([1.0], [2.0]))
    assert report.violating_steps.tolist() == [3]
    assert report.acc_ratio.tolist() == [1.5] and report.jerk_ratio.tolist() == [0.75]
    assert not report.ok


# ---------------------------------------------------------------------------------------------
# limit check: at, just under and over each limit


def test_the_tolerance_is_one_part_in_a_million():
    assert RELATIVE_TOLERANCE == 1e-6


FACTORS = [
    pytest.param(1.0, True, id="at-limit"),
    pytest.param(1.0 + 0.5e-6, True, id="0.5e-6-over-within-tolerance"),
    pytest.param(1.0 + 2e-6, False, id="2e-6-over"),
    pytest.param(1.0 + 1e-4, False, id="1e-4-over"),
]
PLACES = [pytest.param(1, id="first-rows"), pytest.param(5, id="after-a-hold")]


@pytest.mark.parametrize("hold", PLACES)
@pytest.mark.parametrize(("factor", "within"), FACTORS)
def test_acceleration_at_under_and_over_the_limit(factor, within, hold):
    # the robot is held for `hold` samples, then steps by x and moves on at x per step:
    # a = x only at row `hold`, j = x there and -x the row after; jbar = 4 abar keeps the
    # jerk at a quarter of its limit
    x = 0.25 * factor
    q = [[0.0]] * hold + [[x], [2.0 * x]]
    report = check_limits(q, pathstop.Limits.from_per_step([0.25], [1.0]))
    assert report.acc_ratio.tolist() == [factor]
    assert report.jerk_ratio.tolist() == [0.25 * factor]
    assert report.ok is within
    assert report.violating_steps.tolist() == ([] if within else [hold])
    assert report.worst_ratio == factor


@pytest.mark.parametrize("hold", PLACES)
@pytest.mark.parametrize(("factor", "within"), FACTORS)
def test_jerk_at_under_and_over_the_limit(factor, within, hold):
    # the same motion with abar = 4 jbar: j = +x at row `hold` and -x at the row after both
    # reach the jerk limit, the acceleration stays at a quarter of its own
    x = 0.25 * factor
    q = [[0.0]] * hold + [[x], [2.0 * x]]
    report = check_limits(q, pathstop.Limits.from_per_step([1.0], [0.25]))
    assert report.jerk_ratio.tolist() == [factor]
    assert report.acc_ratio.tolist() == [0.25 * factor]
    assert report.ok is within
    assert report.violating_steps.tolist() == ([] if within else [hold, hold + 1])
    assert report.max_jerk_ratio == factor and report.max_acc_ratio == 0.25 * factor


@pytest.mark.parametrize(("factor", "within"), FACTORS)
def test_a_braking_acceleration_counts_by_its_magnitude(factor, within):
    # moving at 0.5 per step, then slowing by x: from row 3 on, a = -x, 0 and j = -x, x
    x = 0.25 * factor
    q = [[0.0], [0.5], [1.0], [1.5 - x], [2.0 - 2.0 * x]]
    _, a, _ = backward_differences(q)
    assert a[3, 0] == pytest.approx(-x, rel=1e-12, abs=0.0)
    report = check_limits(q, pathstop.Limits.from_per_step([0.25], [1.0]), start=3)
    assert report.acc_ratio[0] == pytest.approx(factor, rel=1e-12, abs=0.0)
    assert report.ok is within
    assert report.violating_steps.tolist() == ([] if within else [3])


def test_per_axis_ratios_and_the_worst_of_them():
    # HAND_Q with abar = (4, 1), jbar = (4, 2): |a|/abar peaks at exactly 1 on both axes (not a
    # violation), |j|/jbar at 1.25 on axis 0 in row 4 (the only violation) and 1 on axis 1
    limits = pathstop.Limits.from_per_step([4.0, 1.0], [4.0, 2.0])
    report = check_limits(HAND_Q, limits)
    assert report.acc_ratio.tolist() == [1.0, 1.0]
    assert report.jerk_ratio.tolist() == [1.25, 1.0]
    assert report.max_acc_ratio == 1.0 and report.max_jerk_ratio == 1.25
    assert report.worst_ratio == 1.25
    assert report.violating_steps.tolist() == [4] and not report.ok


def test_start_skips_earlier_rows_and_steps_stay_absolute():
    limits = pathstop.Limits.from_per_step([4.0, 1.0], [4.0, 2.0])
    # rows 3..5: |a|/abar = (0.25, 1, 0) and (1, 0, 0.5); |j|/jbar = (0, 1.25, 1) and (1, 0.5, 0.25)
    from_3 = check_limits(HAND_Q, limits, start=3)
    assert from_3.acc_ratio.tolist() == [1.0, 1.0]
    assert from_3.jerk_ratio.tolist() == [1.25, 1.0]
    assert from_3.violating_steps.tolist() == [4]
    # row 5 only: a = (0, 0.5), j = (4, 0.5)
    from_5 = check_limits(HAND_Q, limits, start=5)
    assert from_5.acc_ratio.tolist() == [0.0, 0.5]
    assert from_5.jerk_ratio.tolist() == [1.0, 0.25]
    assert from_5.ok and from_5.violating_steps.tolist() == []
    with pytest.raises(pathstop.InvalidInputError, match=r"start must lie in \[0, 5\], got 6"):
        check_limits(HAND_Q, limits, start=6)


def test_violations_on_two_axes_are_one_sorted_list_of_steps():
    # axis 0 steps by 2 at row 2 (a = 2, -2 at rows 2, 3); axis 1 by 3 at row 6 (rows 6, 7)
    q = [[0.0, 0.0]] * 2 + [[2.0, 0.0]] * 4 + [[2.0, 3.0]] * 2
    report = check_limits(q, pathstop.Limits.from_per_step([1.0, 1.0], [10.0, 10.0]))
    assert report.violating_steps.tolist() == [2, 3, 6, 7]
    assert report.acc_ratio.tolist() == [2.0, 3.0]
    assert report.jerk_ratio.tolist() == [0.4, 0.6]


# ---------------------------------------------------------------------------------------------
# path deviation


def test_path_deviation_to_a_polyline_by_hand():
    desired = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0]]  # an L: along x, then up
    points = [
        [1.0, 0.0],  # on the first segment
        [1.0, 1.0],  # 1 from either segment
        [3.0, 1.0],  # 1 right of the second segment
        [-3.0, 4.0],  # before the start: 5 from (0, 0)
        [5.0, 6.0],  # past the end: 5 from (2, 2)
        [1.5, -0.5],  # below the first segment: 0.5
        [2.0, 2.0],  # the last sample
    ]
    assert path_deviation(points, desired).tolist() == [0.0, 1.0, 1.0, 5.0, 5.0, 0.5, 0.0]


def test_path_deviation_with_a_repeated_sample_and_a_single_sample():
    # a zero-length segment (a held sample) is a point, not a division by zero
    desired = [[0.0, 0.0], [0.0, 0.0], [4.0, 0.0]]
    assert path_deviation([[2.0, 3.0], [0.0, -2.0]], desired).tolist() == [3.0, 2.0]
    assert path_deviation([[3.0, 4.0], [0.0, 0.0]], [[0.0, 0.0]]).tolist() == [5.0, 0.0]
    # one axis: the distance is the gap to the interval the samples span
    assert path_deviation([[0.5], [3.0], [-1.0]], [[0.0], [1.0], [2.0]]).tolist() == [
        0.0,
        1.0,
        1.0,
    ]


# ---------------------------------------------------------------------------------------------
# standstill and rebound


@pytest.mark.parametrize(
    ("q", "start", "expected"),
    [
        pytest.param([0, 1, 2, 2, 2, 2], 0, 4, id="two-held-samples-after-the-last-move"),
        pytest.param([0, 1, 2, 2, 2, 2], 5, 5, id="not-before-start"),
        pytest.param([0, 1, 2, 2, 2], 0, 4, id="standstill-at-the-last-sample"),
        pytest.param([0, 1, 2, 2], 0, None, id="one-held-sample-is-not-standstill"),
        pytest.param([0, 1, 2, 3], 0, None, id="still-moving"),
        pytest.param([3, 3, 3], 0, 0, id="at-rest-throughout"),
        pytest.param([0, 0, 0, 1, 0, 0, 0], 0, 6, id="rest-before-a-move-does-not-count"),
        pytest.param([0, 0, 0, 1, 0, 0, 0], 2, 6, id="from-start-on"),
    ],
)
def test_standstill_index_by_hand(q, start, expected):
    assert standstill_index(np.array(q, dtype=float).reshape(-1, 1), start=start) == expected


def test_standstill_waits_for_the_last_axis():
    # axis 0 stops moving at row 1, axis 1 at row 3: standstill is two rows later, at 5
    q = [[0.0, 0.0], [1.0, 1.0], [1.0, 2.0], [1.0, 2.5], [1.0, 2.5], [1.0, 2.5], [1.0, 2.5]]
    assert standstill_index(q) == 5
    assert standstill_index([row[:1] for row in q]) == 3
    assert standstill_index(q, start=6) == 6


@pytest.mark.parametrize(
    ("q", "start", "expected"),
    [
        pytest.param([0, 1, 2, 2.5, 2.75, 2.75, 2.75], 1, False, id="monotone-stop"),
        pytest.param([0, 1, 2, 2.5, 2.4, 2.4, 2.4], 1, True, id="turns-back"),
        pytest.param([0, 1, 2, 2, 3, 3, 3], 1, True, id="resumes-after-zero-velocity"),
        pytest.param([0, 1, 0, 0, 0, 0], 3, False, id="reversal-before-start-ignored"),
        pytest.param([0, 1, 0, 0, 0, 0], 1, True, id="reversal-from-start-on"),
        pytest.param([0, 1, 2, 3], 1, False, id="still-moving-forward"),
        pytest.param([0, 1, 2], 2, False, id="one-row-cannot-rebound"),
        # from row 0 on: its zero velocity is the padding before the first sample, not a stop
        pytest.param([0, 1, 2, 2, 2], 0, False, id="from-rest-at-the-first-sample"),
        pytest.param([0, 1, 2, 2, 3], 0, True, id="resumes-from-row-0-on"),
        pytest.param([0, 0, 1, 2], 0, True, id="at-rest-then-moving"),
    ],
)
def test_has_rebound_by_hand(q, start, expected):
    assert has_rebound(np.array(q, dtype=float).reshape(-1, 1), start=start) is expected


def test_rebound_is_the_velocity_vector_turning_back_not_one_axis():
    # v = (1, 1) then (2, -0.5): axis 1 reverses but the dot product 1.5 is positive (a corner
    # of the path, not a rebound); then (-1, 0.25) against (2, -0.5): dot -2.125, a rebound
    corner = [[0.0, 0.0], [1.0, 1.0], [3.0, 0.5], [3.0, 0.5], [3.0, 0.5]]
    assert not has_rebound(corner, start=1)
    back = [[0.0, 0.0], [1.0, 1.0], [3.0, 0.5], [2.0, 0.75], [2.0, 0.75], [2.0, 0.75]]
    assert has_rebound(back, start=1)
    assert not has_rebound(back[:3], start=1)
