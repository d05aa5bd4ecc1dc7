import csv
import io

import numpy as np
import pytest

import pathstop
from pathstop.stop_map import path_window
from pathstop.stop_map_files import stop_map_csv
from toy_robots import PlanarArm, blended_ptp, limits_3axis

TRIGGERS = list(range(20, 460, 37))


def brute_force(result, points_of=lambda q: q):
    """Deviation from the whole polyline ahead of the trigger, every segment tried."""
    commanded = points_of(result.q[result.trigger : result.stop_index + 1])
    ahead = points_of(result.q_desired[result.trigger - 1 :])
    return float(pathstop.path_deviation(commanded, ahead).max())


@pytest.mark.parametrize("method", ["ali", "dpi"])
def test_deviation_equals_the_brute_force_over_the_whole_path_ahead(method):
    program, limits, arm = blended_ptp(), limits_3axis(), PlanarArm()
    stop_map = pathstop.stop_map(
        program, limits, triggers=TRIGGERS, method=method, kinematics=arm, workers=1
    )
    for i, trigger in enumerate(TRIGGERS):
        result = pathstop.simulate_stop(program, trigger, limits, method=method)
        assert stop_map.max_path_deviation[i] == brute_force(result)
        assert stop_map.max_tcp_deviation[i] == brute_force(result, arm.tcp_positions)
    if method == "dpi":  # DPI cuts the corners of the blend: some stops leave the path
        assert stop_map.max_path_deviation.max() > 1e-4
        assert stop_map.max_tcp_deviation.max() > 1e-5
    else:
        assert stop_map.max_path_deviation.max() < 1e-4


def corner_result(commanded):
    """A hand-made stop on the corner path (0, 0) -> (1, 0) -> (1, 1), 10 samples a side."""
    side = np.linspace(0.0, 1.0, 11)
    desired = np.vstack(
        [np.stack([side, np.zeros(11)], axis=1), np.stack([np.ones(10), side[1:]], axis=1)]
    )
    trigger = 5  # the robot is at q_d(4) = (0.4, 0)
    q = np.vstack([desired[:trigger], commanded])
    limits = pathstop.Limits.from_per_step([1.0, 1.0], [1.0, 1.0])
    return pathstop.StopResult(
        q=q,
        s=np.arange(q.shape[0], dtype=float),
        trigger=trigger,
        stop_index=q.shape[0] - 1,
        status=pathstop.StopStatus.STOPPED,
        q_desired=desired,
        limits=limits,
    )


def test_deviation_by_hand_on_a_corner():
    # a stop that runs 0.3 off the first side and back, ending at rest near the corner
    commanded = np.array([[0.5, 0.1], [0.7, 0.3], [0.9, 0.05], [0.9, 0.05], [0.9, 0.05]])
    measures = pathstop.measure_stop(corner_result(commanded))
    assert measures.max_path_deviation == pytest.approx(0.3, abs=1e-15)  # (0.7, 0.3): 0.3 to y=0
    assert np.isnan(measures.max_tcp_deviation)


def test_the_path_behind_the_trigger_does_not_count():
    # (0.1, 0) lies on the path behind the robot at (0.4, 0): 0.3 from the path ahead
    commanded = np.array([[0.3, 0.0], [0.1, 0.0], [0.1, 0.0], [0.1, 0.0]])
    result = corner_result(commanded)
    assert pathstop.measure_stop(result).max_path_deviation == pytest.approx(0.3, abs=1e-15)
    assert result.check().max_path_deviation == 0.0  # check() measures the whole polyline


def test_the_window_reaches_twice_the_travel_plus_one_sample():
    program = np.arange(20, dtype=float)[:, None] * np.array([[0.1, 0.0]])
    window = path_window(program, trigger=3, travel=0.25)  # from q_d(2), arc 0.5 at q_d(7)
    np.testing.assert_array_equal(window, program[2:9])
    np.testing.assert_array_equal(path_window(program, 3, 10.0), program[2:])
    for look_ahead in (2, 5, 7, 100):  # the first slice's size changes nothing
        np.testing.assert_array_equal(path_window(program, 3, 0.25, look_ahead), program[2:9])


def test_csv_has_the_deviation_columns():
    program, limits, arm = blended_ptp(), limits_3axis(), PlanarArm()
    stop_map = pathstop.stop_map(
        program, limits, triggers=TRIGGERS[:4], method="dpi", kinematics=arm, workers=1
    )
    rows = list(csv.DictReader(io.StringIO(stop_map_csv(stop_map))))
    for i, row in enumerate(rows):
        assert float(row["max_path_deviation [rad]"]) == stop_map.max_path_deviation[i]
        assert float(row["max_tcp_deviation [m]"]) == stop_map.max_tcp_deviation[i]
    plain = pathstop.stop_map(program, limits, triggers=TRIGGERS[:2], workers=1)
    assert plain.max_tcp_deviation is None
    header = next(csv.reader(io.StringIO(stop_map_csv(plain))))
    assert "max_path_deviation [rad]" in header and "max_tcp_deviation [m]" not in header
