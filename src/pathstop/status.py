"""States, step statuses and constraint kinds: expected outcomes are values, not exceptions."""

from __future__ import annotations

from enum import Enum
from typing import NamedTuple

__all__ = ["StopperState", "StepStatus", "ConstraintKind", "ActiveConstraint", "StepInfo"]


class StopperState(Enum):
    """Phase of a :class:`~pathstop.Stopper`."""

    FOLLOWING = "following"
    """The command equals the desired sample."""
    BRAKING = "braking"
    """A stop was triggered and standstill is not reached yet."""
    STOPPED = "stopped"
    """Standstill: ``v = a = 0``; the command is held from here on."""


class StepStatus(Enum):
    """Outcome of one :meth:`~pathstop.Stopper.update`."""

    FOLLOWING = "following"
    """Not braking: the command is the desired sample."""
    BRAKING = "braking"
    """A braking step within every limit, on the path."""
    STOPPED = "stopped"
    """Standstill reached or held."""
    INFEASIBLE = "infeasible"
    """No path parameter satisfied every limit; see the method's docstring for what it did."""
    OFF_PATH = "off_path"
    """Within every limit, but off the path: a path correction too large to reach within the
    limits before the next sample is being joined smoothly, or (``"ali"``) no point of the path
    was within the limits and the stop finishes with every axis braking on its own."""
    PATH_END = "path_end"
    """The received samples ended before standstill; braking continues at the path's end."""
    INVALID_SAMPLE = "invalid_sample"
    """The sample was non-finite or of the wrong shape: it was ignored (and a stop started)."""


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
    """

    k: int
    s: float
    status: StepStatus
    active: ActiveConstraint | None = None
    iterations: int = 0
    feasible: bool = True
