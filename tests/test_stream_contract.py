"""The stream contract: path ends, repeated and late samples, motion range, honest statuses."""

import math

import numpy as np
import pytest

import pathstop
from pathstop import InvalidInputError, Limits, StepFlags, StepStatus, StopperState, StopStatus
from pathstop.methods.axis_stop import axis_stop_velocities, stop_keeps_range
from pathstop.stopper import DEFAULT_PATH_TOLERANCE, MAX_BRIDGED_SAMPLES

CYCLE = 0.004
LIMITS = Limits([5.0, 5.0], [50.0, 50.0], CYCLE)


def _smootherstep(u):
    u = np.clip(u, 0.0, 1.0)
    return u**3 * (10.0 - 15.0 * u + 6.0 * u * u)


def circle(n=600, radius=0.5, speed=1.0, ramp=150, rest_at=None):
    """Two axes on a circle [rad]: from rest to ``speed`` rad/s along it (smootherstep), and
    back to rest at sample ``rest_at`` if given (held from there)."""
    k = np.arange(n, dtype=float)
    w = _smootherstep(k / ramp)
    if rest_at is not None:
        w = w * _smootherstep((rest_at - k) / ramp)
    angle = np.cumsum(speed * CYCLE * w) / radius
    return np.stack([0.3 + radius * np.cos(angle), -0.2 + radius * np.sin(angle)], axis=1)


def run(q, trigger, limits=LIMITS, method="ali", stream=None, **options):
    """The online loop over ``q``; ``stream(k)`` may replace the sample sent at cycle ``k``."""
    stopper = pathstop.Stopper(limits, method=method, **options)
    commands, infos = [], []
    for k in range(q.shape[0] + 400):
        if k == trigger:
            stopper.trigger()
        if k == q.shape[0]:
            stopper.end_path()
        sample = q[min(k, q.shape[0] - 1)] if stream is None else stream(k)
        commands.append(stopper.update(sample))
        infos.append(stopper.last_step)
        if stopper.state is StopperState.STOPPED:
            break
    return np.array(commands), infos


# ---------------------------------------------------------------------------------------------
# repeated and late samples


def test_the_circle_is_within_the_limits_and_its_stop_on_the_path():
    q = circle()
    assert pathstop.check_limits(q, LIMITS).ok
    commands, _ = run(q, 300)
    assert pathstop.path_deviation(commands[300:], q).max() < 5e-6  # the curve's chord gap


@pytest.mark.parametrize("delay", [0, 1, 3, 8, 20])
@pytest.mark.parametrize("model", ["lost", "one cycle late"])
def test_a_late_packet_during_a_stop_on_a_circle_keeps_it_on_the_path(delay, model):
    # the sample of cycle 300 + delay repeats the one before; then the stream goes on with the
    # next cycle's sample (the late one is lost) or with the late one (one cycle late from then)
    q = circle()
    trigger, late = 300, 300 + delay
    clean, _ = run(q, trigger)
    gap = pathstop.path_deviation(clean[trigger:], q).max()

    def stream(k):
        if k == late or (model == "one cycle late" and k > late):
            return q[min(k - 1, q.shape[0] - 1)]
        return q[min(k, q.shape[0] - 1)]

    commands, infos = run(q, trigger, stream=stream)
    assert pathstop.check_limits(commands, LIMITS, start=trigger).ok
    deviation = pathstop.path_deviation(commands[trigger:], q).max()
    assert deviation <= 1.01 * gap + 1e-9, (deviation, gap)
    assert infos[late].status is StepStatus.INVALID_SAMPLE
    assert infos[late].flags & StepFlags.LATE_SAMPLE
    assert not any(info.flags & StepFlags.PAST_PATH_END for info in infos)
    assert not any(info.flags & StepFlags.OFF_PATH for info in infos)


def test_a_late_packet_while_following_starts_a_stop_on_the_path():
    q = circle()
    commands, infos = run(q, 10_000, stream=lambda k: q[k - 1] if k == 250 else q[min(k, 599)])
    assert infos[249].status is StepStatus.FOLLOWING
    assert infos[250].status is StepStatus.INVALID_SAMPLE
    assert infos[250].flags & StepFlags.LATE_SAMPLE
    assert infos[-1].status is StepStatus.STOPPED
    assert pathstop.check_limits(commands, LIMITS, start=250).ok
    assert pathstop.path_deviation(commands[250:], q).max() < 5e-6


