"""Stop maps: stopping time and distance for a stop triggered at every instant of a program.

Each row of a map is one offline stop, :func:`pathstop.simulate_stop` itself run for that trigger
(so every row is exactly what ``simulate_stop`` gives), reduced to the numbers a safety or
application engineer needs: stopping time, per-axis travel and, with kinematics, the TCP travel.
Stops are independent, so the map runs them in worker processes, in chunks of triggers.
"""

from __future__ import annotations

import math
import os
import pickle
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, Executor, Future, ProcessPoolExecutor, wait
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pathstop._validation import FloatArray, as_trajectory, check_choice, check_index
from pathstop.checks import (
    RELATIVE_TOLERANCE,
    LimitReport,
    backward_differences,
    check_limits,
)
from pathstop.errors import InvalidInputError
from pathstop.kinematics import Kinematics
from pathstop.limits import Limits
from pathstop.methods import METHODS, AliOptions
from pathstop.resample import INTERPOLATIONS, override_path_parameter, resample_program
from pathstop.simulate import DEFAULT_EXTRA_STEPS, StopResult, StopStatus, simulate_stop
from pathstop.stopper import DEFAULT_MARGIN, Stopper

__all__ = ["path_window", "StopMap", "StopMeasures", "stop_map", "measure_stop"]

IntArray = NDArray[np.intp]
_EPS = float(np.finfo(np.float64).eps)


@dataclass(frozen=True)
class StopMeasures:
    """The stopping numbers of one stop (one row of a :class:`StopMap`).

    Attributes
    ----------
    trigger
        Index of the first braking cycle. The stop is triggered while the robot is at
        ``q_d(trigger - 1)``.
    status
        How the stop ended (:class:`pathstop.StopStatus`).
    stop_steps
        Cycles from the trigger to standstill, ``stop_index - trigger`` (standstill is the first
        cycle with ``q(k) = q(k-1) = q(k-2)``, so the last two counted cycles carry no motion).
    stop_time
        ``stop_steps`` times the cycle time [s].
    axis_stop_time
        Per axis, the same standstill definition applied to that axis alone [s], shape
        ``(n_axes,)``; its maximum is ``stop_time`` for a stop that reached standstill.
    joint_distance
        Path length of each axis [rad] from ``q_c(trigger - 1)`` to standstill, the sum of
        ``|q_i(k) - q_i(k-1)|`` over ``k = trigger .. stop_index``. Shape ``(n_axes,)``.
    joint_displacement
        Net signed displacement of each axis [rad], ``q(stop_index) - q(trigger - 1)``.
        ``|joint_displacement| = joint_distance`` unless the axis reverses during the stop.
    trigger_position, stop_position
        Joint positions [rad] at the trigger (``q_c(trigger - 1)``) and at standstill.
    infeasible_steps
        Braking cycles in which the method found no command within the limits.
    max_acc_ratio, max_jerk_ratio
        Largest ``|a|/abar`` and ``|j|/jbar`` of the commanded positions from the trigger on,
        over all axes (by backward differences; > 1 + 1e-6 is a limit violation).
    max_path_deviation
        Largest distance [rad] of a commanded position ``q_c(trigger .. stop_index)`` to the
        path ahead: the polyline of the desired samples from ``q_d(trigger - 1)`` on, over the
        stretch the stop can reach (:func:`path_window`). 0 for a stop on the path.
    max_tcp_deviation
        The same in TCP space [m]: largest distance of a commanded TCP position to the polyline
        of the TCP positions of the same desired samples; ``nan`` without kinematics.
    tcp_distance
        TCP path length travelled [m]: the sum of the segment lengths of the commanded TCP
        positions from ``trigger - 1`` to standstill; ``nan`` without kinematics.
    trigger_tcp, stop_tcp
        TCP position [m] at the trigger and at standstill, shape ``(3,)``; ``nan`` without
        kinematics.
    """

    trigger: int
    status: StopStatus
    stop_steps: int
    stop_time: float
    axis_stop_time: FloatArray
    joint_distance: FloatArray
    joint_displacement: FloatArray
    trigger_position: FloatArray
    stop_position: FloatArray
    infeasible_steps: int
    max_acc_ratio: float
    max_jerk_ratio: float
    max_path_deviation: float
    max_tcp_deviation: float
    tcp_distance: float
    trigger_tcp: FloatArray
    stop_tcp: FloatArray


