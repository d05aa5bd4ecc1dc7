"""Stopper faults that a stop's verdict hides, each checked directly on a small stop.

A path end continued the wrong way, an infinite sample taken as a position and a braking step
missing from ``StopResult.steps`` all still give a stop that looks plausible; these tests pin
the behaviour on straight lines with dyadic speeds, where the expected numbers are exact.
"""

import numpy as np
import pytest

import pathstop
from pathstop import StepStatus, StopperState, StopStatus

LIMITS = pathstop.Limits([5.0, 5.0], [50.0, 50.0], cycle_time=0.004)
DIRECTION = np.array([2.0**-8, -(2.0**-9)])  # per step: about 1 and 0.5 rad/s
METHODS = ("ali", "ali-paper", "dpi")


def line(n_samples):
    """q(k) = k * DIRECTION, exact in floats."""
    return np.outer(np.arange(n_samples, dtype=float), DIRECTION)


# ---------------------------------------------------------------------------------------------
# the path's end


def test_after_the_path_ends_its_samples_continue_forward_along_the_last_segment():
    # 60 samples, a stop from sample 55: braking needs about 70 cycles, so the samples end
    # (end_path after sample 59) long before standstill and the stopper continues the path
    q = line(60)
    stopper = pathstop.Stopper(LIMITS)
    stopper.follow(q[:55])
    stopper.trigger()
    for m in range(55, 66):
        if m == 60:
            stopper.end_path()
        stopper.update(q[min(m, 59)])
    path = stopper.path
    assert [path.sample(m) for m in range(56, 60)] == q[56:60].tolist()
    # the path ended at sample 59: from there it is 59 + n steps along DIRECTION
    for n in range(1, 7):
        assert path.sample(59 + n) == [(59 + n) * 2.0**-8, -(59 + n) * 2.0**-9]


@pytest.mark.parametrize("method", METHODS)
def test_a_stop_past_the_path_end_keeps_going_forward_and_says_so(method):
    q = line(60)
    result = pathstop.simulate_stop(q, 55, LIMITS, method=method)
    assert result.status is StopStatus.PATH_END
    statuses = [step.status for step in result.steps]
    assert StepStatus.PATH_END in statuses
    # the commanded motion along the line never turns back, and ends beyond the last sample
    along = np.diff(result.q, axis=0) @ DIRECTION
    assert np.all(along >= 0.0)
    assert (result.q[-1] - q[-1]) @ DIRECTION > 0.0
    # a step is reported PATH_END exactly when its command lies past the last sample (the
    # step that reaches standstill reports STOPPED)
    for step, row in zip(result.steps, result.q[result.trigger :]):
        past = (row - q[-1]) @ DIRECTION > 0.0
        assert (step.status is StepStatus.PATH_END) == (
            past and step.status is not StepStatus.STOPPED
        )
    report = result.check()
    assert report.limits.ok and not report.rebound
    assert np.all(result.q[-1] * np.sign(DIRECTION) > q[-1] * np.sign(DIRECTION))


@pytest.mark.parametrize("method", METHODS)
def test_a_stop_that_fits_in_the_path_does_not_reach_its_end(method):
    q = line(200)
    result = pathstop.simulate_stop(q, 55, LIMITS, method=method)
    assert result.status is StopStatus.STOPPED
    assert all(step.status is not StepStatus.PATH_END for step in result.steps)
    assert (result.q[-1] - q[-1]) @ DIRECTION < 0.0


# ---------------------------------------------------------------------------------------------
# non-finite samples


INFINITE = [
    pytest.param(np.array([np.inf, 0.0]), id="inf-array"),
    pytest.param(np.array([0.0, -np.inf]), id="minus-inf-array"),
    pytest.param([float("inf"), 0.0], id="inf-list"),
    pytest.param([0.0, float("-inf")], id="minus-inf-list"),
    pytest.param(np.array([np.inf, -np.inf]), id="inf-and-minus-inf"),
    pytest.param(np.array([np.nan, 0.0]), id="nan"),
    pytest.param(np.array([np.inf, 0.0], dtype=np.float32), id="inf-float32"),
]


