import math

import numpy as np
import pytest

import pathstop
from pathstop.annex_b import annex_b_summary
from pathstop.stop_map import StopMap
from toy_robots import PlanarArm, blended_ptp, limits_3axis


def synthetic_map(override, joint_distance, axis_stop_time, tcp_distance=None, statuses=None):
    """A StopMap with chosen numbers, to test the summary independently of any simulation."""
    joint_distance = np.asarray(joint_distance, dtype=float)
    n, n_axes = joint_distance.shape
    limits = pathstop.Limits([1.0] * n_axes, [10.0] * n_axes, 0.01)
    triggers = np.arange(1, n + 1) * 10
    stop_time = np.asarray(axis_stop_time, dtype=float).max(axis=1)
    statuses = statuses or (pathstop.StopStatus.STOPPED,) * n
    program = np.zeros((int(triggers[-1] / override) + 2, n_axes))
    return StopMap(
        triggers=triggers,
        path_parameter=override * triggers,
        status=tuple(statuses),
        stop_steps=np.round(stop_time / 0.01).astype(np.intp),
        stop_time=stop_time,
        axis_stop_time=np.asarray(axis_stop_time, dtype=float),
        joint_distance=joint_distance,
        joint_displacement=joint_distance,
        trigger_position=np.zeros((n, n_axes)),
        stop_position=np.zeros((n, n_axes)),
        infeasible_steps=np.zeros(n, dtype=np.intp),
        max_acc_ratio=np.full(n, 0.5),
        max_jerk_ratio=np.full(n, 0.5),
        max_path_deviation=np.zeros(n),
        max_tcp_deviation=None if tcp_distance is None else np.zeros(n),
        tcp_distance=None if tcp_distance is None else np.asarray(tcp_distance, dtype=float),
        trigger_tcp=None if tcp_distance is None else np.zeros((n, 3)),
        stop_tcp=None if tcp_distance is None else np.zeros((n, 3)),
        speed_override=override,
        interpolation="cubic",
        method="ali",
        limits=limits,
        q_desired=program,
        desired_limits=pathstop.check_limits(program, limits),
    )


def test_summary_picks_the_worst_stop_of_each_axis_and_override():
    slow = synthetic_map(
        0.5,
        joint_distance=[[0.1, 0.2, 0.0, 9.0], [0.3, 0.1, 0.05, 0.0]],
        axis_stop_time=[[0.2, 0.4, 0.0, 0.1], [0.3, 0.1, 0.2, 0.0]],
        statuses=[pathstop.StopStatus.STOPPED, pathstop.StopStatus.INFEASIBLE],
    )
    fast = synthetic_map(
        1.0,
        joint_distance=[[0.5, 0.6, 0.7, 0.0], [0.4, 0.9, 0.1, 0.0]],
        axis_stop_time=[[0.5, 0.5, 0.6, 0.0], [0.4, 0.7, 0.1, 0.0]],
        tcp_distance=[0.02, 0.03],
    )
    summary = annex_b_summary([slow, fast])
    rows = {(r.speed_override, r.axis): r for r in summary.rows}
    assert len(summary.rows) == 6  # axes 1-3 only (axis 4's 9.0 rad is ignored)
    assert rows[(0.5, 0)].max_distance == 0.3 and rows[(0.5, 0)].distance_trigger == 20
    assert rows[(0.5, 1)].max_stop_time == 0.4 and rows[(0.5, 1)].stop_time_trigger == 10
    assert rows[(0.5, 1)].stop_time_program_time == pytest.approx(0.5 * 10 * 0.01)
    assert rows[(1.0, 1)].max_distance == 0.9 and rows[(1.0, 1)].distance_trigger == 20
    assert rows[(1.0, 2)].max_stop_time == 0.6 and rows[(1.0, 2)].stop_time_trigger == 10
    # the slow map's second stop is not clean: its worst cases are flagged, clean-only kept
    assert not rows[(0.5, 0)].distance_clean and rows[(0.5, 0)].max_clean_distance == 0.1
    assert rows[(0.5, 1)].stop_time_clean and rows[(0.5, 1)].max_clean_stop_time == 0.4
    assert not rows[(0.5, 2)].stop_time_clean and rows[(0.5, 2)].max_clean_stop_time == 0.0
    assert all(r.stop_time_clean and r.distance_clean for r in summary.rows[3:])
    slow_all, fast_all = summary.overall
    assert slow_all.n_not_clean == 1 and fast_all.n_not_clean == 0
    assert slow_all.max_stop_time == 0.4 and fast_all.max_stop_time == 0.7
    assert slow_all.max_clean_stop_time == 0.4
    assert math.isnan(slow_all.max_clean_tcp_distance)
    assert fast_all.max_clean_tcp_distance == 0.03
    assert math.isnan(slow_all.max_tcp_distance)
    assert fast_all.max_tcp_distance == 0.03
    assert fast_all.tcp_distance_program_time == pytest.approx(20 * 0.01)


