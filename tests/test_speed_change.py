"""Speed override along the path: set_speed, resume, simulate_speed and the pausing interface."""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest

import pathstop
from pathstop import corpus
from pathstop.simulate_speed import forced_past
from pathstop.speed_change import release_gain
from pathstop.status import StepStatus, StopperState

SPEED_STATES = {StepStatus.OVERRIDE, StepStatus.BRAKING, StepStatus.STOPPED}


def _case(name_start: str, seed: int = 3):
    for case in corpus.generate(60, seed=seed):
        if case.name.startswith(name_start):
            return case
    raise AssertionError(f"no corpus case {name_start}")


def _online(case, events, extra=4000):
    """The loop an application writes: set_speed before the update of its cycle."""
    stopper = pathstop.Stopper(case.limits)
    rows = []
    n = case.q_desired.shape[0]
    todo = dict(events)
    for k in range(n + extra):
        if k == n:
            stopper.end_path()
        if k in todo:
            stopper.set_speed(todo[k])
        rows.append(stopper.update(case.q_desired[min(k, n - 1)]))
        if k > max(todo) and stopper.state is StopperState.STOPPED:
            break
    return np.array(rows), stopper


def test_release_gain_sums_the_release():
    assert release_gain(0.3, 1.0) == pytest.approx(0.3)
    assert release_gain(3.0, 1.0) == pytest.approx(3.0 + 2.0 + 1.0)
    assert release_gain(2.5, 1.0) == pytest.approx(2.5 + 1.5 + 0.5)
    assert release_gain(-2.5, 1.0) == pytest.approx(-4.5)
    assert release_gain(0.0, 1.0) == 0.0
    assert math.isinf(release_gain(1.0, 0.0))
    gains = [release_gain(a, 0.1) for a in np.linspace(-1.0, 1.0, 201)]
    assert all(b >= a for a, b in zip(gains, gains[1:]))


def test_set_speed_rejects_bad_input():
    limits = pathstop.Limits([1.0], [10.0], cycle_time=0.004)
    with pytest.raises(pathstop.InvalidInputError, match="method='ali'"):
        pathstop.Stopper(limits, method="dpi").set_speed(0.5)
    stopper = pathstop.Stopper(limits)
    for bad in (-0.1, 1.5, math.nan, True, "0.5", None):
        with pytest.raises(pathstop.InvalidInputError, match="fraction"):
            stopper.set_speed(bad)  # type: ignore[arg-type]


def test_trigger_is_set_speed_zero_bit_for_bit():
    case = _case("corner/")
    t = case.trigger
    a, _ = _online(case, [(t, 0.0)])
    b = pathstop.simulate_stop(case.q_desired, t, case.limits).q
    assert np.array_equal(a[: b.shape[0]], b)
    # and during a slow-down: trigger() and set_speed(0) at the same cycle
    c, _ = _online(case, [(t, 0.4), (t + 40, 0.0)])
    stopper = pathstop.Stopper(case.limits)
    rows = []
    for k in range(c.shape[0]):
        if k == t:
            stopper.set_speed(0.4)
        if k == t + 40:
            stopper.trigger()
        rows.append(stopper.update(case.q_desired[min(k, case.q_desired.shape[0] - 1)]))
    assert np.array_equal(np.array(rows), c)


def test_full_speed_while_following_changes_nothing():
    case = _case("spline/")
    a, _ = _online(case, [(case.trigger, 1.0)], extra=0)
    assert np.array_equal(a, case.q_desired[: a.shape[0]])


