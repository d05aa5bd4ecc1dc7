"""Lower bound on the stop time: every axis alone, stopping time-optimally in discrete time.

No stop can reach standstill sooner than its slowest axis could on its own, from the same state
and under the same per-step limits (the lower bound of the docs' "Definitions" page). The bound
is exact in the discrete setting of the project: accelerations and jerks are backward differences
(``a(k) = v(k) - v(k-1)``, ``j(k) = a(k) - a(k-1)``), as :func:`pathstop.check_limits` defines
them, and standstill at index ``S`` means ``q(S) == q(S-1) == q(S-2)`` with the position held
afterwards.

Method (numpy only). Let one axis enter braking step ``t`` with velocity ``v0 = v(t-1)`` and
acceleration ``a0 = a(t-1)``, and consider standstill at ``S = t + K``. Standstill means
``v(S-1) = v(S) = 0``, i.e. ``a(S) = 0`` and ``a(t) + ... + a(S-1) = -v0``. The accelerations
``a(t..S)`` must lie in ``[-abar, abar]``, change by at most ``jbar`` per step, start next to
``a0`` and end at ``a(S) = 0``. This set of sequences is convex, and it has a pointwise lowest
member, ``L_i = max(-abar, a0 - i jbar, -(K + 1 - i) jbar)`` for ``i = k - t + 1``, and a
pointwise highest one, ``U_i = min(abar, a0 + i jbar, (K + 1 - i) jbar)``; both satisfy every
constraint whenever ``|a0| <= (K + 1) jbar`` and ``|a0| <= abar + jbar``. Hence standstill at
``t + K`` is possible exactly when those two conditions hold and
``sum(L_1..L_K) <= -v0 <= sum(U_1..U_K)``. Feasibility for ``K`` implies it for ``K + 1``
(hold the standstill one step longer), so the smallest ``K`` is found by exponential and then
binary search.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from pathstop._validation import as_trajectory, check_index
from pathstop.errors import InvalidInputError
from pathstop.limits import Limits

__all__ = ["axis_stop_steps", "lower_bound_steps", "lower_bound_steps_per_axis", "trigger_state"]

_ROUNDING_SLACK = 1e-12
"""Relative slack on the velocity balance, so rounding never makes the bound one step too high."""

_MAX_STEPS = 1 << 30


def _feasible(v0: float, a0: float, abar: float, jbar: float, steps: int) -> bool:
    """True if one axis can be at standstill ``steps`` steps after entering braking."""
    if abs(a0) > (steps + 1) * jbar or abs(a0) > abar + jbar:
        return False
    if steps == 0:
        return v0 == 0.0
    i = np.arange(1, steps + 1, dtype=np.float64)
    ramp_down = (steps + 1 - i) * jbar  # |a| that can still return to a(S) = 0 in time
    lowest = np.maximum(np.maximum(-abar, a0 - i * jbar), -ramp_down)
    highest = np.minimum(np.minimum(abar, a0 + i * jbar), ramp_down)
    slack = _ROUNDING_SLACK * (abs(v0) + steps * abar)
    return bool(lowest.sum() <= -v0 + slack and -v0 - slack <= highest.sum())


def axis_stop_steps(velocity: float, acceleration: float, abar: float, jbar: float) -> int:
    """Fewest braking steps after which one axis alone can be at standstill.

    Parameters
    ----------
    velocity, acceleration
        State entering braking step ``t``: ``v(t-1)`` [rad/step] and ``a(t-1)`` [rad/step^2]
        (backward differences of the commanded positions before ``t``).
    abar, jbar
        Per-step limits of this axis [rad/step^2], [rad/step^3], both positive.

    Returns
    -------
    int
        The smallest ``K >= 0`` such that per-step accelerations within ``abar`` and jerks
        within ``jbar`` bring the axis to ``q(t+K) == q(t+K-1) == q(t+K-2)``; the axis may
        reverse on the way (it is a lower bound, not a path-accurate stop).

    Raises
    ------
    InvalidInputError
        If a value is not finite, a limit is not positive, or ``|acceleration|`` exceeds
        ``abar + jbar`` (no step can bring it back within the limits).
    """
    values = {"velocity": velocity, "acceleration": acceleration, "abar": abar, "jbar": jbar}
    for name, value in values.items():
        if not np.isfinite(value):
            raise InvalidInputError(f"{name} must be finite, got {value}")
    if abar <= 0.0 or jbar <= 0.0:
        raise InvalidInputError(f"abar and jbar must be positive, got {abar} and {jbar}")
    if abs(acceleration) > abar + jbar:
        raise InvalidInputError(
            f"acceleration {acceleration} exceeds abar + jbar = {abar + jbar}: "
            "no step can return within the acceleration limit"
        )
    v0, a0 = float(velocity), float(acceleration)
    if _feasible(v0, a0, abar, jbar, 0):
        return 0
    low, high = 0, 1  # infeasible at low; search for a feasible high
    while not _feasible(v0, a0, abar, jbar, high):
        low, high = high, 2 * high
        if high > _MAX_STEPS:  # pragma: no cover - needs |v0| / abar of about 1e9 steps
            raise InvalidInputError(f"velocity {velocity} needs more than {_MAX_STEPS} steps")
    while high - low > 1:
        middle = (low + high) // 2
        if _feasible(v0, a0, abar, jbar, middle):
            high = middle
        else:
            low = middle
    return high


def trigger_state(q_desired: Any, trigger: int, n_axes: int) -> tuple[np.ndarray, np.ndarray]:
    """Velocity and acceleration per axis entering braking step ``trigger``.

    Before the trigger the command equals the desired samples, so the state is
    ``v = q_d(t-1) - q_d(t-2)`` [rad/step] and ``a = v - (q_d(t-2) - q_d(t-3))`` [rad/step^2],
    with samples before 0 equal to sample 0. Returns two arrays of shape ``(n_axes,)``.
    """
    q = as_trajectory(q_desired, "q_desired", n_axes)
    trigger = check_index(trigger, "trigger", 1, q.shape[0] - 1)
    rows = [q[max(trigger - d, 0)] for d in (3, 2, 1)]
    velocity = rows[2] - rows[1]
    acceleration = velocity - (rows[1] - rows[0])
    return velocity, acceleration


def lower_bound_steps_per_axis(q_desired: Any, trigger: int, limits: Limits) -> np.ndarray:
    """:func:`axis_stop_steps` of every axis from its state at ``trigger``, shape ``(n_axes,)``."""
    if not isinstance(limits, Limits):
        raise InvalidInputError(f"limits must be a pathstop.Limits, got {type(limits).__name__}")
    velocity, acceleration = trigger_state(q_desired, trigger, limits.n_axes)
    for axis, (a0, abar, jbar) in enumerate(zip(acceleration, limits.abar, limits.jbar)):
        if abs(a0) > abar + jbar:
            raise InvalidInputError(
                f"q_desired has acceleration {a0} on axis {axis} before trigger {trigger}, "
                f"beyond abar + jbar = {abar + jbar}: it does not satisfy the limits"
            )
    steps = [
        axis_stop_steps(float(v0), float(a0), float(abar), float(jbar))
        for v0, a0, abar, jbar in zip(velocity, acceleration, limits.abar, limits.jbar)
    ]
    return np.array(steps, dtype=np.int64)


def lower_bound_steps(q_desired: Any, trigger: int, limits: Limits) -> int:
    """Per-axis time-optimal lower bound on the stop steps of a stop triggered at ``trigger``.

    Parameters
    ----------
    q_desired
        Desired joint positions [rad], shape ``(N, n_axes)``; only rows before ``trigger``
        are used.
    trigger
        Index of the first braking step, ``1 <= trigger <= N - 1`` (as for
        :func:`pathstop.simulate_stop`).
    limits
        Acceleration and jerk limits and the cycle time.

    Returns
    -------
    int
        The largest over the axes of the fewest steps in which that axis alone can reach
        standstill (module docstring). Directly comparable to ``StopResult.stop_steps``: no
        stop within the limits, on the path or not, has fewer.

    Examples
    --------
    >>> import numpy as np, pathstop
    >>> limits = pathstop.Limits.from_per_step([1.0], [1.0])
    >>> q = np.arange(10.0).reshape(-1, 1) * 3.0  # 3 rad/step, no acceleration
    >>> pathstop.lower_bound_steps(q, 5, limits)  # a = -1, -1, -1, then 0: v = 2, 1, 0, 0
    3
    """
    return int(lower_bound_steps_per_axis(q_desired, trigger, limits).max())
