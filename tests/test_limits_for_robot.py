import json
from types import SimpleNamespace

import numpy as np
import pytest

import pathstop
from pathstop.input_files import FileFormatError, read_limits

ARM = SimpleNamespace(joint_names=("shoulder", "elbow", "wrist"))
UNITS = {"acceleration": "deg/s^2", "jerk": "rad/s^3", "time": "ms"}


def write(tmp_path, **fields):
    path = tmp_path / "limits.json"
    path.write_text(json.dumps({"units": UNITS, "cycle_time": 2, **fields}, indent=1))
    return path


def test_named_limits_come_in_the_robots_joint_order(tmp_path):
    path = write(
        tmp_path,
        max_acceleration={"wrist": 90.0, "shoulder": 180.0, "elbow": 45.0},
        max_jerk={"elbow": 20.0, "wrist": 30.0, "shoulder": 10.0},
    )
    limits = pathstop.Limits.for_robot(ARM, path)
    np.testing.assert_allclose(limits.max_acceleration, np.radians([180.0, 45.0, 90.0]))
    np.testing.assert_array_equal(limits.max_jerk, [10.0, 20.0, 30.0])
    assert limits.cycle_time == 0.002


def test_a_list_must_have_one_value_per_joint(tmp_path):
    path = write(tmp_path, max_acceleration=[1.0, 2.0, 3.0], max_jerk=[4.0, 5.0, 6.0])
    np.testing.assert_array_equal(pathstop.Limits.for_robot(ARM, path).max_jerk, [4.0, 5.0, 6.0])
    path = write(tmp_path, max_acceleration=[1.0, 2.0], max_jerk=[4.0, 5.0])
    with pytest.raises(FileFormatError, match=r"2 entries but the robot has 3 joints \(shoulder"):
        pathstop.Limits.for_robot(ARM, path)


@pytest.mark.parametrize(
    ("acceleration", "message"),
    [
        ({"shoulder": 1.0, "elbow": 1.0}, "no value for joint 'wrist'"),
        ({"shoulder": 1.0, "elbow": 1.0, "wrist": 1.0, "hand": 1.0}, "names joint 'hand'"),
        ({"shoulder": 1.0, "elbow": -2.0, "wrist": 1.0}, "axis elbow must be a positive.*-2.0"),
    ],
)
def test_bad_named_limits_name_the_joint_and_the_line(tmp_path, acceleration, message):
    path = write(tmp_path, max_acceleration=acceleration, max_jerk=[1.0, 1.0, 1.0])
    with pytest.raises(FileFormatError, match=message) as error:
        pathstop.Limits.for_robot(ARM, path)
    assert error.value.line is not None and str(error.value).startswith(f"{path}:")


def test_named_limits_need_a_robot(tmp_path):
    path = write(tmp_path, max_acceleration={"a": 1.0}, max_jerk={"a": 1.0})
    with pytest.raises(FileFormatError, match="names joints .a.: reading it needs the robot"):
        read_limits(path)
    with pytest.raises(pathstop.InvalidInputError, match="must name its joints"):
        pathstop.Limits.for_robot(object(), path)


def test_the_kr16_reads_its_bundled_limits_by_its_joint_names(tmp_path):
    robot = pathstop.KR16()
    path = write(
        tmp_path,
        max_acceleration=dict(zip(robot.joint_names, robot.max_acceleration.tolist())),
        max_jerk=dict(zip(reversed(robot.joint_names), reversed(robot.max_jerk.tolist()))),
    )
    path.write_text(path.read_text().replace('"deg/s^2"', '"rad/s^2"'))
    limits = pathstop.Limits.for_robot(robot, path)
    np.testing.assert_array_equal(limits.max_acceleration, robot.max_acceleration)
    np.testing.assert_array_equal(limits.max_jerk, robot.max_jerk)


def test_the_robots_velocity_limits_and_range_come_along(tmp_path):
    path = write(tmp_path, max_acceleration=[1.0, 2.0, 3.0], max_jerk=[4.0, 5.0, 6.0])
    robot = SimpleNamespace(
        joint_names=("shoulder", "elbow", "wrist"),
        max_velocity=np.array([2.0, 2.5, 3.0]),
        lower=np.array([-1.0, -2.0, -3.0]),
        upper=np.array([1.0, 2.0, 3.0]),
    )
    limits = pathstop.Limits.for_robot(robot, path)
    np.testing.assert_array_equal(limits.max_velocity, [2.0, 2.5, 3.0])
    np.testing.assert_array_equal(limits.position_limits, [[-1.0, 1.0], [-2.0, 2.0], [-3.0, 3.0]])
    plain = pathstop.Limits.for_robot(robot, path, motion_limits=False)
    assert plain.max_velocity is None and plain.position_limits is None
    np.testing.assert_array_equal(plain.max_jerk, limits.max_jerk)
    # a robot that states no finite range (or none at all) adds nothing
    unbounded = SimpleNamespace(**{**vars(robot), "upper": np.array([1.0, np.inf, 3.0])})
    limits = pathstop.Limits.for_robot(unbounded, path)
    assert limits.position_limits is None
    np.testing.assert_array_equal(limits.max_velocity, [2.0, 2.5, 3.0])
    assert pathstop.Limits.for_robot(ARM, path).max_velocity is None


def test_a_urdf_robots_limits_are_those_of_its_file(tmp_path):
    pytest.importorskip("pinocchio")
    from pathstop.robots import from_urdf
    from robot_data import urdf_path

    robot = from_urdf(urdf_path("ur5"), "tool0")
    path = write(tmp_path, max_acceleration=[5.0] * 6, max_jerk=[50.0] * 6)
    limits = pathstop.Limits.for_robot(robot, path)
    np.testing.assert_array_equal(limits.max_velocity, robot.max_velocity)
    np.testing.assert_array_equal(limits.position_limits[:, 0], robot.lower)
    np.testing.assert_array_equal(limits.position_limits[:, 1], robot.upper)
