"""The stream contract to the bit: range stop, late-packet rule, desired ratio, path distance.

Expected values come from independent arithmetic (the per-axis rule run by hand, backward
differences, distances to the polyline) or from feeding the same samples another way.
"""

import math

import numpy as np
import pytest

import pathstop
from pathstop import InvalidInputError, Limits, StepFlags, StepStatus, StopperState
from pathstop.methods.axis_stop import axis_stop_velocities
from pathstop.stopper import DEFAULT_MARGIN, DEFAULT_PATH_TOLERANCE, OVER_LIMIT

CYCLE = 0.004


def _smootherstep(u):
    u = np.clip(u, 0.0, 1.0)
    return u**3 * (10.0 - 15.0 * u + 6.0 * u * u)


def _line(n=600, speed=0.5, ramp=300):
    """Both axes from rest to ``speed`` rad/s along the diagonal (smootherstep)."""
    x = np.cumsum(speed * CYCLE * _smootherstep(np.arange(n, dtype=float) / ramp))
    return np.stack([x, x], axis=1)


# axis 0 brakes fast, axis 1 slowly: a stop on the diagonal travels as far as axis 1 needs
COUPLED = Limits([50.0, 1.0], [500.0, 10.0], CYCLE, position_limits=[[-1.0, 0.3], [-1.0, 5.0]])


def _run(stopper, q, trigger=None, stream=None, extra=400):
    commands, infos = [], []
    for k in range(q.shape[0] + extra):
        if k == trigger:
            stopper.trigger()
        sample = q[min(k, q.shape[0] - 1)] if stream is None else stream(k)
        commands.append(stopper.update(sample))
        infos.append(stopper.last_step)
        if stopper.state is StopperState.STOPPED:
            for m in range(k + 1, k + 4):  # held
                commands.append(stopper.update(q[min(m, q.shape[0] - 1)]))
                infos.append(stopper.last_step)
            break
    return np.array(commands), infos


# ---------------------------------------------------------------------------------------------
# the per-axis range stop


def test_the_range_stop_brakes_every_axis_by_the_per_axis_rule_within_the_range():
    q = _line()
    assert pathstop.check_limits(q, Limits([50.0, 1.0], [500.0, 10.0], CYCLE)).ok
    commands, infos = _run(pathstop.Stopper(COUPLED), q)
    start = next(info.k for info in infos if info.status is not StepStatus.FOLLOWING)
    # following until the range check fails: the stop on the diagonal would cross 0.3 rad
    assert np.array_equal(commands[:start], q[:start])
    assert 0.28 < q[start, 0] < 0.3
    # from the first braking step on, every axis by the rule of axis_stop, from the commands
    acc = [float(a) * (1.0 - 2.0 * DEFAULT_MARGIN) for a in COUPLED.abar]
    jerk = [float(j) * (1.0 - 2.0 * DEFAULT_MARGIN) for j in COUPLED.jbar]
    expected = [commands[start - 3].tolist(), commands[start - 2].tolist()]
    expected.append(commands[start - 1].tolist())
    while len(expected) < commands.shape[0] - start + 3:
        q3, q2, q1 = expected[-3:]
        v1 = [x - y for x, y in zip(q1, q2)]
        a1 = [v - (y - z) for v, y, z in zip(v1, q2, q3)]
        velocities = axis_stop_velocities(v1, a1, acc, jerk)
        expected.append([x + v for x, v in zip(q1, velocities)])
    assert np.array_equal(commands[start:], np.array(expected[3:]))
    braking = infos[start:]
    assert all(info.feasible for info in braking)
    # after the first step (the method's, refused) one step of the rule each
    moving = braking[1:-4]
    assert moving and all(info.iterations == 1 for info in moving)
    assert braking[-4].status is StepStatus.STOPPED and braking[-4].iterations == 1
    # held there: the flags of the stop that ended off the path by the range stop stay
    stopped = braking[-4].flags
    assert stopped == StepFlags.RANGE_STOP | StepFlags.LEFT_PATH | StepFlags.OFF_PATH
    for info in braking[-3:]:
        assert info.status is StepStatus.STOPPED and info.iterations == 0
        assert info.flags == stopped and info.path_distance == braking[-4].path_distance
    assert np.all(commands[-3:] == commands[-4])
    assert all(
        info.flags & StepFlags.RANGE_STOP and info.flags & StepFlags.LEFT_PATH for info in braking
    )
    assert all(info.s == start - 1 for info in braking)  # off the path: s stays where it was
    assert commands[:, 0].max() <= 0.3
    assert pathstop.check_limits(commands, COUPLED, start=start).ok


