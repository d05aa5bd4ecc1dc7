"""Figures of the paper's experiments (Figs. 5-8 analogues) as PNG files, with matplotlib.

matplotlib is an optional extra (``pip install pathstop[plot]``), imported only inside the
functions here; without it they raise :class:`~pathstop.MissingExtraError`. The figures use
matplotlib's object interface with the Agg canvas, so they never touch a global backend.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from pathstop._validation import FloatArray
from pathstop.checks import backward_differences
from pathstop.errors import MissingExtraError
from pathstop.kinematics import Kinematics, tcp_deviation
from pathstop.scenarios import Scenario
from pathstop.simulate import StopResult
from pathstop.status import ConstraintKind

if TYPE_CHECKING:
    from pathstop.speed_demo import SeparationRun

__all__ = [
    "METHOD_STYLES",
    "plot_tcp_stop",
    "plot_normalised_limits",
    "most_restricted_axes",
    "jerk_limited_continuation",
    "plot_speed_override",
]

METHOD_STYLES: dict[str, dict[str, Any]] = {
    "dpi": {"color": "tab:red", "linestyle": "-", "label": "DPI"},
    "ali-paper": {"color": "tab:orange", "linestyle": "-", "label": "ALI (as printed)"},
    "ali": {"color": "tab:blue", "linestyle": "--", "label": "ALI (pathstop)"},
    "time-scaling": {"color": "tab:green", "linestyle": "-", "label": "time scaling"},
    "ruckig-sync": {"color": "tab:purple", "linestyle": ":", "label": "Ruckig (sync)"},
}
"""Colour, line style and legend label per method."""

_DEVIATION_FLOOR_MM = 1e-7
_RATIO_AXIS_LIMIT = 1.6


def _figure(width: float, height: float) -> Any:
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError as error:
        raise MissingExtraError("matplotlib", "plot", "Plotting the experiments") from error
    figure = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(figure)
    return figure


def _style(method: str) -> dict[str, Any]:
    return dict(METHOD_STYLES.get(method, {"color": "tab:gray", "linestyle": ":", "label": method}))


def _save(figure: Any, path: Path | str) -> Path:
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(target, dpi=120)
    return target


def plot_tcp_stop(
    scenario: Scenario,
    results: Mapping[str, StopResult],
    path: Path | str,
    title: str,
    kinematics: Kinematics | None = None,
) -> Path:
    """TCP path in the vertical plane, desired and per method, with a detail of the stop.

    Three panels: (a) survey of the TCP path (``y``, ``z``) with the trigger (*stop*) and each
    method's standstill (*end*); (b) detail around the standstill points; (c) distance of the
    commanded TCP to the desired TCP path (the polyline through the desired TCP samples) over
    the stop, on a log scale.

    Parameters
    ----------
    scenario
        The experiment (desired samples and trigger).
    results
        Stop per method name, all triggered at the same step.
    path
        PNG file to write.
    title
        Figure title.
    kinematics
        Robot for the TCP positions; default ``scenario.robot``.

    Returns
    -------
    pathlib.Path
        The file written.
    """
    from pathstop.kinematics import tcp_deviation

    robot = scenario.robot if kinematics is None else kinematics
    desired = 1e3 * robot.tcp_positions(scenario.q)
    figure = _figure(15.0, 5.0)
    survey, detail, deviation_axes = figure.subplots(1, 3, width_ratios=[1.2, 1.0, 1.2])
    trigger_point = desired[scenario.trigger]
    ends: list[tuple[str, FloatArray, float]] = []
    for axes in (survey, detail):
        axes.plot(desired[:, 1], desired[:, 2], color="black", lw=1.0, label="desired")
    for method, result in results.items():
        style = _style(method)
        tcp = 1e3 * robot.tcp_positions(result.q)
        braking = tcp[result.trigger :]
        for axes in (survey, detail):
            axes.plot(
                braking[:, 1],
                braking[:, 2],
                color=style["color"],
                ls=style["linestyle"],
                lw=1.6,
                label=style["label"],
            )
            axes.plot(braking[-1, 1], braking[-1, 2], "o", color=style["color"], ms=6, mfc="none")
        distance = 1e3 * tcp_deviation(robot, result.q[result.trigger :], scenario.q)
        ends.append((style["label"], braking[-1], float(distance[-1])))
        steps = np.arange(distance.size)
        deviation_axes.semilogy(
            steps,
            np.maximum(distance, _DEVIATION_FLOOR_MM),
            color=style["color"],
            ls=style["linestyle"],
            lw=1.6,
            label=f"{style['label']}: max {distance.max():.3g} mm, final {distance[-1]:.3g} mm",
        )
    for axes in (survey, detail):
        axes.plot(trigger_point[1], trigger_point[2], "kx", ms=8)
        axes.set_xlabel("y [mm]")
        axes.set_ylabel("z [mm]")
        axes.grid(True, alpha=0.3)
    survey.annotate("stop", trigger_point[1:], textcoords="offset points", xytext=(8, 8))
    labelled: list[FloatArray] = []
    for label, end, _ in ends:
        if any(np.allclose(end, other, atol=1e-3) for other in labelled):
            continue
        labelled.append(end)
        survey.annotate(
            f"end: {label}",
            tuple(end[1:]),
            textcoords="offset points",
            xytext=(6, -12),
            fontsize=7,
        )
    if ends:
        label, worst_end, worst = max(ends, key=lambda item: item[2])
        half = max(3.0 * worst, 1.0)
        detail.set_xlim(worst_end[1] - half, worst_end[1] + half)
        detail.set_ylim(worst_end[2] - half, worst_end[2] + half)
        detail.set_aspect("equal", adjustable="box")
        detail.set_title(f"(b) detail: {label} stops {worst:.3g} mm off the path")
    survey.set_title("(a) survey (x marks the trigger, o the standstill)")
    survey.legend(loc="best", fontsize=8)
    span = desired.max(axis=0) - desired.min(axis=0)
    if span[2] > 0.2 * span[1]:
        survey.set_aspect("equal", adjustable="datalim")
    deviation_axes.set_xlabel(f"steps since the trigger (sample {scenario.trigger}) [-]")
    deviation_axes.set_ylabel(f"TCP path deviation [mm] (log, floor {_DEVIATION_FLOOR_MM:g})")
    deviation_axes.set_title("(c) TCP distance to the desired TCP path")
    deviation_axes.grid(True, which="both", alpha=0.3)
    deviation_axes.legend(loc="best", fontsize=8)
    figure.suptitle(title)
    return _save(figure, path)


def most_restricted_axes(results: Sequence[StopResult], count: int = 2) -> list[int]:
    """The axes most often the active (binding) constraint during the stops.

    Ties, and axes never active, are ordered by their largest ``|a|/abar`` or ``|j|/jbar``
    during the stops.

    Parameters
    ----------
    results
        Stops of one scenario.
    count
        Number of axes returned.

    Returns
    -------
    list of int
        Axis indices (0-based), most restricted first.
    """
    active: Counter[int] = Counter()
    worst: dict[int, float] = {}
    for result in results:
        for step in result.steps:
            if step.active is not None:
                active[step.active.axis] += 1
        report = result.check().limits
        for axis in range(result.q.shape[1]):
            ratio = max(float(report.acc_ratio[axis]), float(report.jerk_ratio[axis]))
            worst[axis] = max(worst.get(axis, 0.0), ratio)
    axes = sorted(worst, key=lambda axis: (-active[axis], -worst[axis]))
    return axes[:count]


def jerk_limited_continuation(result: StopResult) -> tuple[int, FloatArray] | None:
    """What the velocity would do if the jerk limit were kept after the velocity reached zero.

    Without the final stop of Section II-B, the velocity reaches zero while the acceleration
    does not. A stopper that halts there exceeds the jerk limit in that step; one that keeps the
    jerk limit must let the acceleration decay by at most ``jbar`` per step, and the velocity
    changes sign: the paper's rebound (Fig. 8). This continues each axis from the step before
    the one where the velocity reached zero, with the largest jerk that brings its acceleration
    towards zero, until every acceleration is zero.

    Parameters
    ----------
    result
        A stop.

    Returns
    -------
    (int, numpy.ndarray) or None
        Index of the first continued step and velocities [rad/step] from there on, shape
        ``(m, n_axes)``; ``None`` if the stop kept the jerk limit when it reached zero
        velocity.
    """
    v, a, j = backward_differences(result.q)
    zero_step = result.stop_index - 1
    if zero_step <= result.trigger + 1:
        return None
    jbar = result.limits.jbar
    if not np.any(np.abs(j[zero_step]) > jbar * (1.0 + 1e-6)):
        return None
    velocity = v[zero_step - 1].copy()
    acceleration = a[zero_step - 1].copy()
    rows = []
    for _ in range(100_000):
        change = np.minimum(np.abs(acceleration), jbar) * np.sign(acceleration)
        acceleration = acceleration - change
        velocity = velocity + acceleration
        rows.append(velocity.copy())
        if not np.any(acceleration):
            break
    return zero_step, np.array(rows)


def plot_normalised_limits(
    scenario: Scenario,
    results: Mapping[str, StopResult],
    path: Path | str,
    title: str,
    show_velocity: bool = False,
    axes_shown: Sequence[int] | None = None,
) -> Path:
    """Normalised acceleration and jerk of the most restricted axes during the stops.

    One column per method; rows ``a/abar`` and ``j/jbar`` (and, with ``show_velocity``, the
    joint velocity). Filled markers show the steps where that axis's acceleration or jerk was
    the active constraint. The ratio axes are clipped at +-1.6; larger peaks are written into
    the panel.

    Parameters
    ----------
    scenario
        The experiment.
    results
        Stop per method name.
    path
        PNG file to write.
    title
        Figure title.
    show_velocity
        Add a velocity row, with the jerk-limited continuation of
        :func:`jerk_limited_continuation` dashed where a stop halts against its jerk limit.
    axes_shown
        Axes to draw (0-based); default the two of :func:`most_restricted_axes`.

    Returns
    -------
    pathlib.Path
        The file written.
    """
    methods = list(results)
    shown = sorted(
        axes_shown if axes_shown is not None else most_restricted_axes(list(results.values()))
    )
    rows = 3 if show_velocity else 2
    figure = _figure(4.6 * max(len(methods), 1), 2.8 * rows + 0.6)
    grid = np.array(figure.subplots(rows, max(len(methods), 1), sharex="col", squeeze=False))
    colours = ["tab:green", "tab:purple", "tab:brown", "tab:cyan", "tab:olive", "tab:pink"]
    cycle_time = scenario.cycle_time
    for column, method in enumerate(methods):
        result = results[method]
        _, a, j = backward_differences(result.q)
        v = np.diff(result.q, axis=0, prepend=result.q[:1]) / cycle_time
        start = max(result.trigger - 5, 0)
        stop = result.q.shape[0]
        steps = np.arange(start, stop) - result.trigger
        active = {
            (step.k, step.active.axis, step.active.kind)
            for step in result.steps
            if step.active is not None
        }
        for row, (name, values, bound, kind) in enumerate(
            (
                ("a / abar", a, result.limits.abar, ConstraintKind.ACCELERATION),
                ("j / jbar", j, result.limits.jbar, ConstraintKind.JERK),
            )
        ):
            axes = grid[row, column]
            notes = []
            for index, axis in enumerate(shown):
                ratio = values[start:stop, axis] / bound[axis]
                colour = colours[index % len(colours)]
                axes.plot(
                    steps,
                    np.clip(ratio, -_RATIO_AXIS_LIMIT, _RATIO_AXIS_LIMIT),
                    color=colour,
                    lw=1.3,
                    drawstyle="steps-post",
                    label=f"A{axis + 1}",
                )
                marked = [k - start for k in range(start, stop) if (k, axis, kind) in active]
                if marked:
                    axes.plot(
                        steps[marked],
                        np.clip(ratio[marked], -_RATIO_AXIS_LIMIT, _RATIO_AXIS_LIMIT),
                        "o",
                        color=colour,
                        ms=3,
                    )
                peak = float(np.abs(ratio).max())
                if peak > _RATIO_AXIS_LIMIT:
                    notes.append(f"A{axis + 1} peak |{name}| = {peak:.3g}")
            axes.axhline(1.0, color="black", lw=0.8, ls=":")
            axes.axhline(-1.0, color="black", lw=0.8, ls=":")
            axes.set_ylim(-_RATIO_AXIS_LIMIT * 1.05, _RATIO_AXIS_LIMIT * 1.05)
            axes.set_ylabel(f"{name} [-]")
            axes.grid(True, alpha=0.3)
            if notes:
                axes.text(
                    0.02,
                    0.04,
                    "off scale: " + "; ".join(notes),
                    transform=axes.transAxes,
                    fontsize=7,
                    color="darkred",
                    va="bottom",
                    bbox={"facecolor": "white", "edgecolor": "darkred", "alpha": 0.9},
                )
            if row == 0:
                axes.set_title(
                    f"{_style(method)['label']}: {result.status.value}, {result.stop_steps} steps"
                )
                axes.legend(loc="upper right", fontsize=8)
        if show_velocity:
            axes = grid[2, column]
            continuation = jerk_limited_continuation(result)
            for index, axis in enumerate(shown):
                colour = colours[index % len(colours)]
                axes.plot(steps, v[start:stop, axis], color=colour, lw=1.3, label=f"A{axis + 1}")
                if continuation is not None:
                    first, velocities = continuation
                    extra = np.arange(first, first + velocities.shape[0]) - result.trigger
                    axes.plot(
                        np.concatenate([[extra[0] - 1], extra]),
                        np.concatenate([[v[first - 1, axis]], velocities[:, axis] / cycle_time]),
                        color=colour,
                        lw=1.5,
                        ls="--",
                        label=f"A{axis + 1}, jerk-limited continuation (illustration)",
                    )
            axes.axhline(0.0, color="black", lw=0.8)
            axes.set_ylabel("joint velocity [rad/s]")
            axes.grid(True, alpha=0.3)
            axes.legend(loc="upper right", fontsize=7)
        grid[rows - 1, column].set_xlabel(f"steps since the trigger (sample {result.trigger}) [-]")
    figure.suptitle(title)
    return _save(figure, path)


def plot_speed_override(run: SeparationRun, path: Path | str) -> Path:
    """Speed along the path, the largest limit use and the TCP deviation of each method.

    Parameters
    ----------
    run
        :func:`pathstop.speed_demo.run_separation`'s commands.
    path
        PNG file to write.
    """
    scenario = run.scenario
    dt = scenario.cycle_time
    figure = _figure(9.0, 8.0)
    axes = figure.subplots(3, 1, sharex=True)
    start = run.events[0][0]
    for method, q in run.q.items():
        time = np.arange(q.shape[0]) * dt
        style = _style(method)
        axes[0].plot(time, run.speed[method], **style)
        v = np.diff(q, axis=0, prepend=q[:1])
        a = np.diff(v, axis=0, prepend=v[:1])
        j = np.diff(a, axis=0, prepend=a[:1])
        use = np.maximum(
            np.max(np.abs(a) / scenario.limits.abar, axis=1),
            np.max(np.abs(j) / scenario.limits.jbar, axis=1),
        )
        axes[1].plot(time[start:], use[start:], **style)
        tcp = tcp_deviation(scenario.robot, q[start:], scenario.q) * 1e3
        axes[2].plot(time[start:], tcp, **style)
    for k, fraction in run.events:
        for ax in axes:
            ax.axvline(k * dt, color="0.7", lw=0.8, ls=":")
        axes[0].annotate(f"{fraction:.0%}", (k * dt, 1.02), fontsize=8)
    axes[0].set_ylabel("speed along the path [-]")
    axes[1].set_ylabel("largest |a|/abar, |j|/jbar [-]")
    axes[1].set_yscale("log")
    axes[1].axhline(1.0, color="k", lw=0.8)
    axes[2].set_ylabel("TCP off the path [mm]")
    axes[2].set_xlabel("time [s]")
    axes[0].legend(loc="lower left", fontsize=8)
    axes[0].set_title(
        "Speed and separation on the KR 16-2: 30 %, stop, resume (blended LIN, 1 m/s, 250 Hz)\n"
        "Ruckig: the stop only (it leaves the path and has none to resume on)"
    )
    return _save(figure, path)
