"""The per-axis fallback stop of ``"ali"`` (methods/axis_stop.py) and when ``"ali"`` uses it."""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import pathstop
from pathstop import StepStatus, StopStatus
from pathstop.methods.axis_stop import axis_stop_velocities, can_keep_limits


def rebound_avoidable(v, a, jerk, acc):
    """True if the axis can come to rest without reversing (ramp the deceleration down now)."""
    if v < 0.0 or (v == 0.0 and a > 0.0):
        v, a = -v, -a
    while a < 0.0:
        a = min(a + jerk, acc)
        v += a
        if v < 0.0:
            return False
    return True


@settings(max_examples=300, deadline=None)
@given(
    acc=st.floats(0.01, 1.0),
    ratio=st.floats(1.0, 300.0),
    speed=st.floats(-60.0, 60.0),
    scale=st.sampled_from([1.0, 1e-2, 1e-4, 0.0]),
    acceleration=st.floats(-1.0, 1.0),
)
def test_every_axis_comes_to_rest_within_its_limits(acc, ratio, speed, scale, acceleration):
    jerk = acc / ratio
    v, a = speed * acc * scale, acceleration * acc
    direction = math.copysign(1.0, v) if v != 0.0 else (-1.0 if a > 0.0 else 1.0)
    avoidable = rebound_avoidable(v, a, jerk, acc)
    reversed_ = False
    bound = 3 * (abs(v) / acc + 2 * acc / jerk) + 20
    for _ in range(int(bound)):
        v_next = axis_stop_velocities([v], [a], [acc], [jerk])[0]
        a_next = v_next - v
        assert abs(a_next) <= acc * (1 + 1e-9)
        assert abs(a_next - a) <= jerk * (1 + 1e-9)
        reversed_ |= v_next * direction < 0.0
        v, a = v_next, a_next
        if v == 0.0 and a == 0.0:
            break
    else:
        raise AssertionError(f"not at rest after {bound:.0f} steps: v = {v!r}, a = {a!r}")
    if avoidable:
        assert not reversed_, "reversed although a stop without reversing existed"


@settings(max_examples=200, deadline=None)
@given(
    acc=st.floats(0.01, 1.0),
    ratio=st.floats(1.0, 300.0),
    speed=st.floats(-60.0, 60.0),
    excess=st.floats(0.0, 1.0),
    sign=st.sampled_from([-1.0, 1.0]),
)
def test_an_acceleration_beyond_its_limit_is_brought_back_at_once(acc, ratio, speed, excess, sign):
    jerk = acc / ratio
    assert can_keep_limits([sign * (acc + excess * jerk)], [acc], [jerk])
    assert not can_keep_limits([sign * (acc + jerk) * (1 + 1e-9)], [acc], [jerk])
    v, a = speed * acc, sign * (acc + excess * jerk)
    for _ in range(int(3 * (abs(v) / acc + 2 * ratio)) + 20):
        v_next = axis_stop_velocities([v], [a], [acc], [jerk])[0]
        a_next = v_next - v
        assert abs(a_next) <= acc * (1 + 1e-9)
        assert abs(a_next - a) <= jerk * (1 + 1e-9)
        v, a = v_next, a_next
        if v == 0.0 and a == 0.0:
            break
    else:
        raise AssertionError("not at rest")


def test_axes_are_independent_and_a_resting_axis_stays():
    v = axis_stop_velocities([0.5, 0.0, -0.5], [0.0, 0.0, 0.0], [0.1] * 3, [0.01] * 3)
    assert v[1] == 0.0
    assert v[0] == -v[2] and 0.0 < v[0] < 0.5


def kinked_line(kink=2e-3, n=400, kink_at=205):
    """Two axes moving at 4 mm per step; one sample is pushed sideways (an infeasible path)."""
    k = np.arange(n, dtype=float)
    q = np.stack([0.004 * k, np.zeros(n)], axis=1)
    q[kink_at:, 1] += kink
    return q


def test_ali_leaves_an_infeasible_path_rather_than_a_limit():
    q = kinked_line()
    limits = pathstop.Limits([5.0, 5.0], [50.0, 50.0], cycle_time=0.004)
    assert not pathstop.check_limits(q, limits).ok  # the desired path itself is infeasible
    result = pathstop.simulate_stop(q, 200, limits, method="ali")
    report = result.check()
    assert report.limits.ok, report.limits
    assert not report.rebound
    assert result.status is StopStatus.OFF_PATH
    statuses = [step.status for step in result.steps]
    first = statuses.index(StepStatus.OFF_PATH)
    assert all(status is StepStatus.OFF_PATH for status in statuses[first:-1])
    assert statuses[-1] is StepStatus.STOPPED
    assert all(step.feasible for step in result.steps)
    s = result.s[result.trigger :]
    assert np.all(np.diff(s) >= 0.0)  # the path parameter is held once off the path
    # off the path by no more than the kink: the axes brake from where they were
    assert report.max_path_deviation <= 2e-3 + 1e-15


def test_the_paper_ali_on_the_same_path_exceeds_the_limits():
    q = kinked_line()
    limits = pathstop.Limits([5.0, 5.0], [50.0, 50.0], cycle_time=0.004)
    result = pathstop.simulate_stop(q, 200, limits, method="ali-paper")
    assert not result.check().limits.ok


def test_noise_larger_than_the_limits_in_a_correction_keeps_the_limits():
    k = np.arange(600, dtype=float)
    q = np.stack([0.004 * k, 0.002 * k], axis=1)
    limits = pathstop.Limits([5.0, 5.0], [50.0, 50.0], cycle_time=0.004)
    jbar = limits.jbar
    rng = np.random.default_rng(3)
    stopper = pathstop.Stopper(limits, method="ali")
    stopper.follow(q[:300])
    stopper.trigger()
    corrected = q.copy()
    rows, statuses = [], []
    for k in range(300, 600):
        if k == 303:
            start = math.floor(stopper.s) + 1
            corrected[start:] += rng.normal(0.0, 30.0, (600 - start, 2)) * jbar
            stopper.revise_path(start, corrected[start:k])
        rows.append(stopper.update(corrected[k]))
        statuses.append(stopper.last_step.status)
        if stopper.state is pathstop.StopperState.STOPPED:
            break
    assert stopper.state is pathstop.StopperState.STOPPED
    q_c = np.concatenate([q[:300], np.array(rows)])
    assert pathstop.check_limits(q_c, limits, start=300).ok
    assert StepStatus.OFF_PATH in statuses
    assert not pathstop.has_rebound(q_c, start=300)