def test_reset_forgets_a_range_stop_and_a_late_packet():
    q = _line()
    stopper = pathstop.Stopper(COUPLED)
    _run(stopper, q)
    stopper.reset()
    again = _run(stopper, q)
    fresh = _run(pathstop.Stopper(COUPLED), q)
    assert np.array_equal(again[0], fresh[0]) and again[1] == fresh[1]
    # a late packet, then reset: the next stream is followed as by a new stopper
    circle = _circle()
    for method in ("ali", "dpi"):
        stopper = pathstop.Stopper(Limits([5.0, 5.0], [50.0, 50.0], CYCLE), method=method)
        for k in range(305):
            stopper.update(circle[k])
        stopper.update(circle[304])
        assert stopper.last_step.flags & StepFlags.LATE_SAMPLE
        stopper.reset()
        limits = Limits([5.0, 5.0], [50.0, 50.0], CYCLE)
        again = _run(stopper, circle, trigger=300)
        fresh = _run(pathstop.Stopper(limits, method=method), circle, trigger=300)
        assert np.array_equal(again[0], fresh[0]) and again[1] == fresh[1], method


def _circle(n=600, radius=0.5, speed=1.0, ramp=150):
    k = np.arange(n, dtype=float)
    angle = np.cumsum(speed * CYCLE * _smootherstep(k / ramp)) / radius
    return np.stack([0.3 + radius * np.cos(angle), -0.2 + radius * np.sin(angle)], axis=1)


# ---------------------------------------------------------------------------------------------
# the end of the path at a position limit


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_the_path_past_its_end_stops_at_the_lower_or_upper_limit(sign):
    # the line moving at 0.5 rad/s when the stream ends, 0.01 rad before a limit: the path is
    # continued to the limit, not past it, and the stop keeps it without the range stop
    q = sign * _line(n=400, ramp=200)[:, :1]
    edge = float(q[-1, 0]) + sign * 0.01
    bounds = [-1.0, edge] if sign > 0 else [edge, 1.0]
    limits = Limits([5.0], [50.0], CYCLE, position_limits=[bounds])
    result = pathstop.simulate_stop(q, q.shape[0] - 1, limits)
    assert np.all(sign * result.q[:, 0] <= sign * edge)
    past = [step for step in result.steps if step.flags & StepFlags.PAST_PATH_END]
    assert past and not any(step.flags & StepFlags.RANGE_STOP for step in result.steps)
    # the path past the end holds at the last whole segment before the limit, 5 segments on;
    # the stop uses it (a path held at the last sample would stop before 3 segments)
    d = float(q[-1, 0] - q[-2, 0])
    assert math.floor((edge - float(q[-1, 0])) / d) == 5
    assert 3.0 * abs(d) < sign * float(result.q[-1, 0] - q[-1, 0]) <= 5.0 * abs(d)


def test_end_path_after_one_sample_holds_it():
    stopper = pathstop.Stopper(Limits([5.0], [50.0], CYCLE, position_limits=[[-1.0, 1.0]]))
    stopper.update([0.5])
    stopper.end_path()
    for _ in range(4):
        assert stopper.update([0.9]).tolist() == [0.5]
    assert stopper.state is StopperState.STOPPED
    assert stopper.last_step.flags == StepFlags.NONE


# ---------------------------------------------------------------------------------------------
# the late-packet rule: stopping at the sample before would exceed a limit

PER_STEP = Limits.from_per_step([1e-3], [1e-3])  # abar = jbar = 1e-3 rad per step, exactly


def _after(velocities, limits=PER_STEP):
    """A stopper fed from 0 by the per-step ``velocities``, then the last sample again."""
    samples = np.concatenate([[0.0], np.cumsum(velocities)])[:, None]
    stopper = pathstop.Stopper(limits)
    for row in samples:
        stopper.update(row)
    stopper.update(samples[-1])
    return stopper.last_step


