"""Writing stop maps as CSV: one row per stop, units in the header, floats that round-trip."""

from __future__ import annotations

import csv
import io
from collections.abc import Sequence
from pathlib import Path

from pathstop.errors import InvalidInputError
from pathstop.stop_map import StopMap

__all__ = ["stop_map_csv_header", "stop_map_csv", "write_stop_map_csv"]

_PER_AXIS = (
    ("joint_distance", "rad"),
    ("joint_displacement", "rad"),
    ("axis_stop_time", "s"),
    ("trigger_position", "rad"),
    ("stop_position", "rad"),
)
_TCP = (("trigger_tcp", "m"), ("stop_tcp", "m"))


def stop_map_csv_header(n_axes: int, with_tcp: bool) -> list[str]:
    """Column names (with units in brackets) of :func:`stop_map_csv`."""
    header = [
        "speed_override",
        "trigger",
        "trigger_time [s]",
        "program_time [s]",
        "status",
        "stop_steps",
        "stop_time [s]",
        "infeasible_steps",
        "max_acc_ratio",
        "max_jerk_ratio",
        "max_path_deviation [rad]",
    ]
    for name, unit in _PER_AXIS:
        header += [f"{name}_A{axis + 1} [{unit}]" for axis in range(n_axes)]
    if with_tcp:
        header += ["tcp_distance [m]", "max_tcp_deviation [m]"]
        for name, unit in _TCP:
            header += [f"{name}_{c} [{unit}]" for c in "xyz"]
    return header


def stop_map_csv(maps: StopMap | Sequence[StopMap]) -> str:
    """The maps as CSV text, the maps one after the other (one per speed override).

    Floats are written with :func:`repr`, so reading them back gives the same bits. Joint
    values are in [rad] (or [m] for linear axes), times in [s], TCP values in [m].
    """
    map_list = [maps] if isinstance(maps, StopMap) else list(maps)
    if not map_list:
        raise InvalidInputError("maps must not be empty")
    n_axes = map_list[0].n_axes
    with_tcp = map_list[0].tcp_distance is not None
    for stop_map in map_list:
        if stop_map.n_axes != n_axes or (stop_map.tcp_distance is not None) != with_tcp:
            raise InvalidInputError(
                "every map in one CSV must have the same axes and all or none must have TCP data"
            )
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(stop_map_csv_header(n_axes, with_tcp))
    for stop_map in map_list:
        trigger_time = stop_map.trigger_time
        program_time = stop_map.program_time
        for i in range(stop_map.n_triggers):
            row: list[str] = [
                repr(stop_map.speed_override),
                str(int(stop_map.triggers[i])),
                repr(float(trigger_time[i])),
                repr(float(program_time[i])),
                stop_map.status[i].value,
                str(int(stop_map.stop_steps[i])),
                repr(float(stop_map.stop_time[i])),
                str(int(stop_map.infeasible_steps[i])),
                repr(float(stop_map.max_acc_ratio[i])),
                repr(float(stop_map.max_jerk_ratio[i])),
                repr(float(stop_map.max_path_deviation[i])),
            ]
            for name, _ in _PER_AXIS:
                row += [repr(float(x)) for x in getattr(stop_map, name)[i]]
            if with_tcp:
                assert stop_map.tcp_distance is not None
                assert stop_map.max_tcp_deviation is not None
                row.append(repr(float(stop_map.tcp_distance[i])))
                row.append(repr(float(stop_map.max_tcp_deviation[i])))
                for name, _ in _TCP:
                    row += [repr(float(x)) for x in getattr(stop_map, name)[i]]
            writer.writerow(row)
    return buffer.getvalue()


def write_stop_map_csv(maps: StopMap | Sequence[StopMap], path: str | Path) -> None:
    """Write :func:`stop_map_csv` of ``maps`` to ``path``."""
    Path(path).write_text(stop_map_csv(maps), encoding="utf-8")
