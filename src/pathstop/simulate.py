"""Offline stops: the whole desired array in, a checked result out, by the online Stopper itself."""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum
from typing import Any

import numpy as np

from pathstop._validation import FloatArray, as_trajectory, check_choice, check_index
from pathstop.checks import (
    LimitReport,
    backward_differences,
    check_limits,
    has_rebound,
    path_deviation,
)
from pathstop.errors import InvalidInputError
from pathstop.limits import Limits
from pathstop.methods import METHODS, AliOptions
from pathstop.status import StepFlags, StepInfo, StepStatus, StopperState
from pathstop.stopper import DEFAULT_MARGIN, DEFAULT_PATH_TOLERANCE, Stopper

__all__ = ["StopStatus", "StopResult", "StopReport", "simulate_stop", "DEFAULT_EXTRA_STEPS"]

DEFAULT_EXTRA_STEPS = 100_000
"""Cycles simulated past the end of the desired array before giving up (``NOT_STOPPED``)."""


class StopStatus(Enum):
    """How an offline stop ended: the first of these that holds.

    ``NOT_STOPPED``, ``INFEASIBLE``, ``PATH_END``, ``OFF_PATH``, ``STOPPED``. Every condition
    met on the way is in :attr:`StopResult.flags`.
    """

    STOPPED = "stopped"
    """Standstill reached, every braking step feasible."""
    INFEASIBLE = "infeasible"
    """Standstill reached, but at least one braking step found no command within the limits."""
    OFF_PATH = "off_path"
    """Standstill reached within the limits, but a command was farther than the stopper's
    ``path_tolerance`` from the path (see ``StepStatus.OFF_PATH``)."""
    PATH_END = "path_end"
    """The desired path ended before standstill could be reached on it: the stop ran past the
    last sample along the last segment's direction (within the limits)."""
    NOT_STOPPED = "not_stopped"
    """No standstill within the simulated cycles."""


@dataclass(frozen=True)
class StopReport:
    """Limit and path report of a stop (from the trigger on)."""

    limits: LimitReport
    max_path_deviation: float
    rebound: bool

    @property
    def ok(self) -> bool:
        """True if within every limit, without rebound (path deviation is reported only)."""
        return self.limits.ok and not self.rebound


@dataclass(frozen=True)
class StopResult:
    """Result of :func:`simulate_stop`.

    Attributes
    ----------
    q
        Commanded positions [rad] from sample 0 to standstill, shape ``(stop_index + 1, n)``
        (to the last simulated cycle if no standstill was reached).
    s
        Path parameter per row in samples; ``s[k] = k`` before the trigger; ``nan`` while
        braking with DPI, which has no path parameter.
    trigger
        Index of the first braking step: the trigger asked for, or earlier where the stopper
        started the stop by itself (a late or invalid sample, a sample that would cross a
        velocity or position limit, or, with ``desired_over_limits="stop"``, one over the
        acceleration or jerk limits).
    stop_index
        Index of standstill (the first braking step with ``q(k) = q(k-1) = q(k-2)``), or the
        last simulated index if none was reached.
    status
        How the stop ended.
    steps
        Step diagnostics per braking row, from ``trigger`` to ``stop_index``.
    desired_ratio
        Largest :attr:`StepInfo.desired_ratio` over every row received (the desired's own use
        of the limits), before the trigger and after.
    """

    q: FloatArray
    s: FloatArray
    trigger: int
    stop_index: int
    status: StopStatus
    q_desired: FloatArray = field(repr=False)
    limits: Limits = field(repr=False)
    steps: tuple[StepInfo, ...] = field(repr=False, default=())
    desired_ratio: float = 0.0

    @property
    def flags(self) -> StepFlags:
        """Every condition of every braking step (the union of their :class:`StepFlags`)."""
        bits = 0
        for step in self.steps:
            bits |= step.flags.value
        if self.desired_ratio > 1.0 + 1e-6:
            bits |= StepFlags.DESIRED_OVER_LIMITS.value
        return StepFlags(bits)

    @property
    def left_path(self) -> bool:
        """True if a braking step left the method's own curve (``StepFlags.LEFT_PATH``)."""
        return any(step.flags & StepFlags.LEFT_PATH for step in self.steps)

    @property
    def max_path_distance(self) -> float:
        """Largest :attr:`StepInfo.path_distance` of the braking steps [rad]."""
        return max((step.path_distance for step in self.steps), default=0.0)

    @property
    def stop_steps(self) -> int:
        """Cycles from the trigger to standstill: ``stop_index - trigger``."""
        return self.stop_index - self.trigger

    @property
    def stop_time(self) -> float:
        """Stopping time [s]: :attr:`stop_steps` times the cycle time."""
        return self.stop_steps * self.limits.cycle_time

    @property
    def infeasible_steps(self) -> int:
        """Number of braking steps that found no command within the limits."""
        return sum(1 for step in self.steps if not step.feasible)

    def check(self) -> StopReport:
        """Limits (from the trigger on), deviation from the desired polyline, and rebound."""
        limit_report = check_limits(self.q, self.limits, start=self.trigger)
        deviation = path_deviation(self.q[self.trigger :], self.q_desired)
        return StopReport(
            limit_report, float(deviation.max()), has_rebound(self.q, start=self.trigger)
        )