@pytest.mark.parametrize(
    ("velocities", "late"),
    [
        ([1.5e-3, 1.5e-3, 1.5e-3], True),  # |v| > min(abar, jbar)
        ([0.5e-3, 0.5e-3, 0.5e-3], False),  # |v| and |v + a| within: it came to rest
        ([0.6e-3, 0.6e-3, 0.9e-3], True),  # |v| = 0.9e-3 within, |v + a| = 1.2e-3 is not
        ([0.0, 0.9e-3, 0.9e-3], False),  # v = 0.9e-3 at a = 0: within
        ([-0.6e-3, -0.6e-3, -0.9e-3], True),  # the same backwards
        ([0.0, -0.3e-3, 0.4e-3], True),  # reversing: |v + a| = 1.1e-3, |v| = 0.4e-3
        ([0.9e-3], False),  # v + a = 1.8e-3 if the history were kept; it is not: k = 1
    ],
)
def test_a_repeat_is_late_exactly_when_stopping_at_the_sample_before_exceeds_a_limit(
    velocities, late
):
    info = _after(velocities)
    if len(velocities) == 1:
        # the samples before the first equal the first: v(0) = 0, a(0) = 0; v(1) = 0.9e-3
        # and a(1) = 0.9e-3: stopping at sample 1 gives j = -1.8e-3, over the limit
        late = True
    assert bool(info.flags & StepFlags.LATE_SAMPLE) is late
    assert (info.status is StepStatus.INVALID_SAMPLE) is late


def test_after_an_ignored_sample_the_rule_judges_the_samples_taken():
    # braking to v = 0.5e-3 within the limits, a lost sample, then the last sample taken again:
    # the desired came to rest within the limits there, so the repeat is a sample
    samples = np.concatenate([[0.0], np.cumsum([1.5e-3, 1.5e-3, 1.5e-3, 0.5e-3])])[:, None]
    stopper = pathstop.Stopper(PER_STEP)
    for row in samples:
        stopper.update(row)
    stopper.update([math.nan])
    assert stopper.last_step.flags & StepFlags.INVALID_SAMPLE
    stopper.update(samples[-1])
    assert not stopper.last_step.flags & (StepFlags.LATE_SAMPLE | StepFlags.INVALID_SAMPLE)
    # while the samples before it ran at 1.5e-3 per step, the same repeat is late
    samples[-1] = samples[-2] + 1.5e-3
    stopper = pathstop.Stopper(PER_STEP)
    for row in samples:
        stopper.update(row)
    stopper.update([math.nan])
    stopper.update(samples[-1])
    assert stopper.last_step.flags & StepFlags.LATE_SAMPLE


def test_the_rule_keeps_the_limit_itself_inside_its_tolerance():
    # |v| at 1 + 0.5e-6 of the limit: inside the 1e-6 tolerance, a sample; at 1 + 2e-6: late
    assert not _after([0.0, 1e-3 * (1.0 + 0.5e-6), 1e-3 * (1.0 + 0.5e-6)]).flags
    assert _after([0.0, 1e-3 * (1.0 + 2e-6), 1e-3 * (1.0 + 2e-6)]).flags & StepFlags.LATE_SAMPLE
    assert OVER_LIMIT == 1.0 + 1e-6


@pytest.mark.parametrize("prior", [0, 1, 2, 3, 8])
@pytest.mark.parametrize(
    "velocities",
    [
        [1.5e-3, 1.5e-3, 0.0],  # a late repeat by the speed
        [0.6e-3, 0.6e-3, 0.9e-3, 0.0],  # by the jerk of coming to rest
        [0.9e-3, 0.0],  # right after the first sample
        [0.0, -0.3e-3, 0.4e-3, 0.0],  # reversing, by the jerk
        [0.5e-3, 0.5e-3, 0.0, 0.5e-3],  # a sample: at rest within the limits
    ],
)
def test_follow_flags_a_late_repeat_as_update_does(prior, velocities):
    before = np.zeros((prior, 1))
    rows = np.concatenate([[0.0], np.cumsum(velocities)])[:, None]
    one, many = pathstop.Stopper(PER_STEP), pathstop.Stopper(PER_STEP)
    for row in before:
        one.update(row)
    if prior:
        many.follow(before)
    for row in rows:
        one.update(row)
    many.follow(rows)
    assert many.state is one.state and many.last_step == one.last_step
    assert many.stop_start == one.stop_start
    tail = np.full((30, 1), rows[-1, 0])
    assert [many.update(r).tolist() for r in tail] == [one.update(r).tolist() for r in tail]