def _largest_deviation(points: FloatArray, polyline: FloatArray) -> float:
    """Largest distance of ``points`` to ``polyline``, as ``path_deviation(...).max()``.

    Each point is measured, by the formula of :func:`pathstop.path_deviation`, only against the
    segments that can hold its nearest point: a segment from ``a`` to ``b`` is at least
    ``(|p - a| + |p - b| - |b - a|) / 2`` from ``p``, and ``p`` is at most its distance to the
    nearest vertex from the polyline, so segments whose bound exceeds that cannot be nearest.
    The result equals ``path_deviation(points, polyline).max()`` bit for bit.
    """
    if polyline.shape[0] == 1:
        return float(np.sqrt(np.square(points - polyline[0]).sum(axis=1)).max())
    # vertex distances by one matrix product, about the window's start (small coordinates);
    # ``slack`` covers their rounding, so no segment that can be nearest is left out
    local_points = points - polyline[0]
    local_vertices = polyline - polyline[0]
    point2 = np.einsum("ij,ij->i", local_points, local_points)
    vertex2 = np.einsum("ij,ij->i", local_vertices, local_vertices)
    squared = point2[:, None] - 2.0 * (local_points @ local_vertices.T) + vertex2[None, :]
    vertex = np.sqrt(np.maximum(squared, 0.0))
    scale2 = max(float(point2.max()), float(vertex2.max()))
    slack = 4.0 * math.sqrt(64.0 * _EPS * scale2) + 1e-300
    seg = polyline[1:] - polyline[:-1]
    length2 = np.einsum("ij,ij->i", seg, seg)
    bound = 0.5 * (vertex[:, :-1] + vertex[:, 1:] - np.sqrt(length2))
    nearest_vertex = vertex.min(axis=1)
    rows, cols = np.nonzero(bound <= nearest_vertex[:, None] + slack)
    rel = points[rows] - polyline[cols]
    seg_c, length2_c = seg[cols], length2[cols]
    moving = length2_c > 0.0
    t = np.einsum("ij,ij->i", rel, seg_c) / np.where(moving, length2_c, 1.0)
    t = np.minimum(np.maximum(np.where(moving, t, 0.0), 0.0), 1.0)
    dist = rel - t[:, None] * seg_c
    distance = np.sqrt(np.einsum("ij,ij->i", dist, dist))
    first = np.flatnonzero(np.concatenate(([True], rows[1:] != rows[:-1])))
    return float(np.minimum.reduceat(distance, first).max())


def path_window(
    q_desired: FloatArray, trigger: int, travel: float, look_ahead: int = 16
) -> FloatArray:
    """The desired samples a stop's path deviation is measured against: the path ahead.

    Parameters
    ----------
    q_desired
        The program [rad], shape ``(N, n_axes)``.
    trigger
        The stop's first braking cycle; the path ahead starts at ``q_d(trigger - 1)``.
    travel
        The stop's joint-space travel [rad]: the sum of the step lengths
        ``|q_c(k) - q_c(k-1)|`` from ``trigger`` to standstill.
    look_ahead
        Samples to look at first (the window is searched in slices growing from this size; a
        good guess, such as twice the stop's length, saves time, and any size gives the same
        window).

    Returns
    -------
    numpy.ndarray
        ``q_desired[trigger - 1 : j + 1]``, where ``j`` is the first sample whose arc length
        along the polyline from ``q_d(trigger - 1)`` is at least ``2 * travel``, plus one
        sample (or the last sample). No commanded position lies farther than ``travel`` from
        ``q_d(trigger - 1)``, so a point of the path ahead beyond that arc length is nearer to
        none of them unless the path turns back towards its start.
    """
    start = trigger - 1
    n = q_desired.shape[0]
    length = max(int(look_ahead), 2)
    while True:  # look ahead in growing slices: the cost follows the window, not the program
        stop = min(start + length, n)
        steps = np.sqrt(np.square(np.diff(q_desired[start:stop], axis=0)).sum(axis=1))
        reach = np.flatnonzero(np.cumsum(steps) >= 2.0 * travel)
        if reach.size or stop == n:
            break
        length *= 4
    end = start + int(reach[0]) + 2 if reach.size else n
    window: FloatArray = q_desired[start : min(end + 1, n)]
    return window


