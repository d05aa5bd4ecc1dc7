"""States, step statuses and constraint kinds: expected outcomes are values, not exceptions."""

from __future__ import annotations

from enum import Enum, Flag
from typing import NamedTuple

__all__ = [
    "StopperState",
    "StepStatus",
    "StepFlags",
    "ConstraintKind",
    "ActiveConstraint",
    "StepInfo",
    "flags_of",
]


class StopperState(Enum):
    """Phase of a :class:`~pathstop.Stopper`."""

    FOLLOWING = "following"
    """The command equals the desired sample."""
    BRAKING = "braking"
    """A stop was triggered and standstill is not reached yet."""
    STOPPED = "stopped"
    """Standstill: ``v = a = 0``; the command is held there until a resume."""
    OVERRIDE = "override"
    """Moving along the path at the speed :meth:`~pathstop.Stopper.set_speed` asked for (or on
    the way to it), behind the newest sample."""


class StepStatus(Enum):
    """Outcome of one :meth:`~pathstop.Stopper.update`: the most severe condition of the step.

    Conditions that hold together are all in :attr:`StepInfo.flags`; the status names the
    first of ``INFEASIBLE``, ``INVALID_SAMPLE``, ``PATH_END``, ``OFF_PATH`` that holds, else
    ``FOLLOWING``, ``BRAKING`` or ``STOPPED``.
    """

    FOLLOWING = "following"
    """Not braking: the command is the desired sample."""
    BRAKING = "braking"
    """A braking step within every limit, on the path (within the stopper's
    ``path_tolerance``)."""
    STOPPED = "stopped"
    """Standstill reached or held."""
    OVERRIDE = "override"
    """A step at the speed :meth:`~pathstop.Stopper.set_speed` asked for, or on the way to it,
    within every limit, on the path."""
    INFEASIBLE = "infeasible"
    """No path parameter satisfied every limit; see the method's docstring for what it did."""
    OFF_PATH = "off_path"
    """Within every limit, but farther than the stopper's ``path_tolerance`` from the path
    (:attr:`StepInfo.path_distance`): a path correction too large to reach within the limits
    before the next sample is being joined smoothly, or no point of the path was within the
    limits and every axis brakes on its own, or (``"dpi"``) a corner is cut."""
    PATH_END = "path_end"
    """The command is past the end of a path that ended (:meth:`~pathstop.Stopper.end_path`):
    braking continues along the direction of its last segment."""
    INVALID_SAMPLE = "invalid_sample"
    """The sample was ignored and replaced by the extrapolation of the path: it was non-finite,
    of the wrong shape, or a late packet (a repeat of its predecessor while the desired was
    moving). While following, this starts a stop."""


class StepFlags(Flag):
    """Conditions of one step that can hold together (:attr:`StepInfo.flags`)."""

    NONE = 0
    INFEASIBLE = 1
    """No command within every acceleration and jerk limit existed in this step."""
    OFF_PATH = 2
    """The command is farther than the stopper's ``path_tolerance`` from the path."""
    PAST_PATH_END = 4
    """The command is past the last sample of a path that ended."""
    DESIRED_OVER_LIMITS = 8
    """The received desired itself exceeds a limit at this step (:attr:`StepInfo.desired_ratio`
    above ``1 + 1e-6``)."""
    INVALID_SAMPLE = 16
    """The sample was non-finite or misshapen and was ignored."""
    LATE_SAMPLE = 32
    """The sample repeated its predecessor while the desired was moving (a late packet) and
    was ignored."""
    RANGE_STOP = 64
    """A velocity or position limit (:class:`~pathstop.Limits`) would have been crossed by the
    method's command: every axis brakes on its own, within every limit, to the end of the
    stop."""
    LEFT_PATH = 128
    """The command is not on the method's own curve through the samples: a correction too
    large to reach at once is being joined, or every axis brakes on its own (no point of the
    path was within the limits, or ``RANGE_STOP``). Whether that is farther from the path than
    the tolerance is ``OFF_PATH``."""


_ALL_FLAGS = tuple(StepFlags(bits) for bits in range(256))


def flags_of(bits: int) -> StepFlags:
    """The :class:`StepFlags` of the integer ``bits`` (a lookup, cheap every cycle)."""
    return _ALL_FLAGS[bits]


class ConstraintKind(Enum):
    """Which kind of limit bounds a braking step."""

    ACCELERATION = "acceleration"
    JERK = "jerk"


class ActiveConstraint(NamedTuple):
    """The constraint that determined a braking step: axis index and kind."""

    axis: int
    kind: ConstraintKind


class StepInfo(NamedTuple):
    """Diagnostics of one control cycle (an immutable named tuple: cheap to make every cycle).

    Attributes
    ----------
    k
        Index of the cycle (the number of samples received before this one).
    s
        Path parameter of the command, in samples (``s = m`` is desired sample ``m``).
        ``nan`` for DPI, which has no path parameter.
    status
        Outcome of the step.
    active
        The constraint that bounded the step, or ``None`` when none did (for example a step
        that stops within the cycle, or while following).
    iterations
        Iterations the method used in this step (0 while following).
    feasible
        ``False`` if no command within every limit was found in this step.
    path_distance
        Estimated distance [rad] of the command from the polyline through the received
        samples (the path; past its end, from its last sample). Up to the stopper's
        ``path_tolerance`` it is the distance to the polyline's point at ``s`` (an upper bound),
        beyond it the distance to the nearest of the segments around ``s``. 0 while following.
    desired_ratio
        Largest ``|a|/abar``, ``|j|/jbar`` and (with a velocity limit) ``|v|/vbar`` over the axes
        of the received desired at this step, by backward differences of the samples as they
        entered the path. 0 once the path has ended.
    flags
        Every condition of the step (:class:`StepFlags`).
    """

    k: int
    s: float
    status: StepStatus
    active: ActiveConstraint | None = None
    iterations: int = 0
    feasible: bool = True
    path_distance: float = 0.0
    desired_ratio: float = 0.0
    flags: StepFlags = StepFlags.NONE