@pytest.mark.parametrize("repeats", [1, 2, 3])
def test_repeats_after_follow_are_judged_as_after_update(repeats):
    # follow's rows hold no repeat, so it takes them in bulk; the stream then stalls on its
    # last row: the first repeat is late and starts a stop, the next ones repeat the sample
    # taken (not its extrapolation) and are late too, as after update on every row
    rows = np.cumsum(np.full(6, 1.5e-3))[:, None]
    one, many = pathstop.Stopper(PER_STEP), pathstop.Stopper(PER_STEP)
    for row in rows:
        one.update(row)
    many.follow(rows)
    assert many.last_step == one.last_step
    for _ in range(repeats):
        assert many.update(rows[-1]).tolist() == one.update(rows[-1]).tolist()
        assert many.last_step == one.last_step
        assert many.last_step.status is StepStatus.INVALID_SAMPLE
        assert many.last_step.flags & StepFlags.LATE_SAMPLE
        assert not many.last_step.flags & StepFlags.DESIRED_OVER_LIMITS
    tail = np.full((30, 1), rows[-1, 0])
    assert [many.update(r).tolist() for r in tail] == [one.update(r).tolist() for r in tail]
    assert many.last_step == one.last_step


def test_simulate_stop_judges_late_repeats_at_the_trigger_as_the_stopper_does():
    # the row before the trigger and the trigger's row repeat the row before them: two late
    # packets, the first of them the first row simulate_stop gives to update after follow
    q = np.cumsum(np.full(40, 1.5e-3))[:, None]
    trigger = 20
    q[trigger - 1 : trigger + 1] = q[trigger - 2]
    result = pathstop.simulate_stop(q, trigger, PER_STEP)
    stopper = pathstop.Stopper(PER_STEP)
    commands, infos = [], []
    for k in range(result.q.shape[0]):
        if k == trigger:
            stopper.trigger()
        commands.append(stopper.update(q[min(k, q.shape[0] - 1)]).tolist())
        infos.append(stopper.last_step)
    assert result.q.tolist() == commands
    assert [i.status for i in infos[trigger - 1 : trigger + 1]] == [StepStatus.INVALID_SAMPLE] * 2
    assert list(result.steps) == infos[result.trigger :]
    assert result.status is pathstop.StopStatus.STOPPED


def test_a_late_repeat_right_after_the_history_of_follow_is_found():
    # the repeat is the first row of the second block: the rule looks at the samples before
    one, many = pathstop.Stopper(PER_STEP), pathstop.Stopper(PER_STEP)
    first = np.array([[0.0], [0.6e-3], [1.2e-3], [2.1e-3]])
    for rows in (first, first[-1:]):
        many.follow(rows)
        for row in rows:
            one.update(row)
    assert one.last_step.flags & StepFlags.LATE_SAMPLE
    assert many.last_step == one.last_step and many.state is StopperState.BRAKING


# ---------------------------------------------------------------------------------------------
# the desired's own use of the limits


