"""Stopper details that the verdict tests do not reach: margins, path ends, revisions, errors.

Every expected value is worked out by hand in the comments (powers of two keep the arithmetic
exact where equality is asserted).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import pathstop
from pathstop import StepFlags, StepStatus, StopperState
from pathstop.errors import InvalidInputError

# T = 1/16 s: abar = 16 / 256 = 1/16 rad/step^2, jbar = 128 / 4096 = 1/32 rad/step^3, both exact
COARSE = pathstop.Limits([16.0], [128.0], cycle_time=0.0625)
STEP = 0.25  # rad per sample along the path

# abar = 0.1 * 1e-6 = 1e-7 rad/step^2, jbar = 1000 * 1e-9 = 1e-6 rad/step^3
FINE = pathstop.Limits([0.1], [1000.0], cycle_time=0.001)

# the verdict tests' limits: abar = 5 * 0.004^2 = 8e-5, jbar = 50 * 0.004^3 = 3.2e-6
LIMITS = pathstop.Limits([5.0, 5.0], [50.0, 50.0], cycle_time=0.004)
DIRECTION = np.array([2.0**-8, -(2.0**-9)])


def test_the_path_past_its_end_runs_along_the_last_segment_then_holds():
    # samples 0, 1/4, 1/2, 3/4; the stop starts at sample 3, then the path ends (end_path): it
    # has ended at index 3 with direction 1/4. reach = 10 + ceil(|d| / abar + abar / jbar)
    # = 10 + ceil(4 + 2) = 16, so sample m (m >= 4) is 3/4 + min(m - 3, 16) / 4: 1.0 at m = 4,
    # 4.75 from m = 19 on. Invalid samples afterwards are replaced by that same extrapolation,
    # braking or stopped.
    stopper = pathstop.Stopper(COARSE)
    for k in range(3):
        stopper.update([k * STEP])
    stopper.trigger()
    stopper.update([3 * STEP])
    stopper.end_path()
    stopper.update([3 * STEP])
    assert stopper.path.samples[-1] == [1.0]
    for _ in range(5, 26):
        stopper.update([math.nan])
    assert stopper.k == 25 and stopper.path.offset == 0
    expected = [0.75 + min(m - 3, 16) * 0.25 for m in range(4, 26)]
    assert [row[0] for row in stopper.path.samples[4:]] == expected
    assert stopper.path.samples[18] == [4.5] and stopper.path.samples[19] == [4.75]


def test_a_trigger_before_the_first_sample_starts_at_s_zero():
    # nothing lies behind sample 0: the stop starts (and, at rest, ends) at s = 0
    for method in ("ali", "ali-paper"):
        stopper = pathstop.Stopper(COARSE, method=method)
        stopper.trigger()
        q = stopper.update([0.5])
        assert q.tolist() == [0.5]
        assert stopper.state is StopperState.STOPPED
        assert stopper.s == 0.0 and stopper.last_step.s == 0.0


def test_follow_is_rejected_while_braking():
    stopper = pathstop.Stopper(COARSE)
    for k in range(3):
        stopper.update([k * STEP])
    stopper.trigger()
    stopper.update([3 * STEP])
    assert stopper.state is StopperState.BRAKING
    with pytest.raises(InvalidInputError, match="following, it is braking"):
        stopper.follow([[1.0], [1.25]])


def test_revise_path_names_the_first_index_it_would_accept():
    stopper = pathstop.Stopper(COARSE)
    for k in range(6):
        stopper.update([k * STEP])
    # newest sample 5 while following: the first revisable one would be 6
    with pytest.raises(InvalidInputError, match=r"while following.*the first would be 6\)"):
        stopper.revise_path(5, [[1.0]])
    stopper.trigger()
    stopper.update([1.5])
    for _ in range(40):
        stopper.update([1.5])
        if stopper.state is StopperState.STOPPED:
            break
    assert stopper.state is StopperState.STOPPED
    newest = stopper.k
    with pytest.raises(
        InvalidInputError, match=rf"once stopped.*the first would be {newest + 1}\)"
    ):
        stopper.revise_path(newest, [[1.5]])


def test_follow_through_update_keeps_the_count_of_samples():
    # 300 samples: the old ones are dropped in batches, the index of the newest stays 299 and
    # the samples kept end at 299 / 1024
    stopper = pathstop.Stopper(LIMITS)
    for k in range(300):
        stopper.update([k / 1024.0, 0.0])
    assert stopper.k == 299
    assert stopper.path.newest == 299
    assert stopper.path.samples[-1] == [299 / 1024.0, 0.0]
    assert stopper.path.offset + len(stopper.path.samples) == 300


def test_a_long_stop_keeps_the_samples_behind_its_path_parameter():
    # q(k) = k * DIRECTION, trigger at 450: the stop needs about 75 steps and lags tens of
    # samples behind the newest one when old samples are dropped (at k = 516); every step stays
    # feasible and on the straight path, ending at s * DIRECTION
    stopper = pathstop.Stopper(LIMITS)
    statuses = []
    for k in range(700):
        if k == 450:
            stopper.trigger()
        stopper.update(k * DIRECTION)
        if k >= 450:
            statuses.append(stopper.last_step.status)
    assert stopper.state is StopperState.STOPPED
    assert set(statuses) <= {StepStatus.BRAKING, StepStatus.STOPPED}
    final = stopper.update(700 * DIRECTION)
    assert final == pytest.approx(stopper.s * DIRECTION, abs=1e-12)
    assert 450 < stopper.s < 560


def _infeasible_program():
    # k * DIRECTION up to 52, then (2k - 53) * DIRECTION: the speed doubles at sample 54, so
    # the first braking step after it cannot keep the jerk limit
    k = np.arange(60, dtype=float)
    return np.outer(np.where(k < 53, k, 2.0 * k - 53.0), DIRECTION)


def test_an_infeasible_step_is_reported_as_infeasible():
    q = _infeasible_program()
    stopper = pathstop.Stopper(LIMITS)
    for k in range(55):
        stopper.update(q[k])
    stopper.trigger()
    stopper.update(q[55])
    assert stopper.last_step.status is StepStatus.INFEASIBLE
    assert stopper.last_step.feasible is False


def test_an_invalid_sample_that_starts_an_infeasible_stop_keeps_its_feasible_flag():
    q = _infeasible_program()
    stopper = pathstop.Stopper(LIMITS)
    for k in range(55):
        stopper.update(q[k])
    stopper.update([math.nan, 0.0])  # ignored, and starts the stop
    # the worse of the two is the status, both are flags
    assert stopper.last_step.status is StepStatus.INFEASIBLE
    assert stopper.last_step.flags & StepFlags.INVALID_SAMPLE
    assert stopper.last_step.flags & StepFlags.INFEASIBLE
    assert stopper.last_step.feasible is False


def _stop_at(stopper, position):
    for _ in range(3):
        stopper.update([position])
    stopper.trigger()
    stopper.update([position])


def test_margins_and_check_factors():
    # margin m = 1e-7: targets x (1 - 2m), check factors (1 - m) / (1 - 2m) = 1 + 1e-7 + 2e-14
    plain_acc, plain_jerk, plain_factor = 1e-7 * (1 - 2e-7), 1e-6 * (1 - 2e-7), 1.0000001000000200
    # at q = 3 the rounding of positions, 16 ulp(6) = 16 * 2^-50 = 1.4210854715202004e-14, is
    # 1.4210854715202004e-7 of abar = 1e-7 (more than m) and 1.42e-8 of jbar (less)
    raised_m = 1.4210854715202004e-7
    raised_acc = 1e-7 * (1 - 2 * raised_m)  # 9.999997157829057e-08
    raised_factor = (1 - raised_m) / (1 - 2 * raised_m)  # 1 + 1.4210856734e-7
    stopper = pathstop.Stopper(FINE)

    def check(acc, acc_factor):
        limits = stopper._static_limits
        assert limits.acc_target == [pytest.approx(acc, rel=1e-12, abs=0.0)]
        assert limits.jerk_target == [pytest.approx(plain_jerk, rel=1e-12, abs=0.0)]
        assert stopper._acc_check_factor == [pytest.approx(acc_factor, rel=1e-13, abs=0.0)]
        assert limits.acc_check == [pytest.approx(acc * acc_factor, rel=1e-12, abs=0.0)]
        jerk_factor = [c / t for c, t in zip(limits.jerk_check, limits.jerk_target)]
        assert jerk_factor == [pytest.approx(plain_factor, rel=1e-13, abs=0.0)]
        assert limits.jerk_check == [pytest.approx(plain_jerk * plain_factor, rel=1e-12, abs=0.0)]

    check(plain_acc, plain_factor)
    _stop_at(stopper, 3.0)  # beyond the plain reach of 1 rad: margins raised
    check(raised_acc, raised_factor)
    stopper.reset()
    _stop_at(stopper, 0.5)  # within it: the plain limits again
    check(plain_acc, plain_factor)
    stopper.reset()
    _stop_at(stopper, -3.0)
    check(raised_acc, raised_factor)
    stopper.reset()
    _stop_at(stopper, 1.0)  # exactly at the plain reach: 16 ulp(2) / 1e-7 = 7.1e-8 < m
    check(plain_acc, plain_factor)


def test_simulate_stop_with_a_trigger_at_sample_two_keeps_the_sample_indices():
    # trigger 2: sample 0 is followed first, sample 1 is the cycle before the trigger, so the
    # first braking step is cycle 2 and its path parameter starts from s = 1
    q = np.outer(np.arange(40, dtype=float), DIRECTION)
    result = pathstop.simulate_stop(q, 2, LIMITS)
    assert result.trigger == 2
    assert result.steps[0].k == 2
    assert result.steps[0].s > 1.0


def test_a_step_past_the_path_end_keeps_its_feasible_flag():
    # without the final stop the stop rebounds (the paper's Fig. 8) and its last steps cannot
    # keep the limits. Past the end at sample 50 the path runs on along its last segment,
    # 50 * DIRECTION + n * DIRECTION: the same straight line as the samples that keep coming,
    # so both stops command the same positions; the ended one flags every step from 51 on
    # (all ahead of 50 * DIRECTION) PAST_PATH_END, with the feasible flags of the other, and
    # reports PATH_END where the step is feasible, INFEASIBLE where it is not
    runs = []
    for ended in (True, False):
        stopper = pathstop.Stopper(LIMITS, final_stop=False)
        for k in range(50):
            stopper.update(k * DIRECTION)
        stopper.trigger()
        commands, steps = [], []
        for k in range(50, 200):
            if ended and k == 51:
                stopper.end_path()
            commands.append(stopper.update((50 if ended else k) * DIRECTION).tolist())
            steps.append(stopper.last_step)
            if stopper.state is StopperState.STOPPED:
                break
        runs.append((commands, steps))
    (ended_q, ended_steps), (plain_q, plain_steps) = runs
    assert ended_q == plain_q
    assert all(step.flags & StepFlags.PAST_PATH_END for step in ended_steps[1:])
    assert [step.status for step in ended_steps[1:]] == [
        StepStatus.PATH_END if step.feasible else StepStatus.INFEASIBLE for step in ended_steps[1:]
    ]
    assert [step.feasible for step in ended_steps] == [step.feasible for step in plain_steps]
    infeasible = [step.k for step in plain_steps if not step.feasible]
    assert infeasible and all(
        plain_steps[k - 50].status is StepStatus.INFEASIBLE for k in infeasible
    )
