"""``pathstop map``: a stop map of a program file, with an Annex-B-style summary and a plot."""

from __future__ import annotations

import argparse
import importlib
import math
import sys
from collections.abc import Callable, Iterator
from concurrent.futures import Executor
from contextlib import contextmanager
from dataclasses import fields
from importlib import resources
from pathlib import Path
from typing import Any

from pathstop.annex_b import annex_b_summary
from pathstop.bags import JOINT_TRAJECTORY, bag_topics, read_bag_program
from pathstop.errors import InvalidInputError, MissingExtraError, PathstopError
from pathstop.input_files import Program, read_limits, read_program
from pathstop.kinematics import Kinematics
from pathstop.limits import Limits
from pathstop.methods import METHODS, AliOptions
from pathstop.resample import INTERPOLATIONS, override_path_parameter
from pathstop.robots import BUILTIN_ROBOTS, builtin_robot, from_urdf
from pathstop.stop_map import StopMap, stop_map
from pathstop.stop_map_files import write_stop_map_csv

__all__ = ["add_parser", "run_map", "load_robot", "parse_locked", "NOT_SAFETY_RATED"]

NOT_SAFETY_RATED = (
    "pathstop is not a safety-rated component: these are simulated stops of the commanded "
    "positions; stops must still be monitored by a certified safety controller."
)


def _bundled_limits(cycle_time: float | None) -> Limits:
    """The default limits of the bundled KUKA KR 16-2 data file."""
    with resources.as_file(resources.files("pathstop") / "data" / "kuka_kr16_2.json") as path:
        return read_limits(path, cycle_time)


def parse_overrides(text: str) -> list[float]:
    """``"0.33,0.66,1.0"`` (fractions or percent such as ``33%``) to a list of fractions."""
    overrides = []
    for item in text.split(","):
        item = item.strip()
        try:
            value = float(item[:-1]) / 100.0 if item.endswith("%") else float(item)
        except ValueError:
            raise InvalidInputError(f"--override: cannot read {item!r} as a number") from None
        if not (math.isfinite(value) and 0.0 < value <= 1.0):
            raise InvalidInputError(f"--override values must lie in (0, 1], got {item!r}")
        overrides.append(value)
    if not overrides:
        raise InvalidInputError("--override needs at least one value")
    return overrides


def parse_ali_options(text: str | None) -> AliOptions | None:
    """``"final_share=0.8,viable_depth=8"`` to :class:`~pathstop.AliOptions` (``None``: none)."""
    if text is None:
        return None
    names = {field.name: field.type for field in fields(AliOptions)}
    values: dict[str, float | int] = {}
    for item in text.split(","):
        name, sep, value = (part.strip() for part in item.partition("="))
        if not sep or name not in names:
            raise InvalidInputError(
                f"--ali-options: {item.strip()!r} is not NAME=VALUE with NAME one of "
                f"{', '.join(names)}"
            )
        try:
            values[name] = int(value) if names[name] in (int, "int") else float(value)
        except ValueError:
            raise InvalidInputError(
                f"--ali-options: cannot read {value!r} of {name} as a number"
            ) from None
    return AliOptions(**values)  # type: ignore[arg-type]


@contextmanager
def _progress_bar(total: int, enabled: bool) -> Iterator[Callable[[int], None] | None]:
    """A tqdm progress callback on stderr, or ``None`` if disabled or tqdm is missing."""
    if not enabled:
        yield None
        return
    try:
        from tqdm import tqdm
    except ImportError:
        yield None
        return
    bar = tqdm(total=total, unit="stop", desc="stop map", file=sys.stderr, dynamic_ncols=True)
    try:
        yield bar.update
    finally:
        bar.close()


def _summary_path(out: Path, summary: str | None) -> Path:
    if summary is not None:
        return Path(summary)
    return out.with_name(out.stem + "-annex-b.csv")