def _tcp_of(kinematics: Kinematics, q: FloatArray) -> FloatArray:
    """TCP positions of ``q`` with the shape and finiteness of the result checked."""
    tcp = np.asarray(kinematics.tcp_positions(q), dtype=np.float64)
    if tcp.shape != (q.shape[0], 3):
        raise InvalidInputError(
            f"kinematics.tcp_positions must return shape ({q.shape[0]}, 3) for "
            f"{q.shape[0]} joint positions, got shape {tcp.shape}"
        )
    if not np.all(np.isfinite(tcp)):
        raise InvalidInputError("kinematics.tcp_positions returned a non-finite TCP position")
    return tcp


def measure_stop(
    result: StopResult,
    kinematics: Kinematics | None = None,
    *,
    desired_tcp: FloatArray | None = None,
) -> StopMeasures:
    """Reduce one offline stop to its stopping numbers (one row of a stop map).

    Parameters
    ----------
    result
        A stop from :func:`pathstop.simulate_stop`.
    kinematics
        Optional forward kinematics for the TCP numbers (any :class:`pathstop.Kinematics`).
    desired_tcp
        ``kinematics.tcp_positions(result.q_desired)`` [m], shape ``(N, 3)``, where already
        known (a stop map computes it once for all its stops); default: the TCP positions of
        the desired samples the deviation needs, computed here.

    Returns
    -------
    StopMeasures
        Only the rows ``trigger - 3 .. stop_index`` of ``result.q`` are read, so the cost is
        proportional to the stop's length, not to the trigger index.
    """
    trigger, stop_index = result.trigger, result.stop_index
    cycle_time = result.limits.cycle_time
    segment = result.q[trigger - 1 : stop_index + 1]  # q_c(trigger - 1) .. standstill
    joint_distance = np.abs(np.diff(segment, axis=0)).sum(axis=0)
    # Limit use from the trigger on, as check_limits computes it: backward differences of rows
    # >= trigger need only the three rows before (padding before row 0 repeats it).
    low = max(trigger - 3, 0)
    _, acc, jerk = backward_differences(result.q[low:])
    start = trigger - low
    max_acc_ratio = float((np.abs(acc[start:]) / result.limits.abar).max())
    max_jerk_ratio = float((np.abs(jerk[start:]) / result.limits.jbar).max())
    # Standstill of each axis alone (standstill_index per column): two cycles after its last
    # change q_i(k) != q_i(k-1), and not before the trigger; changes before trigger - 1 cannot
    # move it past the trigger.
    low = max(trigger - 2, 0)
    changed = result.q[low + 1 :] != result.q[low:-1]  # row r is cycle k = low + 1 + r
    moved = changed.any(axis=0)
    last_change = low + changed.shape[0] - np.argmax(changed[::-1], axis=0)
    axis_standstill = np.where(moved, np.maximum(last_change + 2, trigger), trigger)
    axis_standstill = np.where(axis_standstill > stop_index, stop_index, axis_standstill)
    travel = float(np.linalg.norm(np.diff(segment, axis=0), axis=1).sum())
    window = path_window(result.q_desired, trigger, travel, 2 * segment.shape[0])
    max_path_deviation = _largest_deviation(segment[1:], window)
    if kinematics is not None:
        tcp = _tcp_of(kinematics, segment)
        tcp_distance = float(np.linalg.norm(np.diff(tcp, axis=0), axis=1).sum())
        trigger_tcp, stop_tcp = tcp[0], tcp[-1]
        if desired_tcp is None:
            window_tcp = _tcp_of(kinematics, window)
        else:
            window_tcp = desired_tcp[trigger - 1 : trigger - 1 + window.shape[0]]
        max_tcp_deviation = _largest_deviation(tcp[1:], window_tcp)
    else:
        tcp_distance = max_tcp_deviation = math.nan
        trigger_tcp = stop_tcp = np.full(3, math.nan)
    return StopMeasures(
        trigger=trigger,
        status=result.status,
        stop_steps=result.stop_steps,
        stop_time=result.stop_time,
        axis_stop_time=(axis_standstill - trigger).astype(np.float64) * cycle_time,
        joint_distance=joint_distance,
        joint_displacement=segment[-1] - segment[0],
        trigger_position=segment[0].copy(),
        stop_position=segment[-1].copy(),
        infeasible_steps=result.infeasible_steps,
        max_acc_ratio=max_acc_ratio,
        max_jerk_ratio=max_jerk_ratio,
        max_path_deviation=max_path_deviation,
        max_tcp_deviation=max_tcp_deviation,
        tcp_distance=tcp_distance,
        trigger_tcp=np.array(trigger_tcp),
        stop_tcp=np.array(stop_tcp),
    )


