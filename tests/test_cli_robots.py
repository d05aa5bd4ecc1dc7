import csv
import json

import numpy as np
import pytest

pytest.importorskip("pinocchio")
pytest.importorskip("rosbags")

import pathstop  # noqa: E402
from pathstop.bags import read_bag_program  # noqa: E402
from pathstop.cli import main  # noqa: E402
from pathstop.robots import from_urdf  # noqa: E402
from robot_data import UR5_JOINTS, urdf_path  # noqa: E402
from ros_bags import joint_trajectory, write_bag  # noqa: E402

CYCLE = 0.008


def moveit_plan(start, delta, duration=1.2, step=0.1):
    """Points every `step` s with a shorter last step, as MoveIt's time parameterisation."""
    times = np.append(np.arange(0.0, duration - 1e-9, step), duration)
    tau = times / duration
    shape = tau**3 * (10 - 15 * tau + 6 * tau**2)
    return times, np.asarray(start) + np.outer(shape, delta)


def limits_file(tmp_path, joints, acceleration, jerk):
    path = tmp_path / "limits.json"
    path.write_text(
        json.dumps(
            {
                "units": {"acceleration": "rad/s^2", "jerk": "rad/s^3", "time": "s"},
                "cycle_time": CYCLE,
                "max_acceleration": dict(zip(joints, acceleration)),
                "max_jerk": dict(zip(joints, jerk)),
            }
        )
    )
    return path


def read_rows(path):
    with path.open() as handle:
        return list(csv.DictReader(handle))


def test_ur5_stop_map_from_a_moveit_plan_in_a_bag(tmp_path, capsys):
    times, q = moveit_plan([0.0, -1.2, 1.0, -1.4, -1.5, 0.0], [0.6, -0.4, 0.5, 0.3, 0.4, 0.8])
    order = [3, 0, 5, 1, 4, 2]  # the plan names the joints in another order
    plan = joint_trajectory([UR5_JOINTS[i] for i in order], times, q[:, order])
    bag = write_bag(tmp_path / "plan_bag", {"/display_plan": [(2.0, plan)]})
    limits = limits_file(tmp_path, UR5_JOINTS[::-1], [8.0] * 6, [80.0] * 6)
    out = tmp_path / "ur5.csv"
    urdf = urdf_path("ur5")
    code = main(
        ["map", str(bag), "--topic", "/display_plan", "--urdf", str(urdf), "--tip", "tool0"]
        + ["--limits", str(limits), "--out", str(out), "--workers", "1", "--no-progress"]
    )
    assert code == 0, capsys.readouterr().err
    rows = read_rows(out)
    assert len(rows) == round(1.2 / CYCLE)  # one stop per cycle of the plan
    robot = from_urdf(urdf, "tool0")
    program = read_bag_program(bag, "/display_plan", robot.joint_names, CYCLE)
    expected = pathstop.stop_map(
        program.q, pathstop.Limits.for_robot(robot, limits), kinematics=robot, workers=1
    )
    assert [float(r["tcp_distance [m]"]) for r in rows] == expected.tcp_distance.tolist()
    assert [float(r["max_tcp_deviation [m]"]) for r in rows] == expected.max_tcp_deviation.tolist()
    assert [r["status"] for r in rows] == [s.value for s in expected.status]
    assert np.all(expected.clean)
    assert expected.tcp_distance.max() > 0.01
    assert expected.max_tcp_deviation.max() < 1e-4  # on the path at the TCP too
    start = robot.tcp_positions(q[:1])[0]
    first = [float(rows[0][f"trigger_tcp_{c} [m]"]) for c in "xyz"]
    np.testing.assert_array_equal(first, start)  # the plan starts where the robot is
    printed = capsys.readouterr().out
    assert "mm at the TCP" in printed


