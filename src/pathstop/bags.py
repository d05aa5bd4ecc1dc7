"""Programs from ROS 2 bags: MoveIt plans, joint-state recordings and position commands.

Reads a bag with `rosbags <https://gitlab.com/ternaris/rosbags>`_ (pure Python, no ROS
installation; the ``rosbags`` extra, ``pip install pathstop[rosbags]``, imported only when
called). One topic becomes one program, one sample per control cycle, by its message type:

``trajectory_msgs/msg/JointTrajectory`` (a MoveIt plan, a trajectory controller's command)
    One message is the program: its points at their ``time_from_start`` are sampled once per
    cycle by :func:`pathstop.resample_in_time` (:func:`pathstop.resample_program` for evenly
    spaced points), from the first point to the last. A topic with several messages needs
    ``message`` to say which.
``sensor_msgs/msg/JointState``
    Every message is one sample (its ``position``), stamped by ``header.stamp`` (by the time
    the bag received it where every header stamp is zero).
``std_msgs/msg/Float64MultiArray`` (a ``forward_command_controller`` command)
    Every message is one sample, its ``data`` in the robot's joint order, stamped by the time
    the bag received it.

Joints are matched by name to ``joint_names`` (a robot's, :attr:`pathstop.robots.UrdfRobot.
joint_names`); names the robot does not have (a gripper's fingers) are left out. Without
``joint_names`` the message's own order is kept. Recorded samples (``JointState``,
``Float64MultiArray``) must be one per control cycle: stamps strictly increasing and every step
within half a cycle of the cycle time (the given one, or else the median step).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from pathstop._validation import FloatArray
from pathstop.errors import InvalidInputError, MissingExtraError
from pathstop.input_files import Program
from pathstop.resample import resample_in_time

__all__ = ["MESSAGE_TYPES", "read_bag_program", "bag_topics"]

JOINT_TRAJECTORY = "trajectory_msgs/msg/JointTrajectory"
JOINT_STATE = "sensor_msgs/msg/JointState"
FLOAT64_MULTI_ARRAY = "std_msgs/msg/Float64MultiArray"
MESSAGE_TYPES = (JOINT_TRAJECTORY, JOINT_STATE, FLOAT64_MULTI_ARRAY)
"""Message types a program can be read from."""

STEP_TOLERANCE = 0.5
"""Largest deviation of a recorded sample's time step from the cycle time, in cycles."""


def _import_rosbags() -> Any:
    try:
        from rosbags import highlevel
    except ImportError as error:
        raise MissingExtraError("rosbags", "rosbags", "reading a ROS 2 bag") from error
    return highlevel


def _bag_directory(path: str | Path) -> Path:
    bag = Path(path)
    if bag.is_file() and (bag.parent / "metadata.yaml").is_file():
        return bag.parent  # a storage file (.db3, .mcap) inside a bag directory
    if not bag.exists():
        raise InvalidInputError(f"bag {str(path)!r} does not exist")
    return bag


class _Bag:
    """An open bag: its topics and the deserialised messages of one topic."""

    def __init__(self, path: str | Path) -> None:
        highlevel = _import_rosbags()
        self.name = str(path)
        try:
            self._reader = highlevel.AnyReader([_bag_directory(path)])
            self._reader.open()
        except (highlevel.AnyReaderError, OSError) as error:
            raise InvalidInputError(
                f"bag {self.name!r} cannot be read as a ROS 2 bag (a folder with metadata.yaml): "
                f"{error}"
            ) from error

    def __enter__(self) -> _Bag:
        return self

    def __exit__(self, *_: object) -> None:
        self._reader.close()

    def topics(self) -> dict[str, str]:
        return {topic: info.msgtype for topic, info in self._reader.topics.items()}

    def messages(self, topic: str) -> tuple[str, list[tuple[int, Any]]]:
        topics = self.topics()
        if topic not in topics:
            listed = ", ".join(f"{name} ({kind})" for name, kind in sorted(topics.items()))
            raise InvalidInputError(
                f"bag {self.name!r} has no topic {topic!r}; topics: {listed or 'none'}"
            )
        kind = topics[topic]
        if kind not in MESSAGE_TYPES:
            raise InvalidInputError(
                f"topic {topic!r} of bag {self.name!r} has type {kind}; a program is read from "
                f"{', '.join(MESSAGE_TYPES)}"
            )
        connections = [c for c in self._reader.connections if c.topic == topic]
        messages = [
            (int(timestamp), self._reader.deserialize(raw, connection.msgtype))
            for connection, timestamp, raw in self._reader.messages(connections=connections)
        ]
        if not messages:
            raise InvalidInputError(f"topic {topic!r} of bag {self.name!r} holds no message")
        return kind, messages