def test_the_desired_ratio_is_that_of_the_backward_differences_of_the_samples():
    limits = Limits.from_per_step([2e-3, 4e-4], [4e-4, 8e-4])
    limits = Limits(
        limits.max_acceleration, limits.max_jerk, limits.cycle_time, max_velocity=[1.0, 0.8]
    )
    q = np.array([[0.0, 0.0], [1e-4, -2e-4], [5e-4, -3e-4], [1.2e-3, -1e-4], [2e-3, 6e-4]])
    q = np.concatenate([q, q[-1:] + [[1e-3, 5e-4]], q[-1:] + [[3.5e-3, 1.1e-3]]])
    v, a, j = pathstop.backward_differences(q)
    parts = [np.abs(a) / limits.abar, np.abs(j) / limits.jbar, np.abs(v) / limits.vbar]
    expected = np.maximum.reduce(parts).max(axis=1)
    assert expected.min() < 1.0 < expected.max()
    # each of the three ratios is the largest at some sample
    assert {int(np.argmax([p.max(axis=1)[k] for p in parts])) for k in range(1, 7)} == {0, 1, 2}
    stopper = pathstop.Stopper(limits)
    ratios, flagged = [], []
    for row in q:
        stopper.update(row)
        ratios.append(stopper.last_step.desired_ratio)
        flagged.append(bool(stopper.last_step.flags & StepFlags.DESIRED_OVER_LIMITS))
    np.testing.assert_allclose(ratios, expected, rtol=1e-12, atol=0.0)
    assert flagged == (expected > OVER_LIMIT).tolist()
    # follow reports the same ratio and flag for its last row
    many = pathstop.Stopper(limits)
    many.follow(q)
    assert many.last_step == stopper.last_step


def test_a_ratio_of_one_is_within_the_limits():
    # a desired at its acceleration limit exactly (1e-3 per step^2 from rest, jerk 1e-3)
    stopper = pathstop.Stopper(PER_STEP)
    for x in (0.0, 1e-3, 3e-3, 5e-3):
        stopper.update([x])
    assert stopper.last_step.desired_ratio == 1.0 and stopper.last_step.flags == StepFlags.NONE
    many = pathstop.Stopper(PER_STEP)
    many.follow(np.array([[0.0], [1e-3], [3e-3], [5e-3]]))
    assert many.last_step.flags == StepFlags.NONE and many.last_step.desired_ratio == 1.0


# ---------------------------------------------------------------------------------------------
# the distance from the path


def _polyline_distance(x, samples):
    best = math.inf
    for a, b in zip(samples[:-1], samples[1:]):
        seg, rel = b - a, x - a
        length2 = float(seg @ seg)
        t = 0.0 if length2 == 0.0 else min(max(float(rel @ seg) / length2, 0.0), 1.0)
        best = min(best, float(np.linalg.norm(rel - t * seg)))
    return best


@pytest.mark.parametrize("method", ["ali", "ali-paper"])
def test_the_distance_is_to_the_point_at_s_within_the_tolerance(method):
    q = _circle()
    result = pathstop.simulate_stop(q, 300, Limits([5.0, 5.0], [50.0, 50.0], CYCLE), method=method)
    for step, command in zip(result.steps, result.q[300:]):
        m = math.floor(step.s)
        f = step.s - m
        if m + 1 >= q.shape[0]:
            continue  # past the end of the path
        point = q[m] + f * (q[m + 1] - q[m])
        at_s = math.dist(command.tolist(), point.tolist())
        assert at_s <= DEFAULT_PATH_TOLERANCE
        assert step.path_distance == pytest.approx(at_s, rel=1e-9, abs=1e-15), step.k


def test_a_stop_within_a_quarter_of_the_bend_is_on_the_path():
    # the circle's stop runs within its chord gap (4e-6 rad), under a quarter of the samples'
    # second difference (3.2e-5 rad): on the path even at a tolerance of 1e-9 rad
    q = _circle()
    limits = Limits([5.0, 5.0], [50.0, 50.0], CYCLE)
    result = pathstop.simulate_stop(q, 300, limits, path_tolerance=1e-9)
    distances = [step.path_distance for step in result.steps]
    assert 1e-9 < max(distances) < 5e-6
    assert not any(step.flags & StepFlags.OFF_PATH for step in result.steps)


@pytest.mark.parametrize("method", ["ali", "dpi"])
def test_the_distance_beyond_the_tolerance_is_to_the_nearest_segment(method):
    q = _circle()
    limits = Limits([5.0, 5.0], [50.0, 50.0], CYCLE)
    result = pathstop.simulate_stop(q, 300, limits, method=method, path_tolerance=1e-9)
    for step, command in zip(result.steps, result.q[300:]):
        # around s (DPI: around the nearest segment of the step before): on the circle that
        # is the nearest segment of all the samples received
        # (to 1e-9 rad: the distance formula cancels to about sqrt(eps) of the segment)
        near = _polyline_distance(command, q[: step.k + 1])
        assert near - 1e-9 <= step.path_distance <= near + 1e-9, (method, step.k)