def simulate_stop(
    q_desired: Any,
    trigger: int,
    limits: Limits,
    method: str = "ali",
    final_stop: bool = True,
    margin: float = DEFAULT_MARGIN,
    extra_steps: int = DEFAULT_EXTRA_STEPS,
    desired_over_limits: str = "pass",
    path_tolerance: float = DEFAULT_PATH_TOLERANCE,
    options: AliOptions | None = None,
) -> StopResult:
    """Run a stop offline by feeding ``q_desired`` to a :class:`~pathstop.Stopper`.

    Parameters
    ----------
    q_desired
        Desired joint positions [rad], shape ``(N, n_axes)``, one row per cycle. The path ends
        at the last row (:meth:`Stopper.end_path` after it).
    trigger
        Index of the first braking step, ``1 <= trigger <= N - 1``.
    limits
        Acceleration and jerk limits and the cycle time.
    method, final_stop, margin, desired_over_limits, path_tolerance
        As for :class:`~pathstop.Stopper`.
    extra_steps
        Cycles simulated beyond the end of ``q_desired`` before the stop is given up as
        ``NOT_STOPPED``.
    options
        :class:`~pathstop.AliOptions` of ``method="ali"``, as for :class:`~pathstop.Stopper`.

    Returns
    -------
    StopResult
        Offline equals online bit for bit: ``q`` is what the online stopper returns.
    """
    q_desired = _checked_program(q_desired, limits)
    check_choice(method, "method", tuple(METHODS))
    n_samples = q_desired.shape[0]
    trigger = check_index(trigger, "trigger", 1, n_samples - 1)
    extra_steps = check_index(extra_steps, "extra_steps", 0, 10**9)
    stopper = Stopper(
        limits,
        method=method,
        final_stop=final_stop,
        margin=margin,
        desired_over_limits=desired_over_limits,
        path_tolerance=path_tolerance,
        options=options,
    )
    first = _follow_before(stopper, q_desired, trigger - 1)
    ratio = _largest_ratio(q_desired[: first + 1], limits) if first > 0 else 0.0
    rows: list[FloatArray] = []
    s_values: list[float] = []
    steps: list[StepInfo] = []
    held = q_desired[-1]
    path_end = False
    for k in range(first, n_samples + extra_steps):
        if k == n_samples:
            stopper.end_path()
        if k == trigger:
            stopper.trigger()
        sample = q_desired[k] if k < n_samples else held
        rows.append(stopper.update(sample))
        info = stopper.last_step
        assert info is not None
        s_values.append(info.s)
        ratio = max(ratio, info.desired_ratio)
        start = stopper.stop_start
        if start is not None:
            steps.append(info)
            if info.status is StepStatus.PATH_END:
                path_end = True
        if stopper.state is StopperState.STOPPED:
            break
    start = stopper.stop_start
    assert start is not None  # the trigger is at most the last row
    stopped = stopper.state is StopperState.STOPPED
    if not stopped:
        status = StopStatus.NOT_STOPPED
    elif any(not step.feasible for step in steps):
        status = StopStatus.INFEASIBLE
    elif path_end:
        status = StopStatus.PATH_END
    elif any(step.flags & StepFlags.OFF_PATH for step in steps):
        status = StopStatus.OFF_PATH
    else:
        status = StopStatus.STOPPED
    # before ``first`` the command is the desired sample and s(k) = k
    q = np.concatenate([q_desired[:first], np.array(rows)])
    q.setflags(write=False)
    s = np.concatenate([np.arange(first, dtype=np.float64), np.array(s_values)])
    s.setflags(write=False)
    return StopResult(q, s, start, q.shape[0] - 1, status, q_desired, limits, tuple(steps), ratio)


def _checked_program(q_desired: Any, limits: Limits) -> FloatArray:
    """``q_desired`` as a finite ``(N, n_axes)`` array with ``N >= 2``, or InvalidInputError."""
    if not isinstance(limits, Limits):
        raise InvalidInputError(f"limits must be a pathstop.Limits, got {type(limits).__name__}")
    rows = as_trajectory(q_desired, "q_desired", limits.n_axes)
    if rows.shape[0] < 2:
        raise InvalidInputError(f"q_desired needs at least 2 samples, got {rows.shape[0]}")
    return rows


def _follow_before(stopper: Stopper, q_desired: FloatArray, first: int) -> int:
    """Feed the rows before ``first`` in bulk; return the first row ``update`` has to take.

    That is ``first``, or 0 where a row before it started a stop by itself (the stopper is then
    reset, and every row goes through ``update``).
    """
    if first <= 0:
        return max(first, 0)
    stopper.follow(q_desired[:first])
    if stopper.state is not StopperState.FOLLOWING or stopper.stop_start is not None:
        stopper.reset()
        return 0
    return first


def _largest_ratio(q: FloatArray, limits: Limits) -> float:
    """Largest ``|a|/abar``, ``|j|/jbar`` (``|v|/vbar``) of the rows ``q`` (backward differences).

    Computed as :meth:`Stopper.update` computes :attr:`StepInfo.desired_ratio`, row by row.
    """
    v, a, j = backward_differences(q)
    worst = max(float((np.abs(a) / limits.abar).max()), float((np.abs(j) / limits.jbar).max()))
    if limits.vbar is not None:
        worst = max(worst, float((np.abs(v) / limits.vbar).max()))
    return worst