@dataclass(frozen=True)
class StopMap:
    """Stopping time and distance for every trigger of a program (shapes ``(n_triggers, ...)``).

    Every row equals :func:`measure_stop` of :func:`pathstop.simulate_stop` for that trigger on
    :attr:`q_desired` (the program as replayed at :attr:`speed_override`), bit for bit.

    Attributes
    ----------
    triggers
        Trigger indices into :attr:`q_desired`, shape ``(n_triggers,)``.
    path_parameter
        Position of each trigger along the original program [samples], ``s = override * trigger``.
    status
        How each stop ended, a tuple of :class:`pathstop.StopStatus`.
    stop_steps, stop_time
        Cycles and time [s] from trigger to standstill, shape ``(n_triggers,)``.
    axis_stop_time
        Time [s] until each axis alone is at standstill, ``(n_triggers, n_axes)``.
    joint_distance
        Path length of each axis [rad] from trigger to standstill (sum of ``|dq_i|``),
        ``(n_triggers, n_axes)``.
    joint_displacement
        Net displacement of each axis [rad] from trigger to standstill, ``(n_triggers, n_axes)``.
    trigger_position, stop_position
        Joint positions [rad] at the trigger and at standstill, ``(n_triggers, n_axes)``.
    infeasible_steps
        Braking cycles without a command within the limits, ``(n_triggers,)``.
    max_acc_ratio, max_jerk_ratio
        Largest ``|a|/abar`` and ``|j|/jbar`` of each stop, ``(n_triggers,)``.
    max_path_deviation
        Largest distance [rad] of each stop's commanded positions to the path ahead
        (:class:`StopMeasures`), ``(n_triggers,)``.
    max_tcp_deviation
        The same in TCP space [m], ``(n_triggers,)``; ``None`` without kinematics.
    tcp_distance
        TCP path length travelled [m], ``(n_triggers,)``; ``None`` without kinematics.
    trigger_tcp, stop_tcp
        TCP positions [m] at trigger and standstill, ``(n_triggers, 3)``; ``None`` without
        kinematics.
    speed_override, interpolation
        The override the program was replayed at and the interpolation used to re-sample it.
    method
        Braking method name.
    limits
        Limits and cycle time of every stop.
    options
        The :class:`~pathstop.AliOptions` the stops ran with (``None``: the method's defaults).
    q_desired
        The program as replayed (the input itself for override 1), ``(N', n_axes)``.
    desired_limits
        Limit use of :attr:`q_desired` itself (from sample 0 on): a re-sampled program that
        already exceeds the limits makes the stops meaningless.
    """

    triggers: IntArray
    path_parameter: FloatArray
    status: tuple[StopStatus, ...]
    stop_steps: IntArray
    stop_time: FloatArray
    axis_stop_time: FloatArray
    joint_distance: FloatArray
    joint_displacement: FloatArray
    trigger_position: FloatArray
    stop_position: FloatArray
    infeasible_steps: IntArray
    max_acc_ratio: FloatArray
    max_jerk_ratio: FloatArray
    max_path_deviation: FloatArray
    max_tcp_deviation: FloatArray | None
    tcp_distance: FloatArray | None
    trigger_tcp: FloatArray | None
    stop_tcp: FloatArray | None
    speed_override: float
    interpolation: str
    method: str
    limits: Limits = field(repr=False)
    q_desired: FloatArray = field(repr=False)
    desired_limits: LimitReport = field(repr=False)
    options: AliOptions | None = None

    @property
    def n_triggers(self) -> int:
        """Number of stops in the map."""
        return int(self.triggers.size)

    @property
    def n_axes(self) -> int:
        """Number of axes."""
        return self.limits.n_axes

    @property
    def cycle_time(self) -> float:
        """Cycle time [s]."""
        return self.limits.cycle_time

    @property
    def trigger_time(self) -> NDArray[np.float64]:
        """Time of each trigger in the replayed program [s], ``trigger * cycle_time``."""
        return np.asarray(self.triggers * self.cycle_time, dtype=np.float64)

    @property
    def program_time(self) -> NDArray[np.float64]:
        """Time of each trigger along the program at 100 % speed [s], ``s * cycle_time``.

        Use it to compare maps of the same program at different overrides.
        """
        return np.asarray(self.path_parameter * self.cycle_time, dtype=np.float64)

    @property
    def clean(self) -> NDArray[np.bool_]:
        """Per stop: standstill reached with every step feasible and within the limits."""
        within = (self.max_acc_ratio <= 1.0 + RELATIVE_TOLERANCE) & (
            self.max_jerk_ratio <= 1.0 + RELATIVE_TOLERANCE
        )
        stopped = np.array([s is StopStatus.STOPPED for s in self.status], dtype=bool)
        return np.asarray(stopped & within)

    def status_counts(self) -> dict[str, int]:
        """Number of stops per status value (only statuses that occur)."""
        counts: dict[str, int] = {}
        for status in self.status:
            counts[status.value] = counts.get(status.value, 0) + 1
        return counts