def test_a_program_that_comes_to_rest_is_followed_and_stops_at_its_end():
    # the circle slowed to rest within the limits, then its last sample repeated: samples, not
    # late packets; the stop triggered while it slows ends on the path, at its end at most
    q = circle(n=500, rest_at=450)
    assert pathstop.check_limits(q, LIMITS).ok
    end = int(np.flatnonzero(np.any(np.diff(q, axis=0) != 0.0, axis=1))[-1]) + 1  # at rest
    assert end < 460 and np.all(q[end:] == q[end])
    stopper = pathstop.Stopper(LIMITS)
    for k in range(q.shape[0]):
        stopper.update(q[k])
        assert stopper.last_step.status is StepStatus.FOLLOWING, k
        assert stopper.last_step.flags == StepFlags.NONE, k
    for trigger in (end - 40, end - 10, end - 2, end + 5):
        commands, infos = run(q, trigger)
        steps = infos[trigger:]
        assert steps[-1].status is StepStatus.STOPPED, trigger
        assert not any(step.flags for step in steps), trigger
        assert pathstop.check_limits(commands, LIMITS, start=trigger).ok
        assert pathstop.path_deviation(commands[trigger:], q).max() < 5e-6
        if trigger > end:
            assert np.array_equal(commands[-1], q[end]), trigger


def test_a_stalled_stream_ends_after_the_samples_the_extrapolation_bridges():
    q = circle()
    commands, infos = run(q, 300, stream=lambda k: q[min(k, 305)])
    late = [info.k for info in infos if info.flags & StepFlags.LATE_SAMPLE]
    assert late == list(range(306, 306 + MAX_BRIDGED_SAMPLES + 1))
    assert pathstop.check_limits(commands, LIMITS, start=300).ok
    assert infos[-1].status in (StepStatus.STOPPED, StepStatus.PATH_END)


@pytest.mark.parametrize("revised", [False, True])
def test_a_repeat_after_a_revision_is_judged_on_the_path_as_revised(revised):
    # a desired creeping at 0.1 of the limits; while braking the newest sample is revised by
    # 50 steps' worth, then the stream sends that sample again (it runs one cycle late): the
    # desired jumped to it, so the repeat is late. Without the revision it came to rest within
    # the limits: a sample. No earlier step reports the revision's jump.
    limits = Limits.from_per_step([1e-3], [1e-3])
    q = np.arange(11.0)[:, None] * 1e-4
    stopper = pathstop.Stopper(limits)
    stopper.follow(q[:10])
    stopper.trigger()
    stopper.update(q[10])
    assert stopper.state is StopperState.BRAKING and stopper.s < 10
    assert not stopper.last_step.flags
    sample = q[10] + 0.05 if revised else q[10]
    if revised:
        stopper.revise_path(10, [sample])
    stopper.update(sample)
    info = stopper.last_step
    assert bool(info.flags & StepFlags.LATE_SAMPLE) is revised
    assert (info.status is StepStatus.INVALID_SAMPLE) is revised


# ---------------------------------------------------------------------------------------------
# the end of the path


def test_end_path_while_following_stops_past_the_end_within_the_limits():
    q = circle()[:320]  # ends at 1 rad/s
    stopper = pathstop.Stopper(LIMITS)
    with pytest.raises(InvalidInputError, match="end_path"):
        stopper.end_path()
    stopper.follow(q)
    stopper.end_path()
    stopper.end_path()  # a second call does nothing
    assert stopper.path_ended
    commands, infos = [], []
    while stopper.state is not StopperState.STOPPED:
        commands.append(stopper.update([9.0, 9.0]))  # ignored: the path has ended
        infos.append(stopper.last_step)
    assert stopper.stop_start == 320
    assert infos[-1].status is StepStatus.PATH_END
    assert all(info.desired_ratio == 0.0 for info in infos)
    assert pathstop.check_limits(np.concatenate([q, commands]), LIMITS, start=320).ok


