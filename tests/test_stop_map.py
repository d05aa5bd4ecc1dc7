import math

import numpy as np
import pytest

import pathstop
from toy_robots import (
    PlanarArm,
    UnpicklableKinematics,
    WrongShapeKinematics,
    blended_ptp,
    limits_3axis,
    quintic,
)
from trajectories import blended_corner_si as blended_corner


@pytest.fixture(scope="module")
def program():
    return blended_ptp()


@pytest.fixture(scope="module")
def limits():
    return limits_3axis()


@pytest.fixture(scope="module")
def arm_map(program, limits):
    """Every 5th trigger of the blended 3-axis program, in two worker processes."""
    return pathstop.stop_map(
        program, limits, triggers=range(1, program.shape[0], 5), kinematics=PlanarArm(), workers=2
    )


def _assert_row_is_simulate_stop(stop_map, i, kinematics=None, **kwargs):
    """Row i of the map against simulate_stop for that trigger, recomputed here from its q."""
    trigger = int(stop_map.triggers[i])
    result = pathstop.simulate_stop(
        stop_map.q_desired, trigger, stop_map.limits, method=stop_map.method, **kwargs
    )
    q = result.q
    assert stop_map.status[i] is result.status
    assert stop_map.stop_steps[i] == result.stop_steps
    assert stop_map.stop_time[i] == result.stop_time
    assert stop_map.infeasible_steps[i] == result.infeasible_steps
    assert np.array_equal(stop_map.trigger_position[i], stop_map.q_desired[trigger - 1])
    assert np.array_equal(stop_map.stop_position[i], q[-1])
    travel = np.diff(q[trigger - 1 :], axis=0)
    assert np.array_equal(stop_map.joint_distance[i], np.abs(travel).sum(axis=0))
    assert np.array_equal(stop_map.joint_displacement[i], q[-1] - q[trigger - 1])
    # limit ratios and per-axis standstill from the whole stop (the map reads only a window)
    report = result.check().limits
    assert stop_map.max_acc_ratio[i] == report.max_acc_ratio
    assert stop_map.max_jerk_ratio[i] == report.max_jerk_ratio
    for axis in range(q.shape[1]):
        index = pathstop.standstill_index(q[:, axis : axis + 1], start=trigger)
        expected = (result.stop_index if index is None else index) - trigger
        assert stop_map.axis_stop_time[i, axis] == expected * stop_map.cycle_time
    if kinematics is not None:
        tcp = kinematics.tcp_positions(q[trigger - 1 :])
        assert stop_map.tcp_distance[i] == np.linalg.norm(np.diff(tcp, axis=0), axis=1).sum()
        assert np.array_equal(stop_map.stop_tcp[i], tcp[-1])
        assert np.array_equal(stop_map.trigger_tcp[i], tcp[0])


def test_every_row_equals_simulate_stop_bit_for_bit(arm_map):
    for i in range(0, arm_map.n_triggers, 4):
        _assert_row_is_simulate_stop(arm_map, i, PlanarArm())


def test_infeasible_stops_are_rows_too(program, limits):
    # ali-paper jumps inside the blend: its map mixes clean and infeasible stops, row for row
    # equal to simulate_stop as well
    paper_map = pathstop.stop_map(
        program, limits, triggers=range(1, program.shape[0], 15), method="ali-paper", workers=1
    )
    counts = paper_map.status_counts()
    assert counts.get("stopped", 0) > 0 and counts.get("infeasible", 0) > 0
    assert not np.all(paper_map.clean) and np.any(paper_map.clean)
    for i in range(0, paper_map.n_triggers, 3):
        _assert_row_is_simulate_stop(paper_map, i)


def test_the_robust_method_stops_cleanly_everywhere_on_the_program(arm_map):
    assert arm_map.status_counts() == {"stopped": arm_map.n_triggers}
    assert np.all(arm_map.clean)


def test_one_process_gives_the_same_map_as_two(program, limits, arm_map):
    single = pathstop.stop_map(
        program, limits, triggers=arm_map.triggers, kinematics=PlanarArm(), workers=1
    )
    for name in (
        "triggers",
        "stop_steps",
        "stop_time",
        "axis_stop_time",
        "joint_distance",
        "joint_displacement",
        "stop_position",
        "max_acc_ratio",
        "max_jerk_ratio",
        "tcp_distance",
        "stop_tcp",
    ):
        assert np.array_equal(getattr(single, name), getattr(arm_map, name)), name
    assert single.status == arm_map.status


def test_triggers_none_means_every_sample():
    limits = pathstop.Limits([5.0, 5.0], [50.0, 50.0], 0.004)
    q = blended_corner(duration=0.3)
    stop_map = pathstop.stop_map(q, limits, workers=1)
    assert np.array_equal(stop_map.triggers, np.arange(1, q.shape[0]))
    assert stop_map.n_triggers == q.shape[0] - 1
    assert stop_map.tcp_distance is None and stop_map.stop_tcp is None