# ---------------------------------------------------------------------------------------------
# running the stops


@dataclass(frozen=True)
class _StopJob:
    """Everything a worker needs to run stops on one program."""

    q_desired: FloatArray
    limits: Limits
    method: str
    final_stop: bool
    margin: float
    extra_steps: int
    kinematics: Kinematics | None
    desired_tcp: FloatArray | None
    options: AliOptions | None = None


def _run_stops(job: _StopJob, triggers: IntArray) -> list[StopMeasures]:
    return [
        measure_stop(
            simulate_stop(
                job.q_desired,
                int(trigger),
                job.limits,
                method=job.method,
                final_stop=job.final_stop,
                margin=job.margin,
                extra_steps=job.extra_steps,
                options=job.options,
            ),
            job.kinematics,
            desired_tcp=job.desired_tcp,
        )
        for trigger in triggers
    ]


_WORKER_JOB: _StopJob | None = None


def _init_worker(job: _StopJob) -> None:
    global _WORKER_JOB
    _WORKER_JOB = job


def _run_chunk_in_worker(triggers: IntArray) -> list[StopMeasures]:
    assert _WORKER_JOB is not None, "worker not initialised"
    return _run_stops(_WORKER_JOB, triggers)


def _chunk_size(n_triggers: int, workers: int) -> int:
    """Triggers per task: about 16 tasks per worker (balance, progress), 1 to 200 each."""
    return max(1, min(200, math.ceil(n_triggers / (16 * workers))))


def _run_all(
    job: _StopJob,
    triggers: IntArray,
    workers: int,
    progress: Callable[[int], None] | None,
    executor: Executor | None = None,
) -> list[StopMeasures]:
    if executor is None and (workers == 1 or triggers.size < 2):
        rows: list[StopMeasures] = []
        size = _chunk_size(triggers.size, 1)
        for start in range(0, triggers.size, size):
            chunk = triggers[start : start + size]
            rows.extend(_run_stops(job, chunk))
            if progress is not None:
                progress(int(chunk.size))
        return rows
    size = _chunk_size(triggers.size, workers)
    chunks = [triggers[start : start + size] for start in range(0, triggers.size, size)]
    if executor is not None:  # the caller's executor: each task carries the job
        return _gather(
            {executor.submit(_run_stops, job, chunk): i for i, chunk in enumerate(chunks)},
            chunks,
            progress,
        )
    with ProcessPoolExecutor(
        max_workers=min(workers, len(chunks)), initializer=_init_worker, initargs=(job,)
    ) as pool:
        return _gather(
            {pool.submit(_run_chunk_in_worker, chunk): i for i, chunk in enumerate(chunks)},
            chunks,
            progress,
        )


def _gather(
    pending: dict[Future[list[StopMeasures]], int],
    chunks: list[IntArray],
    progress: Callable[[int], None] | None,
) -> list[StopMeasures]:
    """The rows of every chunk in the order of ``chunks``, reporting each as it finishes."""
    results: list[list[StopMeasures] | None] = [None] * len(chunks)
    while pending:
        done, _ = wait(pending, return_when=FIRST_COMPLETED)
        for future in done:
            index = pending.pop(future)
            results[index] = future.result()
            if progress is not None:
                progress(int(chunks[index].size))
    return [row for chunk_rows in results if chunk_rows is not None for row in chunk_rows]


# ---------------------------------------------------------------------------------------------
# the public entry point


