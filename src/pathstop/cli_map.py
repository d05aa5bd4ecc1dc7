"""``pathstop map``: a stop map of a program file, with an Annex-B-style summary and a plot."""

from __future__ import annotations

import argparse
import importlib
import math
import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from importlib import resources
from pathlib import Path

from pathstop.annex_b import annex_b_summary
from pathstop.errors import InvalidInputError, PathstopError
from pathstop.input_files import Program, read_limits, read_program
from pathstop.kinematics import Kinematics
from pathstop.limits import Limits
from pathstop.methods import METHODS
from pathstop.resample import INTERPOLATIONS, override_path_parameter
from pathstop.stop_map import StopMap, stop_map
from pathstop.stop_map_files import write_stop_map_csv

__all__ = ["add_parser", "run_map", "ROBOTS", "NOT_SAFETY_RATED"]

ROBOTS = ("kr16",)
"""Robots ``--robot`` knows (kinematics from :mod:`pathstop.kinematics`)."""

NOT_SAFETY_RATED = (
    "pathstop is not a safety-rated component: these are simulated stops of the commanded "
    "positions; stops must still be monitored by a certified safety controller."
)


def load_robot(name: str) -> Kinematics:
    """The kinematics of a built-in robot, imported only when asked for."""
    if name not in ROBOTS:
        raise InvalidInputError(f"unknown robot {name!r}; available: {', '.join(ROBOTS)}")
    try:
        module = importlib.import_module("pathstop.kinematics")
        robot = module.KR16
    except (ImportError, AttributeError) as error:
        raise InvalidInputError(
            f"--robot {name} needs the KR 16-2 kinematics (pathstop.kinematics.KR16), which this "
            f"installation of pathstop does not provide ({error})"
        ) from error
    kinematics = robot() if isinstance(robot, type) else robot
    if not callable(getattr(kinematics, "tcp_positions", None)):
        raise InvalidInputError("pathstop.kinematics.KR16 has no tcp_positions method")
    result: Kinematics = kinematics
    return result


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


def run_map(args: argparse.Namespace) -> list[StopMap]:
    """Run ``pathstop map`` on parsed arguments; returns the maps (one per override)."""
    program: Program = read_program(
        args.program, time_column=True if args.time_column else None, degrees=args.degrees
    )
    cycle_time = program.cycle_time if args.cycle_time is None else args.cycle_time
    if args.limits is not None:
        limits = read_limits(args.limits, cycle_time)
    elif args.robot == "kr16":
        limits = _bundled_limits(cycle_time)
    else:
        raise InvalidInputError("--limits is required (it may be left out only with --robot)")
    if limits.n_axes != program.q.shape[1]:
        raise InvalidInputError(
            f"{args.limits or 'the robot limits'} has limits for {limits.n_axes} axes but "
            f"{args.program} has {program.q.shape[1]} axis columns"
        )
    kinematics = load_robot(args.robot) if args.robot else None
    overrides = parse_overrides(args.override)
    if args.every < 1:
        raise InvalidInputError(f"--every must be a positive integer, got {args.every}")
    trigger_lists = [
        list(range(1, override_path_parameter(program.q.shape[0], r).size, args.every))
        for r in overrides
    ]
    maps: list[StopMap] = []
    with _progress_bar(sum(map(len, trigger_lists)), not args.no_progress) as progress:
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
        help="CSV (one row per cycle, one column per axis [rad], optional header and time "
        "column) or .npy",
    )
    parser.add_argument(
        "--limits",
        default=None,
        help="JSON or YAML file with max_acceleration, max_jerk, cycle_time and their units "
        "(optional with --robot: the robot's bundled default limits)",
    )
    parser.add_argument("--out", required=True, help="CSV file for the map (one row per stop)")
    parser.add_argument("--robot", choices=ROBOTS, default=None, help="kinematics for TCP data")
    parser.add_argument("--plot", default=None, help="image file for the plot (e.g. map.png)")
    parser.add_argument(
        "--override",
        default="1.0",
        help="comma-separated speed overrides in (0, 1], e.g. 0.33,0.66,1.0 (default 1.0)",
    )
    parser.add_argument("--method", choices=tuple(METHODS), default="ali")
    parser.add_argument(
        "--interpolation",
        choices=INTERPOLATIONS,
        default="cubic",
        help="re-sampling for overrides below 1 (default cubic)",
    )
    parser.add_argument("--every", type=int, default=1, help="trigger every N-th sample")
    parser.add_argument("--workers", type=int, default=None, help="processes (default: all cores)")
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