@pytest.mark.parametrize("bad", INFINITE)
def test_an_infinite_sample_while_following_is_ignored_and_starts_a_stop(bad):
    q = line(40)
    stopper = pathstop.Stopper(LIMITS)
    stopper.follow(q[:30])
    out = stopper.update(bad)
    assert stopper.last_step.status is StepStatus.INVALID_SAMPLE
    assert stopper.state is StopperState.BRAKING
    assert np.all(np.isfinite(out))
    # the sample is replaced by the line's continuation, sample 30 itself
    assert stopper.path.sample(30) == q[30].tolist()
    assert abs(out - q[29]).max() < 2.0 * abs(DIRECTION).max()


@pytest.mark.parametrize("bad", INFINITE)
def test_an_infinite_sample_while_braking_is_ignored(bad):
    q = line(200)
    stopper = pathstop.Stopper(LIMITS)
    stopper.follow(q[:30])
    stopper.trigger()
    for row in q[30:35]:
        stopper.update(row)
    out = stopper.update(bad)
    assert stopper.last_step.status is StepStatus.INVALID_SAMPLE
    assert stopper.state is StopperState.BRAKING
    assert np.all(np.isfinite(out))
    assert stopper.path.sample(35) == q[35].tolist()


def test_the_first_sample_must_not_be_infinite():
    with pytest.raises(pathstop.InvalidInputError, match="first sample"):
        pathstop.Stopper(LIMITS).update([np.inf, 0.0])
    with pytest.raises(pathstop.InvalidInputError, match="first sample"):
        pathstop.Stopper(LIMITS).update(np.array([0.0, -np.inf]))


def test_huge_finite_samples_whose_sum_overflows_are_samples():
    stopper = pathstop.Stopper(LIMITS)
    stopper.update([0.0, 0.0])
    out = stopper.update([1.5e308, 1.5e308])  # the sum is inf, each entry finite
    assert stopper.last_step.status is StepStatus.FOLLOWING
    assert out.tolist() == [1.5e308, 1.5e308]


# ---------------------------------------------------------------------------------------------
# the steps of a stop


@pytest.mark.parametrize("method", METHODS)
def test_steps_hold_one_entry_per_braking_row_from_the_trigger_on(method):
    q = line(200)
    trigger = 55
    result = pathstop.simulate_stop(q, trigger, LIMITS, method=method)
    assert result.status is StopStatus.STOPPED
    assert [step.k for step in result.steps] == list(range(trigger, result.stop_index + 1))
    assert len(result.steps) == result.stop_steps + 1
    assert result.steps[0].status is StepStatus.BRAKING
    assert result.steps[-1].status is StepStatus.STOPPED
    s = result.s[trigger:]
    assert np.array_equal([step.s for step in result.steps], s, equal_nan=True)


@pytest.mark.parametrize("method", METHODS)
def test_steps_are_what_the_online_stopper_reported(method):
    q = line(200)
    trigger = 55
    result = pathstop.simulate_stop(q, trigger, LIMITS, method=method)
    stopper = pathstop.Stopper(LIMITS, method=method)
    online = []
    for k, row in enumerate(q):
        if k == trigger:
            stopper.trigger()
        stopper.update(row)
        if k >= trigger:
            online.append(stopper.last_step)
        if stopper.state is StopperState.STOPPED:
            break
    assert len(online) == len(result.steps)
    for ours, theirs in zip(result.steps, online):
        assert ours.k == theirs.k and ours.status is theirs.status
        assert ours.feasible == theirs.feasible and ours.iterations == theirs.iterations
        assert ours.s == theirs.s or (np.isnan(ours.s) and np.isnan(theirs.s))


@pytest.mark.parametrize("method", METHODS)
def test_an_infeasible_first_braking_step_is_counted(method):
    # the program doubles its speed at sample 54, the cycle before the trigger: a(54) is 2^-8
    # per step^2, about 49 times abar, so the first braking step cannot keep the jerk limit
    # (it is the only step that cannot) and the stop must report it
    k = np.arange(200, dtype=float)
    q = np.outer(np.where(k < 53, k, 2.0 * k - 53.0), DIRECTION)
    result = pathstop.simulate_stop(q, 55, LIMITS, method=method)
    assert result.steps[0].k == 55
    assert [step.feasible for step in result.steps[:3]] == [False, True, True]
    assert result.infeasible_steps == 1
    assert result.status is StopStatus.INFEASIBLE