def _check_triggers(triggers: Any, n_samples: int) -> IntArray:
    if triggers is None:
        return np.arange(1, n_samples, dtype=np.intp)
    array = np.asarray(triggers)
    if array.ndim == 0:
        array = array.reshape(1)
    if array.ndim != 1 or array.size == 0:
        raise InvalidInputError(
            f"triggers must be a non-empty 1-D sequence of indices, got shape {array.shape}"
        )
    if array.dtype.kind not in "iuf":
        raise InvalidInputError(f"triggers must be integers, got {triggers!r}")
    if array.dtype.kind == "f":
        with np.errstate(invalid="ignore"):
            fractional = np.flatnonzero(~np.isfinite(array) | (array % 1.0 != 0.0))
        if fractional.size:
            position = int(fractional[0])
            raise InvalidInputError(
                f"triggers must be integers: triggers[{position}] is {float(array[position])!r}"
            )
    array = array.astype(np.intp)
    outside = np.flatnonzero((array < 1) | (array > n_samples - 1))
    if outside.size:
        position = int(outside[0])
        raise InvalidInputError(
            f"triggers[{position}] = {int(array[position])} is outside [1, {n_samples - 1}]: "
            f"a stop needs a sample before its trigger and the replayed program has "
            f"{n_samples} samples"
        )
    return array


def _check_workers(workers: Any) -> int:
    if workers is None:
        return os.cpu_count() or 1
    if isinstance(workers, bool) or not isinstance(workers, (int, np.integer)) or workers < 1:
        raise InvalidInputError(f"workers must be a positive integer or None, got {workers!r}")
    return int(workers)


def _check_kinematics(kinematics: Any, n_axes: int, workers: int) -> Kinematics | None:
    if kinematics is None:
        return None
    if not callable(getattr(kinematics, "tcp_positions", None)):
        raise InvalidInputError(
            "kinematics must have a method tcp_positions(q) -> (N, 3) array, "
            f"got {type(kinematics).__name__}"
        )
    if workers > 1:
        try:
            pickle.dumps(kinematics)
        except Exception as error:  # any pickling failure means: cannot go to a worker
            raise InvalidInputError(
                f"kinematics of type {type(kinematics).__name__} cannot be pickled, so it cannot "
                "be sent to worker processes; pass workers=1"
            ) from error
    result: Kinematics = kinematics
    _tcp_of(result, np.zeros((1, n_axes)))
    return result


def _stack(rows: Sequence[StopMeasures], name: str, dtype: type = np.float64) -> Any:
    array: NDArray[Any] = np.array([getattr(row, name) for row in rows], dtype=dtype)
    array.setflags(write=False)
    return array


