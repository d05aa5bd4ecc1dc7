"""ROS 2 bags written in the tests with rosbags: MoveIt-style plans, joint states, commands."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

rosbags = pytest.importorskip("rosbags")

from rosbags.rosbag2 import Writer  # noqa: E402
from rosbags.typesys import Stores, get_typestore  # noqa: E402

TYPESTORE = get_typestore(Stores.ROS2_HUMBLE)
TYPES = TYPESTORE.types


def _time(seconds: float):
    sec = int(np.floor(seconds))
    return TYPES["builtin_interfaces/msg/Time"](sec=sec, nanosec=int(round((seconds - sec) * 1e9)))


def _duration(seconds: float):
    sec = int(np.floor(seconds))
    return TYPES["builtin_interfaces/msg/Duration"](
        sec=sec, nanosec=int(round((seconds - sec) * 1e9))
    )


def _header(seconds: float = 0.0):
    return TYPES["std_msgs/msg/Header"](stamp=_time(seconds), frame_id="")


def joint_trajectory(joint_names, times, positions, velocities=None):
    """A trajectory_msgs/JointTrajectory as MoveIt publishes a plan."""
    point = TYPES["trajectory_msgs/msg/JointTrajectoryPoint"]
    empty = np.zeros(0)
    points = [
        point(
            positions=np.ascontiguousarray(q, dtype=np.float64),
            velocities=empty if velocities is None else np.asarray(velocities[i], np.float64),
            accelerations=empty,
            effort=empty,
            time_from_start=_duration(t),
        )
        for i, (t, q) in enumerate(zip(times, positions))
    ]
    return TYPES["trajectory_msgs/msg/JointTrajectory"](
        header=_header(), joint_names=list(joint_names), points=points
    )


def joint_state(stamp, names, position):
    empty = np.zeros(0)
    return TYPES["sensor_msgs/msg/JointState"](
        header=_header(stamp),
        name=list(names),
        position=np.ascontiguousarray(position, dtype=np.float64),
        velocity=empty,
        effort=empty,
    )


def float64_array(data):
    layout = TYPES["std_msgs/msg/MultiArrayLayout"](dim=[], data_offset=0)
    return TYPES["std_msgs/msg/Float64MultiArray"](
        layout=layout, data=np.ascontiguousarray(data, dtype=np.float64)
    )


def write_bag(path: Path, topics: dict[str, list[tuple[float, object]]]) -> Path:
    """A ROS 2 bag (sqlite3) at `path`: per topic, (receive time [s], message) pairs."""
    with Writer(path, version=8) as writer:
        for topic, messages in topics.items():
            msgtype = messages[0][1].__msgtype__
            connection = writer.add_connection(topic, msgtype, typestore=TYPESTORE)
            for received, msg in messages:
                writer.write(
                    connection,
                    int(round(received * 1e9)),
                    TYPESTORE.serialize_cdr(msg, msgtype),
                )
    return path
