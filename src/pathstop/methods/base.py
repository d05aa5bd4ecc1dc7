"""The interface every braking method implements: one ``step`` per control cycle."""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass
from operator import sub
from typing import NamedTuple

from pathstop.path import DesiredPath
from pathstop.status import ActiveConstraint

__all__ = ["BrakingMethod", "StepLimits", "StepOutcome", "velocity_and_acceleration", "violates"]


@dataclass(frozen=True, slots=True)
class StepLimits:
    """Per-step limits of one braking step, per axis.

    ``acc_target``/``jerk_target`` are what the method aims at (the paper's ``abar - epsilon``,
    possibly reduced further by the final stop of Section II-B); ``acc_check``/``jerk_check``
    slightly above them are what a step is accepted against, so that rounding of a step that
    hits its target exactly is not taken for a violation. Both lie inside the true limits.
    """

    acc_target: list[float]
    jerk_target: list[float]
    acc_check: list[float]
    jerk_check: list[float]
    final_stop: bool = False
    """For methods with ``own_final_stop``: apply their own final stop (the others get
    ``acc_target`` already reduced by Section II-B)."""


class StepOutcome(NamedTuple):
    """What a method computed for step ``k``: the command and its diagnostics."""

    q: list[float]
    s: float
    active: ActiveConstraint | None
    iterations: int
    feasible: bool
    on_path: bool = True
    """False while the command joins a corrected path it could not reach at once."""


def velocity_and_acceleration(
    q1: list[float], q2: list[float], q3: list[float]
) -> tuple[list[float], list[float]]:
    """``v1 = q1 - q2`` and ``a1 = v1 - (q2 - q3)`` from the commands ``q_c(k-1..k-3)``."""
    v1 = list(map(sub, q1, q2))
    return v1, list(map(sub, v1, map(sub, q2, q3)))


def violates(
    q: list[float], q1: list[float], v1: list[float], a1: list[float], limits: StepLimits
) -> bool:
    """True if command ``q`` after ``q_c(k-1) = q1`` exceeds an acceleration or jerk check limit."""
    for i, qi in enumerate(q):
        acc = (qi - q1[i]) - v1[i]
        if abs(acc) > limits.acc_check[i] or abs(acc - a1[i]) > limits.jerk_check[i]:
            return True
        if not math.isfinite(acc):
            return True
    return False


class BrakingMethod(ABC):
    """One braking method. Stateless across stops except for what :meth:`reset` clears."""

    name: str = ""
    uses_path_parameter: bool = True
    own_final_stop: bool = False
    """True if the method applies the final stop itself instead of per axis."""

    def reset(self) -> None:  # noqa: B027 - optional hook
        """Forget anything kept from a previous stop."""

    def before_revision(self, path: DesiredPath) -> None:  # noqa: B027 - optional hook
        """Called before received samples of ``path`` are replaced (a sensor correction)."""

    @abstractmethod
    def step(
        self,
        path: DesiredPath,
        q1: list[float],
        v1: list[float],
        a1: list[float],
        s_prev: float,
        limits: StepLimits,
    ) -> StepOutcome:
        """Compute braking step ``k = path.newest``.

        Parameters
        ----------
        path
            Desired samples ``q_d(0..k)`` received so far.
        q1, v1, a1
            Commanded position ``q_c(k-1)``, velocity ``v_c(k-1)`` and acceleration
            ``a_c(k-1)`` per axis, in per-step units.
        s_prev
            Path parameter ``s(k-1)`` in samples (ignored by methods without one).
        limits
            The step's per-step limits.
        """

    def step_from_history(
        self,
        path: DesiredPath,
        q1: list[float],
        q2: list[float],
        q3: list[float],
        s_prev: float,
        limits: StepLimits,
    ) -> StepOutcome:
        """:meth:`step` from the commands ``q_c(k-1)``, ``q_c(k-2)``, ``q_c(k-3)``.

        :func:`velocity_and_acceleration` gives ``v1`` and ``a1``; the compiled ``"ali"``
        computes them in C.
        """
        v1, a1 = velocity_and_acceleration(q1, q2, q3)
        return self.step(path, q1, v1, a1, s_prev, limits)