def stop_map(
    q_desired: Any,
    limits: Limits,
    triggers: Any = None,
    method: str = "ali",
    kinematics: Kinematics | None = None,
    speed_override: float = 1.0,
    *,
    interpolation: str = "cubic",
    final_stop: bool = True,
    margin: float = DEFAULT_MARGIN,
    extra_steps: int = DEFAULT_EXTRA_STEPS,
    workers: int | None = None,
    progress: Callable[[int], None] | None = None,
    options: AliOptions | None = None,
    executor: Executor | None = None,
) -> StopMap:
    """Stopping time and distance for a stop triggered at each of many instants of a program.

    Parameters
    ----------
    q_desired
        The program [rad], shape ``(N, n_axes)``, one sample per cycle of
        ``limits.cycle_time``.
    limits
        Acceleration and jerk limits and the cycle time.
    triggers
        Trigger indices into the program *as replayed* (see ``speed_override``), each in
        ``[1, N' - 1]``; ``None`` (default) means every sample ``1 .. N' - 1``.
    method
        Braking method, as for :func:`pathstop.simulate_stop`.
    kinematics
        Optional forward kinematics (any object with ``tcp_positions(q) -> (N, 3)`` [m]) for
        the TCP distance and positions.
    speed_override
        Fraction ``r`` of the programmed speed, ``0 < r <= 1``. The program is first re-sampled
        along its own path at ``s(k) = r k`` by :func:`pathstop.resample_program` (``r = 1``
        uses it unchanged).
    interpolation
        Re-sampling between samples for ``r < 1``: ``"cubic"`` (default, clamped cubic spline
        through the samples) or ``"linear"`` (the polyline); see :mod:`pathstop.resample`.
    final_stop, margin, extra_steps
        Passed to :func:`pathstop.simulate_stop`.
    workers
        Worker processes; ``None`` (default) means ``os.cpu_count()``; 1 runs in this process.
        With ``executor``, the number of its workers the stops are split for (``None``:
        ``os.cpu_count()``).
    progress
        Called with the number of stops just finished after each chunk (for a progress bar).
    options
        :class:`~pathstop.AliOptions` of ``method="ali"``, as for :class:`~pathstop.Stopper`.
    executor
        Any :class:`concurrent.futures.Executor` to run the stops on instead of a process pool
        of this machine: a ``ProcessPoolExecutor`` of the caller's, or a Dask cluster's
        (``dask.distributed.Client(address).get_executor()``, extra ``distributed``). The
        stops are sent in chunks with the program; the executor is not shut down. The rows
        are the same bits whichever runs them.

    Returns
    -------
    StopMap
        One row per trigger, in the order of ``triggers``. Row ``i`` is exactly
        ``measure_stop(simulate_stop(map.q_desired, map.triggers[i], limits, method, ...))``.
    """
    if not isinstance(limits, Limits):
        raise InvalidInputError(f"limits must be a pathstop.Limits, got {type(limits).__name__}")
    check_choice(method, "method", tuple(METHODS))
    check_choice(interpolation, "interpolation", INTERPOLATIONS)
    program = as_trajectory(q_desired, "q_desired", limits.n_axes)
    if program.shape[0] < 2:
        raise InvalidInputError(f"q_desired needs at least 2 samples, got {program.shape[0]}")
    s = override_path_parameter(program.shape[0], speed_override)
    replayed = resample_program(program, speed_override, interpolation)
    replayed.setflags(write=False)
    trigger_array = _check_triggers(triggers, replayed.shape[0])
    n_workers = _check_workers(workers)
    if executor is not None and not isinstance(executor, Executor):
        raise InvalidInputError(
            f"executor must be a concurrent.futures.Executor or None, got {type(executor).__name__}"
        )
    checked_kinematics = _check_kinematics(
        kinematics, limits.n_axes, 2 if executor is not None else n_workers
    )
    if progress is not None and not callable(progress):
        raise InvalidInputError(f"progress must be callable or None, got {progress!r}")
    Stopper(limits, method=method, final_stop=final_stop, margin=margin, options=options)
    extra_steps = check_index(extra_steps, "extra_steps", 0, 10**9)
    desired_tcp = None if checked_kinematics is None else _tcp_of(checked_kinematics, replayed)
    job = _StopJob(
        replayed,
        limits,
        method,
        bool(final_stop),
        float(margin),
        extra_steps,
        checked_kinematics,
        desired_tcp,
        options,
    )
    rows = _run_all(job, trigger_array, n_workers, progress, executor)
    has_tcp = checked_kinematics is not None
    path_parameter = s[trigger_array]
    path_parameter.setflags(write=False)
    trigger_array.setflags(write=False)
    return StopMap(
        triggers=trigger_array,
        path_parameter=path_parameter,
        status=tuple(row.status for row in rows),
        stop_steps=_stack(rows, "stop_steps", np.intp),
        stop_time=_stack(rows, "stop_time"),
        axis_stop_time=_stack(rows, "axis_stop_time"),
        joint_distance=_stack(rows, "joint_distance"),
        joint_displacement=_stack(rows, "joint_displacement"),
        trigger_position=_stack(rows, "trigger_position"),
        stop_position=_stack(rows, "stop_position"),
        infeasible_steps=_stack(rows, "infeasible_steps", np.intp),
        max_acc_ratio=_stack(rows, "max_acc_ratio"),
        max_jerk_ratio=_stack(rows, "max_jerk_ratio"),
        max_path_deviation=_stack(rows, "max_path_deviation"),
        max_tcp_deviation=_stack(rows, "max_tcp_deviation") if has_tcp else None,
        tcp_distance=_stack(rows, "tcp_distance") if has_tcp else None,
        trigger_tcp=_stack(rows, "trigger_tcp") if has_tcp else None,
        stop_tcp=_stack(rows, "stop_tcp") if has_tcp else None,
        speed_override=float(speed_override),
        interpolation=interpolation,
        method=method,
        limits=limits,
        q_desired=replayed,
        desired_limits=check_limits(replayed, limits),
        options=options,
    )