def test_path_end_does_not_hide_an_infeasible_step():
    # without the final stop the stop past the end rebounds and exceeds the jerk limit there
    q = np.outer(np.arange(60.0), [2.0**-8, -(2.0**-9)])
    result = pathstop.simulate_stop(q, 50, LIMITS, final_stop=False)
    assert result.status is StopStatus.INFEASIBLE
    assert StepFlags.PAST_PATH_END in result.flags and StepFlags.INFEASIBLE in result.flags
    infeasible = [step for step in result.steps if not step.feasible]
    assert infeasible and all(step.status is StepStatus.INFEASIBLE for step in infeasible)
    assert all(step.flags & StepFlags.PAST_PATH_END for step in infeasible)


# ---------------------------------------------------------------------------------------------
# velocity and position limits


def test_an_on_path_stop_never_exceeds_the_desireds_own_velocity():
    q = circle()
    v_desired = np.abs(np.diff(q, axis=0)).max(axis=0)
    for trigger in (160, 200, 300, 450):
        commands, infos = run(q, trigger)
        assert all(b.s - a.s <= 1.0 for a, b in zip(infos[trigger - 1 :], infos[trigger:]))
        v = np.abs(np.diff(commands[trigger - 1 :], axis=0)).max(axis=0)
        assert np.all(v <= v_desired), (trigger, v / v_desired)
    # so a velocity limit the desired keeps never needs the per-axis range stop on the path
    limits = Limits([5.0, 5.0], [50.0, 50.0], CYCLE, max_velocity=v_desired / CYCLE / 0.999)
    for trigger in (160, 300):
        _, infos = run(q, trigger, limits=limits)
        assert not any(info.flags & (StepFlags.RANGE_STOP | StepFlags.LEFT_PATH) for info in infos)


def test_a_desired_speeding_past_the_velocity_limit_is_stopped_before_it():
    # one axis accelerating at 4 rad/s^2 through the velocity limit of 1 rad/s: the stopper
    # starts a stop by itself while the desired is still below it, and never exceeds it
    t = np.arange(200) * CYCLE
    q = (2.0 * t**2)[:, None] * np.ones((1, 2))
    limits = Limits([5.0, 5.0], [50.0, 50.0], CYCLE, max_velocity=[1.0, 10.0])
    commands, infos = run(q, 10_000, limits=limits)
    start = next(info.k for info in infos if info.status is not StepStatus.FOLLOWING)
    assert abs(q[start, 0] - q[start - 1, 0]) < limits.vbar[0]
    assert np.abs(np.diff(commands[:, 0])).max() <= limits.vbar[0]
    assert pathstop.check_limits(commands, limits, start=start).ok
    assert infos[-1].status is StepStatus.STOPPED


def test_the_fallback_keeps_the_velocity_limit_the_desired_keeps():
    # the desired accelerates hard at 0.9 of the velocity limit and turns sharply: no point of
    # its path is within the limits, every axis brakes on its own, within the velocity limit
    t = np.arange(120) * CYCLE
    x = 0.9 * 0.5 * np.minimum(t / 0.2, 1.0) * t
    q = np.stack([x, np.where(t > 0.3, 0.02 * np.sin(40 * (t - 0.3)), 0.0)], axis=1)
    limits = Limits([5.0, 5.0], [50.0, 50.0], CYCLE, max_velocity=[0.5, 0.5])
    for trigger in range(60, 90, 3):
        commands, _ = run(q, trigger, limits=limits)
        v = np.abs(np.diff(commands, axis=0)) / limits.vbar
        assert v.max() <= 1.0, trigger


def test_position_limits_hold_on_the_path_and_past_its_end():
    # a line cut at 1 rad/s, 0.02 rad before the upper limit of axis 0: the path past its end
    # stops at the limit, the stop keeps it
    q = np.outer(np.arange(100.0), [0.004, 0.0])
    top = float(q[-1, 0]) + 0.02
    limits = Limits([5.0, 5.0], [50.0, 50.0], CYCLE, position_limits=[[-1.0, top], [-1.0, 1.0]])
    result = pathstop.simulate_stop(q, 99, limits)
    assert result.q[:, 0].max() <= top
    assert result.check().limits.ok
    assert StepFlags.PAST_PATH_END in result.flags
    # a desired leaving the range is never followed out of it
    far = np.outer(np.cumsum(_smootherstep(np.arange(400.0) / 100.0)), [0.004, 0.0])
    assert pathstop.check_limits(far, limits).ok
    commands, infos = run(far, 10_000, limits=limits)
    assert commands[:, 0].max() <= top
    assert pathstop.check_limits(commands, limits).ok
    assert infos[-1].status is StepStatus.STOPPED