def bag_topics(path: str | Path) -> dict[str, str]:
    """Topics of a ROS 2 bag and their message types, ``{"/topic": "pkg/msg/Type"}``."""
    with _Bag(path) as bag:
        return bag.topics()


def _stamp(seconds: int, nanoseconds: int) -> float:
    """A ROS time [s], correctly rounded from its integer nanoseconds."""
    return (int(seconds) * 1_000_000_000 + int(nanoseconds)) / 1e9


def _select(
    names: Sequence[str], joint_names: Sequence[str] | None, where: str
) -> tuple[list[int], tuple[str, ...]]:
    """Columns of the message to take, in the robot's order, and their names."""
    names = [str(name) for name in names]
    duplicated = sorted({name for name in names if names.count(name) > 1})
    if duplicated:
        raise InvalidInputError(f"{where}: joint {duplicated[0]!r} is named twice")
    if joint_names is None:
        return list(range(len(names))), tuple(names)
    missing = [name for name in joint_names if name not in names]
    if missing:
        raise InvalidInputError(
            f"{where}: the robot's joint {missing[0]!r} is not in the message's joint names "
            f"({', '.join(names) or 'none'})"
        )
    return [names.index(name) for name in joint_names], tuple(joint_names)


def _check_stamps(stamps: FloatArray, where: str, what: str) -> None:
    steps = np.diff(stamps)
    equal = np.flatnonzero(steps == 0.0)
    backward = np.flatnonzero(steps < 0.0)
    for bad, word in ((equal, "equals"), (backward, "is before")):
        if bad.size:
            i = int(bad[0]) + 1
            raise InvalidInputError(
                f"{where}: {what} {i} has the stamp {float(stamps[i])!r} s, which {word} that "
                f"of {what} {i - 1} ({float(stamps[i - 1])!r} s): stamps must be strictly "
                "increasing"
            )


def _trajectory(
    messages: list[tuple[int, Any]],
    where: str,
    joint_names: Sequence[str] | None,
    cycle_time: float | None,
    message: int | None,
) -> Program:
    if message is None and len(messages) > 1:
        raise InvalidInputError(
            f"{where} holds {len(messages)} JointTrajectory messages; choose one with "
            f"message (--message) 0 .. {len(messages) - 1}"
        )
    index = 0 if message is None else message
    if not 0 <= index < len(messages):
        raise InvalidInputError(
            f"{where}: message {index} does not exist; it holds {len(messages)} "
            f"(0 .. {len(messages) - 1})"
        )
    msg = messages[index][1]
    where = f"{where}, message {index}"
    columns, names = _select(msg.joint_names, joint_names, where)
    if len(msg.points) < 2:
        raise InvalidInputError(
            f"{where}: a trajectory needs at least 2 points, got {len(msg.points)}"
        )
    if cycle_time is None:
        raise InvalidInputError(
            f"{where}: a JointTrajectory states no control cycle; give cycle_time "
            "(--cycle-time, or cycle_time in the limits file)"
        )
    rows = []
    for number, point in enumerate(msg.points):
        positions = np.asarray(point.positions, dtype=np.float64)
        if positions.shape != (len(msg.joint_names),):
            raise InvalidInputError(
                f"{where}: points[{number}].positions has {positions.size} values for "
                f"{len(msg.joint_names)} joint names"
            )
        if not np.all(np.isfinite(positions)):
            raise InvalidInputError(f"{where}: points[{number}].positions is not finite")
        rows.append(positions[columns])
    stamps = np.array(
        [_stamp(p.time_from_start.sec, p.time_from_start.nanosec) for p in msg.points]
    )
    _check_stamps(stamps, where, "point")
    q = resample_in_time(stamps, np.array(rows), cycle_time)
    time = stamps[0] + np.arange(q.shape[0]) * cycle_time
    time[-1] = stamps[-1]
    q.setflags(write=False)
    time.setflags(write=False)
    return Program(q, time, float(cycle_time), names)


