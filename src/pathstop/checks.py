"""Checks a user runs on any trajectory: limits, path deviation, standstill and rebound.

These implement the definitions of the project (the docs' "Definitions" page): derivatives are
backward differences in steps, samples before the first equal the first, and a limit is violated
when
``|a(k)| > abar (1 + 1e-6)`` or ``|j(k)| > jbar (1 + 1e-6)``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pathstop._validation import FloatArray, as_trajectory
from pathstop.errors import InvalidInputError
from pathstop.limits import Limits

__all__ = [
    "RELATIVE_TOLERANCE",
    "LimitReport",
    "backward_differences",
    "check_limits",
    "path_deviation",
    "standstill_index",
    "has_rebound",
]

RELATIVE_TOLERANCE = 1e-6
"""Relative tolerance of the limit check: a step exceeds a limit by more than this share of it."""


def backward_differences(q: Any) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Velocity, acceleration and jerk per step by backward differences.

    Parameters
    ----------
    q
        Positions, shape ``(N, n_axes)``. Samples before the first are taken equal to it.

    Returns
    -------
    v, a, j
        Each of shape ``(N, n_axes)``, in [rad/step], [rad/step^2], [rad/step^3]; row ``k``
        is the difference ending at sample ``k``.
    """
    q = np.asarray(q, dtype=np.float64)
    padded = np.concatenate([np.repeat(q[:1], 3, axis=0), q], axis=0)
    v = np.diff(padded, axis=0)
    a = np.diff(v, axis=0)
    j = np.diff(a, axis=0)
    return v[2:], a[1:], j


@dataclass(frozen=True)
class LimitReport:
    """Limit use of a trajectory from step ``start`` on.

    Attributes
    ----------
    acc_ratio, jerk_ratio
        Largest ``|a|/abar`` and ``|j|/jbar`` per axis, shape ``(n_axes,)``.
    violating_steps
        Sorted step indices where any axis exceeds a limit by more than the tolerance.
    """

    acc_ratio: FloatArray
    jerk_ratio: FloatArray
    violating_steps: NDArray[np.intp]

    @property
    def max_acc_ratio(self) -> float:
        """Largest ``|a|/abar`` over all axes."""
        return float(self.acc_ratio.max())

    @property
    def max_jerk_ratio(self) -> float:
        """Largest ``|j|/jbar`` over all axes."""
        return float(self.jerk_ratio.max())

    @property
    def ok(self) -> bool:
        """True if no step exceeds a limit."""
        return self.violating_steps.size == 0

    @property
    def worst_ratio(self) -> float:
        """Largest of :attr:`max_acc_ratio` and :attr:`max_jerk_ratio`."""
        return max(self.max_acc_ratio, self.max_jerk_ratio)


def check_limits(q: Any, limits: Limits, start: int = 0) -> LimitReport:
    """Check positions against the acceleration and jerk limits by backward differences.

    Parameters
    ----------
    q
        Positions [rad], shape ``(N, n_axes)``.
    limits
        The limits; compared in per-step units ``abar``, ``jbar``.
    start
        First step checked (the trigger index for a stop).

    Returns
    -------
    LimitReport
    """
    q = as_trajectory(q, "q", limits.n_axes)
    if not 0 <= start < q.shape[0]:
        raise InvalidInputError(f"start must lie in [0, {q.shape[0] - 1}], got {start}")
    _, a, j = backward_differences(q)
    acc_ratio = np.abs(a[start:]) / limits.abar
    jerk_ratio = np.abs(j[start:]) / limits.jbar
    bad = np.any(
        (acc_ratio > 1.0 + RELATIVE_TOLERANCE) | (jerk_ratio > 1.0 + RELATIVE_TOLERANCE), axis=1
    )
    return LimitReport(acc_ratio.max(axis=0), jerk_ratio.max(axis=0), np.flatnonzero(bad) + start)


def path_deviation(q: Any, q_desired: Any) -> FloatArray:
    """Distance of each row of ``q`` to the polyline through the desired samples.

    Parameters
    ----------
    q
        Positions, shape ``(M, n_axes)``.
    q_desired
        Desired samples, shape ``(N, n_axes)``; the polyline joins consecutive samples.

    Returns
    -------
    numpy.ndarray
        Euclidean distance per row of ``q`` [rad, or the unit of ``q``], shape ``(M,)``.
    """
    q_desired = as_trajectory(
        q_desired, "q_desired", np.shape(q_desired)[-1] if np.ndim(q_desired) == 2 else 1
    )
    q = as_trajectory(q, "q", q_desired.shape[1])
    if q_desired.shape[0] == 1:
        return np.asarray(np.linalg.norm(q - q_desired[0], axis=1), dtype=np.float64)
    start = q_desired[:-1]
    seg = q_desired[1:] - start
    length2 = np.einsum("ij,ij->i", seg, seg)
    result = np.empty(q.shape[0])
    for row, point in enumerate(q):
        rel = point - start
        with np.errstate(invalid="ignore", divide="ignore"):
            t = np.where(length2 > 0.0, np.einsum("ij,ij->i", rel, seg) / length2, 0.0)
        t = np.clip(t, 0.0, 1.0)
        dist = rel - t[:, None] * seg
        result[row] = np.sqrt(np.einsum("ij,ij->i", dist, dist).min())
    return result


def standstill_index(q: Any, start: int = 0) -> int | None:
    """First step ``k >= start`` with ``q(k) == q(k-1) == q(k-2)`` after which ``q`` stays.

    Returns ``None`` if the trajectory does not end at rest in that sense.
    """
    q = np.asarray(q, dtype=np.float64)
    changes = np.flatnonzero(np.any(q[1:] != q[:-1], axis=1)) + 1  # k with q(k) != q(k-1)
    candidate = start if changes.size == 0 else max(int(changes[-1]) + 2, start)
    return candidate if candidate < q.shape[0] else None


def has_rebound(q: Any, start: int = 0) -> bool:
    """True if the motion reverses or resumes after reaching zero velocity, from ``start`` on.

    A rebound is a step where the velocity vector turns back against the previous one
    (negative dot product), or motion that resumes after a step of zero velocity.
    """
    v, _, _ = backward_differences(np.asarray(q, dtype=np.float64))
    v = v[max(start, 1) :]  # row 0 is zero by the padding before the first sample
    if v.shape[0] < 2:
        return False
    reverse = np.einsum("ij,ij->i", v[1:], v[:-1]) < 0.0
    zero = ~np.any(v != 0.0, axis=1)
    first_zero = np.flatnonzero(zero)
    resumes = first_zero.size > 0 and bool(np.any(~zero[first_zero[0] :]))
    return bool(np.any(reverse) or resumes)