def parse_locked(text: str | None) -> dict[str, float]:
    """``"panda_finger_joint1=0.04,panda_finger_joint2=0.04"`` to ``{name: value}``."""
    locked: dict[str, float] = {}
    for item in (text or "").split(","):
        if not item.strip():
            continue
        name, sign, value = item.partition("=")
        try:
            number = float(value)
        except ValueError:
            number = math.nan
        if not sign or not name.strip() or not math.isfinite(number):
            raise InvalidInputError(
                f"--lock: {item.strip()!r} is not JOINT=VALUE with a finite value [rad or m]"
            )
        locked[name.strip()] = number
    return locked


def load_robot(args: argparse.Namespace) -> Kinematics | None:
    """The robot of ``--robot NAME`` or ``--urdf FILE --tip LINK``, or ``None``."""
    if args.urdf is not None and args.robot:
        raise InvalidInputError("give either --robot or --urdf, not both")
    if args.urdf is None:
        for option, value in (("--tip", args.tip), ("--base", args.base), ("--lock", args.lock)):
            if value is not None:
                raise InvalidInputError(f"{option} needs --urdf")
        return builtin_robot(args.robot) if args.robot else None
    if args.tip is None:
        raise InvalidInputError("--urdf needs --tip LINK: the link whose origin is the TCP")
    return from_urdf(args.urdf, args.tip, args.base, parse_locked(args.lock))


def _is_bag(path: str) -> bool:
    bag = Path(path)
    return (bag / "metadata.yaml").is_file() or (bag.parent / "metadata.yaml").is_file()


def _read_input(args: argparse.Namespace, robot: Kinematics | None) -> tuple[Program, Limits]:
    """The program (a file or a bag's topic) and its limits, with one cycle time for both."""
    names = getattr(robot, "joint_names", None)

    def load_limits(cycle_time: float | None) -> Limits:
        if args.limits is None:
            if args.robot == "kr16":
                return _bundled_limits(cycle_time)
            raise InvalidInputError(
                "--limits is required (it may be left out only with --robot kr16): a URDF "
                "states no acceleration and jerk limits"
            )
        if robot is not None:
            return Limits.for_robot(robot, args.limits, cycle_time)
        return read_limits(args.limits, cycle_time)

    if args.topic is None and _is_bag(args.program):
        topics = ", ".join(f"{t} ({k})" for t, k in sorted(bag_topics(args.program).items()))
        raise InvalidInputError(f"{args.program} is a ROS 2 bag: give --topic, one of: {topics}")
    if args.topic is None:
        if args.message is not None:
            raise InvalidInputError("--message needs --topic")
        program = read_program(
            args.program, time_column=True if args.time_column else None, degrees=args.degrees
        )
        if names is not None and set(names) <= set(program.axis_names):
            # the header names the robot's joints: take them by name, in the robot's order
            columns = [program.axis_names.index(name) for name in names]
            q = program.q[:, columns]
            q.setflags(write=False)
            program = Program(q, program.time, program.cycle_time, tuple(names))
        cycle_time = program.cycle_time if args.cycle_time is None else args.cycle_time
        return program, load_limits(cycle_time)
    cycle_time = args.cycle_time
    if cycle_time is None and bag_topics(args.program).get(args.topic) == JOINT_TRAJECTORY:
        cycle_time = load_limits(None).cycle_time  # a plan is sampled at the limits' cycle
    program = read_bag_program(args.program, args.topic, names, cycle_time, args.message)
    return program, load_limits(program.cycle_time if cycle_time is None else cycle_time)


def _print_robots() -> None:
    print("built-in robots (--robot NAME):")
    for name, description in BUILTIN_ROBOTS.items():
        print(f"  {name:<8} {description}")
    print("any other robot: --urdf FILE --tip LINK [--base LINK] [--lock JOINT=VALUE,...]")