def test_slow_stop_resume_reaches_each_speed_and_ends_at_the_last_sample():
    case = _case("spline/")
    n = case.q_desired.shape[0]
    t = min(case.trigger, n // 3)
    events = [(t, 0.3), (t + 150, 0.0), (t + 300, 1.0)]
    result = pathstop.simulate_speed(case.q_desired, events, case.limits)
    report = result.check()
    assert report.ok, report
    assert report.max_path_deviation < 1e-4
    reach = result.reach_steps()
    assert None not in reach
    # held at 0.3 exactly once reached, until the stop
    held = result.speed[t + reach[0] : t + 150]
    assert np.all(held == 0.3)
    # after the resume: the program's speed, a constant lag, to the program's end
    start = t + 300 + reach[2] + 1  # (reached to rounding, then exactly)
    ends = np.flatnonzero(result.s >= n - 1)
    assert ends.size
    run = slice(start, int(ends[0]))
    assert np.all(result.speed[run] == 1.0)
    assert np.ptp(result.lag[run]) <= 1e-9  # (s + 1 rounds where s crosses a power of 2)
    assert result.end_index is not None
    assert np.array_equal(result.q[-1], case.q_desired[-1])
    assert np.array_equal(result.q[-1], result.q[-3])
    states = {step.status for step in result.steps}
    assert states <= SPEED_STATES


def test_simulate_speed_equals_the_online_loop_bit_for_bit():
    case = _case("corner/")
    t = case.trigger
    events = [(t, 0.5), (t + 60, 0.0), (t + 200, 0.8), (t + 320, 1.0)]
    online, _ = _online(case, events)
    offline = pathstop.simulate_speed(case.q_desired, events, case.limits)
    assert np.array_equal(offline.q, online)


def test_a_resume_during_a_stop_brakes_on_until_it_can_take_over():
    case = _case("corner/")
    t = case.trigger
    result = pathstop.simulate_speed(case.q_desired, [(t, 0.0), (t + 3, 1.0)], case.limits)
    statuses = result.statuses
    assert statuses[0] is StepStatus.BRAKING
    assert StepStatus.OVERRIDE in statuses
    report = result.check()
    assert report.limits.ok and not report.overshoot and not report.rebound
    assert result.end_index is not None


def test_a_stop_during_a_slow_down_stops_on_the_path_without_rebound():
    case = _case("spline/")
    t = case.trigger
    result = pathstop.simulate_speed(case.q_desired, [(t, 0.5), (t + 10, 0.0)], case.limits)
    report = result.check()
    assert report.ok, report
    assert all(step.status is not StepStatus.OFF_PATH for step in result.steps)
    assert result.steps[-1].status is StepStatus.STOPPED


def test_events_are_validated():
    case = _case("line/")
    with pytest.raises(pathstop.InvalidInputError, match="cycle order"):
        pathstop.simulate_speed(case.q_desired, [(20, 0.5), (10, 1.0)], case.limits)
    with pytest.raises(pathstop.InvalidInputError, match="fraction"):
        pathstop.simulate_speed(case.q_desired, [(20, 2.0)], case.limits)
    with pytest.raises(pathstop.InvalidInputError, match="pair"):
        pathstop.simulate_speed(case.q_desired, [20], case.limits)  # type: ignore[list-item]


@functools.cache
def _corpus_of(seed: int):
    return corpus.generate(1000, seed=seed)


def _traced(name: str, seed: int = 7):
    """A corpus case whose speed changes were traced cycle by cycle."""
    return next(case for case in _corpus_of(seed) if case.name == name)


@pytest.mark.parametrize(
    ("name", "events"),
    [
        # each release planned to the edge of the room (first order) and then checked exactly
        # fell short of the plan where the path bends hard, and the speed passed the target
        # by 1e-6 to 1e-4 of the program's speed
        ("corner/2800225969/blend-middle@275", [(70, 0.729747902320437), (605, 0.0), (670, 1.0)]),
        ("corner/2324128861/blend-entry@365", [(132, 0.0), (609, 0.0), (1020, 1.0)]),
        (
            "corner/3733486450/blend-entry@129",
            [(30, 0.1488160055055629), (221, 0.26017956909418344), (413, 0.5234157657469459)],
        ),
        (
            "reversal/216119441/just-before-reversal@456",
            [(234, 1.0), (389, 0.8613708616881502), (509, 1.0), (603, 0.0)],
        ),
    ],
)
def test_a_release_checked_exactly_stays_short_of_the_target(name, events):
    case = _traced(name)
    report = pathstop.simulate_speed(case.q_desired, events, case.limits).check()
    assert report.limits.ok and not report.rebound
    assert not report.overshoot and report.forced == ()


def test_a_target_the_speed_is_already_moving_past_too_fast_is_passed_and_then_reached():
    # slowing down to 0.44 at the jerk limit, the target becomes 0.59 with the speed at 0.62
    # and falling by 0.013 per cycle: on this line no jerk within the limits stops it before
    case = _traced("line/939634300/cruise@466")
    events = [(116, 0.43696411249115524), (148, 0.59180729878714), (474, 0.6758597967394641)]
    result = pathstop.simulate_speed(case.q_desired, events, case.limits)
    report = result.check()
    assert report.limits.ok and not report.overshoot
    assert report.forced == (1,)
    assert result.speed[148:474].min() < events[1][1] - 0.01  # passed it
    assert result.reach_steps()[1] is not None  # and came back to it


@pytest.mark.parametrize(
    ("name", "events"),
    [
        ("corner/1943411472/before-blend@206", [(78, 0.0), (406, 1.0)]),
        ("spline/2533061052/slowing-down@313", [(65, 0.568746532415924), (285, 1.0)]),
    ],
)
def test_a_resumed_program_runs_to_its_end_where_the_curve_between_samples_exceeds_a_limit(
    name, events
):
    # back at the program's speed with the command half a sample behind, the curve between
    # two samples that use the whole jerk limit exceeds it; no step at that speed or slower
    # keeps the limits, a step a little faster does (and the speed returns to 1)
    case = _traced(name)
    result = pathstop.simulate_speed(case.q_desired, events, case.limits)
    report = result.check()
    assert report.limits.ok and not report.overshoot
    resumed = result.steps[events[-1][0] - result.first :]
    assert StepStatus.BRAKING not in {step.status for step in resumed}
    assert result.end_index is not None
    assert 0.0 < report.hold_deviation < 1e-3


def test_a_stated_program_share_bounds_a_change_at_a_program_that_starts_at_rest():
    # at its first samples the program has used none of its limits: a change asked for there
    # plans with what the stated share allows beyond the newest sample, and holds its target
    case = _traced("line/1649881890/cruise@299", seed=8)
    events = [(1, 0.5364605784099239), (56, 0.0)]
    options = pathstop.AliOptions(program_share=0.9)
    result = pathstop.simulate_speed(case.q_desired, events, case.limits, options=options)
    report = result.check()
    assert report.limits.ok and not report.overshoot and not report.rebound
    assert report.unheld == () and result.reach_steps()[0] is not None
    assert report.max_path_deviation < 1e-6


def test_forced_past_bounds_the_release_by_the_jerk_limits_on_a_line():
    direction = np.array([0.01, 0.005])
    q = np.arange(40)[:, None] * direction
    limits = pathstop.Limits.from_per_step([1.0, 1.0], [1e-5, 1e-5])
    # alpha = -0.01 let go at most at J / |c'| = 1e-3 per cycle: the speed falls 0.045 more
    assert forced_past(q, 20.0, 0.6, -0.01, 0.59, limits)
    assert forced_past(q, 20.0, 0.6, -0.01, 0.556, limits)
    assert not forced_past(q, 20.0, 0.6, -0.01, 0.554, limits)
    assert not forced_past(q, 20.0, 0.6, 0.0, 0.59, limits)  # not moving towards it
    assert not forced_past(q, 20.0, 0.6, 0.01, 0.59, limits)  # moving away from it
    assert not forced_past(q, 20.0, 0.6, -0.01, 0.59, pathstop.Limits.from_per_step(
        [1.0, 1.0], [1e-3, 1e-3]))  # fmt: skip


def _random_events(rng, n):
    count = int(rng.integers(1, 5))
    cycles = np.sort(rng.choice(np.arange(1, n + 200), size=count, replace=False))
    fractions = [float(rng.choice([0.0, 1.0, rng.uniform(0.05, 1.0)])) for _ in range(count)]
    return list(zip(cycles.tolist(), fractions))


def _fuzz(cases, seed):
    """Runs that break a guarantee (limits, path, rebound, a step without a command within the
    limits), and runs whose speed passed a target (measured, not guaranteed: the room a change
    planned with can narrow under it)."""
    rng = np.random.default_rng(seed)
    failures, passed_target = [], []
    for case in cases:
        events = _random_events(rng, case.q_desired.shape[0])
        result = pathstop.simulate_speed(case.q_desired, events, case.limits)
        report = result.check()
        off = [s.k for s in result.steps if s.flags & pathstop.StepFlags.OFF_PATH]
        infeasible = [s.k for s in result.steps if not s.feasible]
        if not report.limits.ok or report.rebound or off or infeasible:
            failures.append((case.name, events, report, off[:3], infeasible[:3]))
        if report.overshoot:
            passed_target.append((case.name, events))
    return failures, passed_target


@pytest.mark.parametrize("seed", [11, 13, 14, 15])
def test_random_speed_events_on_the_corpus_keep_limits_path_and_targets(seed):
    failures, passed_target = _fuzz(corpus.generate(50, seed=seed), seed=seed)
    assert failures == []
    assert passed_target == []


@pytest.mark.sweep
def test_random_speed_events_sweep():
    failures, passed_target = _fuzz(corpus.generate(1000, seed=12), seed=12)
    assert failures == []
    print(f"{len(passed_target)} of 1000 runs passed a target: {passed_target[:5]}")


def test_advance_keeps_the_buffer_bounded_at_rest_and_the_resume_exact():
    case = _case("spline/")
    limits = case.limits
    q = case.q_desired
    n = q.shape[0]
    t = n // 3
    stopper = pathstop.Stopper(limits)
    fed = 0
    rows = []
    for k in range(n + 60_000):
        if k == t:
            stopper.trigger()
        if k == t + 50_000:
            stopper.resume()
        if fed < n and (stopper.needs_sample or fed >= n):
            rows.append(stopper.update(q[fed]))
            fed += 1
            if fed == n:
                stopper.end_path()
        elif fed >= n and stopper.needs_sample:
            rows.append(stopper.update(q[-1]))
        else:
            rows.append(stopper.advance())
        assert len(stopper.path.samples) <= pathstop.stopper.SAMPLES_AHEAD + 300
        if k > t + 50_000 and stopper.state is StopperState.STOPPED:
            break
    assert fed == n
    assert np.array_equal(rows[-1], q[-1])
    report = pathstop.check_limits(np.array(rows), limits)
    assert report.ok


def test_advance_needs_samples_ahead():
    limits = pathstop.Limits([1.0], [10.0], cycle_time=0.004)
    stopper = pathstop.Stopper(limits)
    stopper.update(np.array([0.0]))
    assert stopper.needs_sample
    with pytest.raises(pathstop.InvalidInputError, match="advance"):
        stopper.advance()


def _corrected_at_half_speed(case, size: float, width: float):
    """At half speed, 60 cycles on, shift every sample from floor(s) + 2 on, smoothly over
    ``width`` samples, by ``size`` times the largest step of an axis; feed the corrected
    program to its end. Returns commands, corrected program, the cycle of the revision and
    the statuses from it on."""
    q = case.q_desired
    n = q.shape[0]
    trigger = n // 3
    stopper = pathstop.Stopper(case.limits)
    stopper.follow(q[:trigger])
    stopper.set_speed(0.5)
    corrected, rows, statuses, revised = q, [], [], None
    for k in range(trigger, n + 3000):
        if k == n:
            stopper.end_path()
        if revised is None and k >= trigger + 60:
            assert stopper.state is StopperState.OVERRIDE
            start = math.floor(stopper.s) + 2
            ramp = np.clip((np.arange(n) - start) / width, 0.0, 1.0)
            shift = size * np.abs(np.diff(q, axis=0)).max()
            corrected = q + np.outer(ramp * ramp * (3.0 - 2.0 * ramp), np.full(q.shape[1], shift))
            stopper.revise_path(start, corrected[start:k])
            revised = k
        rows.append(stopper.update(corrected[min(k, n - 1)]))
        if revised is not None:
            statuses.append(stopper.last_step.status)
        if k >= n and stopper.state is StopperState.STOPPED:
            break
    return np.concatenate([q[:trigger], np.array(rows)]), corrected, trigger, revised, statuses


@pytest.mark.parametrize("family", ["line/", "corner/", "spline/"])
def test_a_correction_ahead_is_followed_at_an_overridden_speed(family):
    case = _case(family)
    q_c, corrected, trigger, revised, statuses = _corrected_at_half_speed(case, 2e-3, 40.0)
    assert pathstop.check_limits(q_c, case.limits, start=trigger).ok
    # the change of speed goes on along the corrected curve to the end of the program
    # (PATH_END: the command reached the last sample of the ended program)
    assert set(statuses[:-1]) <= {StepStatus.OVERRIDE, StepStatus.PATH_END}, set(statuses)
    assert statuses[-1] is StepStatus.STOPPED
    assert pathstop.path_deviation(q_c[revised:], corrected).max() < 2e-5
    assert np.array_equal(q_c[-1], corrected[-1])


def test_a_correction_too_sharp_to_follow_hands_over_to_a_stop_within_the_limits():
    case = _case("line/")
    q_c, corrected, trigger, revised, statuses = _corrected_at_half_speed(case, 0.5, 10.0)
    assert pathstop.check_limits(q_c, case.limits, start=trigger).ok
    assert StepStatus.BRAKING in statuses and statuses[-1] is StepStatus.STOPPED


def test_revise_path_at_an_overridden_speed_keeps_the_segment_under_the_command():
    case = _case("line/")
    stopper = pathstop.Stopper(case.limits)
    stopper.follow(case.q_desired[:50])
    stopper.set_speed(0.5)
    for k in range(50, 80):
        stopper.update(case.q_desired[k])
    assert stopper.state is StopperState.OVERRIDE
    under = math.floor(stopper.s) + 1  # the end of the segment the command is on
    assert under < stopper.k
    with pytest.raises(pathstop.InvalidInputError, match=f"from {under + 1} on"):
        stopper.revise_path(under, case.q_desired[under : stopper.k + 1])
    stopper.revise_path(under + 1, case.q_desired[under + 1 : stopper.k + 1])  # unchanged rows
    assert stopper.state is StopperState.OVERRIDE