def test_the_range_stop_is_what_stop_keeps_range_ran_ahead():
    # the per-axis stop from a state: its peak speed and positions are those of the check
    v, a, acc, jerk = 0.004, 2e-5, 8e-5, 3.2e-6
    x = [0.0 - 2 * v + a, -v, 0.0]  # q_c(k-2), q_c(k-1), q_c(k): v = 0.004, a = 2e-5
    x = [x[0], x[1], x[2]]
    path = [x[2]]
    q2, q1, q = x
    fastest = 0.0
    while True:
        v1, a1 = q - q1, (q - q1) - (q1 - q2)
        if v1 == 0.0 and a1 == 0.0:
            break
        step = axis_stop_velocities([v1], [a1], [acc], [jerk])[0]
        q2, q1, q = q1, q, q + step
        fastest = max(fastest, abs(q - q1))
        path.append(q)
    top = max(path)
    assert stop_keeps_range(x[2], x[1], x[0], acc, jerk, fastest, -1.0, top)
    assert not stop_keeps_range(x[2], x[1], x[0], acc, jerk, fastest, -1.0, math.nextafter(top, 0))
    assert not stop_keeps_range(x[2], x[1], x[0], acc, jerk, math.nextafter(fastest, 0), -1, 1)


def test_offline_equals_online_with_a_motion_range_and_the_stop_policy():
    q = circle()
    v_desired = np.abs(np.diff(q, axis=0)).max(axis=0)
    limits = Limits(
        [5.0, 5.0],
        [50.0, 50.0],
        CYCLE,
        max_velocity=v_desired / CYCLE / 0.999,
        position_limits=[[-0.3, 0.85], [-0.75, 0.31]],
    )
    for options in ({}, {"desired_over_limits": "stop"}):
        for trigger in (200, 420):
            offline = pathstop.simulate_stop(q, trigger, limits, **options)
            online, _ = run(q, trigger, limits=limits, **options)
            assert np.array_equal(offline.q, online), (options, trigger)
            assert offline.q[:, 0].max() <= 0.85 and offline.q[:, 1].max() <= 0.31


# ---------------------------------------------------------------------------------------------
# the desired over the limits; honest statuses


def test_a_spike_in_the_desired_is_reported_and_by_choice_stops():
    q = circle()
    spiked = q.copy()
    spiked[250, 0] += 0.28  # a 0.28 rad spike while following
    stopper = pathstop.Stopper(LIMITS)
    for k in range(252):
        out = stopper.update(spiked[k])
        info = stopper.last_step
        if k < 250:
            assert info.desired_ratio < 1.0, k
    assert np.array_equal(out, spiked[251])  # passed through, as the default says
    assert info.flags & StepFlags.DESIRED_OVER_LIMITS and info.status is StepStatus.FOLLOWING
    commands, infos = run(spiked, 10_000, desired_over_limits="stop")
    assert infos[249].status is StepStatus.FOLLOWING
    assert infos[250].flags & StepFlags.DESIRED_OVER_LIMITS and infos[250].desired_ratio > 1000
    assert pathstop.check_limits(commands, LIMITS, start=250).ok
    assert not np.array_equal(commands[250], spiked[250])
    result = pathstop.simulate_stop(spiked, 400, LIMITS, desired_over_limits="stop")
    assert result.trigger == 250 and result.desired_ratio > 1000
    assert StepFlags.DESIRED_OVER_LIMITS in result.flags


