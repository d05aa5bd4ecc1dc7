"""The certificate of benchmarks.fuzz.unavoidable on fuzz cases of the recorded sweep."""

import numpy as np
import pytest

pytest.importorskip("scipy")

from benchmarks.fuzz.unavoidable import classify, least_travel, room_before_turn  # noqa: E402


def test_a_rebound_no_stop_could_avoid():
    verdict = classify(20257766)
    assert verdict.reason == "unavoidable"
    assert verdict.travel > 1.4 * verdict.room


def test_a_rebound_that_a_stop_on_the_path_could_have_avoided():
    verdict = classify(20285971)  # tests/regressions/fuzz-d2-full-20285971-ali.json
    assert verdict.reason == "avoidable"
    assert verdict.travel < verdict.room


def test_least_travel_of_an_axis_at_constant_speed():
    # v = 0.01 per step, abar = 1e-3, jbar = 1e-4: in continuous time the shortest stop ramps
    # the deceleration up and down with the jerk limit (peak sqrt(v jbar) = abar), 20 steps,
    # travel v T / 2 = 0.1; the discrete stop is within a step of it
    history = np.array([0.0, 0.01, 0.02])
    travel = least_travel(history, 1e-3, 1e-4, 200)
    assert travel is not None
    assert travel == pytest.approx(0.1, abs=0.01)
    assert travel > 0.01**2 / (2 * 1e-3)  # more than with the acceleration limit alone


def test_a_stop_that_must_reverse_has_no_least_travel():
    # decelerating at the limit with almost no speed left: the acceleration cannot be ramped
    # down before the velocity crosses zero
    history = np.array([0.0, 0.002, 0.003])  # v = 0.001, a = -0.001
    assert least_travel(history, 1e-3, 1e-5, 400) is None


def test_room_before_the_turn_of_a_parabola():
    x = 1.0 - (np.arange(20, dtype=float) - 12.0) ** 2 * 1e-3  # rises to 1.0 at sample 12
    room, turns = room_before_turn(x, 6)
    assert turns
    assert room == pytest.approx(1.0 - x[5], rel=1e-3)


def test_a_case_of_several_axes_is_certified_by_the_on_path_search():
    # an 8-axis corner program of the recorded sweep: a warp of the C2 curve stops on the path
    # without reversing, so a rebound there would have been avoidable
    pytest.importorskip("ruckig")  # benchmarks.space
    assert classify(20250601).reason == "avoidable"
