"""The online loop on a Franka Panda: one Stopper.update per 1 kHz cycle, a stop mid-motion.

    python examples/panda_online_loop.py
    python examples/panda_online_loop.py --cycles 1500 --trigger 700

The Panda comes from the URDF of example-robot-data (``pip install pathstop[robots,examples]``)
with its fingers locked; the TCP is ``panda_hand_tcp``. The desired motion is a joint-space
spline streamed one sample per cycle, as a controller would; at cycle ``--trigger`` the stop is
triggered and the Stopper brakes along the path to standstill. Printed: the stop in joint and
TCP terms, judged by the package's own checks.
"""

from __future__ import annotations

import argparse
import importlib.metadata
from pathlib import Path

import numpy as np

import pathstop
from pathstop.robots import from_urdf

CYCLE = 0.001
FINGERS = {"panda_finger_joint1": 0.04, "panda_finger_joint2": 0.04}


def example_robot_data_urdf(relative: str) -> Path:
    """A URDF shipped by the example-robot-data package."""
    dist = importlib.metadata.distribution("example-robot-data")
    return Path(str(dist.locate_file("cmeel.prefix/share/example-robot-data/robots"))) / relative


def desired_stream(n_cycles: int) -> np.ndarray:
    """A 7-axis motion [rad], rest to rest through a via point, one sample per cycle."""
    via = np.array(
        [
            [0.0, -0.4, 0.0, -2.2, 0.0, 1.9, 0.8],
            [0.6, 0.1, -0.3, -1.6, 0.4, 1.5, 1.4],
            [0.2, 0.4, 0.3, -1.2, -0.3, 2.1, 0.2],
        ]
    )
    tau = np.linspace(0.0, 2.0, n_cycles)
    segment = np.minimum(tau.astype(int), 1)
    u = tau - segment
    blend = u**3 * (10 - 15 * u + 6 * u**2)
    return via[segment] + blend[:, None] * (via[segment + 1] - via[segment])


def main(argv: list[str] | None = None) -> pathstop.StopResult:
    """Run the loop with command-line arguments ``argv``; returns the stop, checked offline."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cycles", type=int, default=3000, help="length of the motion")
    parser.add_argument("--trigger", type=int, default=None, help="default: a third of it")
    parser.add_argument("--urdf", default=None, help="default: example-robot-data's Panda")
    args = parser.parse_args(argv)

    urdf = args.urdf or example_robot_data_urdf("panda_description/urdf/panda.urdf")
    panda = from_urdf(urdf, "panda_hand_tcp", locked_joints=FINGERS)
    # A URDF has no acceleration or jerk limits: take them from the robot's data sheet.
    limits = pathstop.Limits(
        max_acceleration=[15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0],
        max_jerk=[7500.0, 3750.0, 5000.0, 6250.0, 7500.0, 10000.0, 10000.0],
        cycle_time=CYCLE,
    )
    q_desired = desired_stream(args.cycles)
    trigger = args.cycles // 3 if args.trigger is None else args.trigger
    stopper = pathstop.Stopper(limits, method="ali")
    commands = []
    for k, q_d in enumerate(q_desired):  # the control loop: one call per cycle
        if k == trigger:
            stopper.trigger()
        commands.append(stopper.update(q_d))
        if stopper.last_step.status is pathstop.StepStatus.STOPPED:
            break
    q = np.array(commands)
    # The same stop offline, bit for bit, and the package's own checks of it.
    result = pathstop.simulate_stop(q_desired, trigger, limits, method="ali")
    assert np.array_equal(result.q[: q.shape[0]], q), "online and offline differ"
    report = result.check()
    tcp = panda.tcp_positions(result.q[trigger - 1 :])
    tcp_deviation = pathstop.tcp_deviation(panda, result.q[trigger:], q_desired)
    speed = np.linalg.norm(tcp[1] - tcp[0]) / CYCLE
    print(f"Panda ({panda.n_axes} axes, TCP {panda.tip_link}), {1 / CYCLE:.0f} Hz")
    print(f"stop triggered at cycle {trigger}, TCP speed {speed:.3f} m/s: {result.status.value}")
    print(
        f"stopped in {result.stop_steps} cycles ({result.stop_time:.3f} s), TCP travel "
        f"{1e3 * np.linalg.norm(np.diff(tcp, axis=0), axis=1).sum():.1f} mm"
    )
    print(
        f"limits used: {report.limits.max_acc_ratio:.3f} of the acceleration, "
        f"{report.limits.max_jerk_ratio:.3f} of the jerk; within limits: {report.limits.ok}"
    )
    print(
        f"largest deviation from the path: {1e3 * report.max_path_deviation:.3g} mrad, "
        f"{1e3 * tcp_deviation.max():.3g} mm at the TCP; rebound: {report.rebound}"
    )
    return result


if __name__ == "__main__":
    main()