def test_triggers_keep_their_order_and_duplicates(program, limits):
    triggers = [300, 10, 300, 150]
    stop_map = pathstop.stop_map(program, limits, triggers=triggers, workers=2)
    assert stop_map.triggers.tolist() == triggers
    assert np.array_equal(stop_map.stop_position[0], stop_map.stop_position[2])
    for i in range(4):
        _assert_row_is_simulate_stop(stop_map, i)


def test_speed_override_maps_the_resampled_program(program, limits):
    stop_map = pathstop.stop_map(program, limits, triggers=[1, 77, 400, 700], speed_override=0.5)
    assert np.array_equal(stop_map.q_desired, pathstop.resample_program(program, 0.5))
    assert stop_map.q_desired.shape[0] == 2 * program.shape[0] - 1
    assert np.array_equal(stop_map.path_parameter, 0.5 * stop_map.triggers)
    assert np.allclose(stop_map.program_time, stop_map.triggers * 0.5 * limits.cycle_time)
    for i in range(stop_map.n_triggers):
        _assert_row_is_simulate_stop(stop_map, i)


def test_lower_override_stops_sooner_and_shorter(program, limits):
    # the same instant of the program (s = 250 samples) at 50 % and 100 % speed
    full = pathstop.stop_map(program, limits, triggers=[251], kinematics=PlanarArm())
    half = pathstop.stop_map(
        program, limits, triggers=[501], kinematics=PlanarArm(), speed_override=0.5
    )
    assert half.path_parameter[0] == 250.5 and full.path_parameter[0] == 251.0
    assert half.stop_time[0] < full.stop_time[0]
    assert half.tcp_distance[0] < full.tcp_distance[0]
    assert np.all(half.joint_distance[0] < full.joint_distance[0])


@pytest.mark.parametrize("speed", [0.2, 1.0, 2.0])
def test_single_axis_stop_matches_the_time_optimal_stop(speed):
    # One axis at constant speed v [m/s]; the continuous time-optimal jerk-limited stop from
    # (v, a = 0) takes t = v/A + A/J (if v >= A^2/J, else 2 sqrt(v/J)) and travels v t / 2
    # (the velocity profile is point-symmetric about its middle). The discrete stop must agree
    # to within the discretisation, two cycles of time and of travel.
    cycle, acc, jerk = 0.004, 5.0, 50.0
    limits = pathstop.Limits([acc], [jerk], cycle)
    t = np.arange(800) * cycle
    velocity = speed * (10 * (t / 0.8) ** 3 - 15 * (t / 0.8) ** 4 + 6 * (t / 0.8) ** 5)
    velocity[t >= 0.8] = speed
    q = np.concatenate([[0.0], np.cumsum(velocity[1:] * cycle)])[:, None]
    assert pathstop.check_limits(q, limits).ok
    # the paper's ALI, time-optimal on a line; the robust ali reserves capacity for the unseen
    # path and is slower by design (benchmarks/RESULTS.md)
    stop_map = pathstop.stop_map(q, limits, triggers=[500], workers=1, method="ali-paper")
    optimal = speed / acc + acc / jerk if speed >= acc**2 / jerk else 2 * math.sqrt(speed / jerk)
    assert stop_map.status == (pathstop.StopStatus.STOPPED,)
    assert abs(stop_map.stop_time[0] - optimal) <= 2 * cycle
    assert abs(stop_map.joint_distance[0, 0] - speed * optimal / 2) <= 2 * speed * cycle
    # a monotone stop: path length equals the net displacement
    assert stop_map.joint_distance[0, 0] == pytest.approx(stop_map.joint_displacement[0, 0])


def test_path_length_exceeds_displacement_when_an_axis_turns_back():
    # x runs forward, then the path turns round (a U-turn) within the stopping distance
    cycle = 0.004
    limits = pathstop.Limits([5.0, 5.0], [50.0, 50.0], cycle)
    t = np.arange(700) * cycle
    ramp = np.clip(t / 0.6, 0, 1)
    speed = 0.3 * (10 * ramp**3 - 15 * ramp**4 + 6 * ramp**5)
    turn = np.clip((t - 0.9) / 0.8, 0, 1)
    heading = math.pi * (10 * turn**3 - 15 * turn**4 + 6 * turn**5)
    velocity = speed[:, None] * np.stack([np.cos(heading), np.sin(heading)], axis=1)
    q = np.concatenate([[[0.0, 0.0]], np.cumsum(velocity[1:] * cycle, axis=0)])
    turn_back = int(np.flatnonzero(np.diff(q[:, 0]) < 0)[0])  # x starts to run backward
    triggers = [turn_back - 8, turn_back - 4, turn_back - 1]
    stop_map = pathstop.stop_map(q, limits, triggers=triggers, workers=1)
    assert all(s is pathstop.StopStatus.STOPPED for s in stop_map.status)
    distance, displacement = stop_map.joint_distance[:, 0], stop_map.joint_displacement[:, 0]
    assert np.all(distance >= np.abs(displacement))
    assert np.any(distance > np.abs(displacement) + 1e-4)


def test_axis_stop_times_end_with_the_robot(arm_map):
    stopped = np.array([s is not pathstop.StopStatus.NOT_STOPPED for s in arm_map.status])
    assert np.array_equal(arm_map.axis_stop_time.max(axis=1)[stopped], arm_map.stop_time[stopped])
    assert np.all(arm_map.axis_stop_time <= arm_map.stop_time[:, None])