def run_map(args: argparse.Namespace) -> list[StopMap]:
    """Run ``pathstop map`` on parsed arguments; returns the maps (one per override)."""
    if args.robot == "":
        _print_robots()
        return []
    if args.program is None or args.out is None:
        raise InvalidInputError("pathstop map needs PROGRAM and --out FILE")
    kinematics = load_robot(args)
    program, limits = _read_input(args, kinematics)
    if limits.n_axes != program.q.shape[1]:
        raise InvalidInputError(
            f"{args.limits or 'the robot limits'} has limits for {limits.n_axes} axes but "
            f"{args.program} has {program.q.shape[1]} axis columns"
        )
    n_joints = len(getattr(kinematics, "joint_names", ())) or program.q.shape[1]
    if n_joints != program.q.shape[1]:
        raise InvalidInputError(
            f"the robot has {n_joints} joints but {args.program} has {program.q.shape[1]} axis "
            "columns"
        )
    overrides = parse_overrides(args.override)
    if args.every < 1:
        raise InvalidInputError(f"--every must be a positive integer, got {args.every}")
    trigger_lists = [
        list(range(1, override_path_parameter(program.q.shape[0], r).size, args.every))
        for r in overrides
    ]
    options = parse_ali_options(args.ali_options)
    if options is not None and args.method != "ali":
        raise InvalidInputError(f"--ali-options: method {args.method!r} takes no options")
    maps: list[StopMap] = []
    with (
        _progress_bar(sum(map(len, trigger_lists)), not args.no_progress) as progress,
        _scheduler_executor(args.scheduler) as executor,
    ):
        for override, triggers in zip(overrides, trigger_lists):
            maps.append(
                stop_map(
                    program.q,
                    limits,
                    triggers=triggers,
                    method=args.method,
                    kinematics=kinematics,
                    speed_override=override,
                    interpolation=args.interpolation,
                    workers=args.workers,
                    progress=progress,
                    executor=executor,
                    options=options,
                )
            )
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    write_stop_map_csv(maps, out)
    summary = annex_b_summary(maps)
    summary_path = _summary_path(out, args.summary)
    summary_path.write_text(f"# {NOT_SAFETY_RATED}\n" + summary.to_csv(), encoding="utf-8")
    for stop_map_ in maps:
        use = stop_map_.desired_limits
        counts = ", ".join(f"{n} {status}" for status, n in stop_map_.status_counts().items())
        print(
            f"override {stop_map_.speed_override * 100:.0f} %: {stop_map_.n_triggers} stops "
            f"({counts}); program as replayed uses {use.max_acc_ratio:.3f} of the acceleration "
            f"and {use.max_jerk_ratio:.3f} of the jerk limit"
        )
        deviation = f"  largest path deviation {1e3 * stop_map_.max_path_deviation.max():.3g} mrad"
        if stop_map_.max_tcp_deviation is not None and stop_map_.tcp_distance is not None:
            deviation += (
                f", {1e3 * stop_map_.max_tcp_deviation.max():.3g} mm at the TCP; "
                f"longest TCP stopping distance {1e3 * stop_map_.tcp_distance.max():.1f} mm"
            )
        print(deviation)
        if not use.ok:
            print(
                f"  warning: the program as replayed at {stop_map_.speed_override * 100:.0f} % "
                f"exceeds the limits itself at {use.violating_steps.size} steps",
            )
    print()
    print(summary.to_text())
    print()
    print(f"wrote {out} and {summary_path}")
    if args.plot:
        from pathstop.stop_map_plot import plot_stop_maps

        Path(args.plot).parent.mkdir(parents=True, exist_ok=True)
        plot_stop_maps(maps, args.plot)
        print(f"wrote {args.plot}")
    print(NOT_SAFETY_RATED)
    return maps


SCHEDULER_TIMEOUT = 10.0
"""Seconds ``--scheduler`` waits for the Dask scheduler to answer."""


@contextmanager
def _scheduler_executor(address: str | None) -> Iterator[Executor | None]:
    """An executor of the Dask scheduler at ``address`` (extra ``distributed``), or ``None``."""
    if address is None:
        yield None
        return
    try:
        distributed: Any = importlib.import_module("distributed")
    except ImportError as error:
        raise MissingExtraError("distributed", "distributed", "--scheduler") from error
    try:
        client = distributed.Client(address, timeout=SCHEDULER_TIMEOUT)
    except (OSError, TimeoutError) as error:
        raise InvalidInputError(
            f"--scheduler: no Dask scheduler answers at {address!r} ({error})"
        ) from error
    try:
        yield client.get_executor()
    finally:
        client.close()


