import numpy as np
import pytest

pytest.importorskip("rosbags")

import pathstop  # noqa: E402
from pathstop.bags import bag_topics, read_bag_program  # noqa: E402
from ros_bags import (  # noqa: E402
    TYPES,
    float64_array,
    joint_state,
    joint_trajectory,
    write_bag,
)

ARM = ("shoulder", "elbow", "wrist")


def plan(duration=0.85, step=0.1):
    """A MoveIt-style plan: points every `step` s and a shorter last step, at rest at the ends."""
    times = np.append(np.arange(0.0, duration - 1e-9, step), duration)
    tau = times / duration
    shape = tau**3 * (10 - 15 * tau + 6 * tau**2)
    positions = np.stack([0.5 * shape, -0.3 * shape, 0.2 * shape, 0.01 + 0 * shape], axis=1)
    return times, positions


def test_a_moveit_plan_gives_one_sample_per_cycle_in_the_robots_joint_order(tmp_path):
    times, positions = plan()
    names = ("wrist", "finger", "shoulder", "elbow")  # another order, one joint more
    msg = joint_trajectory(names, times, positions[:, [2, 3, 0, 1]])
    columns = [2, 3, 0]  # shoulder, elbow, wrist in the message
    bag = write_bag(tmp_path / "bag", {"/plan": [(0.5, msg)]})
    program = read_bag_program(bag, "/plan", joint_names=ARM, cycle_time=0.005)
    assert program.axis_names == ARM
    assert program.cycle_time == 0.005
    assert program.q.shape == (171, 3)  # 0.85 s of 5 ms cycles, and the start
    message_q = np.array([p.positions for p in msg.points])
    stamps = [(p.time_from_start.sec * 10**9 + p.time_from_start.nanosec) / 1e9 for p in msg.points]
    expected = pathstop.resample_in_time(stamps, message_q[:, columns], 0.005)
    np.testing.assert_array_equal(program.q, expected)
    np.testing.assert_array_equal(program.q[20], message_q[1, columns])  # 0.1 s is cycle 20
    np.testing.assert_allclose(program.time, np.append(0.005 * np.arange(170), 0.85))


def test_joint_states_and_commands_are_one_sample_per_message(tmp_path):
    t = 0.002 * np.arange(50)
    q = np.stack([np.sin(t), np.cos(t), t], axis=1)
    states = [
        (10.0 + s, joint_state(100.0 + s, ("elbow", "wrist", "shoulder"), r[[1, 2, 0]]))
        for s, r in zip(t, q)
    ]
    commands = [(20.0 + s + 1e-5 * (i % 3), float64_array(r)) for i, (s, r) in enumerate(zip(t, q))]
    bag = write_bag(tmp_path / "bag", {"/joint_states": states, "/commands": commands})
    from_states = read_bag_program(bag, "/joint_states", joint_names=ARM)
    np.testing.assert_array_equal(from_states.q, q)
    assert from_states.cycle_time == pytest.approx(0.002, rel=1e-9)  # header stamps
    from_commands = read_bag_program(bag, "/commands", joint_names=ARM, cycle_time=0.002)
    np.testing.assert_array_equal(from_commands.q, q)
    assert from_commands.axis_names == ARM
    assert read_bag_program(bag, "/commands").axis_names == ("A1", "A2", "A3")


def test_missing_topic_and_wrong_type_are_named(tmp_path):
    text = TYPES["std_msgs/msg/String"](data="hello")
    bag = write_bag(tmp_path / "bag", {"/chatter": [(0.0, text)]})
    with pytest.raises(pathstop.InvalidInputError, match=r"no topic '/plan'; topics: /chatter"):
        read_bag_program(bag, "/plan")
    with pytest.raises(pathstop.InvalidInputError, match="has type std_msgs/msg/String"):
        read_bag_program(bag, "/chatter")
    assert bag_topics(bag) == {"/chatter": "std_msgs/msg/String"}
    with pytest.raises(pathstop.InvalidInputError, match="does not exist"):
        read_bag_program(tmp_path / "other", "/plan")
    (tmp_path / "empty").mkdir()
    (tmp_path / "plan.txt").write_text("not a bag")
    for path in (tmp_path / "empty", tmp_path / "plan.txt"):
        with pytest.raises(pathstop.InvalidInputError, match="cannot be read as a ROS 2 bag"):
            read_bag_program(path, "/plan")


def test_duplicated_and_unsorted_stamps_are_named(tmp_path):
    times, positions = plan()
    duplicated = times.copy()
    duplicated[3] = duplicated[2]
    unsorted = times.copy()
    unsorted[[3, 4]] = unsorted[[4, 3]]
    t = 0.004 * np.arange(6)
    states = [(1.0 + s, joint_state(1.0 + s, ARM, [s, s, s])) for s in t]
    states[4] = (states[4][0], joint_state(1.0 + t[2], ARM, [0, 0, 0]))
    bag = write_bag(
        tmp_path / "bag",
        {
            "/duplicated": [(0.0, joint_trajectory(ARM, duplicated, positions[:, :3]))],
            "/unsorted": [(0.0, joint_trajectory(ARM, unsorted, positions[:, :3]))],
            "/states": states,
        },
    )
    with pytest.raises(
        pathstop.InvalidInputError, match=r"point 3 has the stamp 0.2 s, which equals"
    ):
        read_bag_program(bag, "/duplicated", cycle_time=0.004)
    with pytest.raises(
        pathstop.InvalidInputError, match=r"point 4 has the stamp 0.3 s, which is before"
    ):
        read_bag_program(bag, "/unsorted", cycle_time=0.004)
    with pytest.raises(
        pathstop.InvalidInputError,
        match=r"'/states'.*message 4 has the stamp 1.008 s, which is before",
    ):
        read_bag_program(bag, "/states")


def test_a_dropped_sample_a_missing_joint_and_several_plans_are_named(tmp_path):
    t = np.delete(0.004 * np.arange(10), 6)
    states = [(s, joint_state(1.0 + s, ARM, [s, s, s])) for s in t]
    times, positions = plan()
    first = joint_trajectory(ARM[:2], times, positions[:, :2])
    second = joint_trajectory(ARM, times, positions[:, :3])
    bag = write_bag(tmp_path / "bag", {"/states": states, "/plans": [(0.0, first), (1.0, second)]})
    with pytest.raises(
        pathstop.InvalidInputError, match=r"message 6 comes 0.008.* not one cycle of 0.004"
    ):
        read_bag_program(bag, "/states", cycle_time=0.004)
    with pytest.raises(
        pathstop.InvalidInputError, match=r"holds 2 JointTrajectory messages.*0 \.\. 1"
    ):
        read_bag_program(bag, "/plans", cycle_time=0.004)
    with pytest.raises(
        pathstop.InvalidInputError, match=r"message 0: the robot's joint 'wrist' is not"
    ):
        read_bag_program(bag, "/plans", joint_names=ARM, cycle_time=0.004, message=0)
    program = read_bag_program(bag, "/plans", joint_names=ARM, cycle_time=0.004, message=1)
    assert program.q.shape == (round(0.85 / 0.004) + 2, 3)
    with pytest.raises(pathstop.InvalidInputError, match="states no control cycle"):
        read_bag_program(bag, "/plans", message=1)