def test_panda_stop_map_from_a_csv_with_locked_fingers(tmp_path, capsys):
    joints = tuple(f"panda_joint{i}" for i in range(1, 8))
    times, q = moveit_plan(
        [0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8], [0.5, 0.4, -0.3, 0.6, 0.5, -0.4, 0.7], step=CYCLE
    )
    program = tmp_path / "panda.csv"
    lines = [",".join(["time [s]", *joints])]
    lines += [",".join(repr(float(v)) for v in [t, *row]) for t, row in zip(times, q)]
    program.write_text("\n".join(lines[:-1]) + "\n")  # the last, shorter step left out
    limits = limits_file(tmp_path, joints, [10.0] * 7, [100.0] * 7)
    out = tmp_path / "panda.csv.map"
    urdf = urdf_path("panda")
    lock = "panda_finger_joint1=0.02,panda_finger_joint2=0.02"
    code = main(
        ["map", str(program), "--urdf", str(urdf), "--tip", "panda_hand_tcp", "--lock", lock]
        + ["--limits", str(limits), "--out", str(out), "--every", "10", "--workers", "1"]
        + ["--no-progress"]
    )
    assert code == 0, capsys.readouterr().err
    robot = from_urdf(
        urdf,
        "panda_hand_tcp",
        locked_joints={"panda_finger_joint1": 0.02, "panda_finger_joint2": 0.02},
    )
    expected = pathstop.stop_map(
        q[:-1],
        pathstop.Limits.for_robot(robot, limits),
        triggers=range(1, q.shape[0] - 1, 10),
        kinematics=robot,
        workers=1,
    )
    rows = read_rows(out)
    assert [float(r["tcp_distance [m]"]) for r in rows] == expected.tcp_distance.tolist()
    assert [float(r["stop_tcp_z [m]"]) for r in rows] == expected.stop_tcp[:, 2].tolist()
    # columns in another order, and one more, are taken by the header's joint names
    order = [6, 2, 0, 5, 1, 3, 4]
    shuffled = tmp_path / "shuffled.csv"
    header = ",".join(["time [s]", "panda_finger_joint1", *(joints[i] for i in order)])
    lines = [header] + [
        ",".join(repr(float(v)) for v in [t, 0.02, *row[order]]) for t, row in zip(times, q)
    ]
    shuffled.write_text("\n".join(lines[:-1]) + "\n")
    again = tmp_path / "shuffled.map"
    code = main(
        ["map", str(shuffled), "--urdf", str(urdf), "--tip", "panda_hand_tcp", "--lock", lock]
        + ["--limits", str(limits), "--out", str(again), "--every", "10", "--workers", "1"]
        + ["--no-progress"]
    )
    assert code == 0, capsys.readouterr().err
    assert again.read_text() == out.read_text()


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--tip", "tool0"], "--limits is required"),
        ([], "--urdf needs --tip LINK"),
        (["--tip", "tool9", "--limits", "L"], "tip_link 'tool9' is not a link"),
        (["--tip", "tool0", "--lock", "elbow_joint"], "--lock: 'elbow_joint' is not JOINT=VALUE"),
        (["--tip", "tool0", "--robot", "kr16"], "either --robot or --urdf"),
    ],
)
def test_urdf_option_errors_are_named(tmp_path, capsys, extra, message):
    program = tmp_path / "p.npy"
    np.save(program, np.zeros((10, 6)))
    code = main(["map", str(program), "--urdf", str(urdf_path("ur5")), "--out", "m.csv"] + extra)
    assert code == 2
    assert message in capsys.readouterr().err


def test_a_bag_without_topic_lists_its_topics(tmp_path, capsys):
    times, q = moveit_plan(np.zeros(6), np.ones(6))
    bag = write_bag(tmp_path / "bag", {"/plan": [(0.0, joint_trajectory(UR5_JOINTS, times, q))]})
    assert main(["map", str(bag), "--out", str(tmp_path / "m.csv")]) == 2
    err = capsys.readouterr().err
    assert (
        "is a ROS 2 bag: give --topic, one of: /plan (trajectory_msgs/msg/JointTrajectory)" in err
    )
    assert main(["map", str(bag), "--topic", "/nope", "--out", "m.csv", "--limits", "x"]) == 2
    assert "has no topic '/nope'" in capsys.readouterr().err