def _run(args: argparse.Namespace) -> int:
    try:
        run_map(args)
    except PathstopError as error:
        print(f"pathstop map: error: {error}", file=sys.stderr)
        return 2
    except OSError as error:
        print(f"pathstop map: error: {error}", file=sys.stderr)
        return 1
    return 0


def add_parser(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register ``pathstop map``."""
    parser = subparsers.add_parser(
        "map",
        help="stopping time and distance for a stop at every sample of a program",
        description=(
            "Simulate a path-accurate stop triggered at every sample of PROGRAM and write the "
            "stopping time and distance of each (CSV), an Annex-B-style summary and a plot."
        ),
        epilog=NOT_SAFETY_RATED,
    )
    parser.add_argument(
        "program",
        nargs="?",
        help="CSV (one row per cycle, one column per axis [rad], optional header and time "
        "column; a header naming the robot's joints is matched by name), .npy, or a ROS 2 bag "
        "directory (with --topic)",
    )
    parser.add_argument(
        "--limits",
        default=None,
        help="JSON or YAML file with max_acceleration, max_jerk, cycle_time and their units "
        "(optional with --robot: the robot's bundled default limits)",
    )
    parser.add_argument("--out", default=None, help="CSV file for the map (one row per stop)")
    parser.add_argument(
        "--robot",
        nargs="?",
        const="",
        default=None,
        metavar="NAME",
        help=f"a built-in robot for TCP data ({', '.join(BUILTIN_ROBOTS)}); "
        "without NAME: list the built-in robots",
    )
    parser.add_argument("--urdf", default=None, help="URDF file of the robot (TCP data)")
    parser.add_argument("--tip", default=None, help="with --urdf: the TCP link, e.g. tool0")
    parser.add_argument(
        "--base", default=None, help="with --urdf: the base link (default: the URDF's root)"
    )
    parser.add_argument(
        "--lock",
        default=None,
        metavar="JOINT=VALUE,...",
        help="with --urdf: joints held at a value [rad or m], e.g. panda_finger_joint1=0.04",
    )
    parser.add_argument(
        "--topic",
        default=None,
        help="the bag's topic (JointTrajectory, JointState or Float64MultiArray)",
    )
    parser.add_argument(
        "--message",
        type=int,
        default=None,
        help="with --topic: which JointTrajectory message (0-based) of several",
    )
    parser.add_argument("--plot", default=None, help="image file for the plot (e.g. map.png)")
    parser.add_argument(
        "--override",
        default="1.0",
        help="comma-separated speed overrides in (0, 1], e.g. 0.33,0.66,1.0 (default 1.0)",
    )
    parser.add_argument("--method", choices=tuple(METHODS), default="ali")
    parser.add_argument(
        "--ali-options",
        default=None,
        metavar="NAME=VALUE,...",
        help="options of method ali (pathstop.AliOptions), e.g. arrival_credit=0,viable_depth=8",
    )
    parser.add_argument(
        "--interpolation",
        choices=INTERPOLATIONS,
        default="cubic",
        help="re-sampling for overrides below 1 (default cubic)",
    )
    parser.add_argument("--every", type=int, default=1, help="trigger every N-th sample")
    parser.add_argument("--workers", type=int, default=None, help="processes (default: all cores)")
    parser.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="run the stops on the Dask scheduler at ADDRESS, e.g. tcp://10.0.0.5:8786 "
        "(extra distributed)",
    )
    parser.add_argument(
        "--summary", default=None, help="CSV for the summary (default: OUT-annex-b.csv)"
    )
    parser.add_argument(
        "--cycle-time", type=float, default=None, help="cycle time [s] if no file states it"
    )
    parser.add_argument(
        "--time-column", action="store_true", help="the first CSV column is time [s]"
    )
    parser.add_argument(
        "--degrees", action="store_true", help="program values are in degrees (default rad)"
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.set_defaults(func=_run)
