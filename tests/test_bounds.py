"""The per-axis time-optimal lower bound on stop steps (pathstop.lower_bound_steps)."""

import math

import numpy as np
import pytest

import pathstop
from lp_bound import lp_stop_steps
from pathstop import corpus
from pathstop.bounds import axis_stop_steps, lower_bound_steps_per_axis, trigger_state


def history(v0, a0):
    """q(t-3), q(t-2), q(t-1) with v(t-1) = v0 and a(t-1) = a0."""
    q1 = 0.0
    q2 = q1 - v0
    q3 = q2 - (v0 - a0)
    return np.array([q3, q2, q1])


# ------------------------------------------------------------------------------------------------
# closed forms


def test_at_rest_needs_no_step():
    assert axis_stop_steps(0.0, 0.0, 1.0, 0.1) == 0


@pytest.mark.parametrize("multiple", [1, 2, 3, 5, 6, 6.5, 9, 9.01, 12, 16, 20, 100, 1234.5])
def test_jerk_limited_stop_matches_the_triangular_profile(multiple):
    # Acceleration limit out of reach: the fastest stop from v0 (a0 = 0) uses the triangle
    # a = -jbar * min(i, K + 1 - i), i = 1..K, then a(t+K) = 0; it removes
    # jbar * floor((K + 1)^2 / 4) of velocity. So K is the smallest with that >= v0.
    jbar = 0.25
    v0 = multiple * jbar
    expected = next(k for k in range(10_000) if jbar * math.floor((k + 1) ** 2 / 4) >= v0)
    assert axis_stop_steps(v0, 0.0, 1e6, jbar) == expected
    assert axis_stop_steps(-v0, 0.0, 1e6, jbar) == expected


@pytest.mark.parametrize(("v0", "expected"), [(1.0, 1), (10.0, 10), (10.5, 11), (0.4, 1)])
def test_acceleration_limited_stop_is_v_over_abar(v0, expected):
    # Jerk limit out of reach (jbar >= abar): full deceleration abar for ceil(v0 / abar) steps.
    assert axis_stop_steps(v0, 0.0, 1.0, 10.0) == expected


def test_a_large_deceleration_must_first_be_undone():
    # v0 = jbar, a0 = -3 jbar: the acceleration has to return to 0 at a rate of jbar per step,
    # the velocity passes zero and comes back; by hand the fewest steps are 5
    # (a = -2, -1, 0, 1, 1 times jbar, then 0: v = -1, -2, -2, -1, 0, 0).
    assert axis_stop_steps(1.0, -3.0, 100.0, 1.0) == 5


def test_docstring_example_and_multi_axis_maximum():
    limits = pathstop.Limits.from_per_step([1.0, 1.0], [1.0, 1.0])
    k = np.arange(10.0)
    q = np.stack([3.0 * k, 0.5 * k], axis=1)
    per_axis = lower_bound_steps_per_axis(q, 5, limits)
    assert per_axis.tolist() == [3, 1]
    assert pathstop.lower_bound_steps(q, 5, limits) == 3


def test_samples_before_the_first_equal_it():
    limits = pathstop.Limits.from_per_step([1.0], [1.0])
    q = np.array([[2.0], [2.5], [3.5], [5.0]])
    v, a = trigger_state(q, 1, 1)
    assert v.tolist() == [0.0] and a.tolist() == [0.0]
    v, a = trigger_state(q, 2, 1)
    assert v.tolist() == [0.5] and a.tolist() == [0.5]
    assert pathstop.lower_bound_steps(q, 1, limits) == 0


# ------------------------------------------------------------------------------------------------
# against an independent LP, and achievability


def random_states(n, seed):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        abar = 1.0
        jbar = float(rng.uniform(0.05, 1.5))
        v0 = float(rng.uniform(-25.0, 25.0))
        a0 = float(rng.uniform(-abar, abar))
        yield v0, a0, abar, jbar


@pytest.mark.parametrize(("v0", "a0", "abar", "jbar"), list(random_states(40, seed=7)))
def test_agrees_with_the_linear_program(v0, a0, abar, jbar):
    assert axis_stop_steps(v0, a0, abar, jbar) == lp_stop_steps(history(v0, a0), abar, jbar)


def optimal_positions(v0, a0, abar, jbar, steps):
    """Positions reaching standstill in ``steps``: blend of the lowest and highest sequences."""
    i = np.arange(1, steps + 2, dtype=float)
    back = (steps + 1 - i) * jbar
    low = np.maximum(np.maximum(-abar, a0 - i * jbar), -back)
    high = np.minimum(np.minimum(abar, a0 + i * jbar), back)
    span = high[:-1].sum() - low[:-1].sum()
    weight = 0.0 if span == 0 else (-v0 - low[:-1].sum()) / span
    acc = low + weight * (high - low)
    v = v0 + np.cumsum(acc)
    q = history(v0, a0)[-1] + np.cumsum(v)
    return np.concatenate([history(v0, a0), q, [q[-1]] * 3]).reshape(-1, 1)


@pytest.mark.parametrize(("v0", "a0", "abar", "jbar"), list(random_states(40, seed=11)))
def test_the_bound_is_attained_within_the_limits(v0, a0, abar, jbar):
    steps = axis_stop_steps(v0, a0, abar, jbar)
    q = optimal_positions(v0, a0, abar, jbar, steps)
    limits = pathstop.Limits.from_per_step([abar], [jbar])
    assert pathstop.check_limits(q, limits, start=3).ok
    # rounding of the blend leaves ~1e-15 rad; snap the tail to find the standstill index
    tail = np.abs(np.diff(q[:, 0])) < 1e-12
    moving = np.flatnonzero(~tail)
    standstill = (int(moving[-1]) + 1 if moving.size else 0) + 2
    assert max(standstill, 3) - 3 == steps


def test_no_method_within_the_limits_beats_the_bound_on_corpus_lines():
    cases = corpus.straight_lines(24, seed=5)
    for case in cases:
        bound = pathstop.lower_bound_steps(case.q_desired, case.trigger, case.limits)
        for method in ("dpi", "ali"):
            result = pathstop.simulate_stop(case.q_desired, case.trigger, case.limits, method)
            if result.check().limits.ok:
                assert result.stop_steps >= bound, (case.name, method)


# ------------------------------------------------------------------------------------------------
# input errors


def test_bad_input_names_the_field():
    limits = pathstop.Limits.from_per_step([1.0], [1.0])
    q = np.zeros((5, 1))
    with pytest.raises(pathstop.InvalidInputError, match="trigger"):
        pathstop.lower_bound_steps(q, 5, limits)
    with pytest.raises(pathstop.InvalidInputError, match="limits"):
        pathstop.lower_bound_steps(q, 2, "limits")
    with pytest.raises(pathstop.InvalidInputError, match="shape"):
        pathstop.lower_bound_steps(np.zeros((5, 2)), 2, limits)
    with pytest.raises(pathstop.InvalidInputError, match="acceleration"):
        axis_stop_steps(0.0, 3.0, 1.0, 1.0)
    with pytest.raises(pathstop.InvalidInputError, match="velocity"):
        axis_stop_steps(float("nan"), 0.0, 1.0, 1.0)
    jump = np.array([[0.0], [0.0], [5.0], [5.0]])
    with pytest.raises(pathstop.InvalidInputError, match="axis 0"):
        pathstop.lower_bound_steps(jump, 3, limits)