def _samples(
    kind: str,
    messages: list[tuple[int, Any]],
    where: str,
    joint_names: Sequence[str] | None,
    cycle_time: float | None,
) -> Program:
    received = np.array([timestamp / 1e9 for timestamp, _ in messages])
    if kind == JOINT_STATE:
        stamps = np.array(
            [_stamp(msg.header.stamp.sec, msg.header.stamp.nanosec) for _, msg in messages]
        )
        if not np.any(stamps):
            stamps = received
        first_names = [str(name) for name in messages[0][1].name]
    else:
        stamps = received
        width = len(messages[0][1].data)
        first_names = list(joint_names) if joint_names is not None else []
        if joint_names is not None and width != len(joint_names):
            raise InvalidInputError(
                f"{where}, message 0: data has {width} values but the robot has "
                f"{len(joint_names)} joints ({', '.join(joint_names)})"
            )
        first_names = first_names or [f"A{axis + 1}" for axis in range(width)]
    _check_stamps(stamps, where, "message")
    rows = []
    names: tuple[str, ...] = ()
    for number, (_, msg) in enumerate(messages):
        here = f"{where}, message {number}"
        if kind == JOINT_STATE:
            columns, names = _select(msg.name, joint_names, here)
            if joint_names is None and list(msg.name) != first_names:
                raise InvalidInputError(
                    f"{here}: joint names {list(msg.name)} differ from message 0's "
                    f"{first_names}; give the robot's joint names to match them"
                )
            values = np.asarray(msg.position, dtype=np.float64)
            field = "position"
            count = len(msg.name)
        else:
            values = np.asarray(msg.data, dtype=np.float64)
            columns, names = list(range(len(first_names))), tuple(first_names)
            field = "data"
            count = len(first_names)
        if values.shape != (count,):
            raise InvalidInputError(f"{here}: {field} has {values.size} values, expected {count}")
        if not np.all(np.isfinite(values)):
            raise InvalidInputError(f"{here}: {field} is not finite")
        rows.append(values[columns])
    if len(rows) < 2:
        raise InvalidInputError(f"{where} holds {len(rows)} sample; a program needs at least 2")
    steps = np.diff(stamps)
    period = float(np.median(steps)) if cycle_time is None else float(cycle_time)
    off = np.flatnonzero(np.abs(steps - period) > STEP_TOLERANCE * period)
    if off.size:
        i = int(off[0]) + 1
        raise InvalidInputError(
            f"{where}: message {i} comes {float(steps[i - 1])!r} s after message {i - 1}, not "
            f"one cycle of {period!r} s: recorded samples must be one per control cycle"
        )
    q = np.array(rows)
    q.setflags(write=False)
    time = stamps - stamps[0]
    time.setflags(write=False)
    if not math.isfinite(period) or period <= 0.0:
        raise InvalidInputError(f"{where}: cannot tell the cycle time from the stamps")
    return Program(q, time, period, names)


def read_bag_program(
    path: str | Path,
    topic: str,
    joint_names: Sequence[str] | None = None,
    cycle_time: float | None = None,
    message: int | None = None,
) -> Program:
    """Read a program from one topic of a ROS 2 bag (see the module docstring).

    Parameters
    ----------
    path
        The bag: its directory (with ``metadata.yaml``), or a storage file inside it.
    topic
        The topic, e.g. ``"/joint_trajectory_controller/joint_trajectory"``.
    joint_names
        The robot's joints in axis order; the program's columns follow them. ``None`` keeps
        the message's order.
    cycle_time
        Control cycle [s]. Required for a ``JointTrajectory``; for recorded samples, the cycle
        the stamps are checked against (default their median step).
    message
        Which ``JointTrajectory`` message of the topic (0-based), if it holds several.

    Returns
    -------
    Program
        ``q`` [rad] ``(N, n_axes)``, one row per cycle; ``time`` [s] from the first sample;
        ``cycle_time`` [s]; ``axis_names`` the joint names.

    Raises
    ------
    MissingExtraError
        If rosbags (the ``rosbags`` extra) is not installed.
    InvalidInputError
        Naming the topic, message, field, joint and value: a missing topic, an unsupported
        type, a missing joint, duplicated or unsorted stamps, a dropped sample.
    """
    if cycle_time is not None and not (math.isfinite(cycle_time) and cycle_time > 0.0):
        raise InvalidInputError(f"cycle_time must be a positive number, got {cycle_time!r}")
    if message is not None and (isinstance(message, bool) or not isinstance(message, int)):
        raise InvalidInputError(f"message must be an integer index, got {message!r}")
    with _Bag(path) as bag:
        kind, messages = bag.messages(topic)
    where = f"topic {topic!r} of bag {str(path)!r}"
    if kind == JOINT_TRAJECTORY:
        return _trajectory(messages, where, joint_names, cycle_time, message)
    if message is not None:
        raise InvalidInputError(f"{where}: message selects a JointTrajectory; {kind} has none")
    return _samples(kind, messages, where, joint_names, cycle_time)