def test_progress_reports_every_stop_once(program, limits):
    seen = []
    stop_map = pathstop.stop_map(
        program, limits, triggers=range(1, 479, 9), workers=2, progress=seen.append
    )
    assert sum(seen) == stop_map.n_triggers
    assert len(seen) > 1


def test_results_are_read_only(arm_map):
    with pytest.raises(ValueError):
        arm_map.joint_distance[0, 0] = 1.0
    with pytest.raises(ValueError):
        arm_map.q_desired[0, 0] = 1.0


def test_desired_limits_report_the_replayed_program(program, limits, arm_map):
    assert (
        arm_map.desired_limits.max_acc_ratio == pathstop.check_limits(program, limits).max_acc_ratio
    )
    assert arm_map.desired_limits.ok


@pytest.mark.parametrize(
    ("triggers", "message"),
    [
        ([0], r"triggers\[0\] = 0 is outside \[1, 479\]"),
        ([5, 480], r"triggers\[1\] = 480 is outside \[1, 479\]"),
        ([2.5], r"triggers\[0\] is 2.5"),
        ([], "non-empty"),
        ([[1, 2]], "1-D"),
        (["a"], "integers"),
    ],
)
def test_bad_triggers_are_named(program, limits, triggers, message):
    with pytest.raises(pathstop.InvalidInputError, match=message):
        pathstop.stop_map(program, limits, triggers=triggers, workers=1)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"workers": 0}, "workers must be a positive integer"),
        ({"speed_override": 1.5}, r"speed_override must lie in \(0, 1\]"),
        ({"speed_override": 0.0}, r"speed_override must lie in \(0, 1\]"),
        ({"method": "fast"}, "unknown method 'fast'"),
        ({"interpolation": "spline"}, "unknown interpolation 'spline'"),
        ({"margin": 0.1}, "margin must be a number"),
        ({"extra_steps": -1}, "extra_steps must lie in"),
        ({"kinematics": object()}, "kinematics must have a method tcp_positions"),
        ({"kinematics": WrongShapeKinematics()}, r"must return shape \(1, 3\)"),
        ({"progress": 3}, "progress must be callable"),
    ],
)
def test_bad_arguments_are_named(program, limits, kwargs, message):
    with pytest.raises(pathstop.InvalidInputError, match=message):
        pathstop.stop_map(program, limits, triggers=[5, 6], **kwargs)


def test_wrong_axes_and_limits_type_are_named(program, limits):
    with pytest.raises(pathstop.InvalidInputError, match=r"shape \(N, 2\)"):
        pathstop.stop_map(program, pathstop.Limits([1.0, 1.0], [1.0, 1.0], 0.004))
    with pytest.raises(pathstop.InvalidInputError, match="limits must be a pathstop.Limits"):
        pathstop.stop_map(program, {"max_acceleration": 1})


def test_unpicklable_kinematics_needs_one_process(program, limits):
    with pytest.raises(pathstop.InvalidInputError, match="cannot be pickled"):
        pathstop.stop_map(
            program, limits, triggers=[5, 6], kinematics=UnpicklableKinematics(), workers=2
        )
    stop_map = pathstop.stop_map(
        program, limits, triggers=[5, 6], kinematics=UnpicklableKinematics(), workers=1
    )
    assert stop_map.tcp_distance is not None


def test_measure_stop_without_kinematics_gives_nan_tcp(program, limits):
    result = pathstop.simulate_stop(program, 200, limits)
    measures = pathstop.measure_stop(result)
    assert math.isnan(measures.tcp_distance)
    assert np.all(np.isnan(measures.stop_tcp))
    assert measures.stop_steps == result.stop_steps


def test_planar_arm_satisfies_the_protocol():
    assert isinstance(PlanarArm(), pathstop.Kinematics)
    assert not isinstance(object(), pathstop.Kinematics)


def test_an_axis_at_rest_or_stopping_early_has_its_own_stop_time():
    # axis 0 moves throughout; axis 1 stands still; axis 2 finishes its move before the stop
    cycle = 0.004
    limits = pathstop.Limits([5.0] * 3, [50.0] * 3, cycle)
    t = np.arange(400) * cycle

    def move(t0, duration):
        return quintic((t - t0) / duration)

    q = np.stack([0.5 * move(0.04, 1.4), np.zeros_like(t), 0.05 * move(0.04, 0.5)], axis=1)
    stop_map = pathstop.stop_map(q, limits, triggers=[60, 100, 200, 300], workers=1)
    assert np.all(stop_map.axis_stop_time[:, 1] == 0.0)
    assert np.all(stop_map.joint_distance[:, 1] == 0.0)
    late = stop_map.triggers > 0.6 / cycle  # axis 2 is at rest from 0.54 s on
    assert np.all(stop_map.axis_stop_time[late, 2] == 0.0)
    assert np.all(stop_map.axis_stop_time[~late, 2] > 0.0)
    for i in range(stop_map.n_triggers):
        _assert_row_is_simulate_stop(stop_map, i)