def test_off_path_only_beyond_the_tolerance_with_the_distance_reported():
    q = circle()
    result = pathstop.simulate_stop(q, 300, LIMITS)
    deviation = pathstop.path_deviation(result.q[300:], q)
    distances = np.array([step.path_distance for step in result.steps])
    assert np.all(distances >= deviation - 1e-12) and distances.max() < DEFAULT_PATH_TOLERANCE
    assert result.status is StopStatus.STOPPED and not result.flags
    # a correction of 5 mrad while braking: joined within the limits, off the path
    stopper = pathstop.Stopper(LIMITS)
    stopper.follow(q[:300])
    stopper.trigger()
    for k in range(300, 306):
        stopper.update(q[k])
    start = math.floor(stopper.s) + 1
    stopper.revise_path(start, q[start:306] + 0.005)
    off = []
    while stopper.state is not StopperState.STOPPED:
        stopper.update(q[stopper.k + 1] + 0.005)
        off.append(stopper.last_step)
    flagged = [step for step in off if step.flags & StepFlags.OFF_PATH]
    assert flagged and all(step.path_distance > DEFAULT_PATH_TOLERANCE for step in flagged)
    moving = [step for step in flagged if step.feasible and step is not off[-1]]
    assert moving and all(step.status is StepStatus.OFF_PATH for step in moving)
    assert off[-1].status is StepStatus.STOPPED  # standstill: the status says so, flags the rest
    assert any(step.flags & StepFlags.LEFT_PATH for step in off)


# ---------------------------------------------------------------------------------------------
# Limits


@pytest.mark.parametrize(
    ("cycle_time", "pattern"),
    [
        (4, r"cycle_time is in seconds .* got 4 s; for 4 ms pass 0.004"),
        (0.25, r"must lie in \[0.0001, 0.1\] s \(0.1 ms to 100 ms\), got 0.25 s"),
        (5e-5, r"got 5e-05 s"),
    ],
)
def test_a_cycle_time_outside_a_tenth_to_a_hundred_milliseconds_is_refused(cycle_time, pattern):
    with pytest.raises(InvalidInputError, match=pattern):
        Limits([1.0], [1.0], cycle_time)
    assert Limits([1.0], [1.0], 1e-4).cycle_time == 1e-4
    assert Limits([1.0], [1.0], 0.1).cycle_time == 0.1


@pytest.mark.parametrize(
    ("options", "pattern"),
    [
        ({"max_velocity": [1.0, -1.0]}, r"max_velocity of axis 1 must be positive, got -1"),
        ({"max_velocity": [1.0, 0.0]}, r"max_velocity of axis 1 must be positive, got 0"),
        ({"max_velocity": 0.0}, r"max_velocity of axis 0 must be positive, got 0"),
        ({"max_velocity": [1.0, np.nan]}, r"max_velocity must be finite: axis 1 is nan"),
        ({"position_limits": [[0.0, 1.0]]}, r"position_limits must have shape \(2, 2\)"),
        ({"position_limits": [[0.0, 1.0], [1.0, 1.0]]}, r"axis 1 must have min < max"),
        ({"position_limits": [[0.0, np.inf], [0.0, 1.0]]}, r"position_limits must be finite"),
    ],
)
def test_bad_velocity_and_position_limits_name_field_axis_and_value(options, pattern):
    with pytest.raises(InvalidInputError, match=pattern):
        Limits([1.0, 1.0], [1.0, 1.0], 0.004, **options)


def test_limits_without_velocity_and_position_limits_are_as_before():
    limits = Limits([1.0, 2.0], [3.0, 4.0], 0.004)
    assert limits.max_velocity is None and limits.position_limits is None
    assert limits.vbar is None and not limits.has_motion_range
    ranged = Limits([1.0], [3.0], 0.004, max_velocity=2.0, position_limits=[-1.0, 1.0])
    assert ranged.vbar.tolist() == [0.008] and ranged.position_limits.tolist() == [[-1.0, 1.0]]
    scaled = ranged.scaled(0.5)
    assert scaled.max_velocity.tolist() == [2.0] and scaled.vbar.tolist() == [0.008]
    assert scaled.position_limits.tolist() == [[-1.0, 1.0]]


def test_a_first_sample_outside_the_position_limits_is_refused():
    limits = Limits([1.0], [3.0], 0.004, position_limits=[-1.0, 1.0])
    with pytest.raises(InvalidInputError, match="axis 0 is at 2 rad"):
        pathstop.Stopper(limits).update([2.0])


def test_stopper_options_are_checked():
    with pytest.raises(InvalidInputError, match="desired_over_limits"):
        pathstop.Stopper(LIMITS, desired_over_limits="ignore")
    with pytest.raises(InvalidInputError, match="path_tolerance"):
        pathstop.Stopper(LIMITS, path_tolerance=0.0)
