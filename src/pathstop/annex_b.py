"""An ISO 10218-1 Annex-B-style summary of stop maps: worst stopping time and distance per axis.

ISO 10218-1 (Annex B) asks for the stopping time and distance of the three axes with the
largest displacement (usually axes 1-3) at 33 %, 66 % and 100 % of speed. This module reduces
one :class:`~pathstop.StopMap` per speed override to that table: for each override and axis the
worst (largest) stopping time of that axis and the worst path length it travels, over every
stop of the map, and where in the program they occur.

The numbers are those of the simulated commanded positions; they say nothing about the real
robot's brakes, servo lag or a category-0 stop. pathstop is not a safety-rated component.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from pathstop.errors import InvalidInputError
from pathstop.stop_map import StopMap

__all__ = ["AnnexBRow", "OverrideWorstCase", "AnnexBSummary", "annex_b_summary"]


@dataclass(frozen=True)
class AnnexBRow:
    """Worst case of one axis at one speed override.

    Attributes
    ----------
    speed_override
        Fraction of the programmed speed.
    axis
        Axis index (0-based; axis 1 of the standard is index 0).
    max_stop_time
        Largest time [s] until this axis is at standstill, over all stops of the map.
    stop_time_trigger, stop_time_program_time
        Trigger index (in the replayed program) and position along the program at 100 %
        speed [s] of that stop.
    max_distance
        Largest path length [rad] of this axis from trigger to standstill.
    distance_trigger, distance_program_time
        Trigger index and program time [s] of that stop.
    stop_time_clean, distance_clean
        Whether the stop of :attr:`max_stop_time` (:attr:`max_distance`) ended cleanly
        (:attr:`StopMap.clean`). A worst case from a stop that did not is the method failing
        there, not the robot's stopping performance.
    max_clean_stop_time, max_clean_distance
        The same worst cases over the clean stops only [s], [rad]; ``nan`` if there are none.
    """

    speed_override: float
    axis: int
    max_stop_time: float
    stop_time_trigger: int
    stop_time_program_time: float
    max_distance: float
    distance_trigger: int
    distance_program_time: float
    stop_time_clean: bool
    distance_clean: bool
    max_clean_stop_time: float
    max_clean_distance: float


@dataclass(frozen=True)
class OverrideWorstCase:
    """Worst case of the whole robot at one speed override.

    Attributes
    ----------
    speed_override
        Fraction of the programmed speed.
    n_stops
        Stops in the map.
    n_not_clean
        Stops that did not end in a clean standstill (status other than ``stopped``, or a limit
        exceeded); their numbers are included in the worst case but deserve a look.
    max_stop_time
        Largest stopping time [s] of the robot (all axes at standstill).
    stop_time_program_time
        Program time [s] at 100 % speed of that stop.
    max_tcp_distance
        Largest TCP path length [m]; ``nan`` when the map has no kinematics.
    tcp_distance_program_time
        Program time [s] of that stop; ``nan`` without kinematics.
    max_clean_stop_time, max_clean_tcp_distance
        The same over the clean stops only [s], [m]; ``nan`` if there are none (or no
        kinematics).
    """

    speed_override: float
    n_stops: int
    n_not_clean: int
    max_stop_time: float
    stop_time_program_time: float
    max_tcp_distance: float
    tcp_distance_program_time: float
    max_clean_stop_time: float
    max_clean_tcp_distance: float


@dataclass(frozen=True)
class AnnexBSummary:
    """Worst stopping time and distance per axis and speed override (see :func:`annex_b_summary`).

    Attributes
    ----------
    rows
        One row per (override, axis), overrides in the order of the maps.
    overall
        One entry per override: the whole robot's worst stopping time and TCP distance.
    """

    rows: tuple[AnnexBRow, ...]
    overall: tuple[OverrideWorstCase, ...]

    def to_text(self) -> str:
        """The summary as a fixed-width text table (distances in rad and deg)."""
        lines = [
            "Annex-B-style summary: worst case over every stop of the program "
            "(* = that stop was not clean)",
            f"{'override':>8}  {'axis':>4}  {'stop time [s]':>13}  {'at t [s]':>9}  "
            f"{'distance [rad]':>14}  {'[deg]':>9}  {'at t [s]':>9}  "
            f"{'clean only: [s]':>15}  {'[deg]':>7}",
        ]
        for row in self.rows:
            time_mark = " " if row.stop_time_clean else "*"
            distance_mark = " " if row.distance_clean else "*"
            lines.append(
                f"{row.speed_override * 100:>7.0f}%  {'A' + str(row.axis + 1):>4}  "
                f"{row.max_stop_time:>12.3f}{time_mark}  {row.stop_time_program_time:>9.3f}  "
                f"{row.max_distance:>13.4f}{distance_mark}  "
                f"{math.degrees(row.max_distance):>9.2f}  {row.distance_program_time:>9.3f}  "
                f"{row.max_clean_stop_time:>15.3f}  {math.degrees(row.max_clean_distance):>7.2f}"
            )
        lines.append(
            f"{'override':>8}  {'stops':>6}  {'not clean':>9}  {'stop time [s]':>13}  "
            f"{'at t [s]':>9}  {'TCP distance [mm]':>17}  {'at t [s]':>9}  "
            f"{'clean only: [s]':>15}  {'[mm]':>7}"
        )
        for worst in self.overall:
            if math.isfinite(worst.max_tcp_distance):
                tcp = (
                    f"{worst.max_tcp_distance * 1e3:>17.1f}  "
                    f"{worst.tcp_distance_program_time:>9.3f}"
                )
            else:
                tcp = f"{'-':>17}  {'-':>9}"
            clean_tcp = (
                f"{worst.max_clean_tcp_distance * 1e3:>7.1f}"
                if math.isfinite(worst.max_clean_tcp_distance)
                else f"{'-':>7}"
            )
            lines.append(
                f"{worst.speed_override * 100:>7.0f}%  {worst.n_stops:>6}  "
                f"{worst.n_not_clean:>9}  {worst.max_stop_time:>13.3f}  "
                f"{worst.stop_time_program_time:>9.3f}  {tcp}  "
                f"{worst.max_clean_stop_time:>15.3f}  {clean_tcp}"
            )
        lines.append("t: position along the program at 100 % speed. Not a safety-rated result.")
        return "\n".join(lines)

    def to_csv(self) -> str:
        """The per-axis rows as CSV text with a header stating the units."""
        header = (
            "speed_override,axis,max_stop_time [s],stop_time_trigger,"
            "stop_time_program_time [s],max_distance [rad],max_distance [deg],"
            "distance_trigger,distance_program_time [s],stop_time_clean,distance_clean,"
            "max_clean_stop_time [s],max_clean_distance [rad]"
        )
        lines = [header]
        for row in self.rows:
            lines.append(
                ",".join(
                    [
                        repr(row.speed_override),
                        f"A{row.axis + 1}",
                        repr(row.max_stop_time),
                        str(row.stop_time_trigger),
                        repr(row.stop_time_program_time),
                        repr(row.max_distance),
                        repr(math.degrees(row.max_distance)),
                        str(row.distance_trigger),
                        repr(row.distance_program_time),
                        str(row.stop_time_clean).lower(),
                        str(row.distance_clean).lower(),
                        repr(row.max_clean_stop_time),
                        repr(row.max_clean_distance),
                    ]
                )
            )
        return "\n".join(lines) + "\n"


def annex_b_summary(
    maps: StopMap | Sequence[StopMap], axes: Sequence[int] | None = None
) -> AnnexBSummary:
    """Worst stopping time and distance of the chosen axes, per speed override.

    Parameters
    ----------
    maps
        One stop map per speed override (for example 0.33, 0.66 and 1.0), all of the same
        number of axes.
    axes
        0-based axis indices; ``None`` (default) means axes 1-3 of the standard, ``(0, 1, 2)``
        (fewer if the robot has fewer axes).

    Returns
    -------
    AnnexBSummary
        Per override and axis: the largest :attr:`StopMap.axis_stop_time` and
        :attr:`StopMap.joint_distance` over every stop, with the first trigger where each
        occurs.
    """
    map_list = [maps] if isinstance(maps, StopMap) else list(maps)
    if not map_list or not all(isinstance(m, StopMap) for m in map_list):
        raise InvalidInputError("maps must be a StopMap or a non-empty sequence of StopMaps")
    n_axes = map_list[0].n_axes
    if any(m.n_axes != n_axes for m in map_list):
        raise InvalidInputError(
            "every map must have the same number of axes, got "
            + ", ".join(str(m.n_axes) for m in map_list)
        )
    axis_list = list(range(min(3, n_axes))) if axes is None else list(axes)
    if not axis_list:
        raise InvalidInputError("axes must not be empty")
    for axis in axis_list:
        if isinstance(axis, bool) or not isinstance(axis, (int, np.integer)):
            raise InvalidInputError(f"axes must be integers, got {axis!r}")
        if not 0 <= axis < n_axes:
            raise InvalidInputError(f"axis {axis} is outside [0, {n_axes - 1}]")
    rows: list[AnnexBRow] = []
    overall: list[OverrideWorstCase] = []
    for stop_map in map_list:
        program_time = stop_map.program_time
        clean = stop_map.clean
        for axis in axis_list:
            time_at = int(np.argmax(stop_map.axis_stop_time[:, axis]))
            distance_at = int(np.argmax(stop_map.joint_distance[:, axis]))
            any_clean = bool(np.any(clean))
            rows.append(
                AnnexBRow(
                    speed_override=stop_map.speed_override,
                    axis=int(axis),
                    max_stop_time=float(stop_map.axis_stop_time[time_at, axis]),
                    stop_time_trigger=int(stop_map.triggers[time_at]),
                    stop_time_program_time=float(program_time[time_at]),
                    max_distance=float(stop_map.joint_distance[distance_at, axis]),
                    distance_trigger=int(stop_map.triggers[distance_at]),
                    distance_program_time=float(program_time[distance_at]),
                    stop_time_clean=bool(clean[time_at]),
                    distance_clean=bool(clean[distance_at]),
                    max_clean_stop_time=(
                        float(stop_map.axis_stop_time[clean, axis].max()) if any_clean else math.nan
                    ),
                    max_clean_distance=(
                        float(stop_map.joint_distance[clean, axis].max()) if any_clean else math.nan
                    ),
                )
            )
        time_at = int(np.argmax(stop_map.stop_time))
        any_clean = bool(np.any(clean))
        clean_tcp = math.nan
        if stop_map.tcp_distance is not None:
            tcp_at = int(np.argmax(stop_map.tcp_distance))
            max_tcp, tcp_time = float(stop_map.tcp_distance[tcp_at]), float(program_time[tcp_at])
            if any_clean:
                clean_tcp = float(stop_map.tcp_distance[clean].max())
        else:
            max_tcp, tcp_time = math.nan, math.nan
        overall.append(
            OverrideWorstCase(
                speed_override=stop_map.speed_override,
                n_stops=stop_map.n_triggers,
                n_not_clean=int(np.count_nonzero(~stop_map.clean)),
                max_stop_time=float(stop_map.stop_time[time_at]),
                stop_time_program_time=float(program_time[time_at]),
                max_tcp_distance=max_tcp,
                tcp_distance_program_time=tcp_time,
                max_clean_stop_time=(
                    float(stop_map.stop_time[clean].max()) if any_clean else math.nan
                ),
                max_clean_tcp_distance=clean_tcp,
            )
        )
    return AnnexBSummary(tuple(rows), tuple(overall))
