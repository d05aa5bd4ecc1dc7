"""A UR5 stop map from a MoveIt plan in a ROS 2 bag: TCP stopping distance at every cycle.

    python examples/ur5_stop_map_from_bag.py --out ur5-out
    python examples/ur5_stop_map_from_bag.py --bag my_bag --topic /plan --urdf ur5.urdf

Without ``--bag`` it first writes a MoveIt-style plan (a ``trajectory_msgs/JointTrajectory``
with points every 0.1 s and a shorter last step, as MoveIt's time parameterisation gives) into
``OUT/ur5_plan`` with rosbags, the way ``ros2 bag record`` would have stored it. The UR5 comes
from the URDF of example-robot-data (``pip install pathstop[robots,rosbags,examples]``), its
acceleration and jerk limits from ``examples/ur5_limits.json``, which names the joints.
"""

from __future__ import annotations

import argparse
import importlib.metadata
from pathlib import Path

import numpy as np

import pathstop
from pathstop.bags import read_bag_program
from pathstop.robots import from_urdf
from pathstop.stop_map_files import write_stop_map_csv

HERE = Path(__file__).resolve().parent
TOPIC = "/arm_controller/joint_trajectory"


def example_robot_data_urdf(relative: str) -> Path:
    """A URDF shipped by the example-robot-data package."""
    dist = importlib.metadata.distribution("example-robot-data")
    return Path(str(dist.locate_file("cmeel.prefix/share/example-robot-data/robots"))) / relative


def write_plan_bag(path: Path, joint_names: tuple[str, ...]) -> Path:
    """A bag holding one MoveIt-style plan of the UR5 on TOPIC."""
    from rosbags.rosbag2 import Writer
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_HUMBLE)
    types = store.types
    duration, step = 2.35, 0.1
    times = np.append(np.arange(0.0, duration - 1e-9, step), duration)
    tau = times / duration
    shape = tau**3 * (10 - 15 * tau + 6 * tau**2)
    start = np.array([0.0, -1.57, 1.57, -1.57, -1.57, 0.0])
    delta = np.array([1.2, -0.5, 0.7, 0.6, 0.8, 1.5])
    empty = np.zeros(0)
    points = [
        types["trajectory_msgs/msg/JointTrajectoryPoint"](
            positions=start + s * delta,
            velocities=empty,
            accelerations=empty,
            effort=empty,
            time_from_start=types["builtin_interfaces/msg/Duration"](
                sec=int(t), nanosec=int(round((t - int(t)) * 1e9))
            ),
        )
        for t, s in zip(times, shape)
    ]
    header = types["std_msgs/msg/Header"](
        stamp=types["builtin_interfaces/msg/Time"](sec=0, nanosec=0), frame_id=""
    )
    plan = types["trajectory_msgs/msg/JointTrajectory"](
        header=header, joint_names=list(joint_names), points=points
    )
    kind = "trajectory_msgs/msg/JointTrajectory"
    with Writer(path, version=8) as writer:
        connection = writer.add_connection(TOPIC, kind, typestore=store)
        writer.write(connection, 1_000_000_000, store.serialize_cdr(plan, kind))
    return path


def main(argv: list[str] | None = None) -> pathstop.StopMap:
    """Run the example with command-line arguments ``argv``; returns the stop map."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="ur5-out", help="folder for the bag and the map")
    parser.add_argument("--bag", default=None, help="a ROS 2 bag (default: write one)")
    parser.add_argument("--topic", default=TOPIC)
    parser.add_argument("--urdf", default=None, help="default: example-robot-data's UR5")
    parser.add_argument("--limits", default=str(HERE / "ur5_limits.json"))
    parser.add_argument("--every", type=int, default=1, help="trigger every N-th cycle")
    parser.add_argument("--workers", type=int, default=None)
    args = parser.parse_args(argv)

    urdf = args.urdf or example_robot_data_urdf("ur_description/urdf/ur5_robot.urdf")
    robot = from_urdf(urdf, "tool0")
    limits = pathstop.Limits.for_robot(robot, args.limits)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    bag = Path(args.bag) if args.bag else out / "ur5_plan"
    if args.bag is None and not bag.exists():
        write_plan_bag(bag, robot.joint_names)
    program = read_bag_program(bag, args.topic, robot.joint_names, limits.cycle_time)
    triggers = range(1, program.q.shape[0], args.every)
    stop_map = pathstop.stop_map(
        program.q, limits, triggers=triggers, kinematics=robot, workers=args.workers
    )
    write_stop_map_csv(stop_map, out / "ur5_map.csv")
    assert stop_map.tcp_distance is not None and stop_map.max_tcp_deviation is not None
    longest = int(np.argmax(stop_map.tcp_distance))
    print(f"UR5 ({robot.n_axes} axes, TCP {robot.tip_link}), plan of {program.q.shape[0]} cycles")
    print(
        f"{stop_map.n_triggers} stops: {stop_map.status_counts()}, "
        f"{int(stop_map.clean.sum())} clean"
    )
    print(
        f"longest TCP stopping distance {1e3 * stop_map.tcp_distance[longest]:.1f} mm in "
        f"{stop_map.stop_time[longest]:.3f} s, triggered at {stop_map.trigger_time[longest]:.3f} s"
    )
    print(
        f"largest deviation from the path: {1e3 * stop_map.max_path_deviation.max():.3g} mrad, "
        f"{1e3 * stop_map.max_tcp_deviation.max():.3g} mm at the TCP"
    )
    print(f"wrote {out / 'ur5_map.csv'}")
    return stop_map


if __name__ == "__main__":
    main()