def test_summary_axes_can_be_chosen_and_default_to_at_most_three():
    two_axes = synthetic_map(1.0, [[0.1, 0.2]], [[0.1, 0.2]])
    assert [r.axis for r in annex_b_summary(two_axes).rows] == [0, 1]
    four = synthetic_map(1.0, [[0.1, 0.2, 0.3, 0.4]], [[0.1, 0.2, 0.3, 0.4]])
    assert [r.axis for r in annex_b_summary(four, axes=[3]).rows] == [3]
    with pytest.raises(pathstop.InvalidInputError, match=r"axis 4 is outside \[0, 3\]"):
        annex_b_summary(four, axes=[4])
    with pytest.raises(pathstop.InvalidInputError, match="same number of axes"):
        annex_b_summary([two_axes, four])
    with pytest.raises(pathstop.InvalidInputError, match="non-empty"):
        annex_b_summary([])


def test_summary_text_and_csv_carry_the_numbers():
    fast = synthetic_map(1.0, [[0.5, 0.6, 0.7]], [[0.5, 0.5, 0.6]], tcp_distance=[0.0123])
    summary = annex_b_summary(fast)
    text = summary.to_text()
    assert "100%" in text and "A3" in text
    assert f"{math.degrees(0.7):.2f}" in text and "12.3" in text
    assert "Not a safety-rated result" in text
    lines = summary.to_csv().splitlines()
    assert lines[0].startswith("speed_override,axis,max_stop_time [s]")
    cells = lines[3].split(",")
    assert cells[:3] == ["1.0", "A3", "0.6"]
    assert float(cells[5]) == 0.7 and float(cells[6]) == math.degrees(0.7)
    assert cells[9:11] == ["true", "true"] and float(cells[12]) == 0.7


def test_summary_without_any_clean_stop_gives_nan_clean_values():
    failed = synthetic_map(
        1.0, [[0.5, 0.6, 0.7]], [[0.5, 0.5, 0.6]], statuses=[pathstop.StopStatus.PATH_END]
    )
    summary = annex_b_summary(failed)
    assert all(math.isnan(r.max_clean_distance) for r in summary.rows)
    assert summary.overall[0].n_not_clean == 1
    assert "nan" in summary.to_text()


def test_summary_of_simulated_maps_agrees_with_the_maps():
    program, limits = blended_ptp(), limits_3axis()
    maps = [
        pathstop.stop_map(
            program,
            limits,
            triggers=range(1, int(479 / r), 13),
            kinematics=PlanarArm(),
            speed_override=r,
            workers=1,
        )
        for r in (0.5, 1.0)
    ]
    summary = annex_b_summary(maps)
    for row in summary.rows:
        stop_map = maps[0] if row.speed_override == 0.5 else maps[1]
        assert row.max_distance == stop_map.joint_distance[:, row.axis].max()
        assert row.max_stop_time == stop_map.axis_stop_time[:, row.axis].max()
    # slower replay, shorter worst-case stops
    half = [r for r in summary.rows if r.speed_override == 0.5]
    full = [r for r in summary.rows if r.speed_override == 1.0]
    assert all(h.max_distance < f.max_distance for h, f in zip(half, full))
    assert summary.overall[0].max_tcp_distance < summary.overall[1].max_tcp_distance
