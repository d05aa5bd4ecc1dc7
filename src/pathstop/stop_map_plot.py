"""Plot of stop maps: stopping time and distance along the program, TCP path by distance.

Needs matplotlib (the ``plot`` extra), imported only when a plot is made.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from pathstop.errors import InvalidInputError, MissingExtraError
from pathstop.stop_map import StopMap

__all__ = ["plot_stop_maps"]


def plot_stop_maps(maps: StopMap | Sequence[StopMap], path: str | Path | None = None) -> Any:
    """Draw stop maps of one program (one map per speed override) and optionally save them.

    Panels: stopping time along the program for every override (stops that did not end
    cleanly marked ``x``); each axis' stopping distance [deg] along the program at the highest
    override; with kinematics, the TCP stopping distance [mm] along the program for every
    override and the TCP path of the program, coloured by the TCP stopping distance at the
    highest override. The horizontal axis is the position along the program at 100 % speed [s],
    so overrides line up.

    Parameters
    ----------
    maps
        One or more stop maps of the same program.
    path
        Where to save the figure (format from the suffix, e.g. ``.png``); ``None`` to only
        return it.

    Returns
    -------
    matplotlib.figure.Figure
    """
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError as error:
        raise MissingExtraError("matplotlib", "plot", "plotting a stop map") from error
    map_list = [maps] if isinstance(maps, StopMap) else list(maps)
    if not map_list:
        raise InvalidInputError("maps must not be empty")
    map_list.sort(key=lambda m: m.speed_override)
    fastest = map_list[-1]
    with_tcp = all(m.tcp_distance is not None and m.trigger_tcp is not None for m in map_list)
    figure = Figure(figsize=(13.0, 8.5 if with_tcp else 4.5), layout="constrained")
    FigureCanvasAgg(figure)
    rows = 2 if with_tcp else 1
    ax_time = figure.add_subplot(rows, 2, 1)
    ax_joint = figure.add_subplot(rows, 2, 2)
    colours = [f"C{i}" for i in range(10)]
    for index, stop_map in enumerate(map_list):
        colour = colours[index % len(colours)]
        label = f"{stop_map.speed_override * 100:.0f} %"
        t = stop_map.program_time
        ax_time.plot(t, stop_map.stop_time, color=colour, lw=1.0, label=label)
        bad = ~stop_map.clean
        if np.any(bad):
            ax_time.plot(t[bad], stop_map.stop_time[bad], "x", color=colour, ms=4, alpha=0.7)
    ax_time.set_xlabel("position along the program at 100 % speed [s]")
    ax_time.set_ylabel("stopping time [s]")
    ax_time.set_title(f"Stopping time ({fastest.method}; x: stop not clean)")
    ax_time.legend(title="override")
    ax_time.grid(alpha=0.3)
    for axis in range(fastest.n_axes):
        ax_joint.plot(
            fastest.program_time,
            np.degrees(fastest.joint_distance[:, axis]),
            lw=1.0,
            label=f"A{axis + 1}",
        )
    ax_joint.set_xlabel("position along the program at 100 % speed [s]")
    ax_joint.set_ylabel("stopping distance (path length) [deg]")
    ax_joint.set_title(f"Axis stopping distance at {fastest.speed_override * 100:.0f} %")
    ax_joint.legend(ncol=2)
    ax_joint.grid(alpha=0.3)
    if with_tcp:
        ax_tcp = figure.add_subplot(rows, 2, 3)
        for index, stop_map in enumerate(map_list):
            assert stop_map.tcp_distance is not None
            ax_tcp.plot(
                stop_map.program_time,
                1e3 * stop_map.tcp_distance,
                color=colours[index % len(colours)],
                lw=1.0,
                label=f"{stop_map.speed_override * 100:.0f} %",
            )
        ax_tcp.set_xlabel("position along the program at 100 % speed [s]")
        ax_tcp.set_ylabel("TCP stopping distance [mm]")
        ax_tcp.set_title("TCP stopping distance (path length)")
        ax_tcp.legend(title="override")
        ax_tcp.grid(alpha=0.3)
        _tcp_path(figure, fastest, rows)
    if path is not None:
        figure.savefig(str(path), dpi=110)
    return figure


def _tcp_path(figure: Any, stop_map: StopMap, rows: int) -> None:
    """3-D TCP path of the program at the triggers, coloured by the TCP stopping distance."""
    assert stop_map.trigger_tcp is not None and stop_map.tcp_distance is not None
    ax = figure.add_subplot(rows, 2, 4, projection="3d")
    xyz = stop_map.trigger_tcp
    distance_mm = 1e3 * stop_map.tcp_distance
    points = ax.scatter(
        xyz[:, 0], xyz[:, 1], xyz[:, 2], c=distance_mm, cmap="viridis", s=4, depthshade=False
    )
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    span = float(np.max(np.ptp(xyz, axis=0)))
    centre = 0.5 * (xyz.max(axis=0) + xyz.min(axis=0))
    half = 0.5 * span if span > 0 and math.isfinite(span) else 0.5
    for setter, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), centre):
        setter(c - half, c + half)
    ax.set_title(
        f"TCP path, coloured by TCP stopping distance at {stop_map.speed_override * 100:.0f} %"
    )
    figure.colorbar(points, ax=ax, shrink=0.7, label="TCP stopping distance [mm]")