def test_a_correction_is_measured_from_the_nearest_segment_and_off_only_past_the_bend():
    q = _circle()
    limits = Limits([5.0, 5.0], [50.0, 50.0], CYCLE)
    for method, tolerance in (("ali", 1e-4), ("dpi", 1e-4), ("ali", 0.5)):
        stopper = pathstop.Stopper(limits, method=method, path_tolerance=tolerance)
        stopper.follow(q[:300])
        stopper.trigger()
        steps = []
        while stopper.state is not StopperState.STOPPED:
            sample = q[stopper.k + 1] + (0.004 if stopper.k + 1 >= 303 else 0.0)
            command = stopper.update(sample)
            step = stopper.last_step
            received = np.concatenate(
                [q[: stopper.k + 1 if stopper.k < 303 else 303], q[303 : stopper.k + 1] + 0.004]
            )
            nearest = _polyline_distance(command, received[max(290, 0) :])
            # the distance is at least that to the whole polyline, and is that to a segment
            # near s: it exceeds the true nearest distance only where s is far behind
            assert step.path_distance >= nearest - 1e-12, (method, step.k)
            bend = np.linalg.norm(np.diff(received, 2, axis=0), axis=1).max()
            if step.path_distance <= tolerance:
                assert not step.flags & StepFlags.OFF_PATH
            if step.path_distance > tolerance + 0.25 * bend:
                assert step.flags & StepFlags.OFF_PATH, (method, step.k)
            steps.append(step)
        off = [s for s in steps if s.flags & StepFlags.OFF_PATH]
        assert bool(off) is (tolerance < 1e-3), method
        assert all(s.path_distance > tolerance for s in off)


# ---------------------------------------------------------------------------------------------
# checks at the first sample


def test_a_first_sample_on_a_position_limit_is_inside_the_range():
    limits = Limits([1.0, 1.0], [3.0, 3.0], 0.004, position_limits=[[-1.0, 1.0], [-2.0, 2.0]])
    assert pathstop.Stopper(limits).update([1.0, -2.0]).tolist() == [1.0, -2.0]
    with pytest.raises(InvalidInputError, match="axis 1 is at -2.5 rad"):
        pathstop.Stopper(limits).update([1.0, -2.5])
    with pytest.raises(InvalidInputError, match="axis 0 is at 1.5 rad"):
        pathstop.Stopper(limits).update([1.5, 0.0])


def test_the_velocity_limit_keeps_the_margin():
    # a desired creeping through the velocity limit, 1e-8 rad/step faster each step: the stop
    # starts by itself within a few steps of (1 - margin) times the limit and never exceeds it
    vbar = 0.004  # rad/step: 1 rad/s
    ramp = 0.997 * vbar * _smootherstep(np.arange(200.0) / 200.0)
    creep = 0.997 * vbar + 1e-8 * np.arange(1, 1001)
    q = np.concatenate([[0.0], np.cumsum(np.concatenate([ramp, creep]))])[:, None]
    limits = Limits([5.0], [50.0], CYCLE, max_velocity=[1.0])
    assert pathstop.check_limits(q, Limits([5.0], [50.0], CYCLE)).ok
    result = pathstop.simulate_stop(q, q.shape[0] - 1, limits, margin=1e-3)
    v = np.abs(np.diff(result.q[:, 0]))
    assert vbar * (1.0 - 1e-3) - 1e-7 < v.max() <= vbar * (1.0 - 1e-3)
    assert result.trigger < q.shape[0] - 100 and result.steps[-1].status is StepStatus.STOPPED


def test_stopper_keeps_its_options():
    limits = Limits([5.0], [50.0], CYCLE)
    assert pathstop.Stopper(limits, desired_over_limits="stop").desired_over_limits == "stop"
    with pytest.raises(InvalidInputError, match="path_tolerance"):
        pathstop.Stopper(limits, path_tolerance=math.inf)
