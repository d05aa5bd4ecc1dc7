"""Each axis brakes on its own: the fallback when no point of the path is within the limits.

When the desired path itself is infeasible (a sensor correction with a kink or noise larger
than the limits allow, a path that turns too sharply right ahead), no path parameter gives a
command within every limit. Rather than exceed a limit, ``"ali"`` then leaves the path and
finishes the stop with this rule, on every axis by itself. With the deceleration
``d = -a_c(k-1)`` (in the direction of motion) it

1. stops within the step if that and holding still are within the limits;
2. else raises the deceleration by ``jbar`` (up to ``abar``) if, from the new state, ramping
   it down again at ``jbar`` per step still ends with the velocity not below zero;
3. else holds the deceleration if that is still true;
4. else ramps the deceleration down by ``jbar``.

From a state within the limits every choice keeps the acceleration and jerk limits, and 2.-4.
keep the ramp-down possible, so an axis that could stop without reversing does (no rebound);
only an axis already braking too hard for its speed reverses, as it must. Unlike the paper's
final stop (eqs. (5)-(10)), which assumes a deceleration ramped up from zero, this rule holds
from any state within the limits. From a state beyond an acceleration limit (an infeasible
history) the velocity is clamped into the range both limits allow; that range is not empty
while ``|a_c(k-1)| <= abar + jbar``, so the acceleration is back within its limit at once.
"""

from __future__ import annotations

import math

__all__ = ["axis_stop_velocities", "can_keep_limits", "stop_keeps_range", "MAX_RANGE_STEPS"]

MAX_RANGE_STEPS = 1_000_000
"""Steps :func:`stop_keeps_range` runs ahead at most; a stop not at rest by then fails it."""


def can_keep_limits(a1: list[float], acc: list[float], jerk: list[float]) -> bool:
    """True if a step within both limits exists on every axis: ``|a_c(k-1)| <= abar + jbar``."""
    return all(abs(a) <= ab + jb for a, ab, jb in zip(a1, acc, jerk))


def _ramp_down_loss(decel: float, jerk: float) -> float:
    """Velocity lost while a deceleration ``decel`` ramps down to zero at ``jerk`` per step.

    The decelerations of the ramp are ``decel - i jerk`` for ``i = 1, 2, ...`` while positive.
    """
    if decel <= 0.0:
        return 0.0
    n = math.ceil(decel / jerk) - 1
    return n * decel - jerk * n * (n + 1) / 2.0


def _axis_velocity(v: float, a: float, acc: float, jerk: float) -> float:
    """Next velocity of one axis moving with ``v >= 0`` (mirror the axis for ``v < 0``)."""
    if v <= jerk and abs(v + a) <= jerk and v <= acc:
        return 0.0  # 1. rest now; holding it next step needs a jerk of v <= jerk
    decel = -a
    harder = min(decel + jerk, acc)
    if harder > decel and v - harder >= _ramp_down_loss(harder, jerk):
        return v - harder  # 2.
    if v - decel >= _ramp_down_loss(decel, jerk):
        return v - decel  # 3.
    return v - (decel - jerk)  # 4.


def axis_stop_velocities(
    v1: list[float], a1: list[float], acc: list[float], jerk: list[float]
) -> list[float]:
    """Velocity ``v_c(k)`` per axis [rad/step] of a per-axis stop from ``v_c(k-1)``, ``a_c(k-1)``.

    Parameters
    ----------
    v1, a1
        Commanded velocity and acceleration of the last step per axis, per-step units, with
        :func:`can_keep_limits` true.
    acc, jerk
        Per-step acceleration and jerk limits to keep (already reduced by the margin).
    """
    out = []
    for v, a, ab, jb in zip(v1, a1, acc, jerk):
        # the direction of motion; at v = 0 the one the acceleration came from
        if v > 0.0 or (v == 0.0 and a <= 0.0):
            v_next = _axis_velocity(v, a, ab, jb)
        else:
            v_next = -_axis_velocity(-v, -a, ab, jb)
        lo = max(v - ab, v + a - jb)  # (20), (21) for one axis
        hi = min(v + ab, v + a + jb)
        out.append(min(max(v_next, lo), hi))  # a no-op from a state within the limits
    return out


def _peak_speed(v: float, a: float, jerk: float) -> float:
    """Upper bound of ``|v|`` on the per-axis stop from ``v``, ``a`` within the limits.

    Where the acceleration pushes the speed up, the rule ramps it down at ``jerk`` per step:
    the speed grows by at most :func:`_ramp_down_loss` of it; an axis braking too hard for
    its speed reverses, to at most that loss less the speed (one ``jerk`` more for rounding).
    """
    return abs(v) + _ramp_down_loss(abs(a), jerk) + jerk


def stop_keeps_range(
    q: float,
    q1: float,
    q2: float,
    acc: float,
    jerk: float,
    vbar: float,
    low: float,
    high: float,
) -> bool:
    """True if the per-axis stop from the commands ``q_c(k), q_c(k-1), q_c(k-2)`` keeps the range.

    Parameters
    ----------
    q, q1, q2
        The axis' last three commands [rad], newest first: the state ``v = q - q1``,
        ``a = v - (q1 - q2)`` in per-step units.
    acc, jerk
        Per-step acceleration and jerk limits the stop keeps (as for
        :func:`axis_stop_velocities`).
    vbar
        Velocity limit [rad/step] for ``|v|`` of every step, ``inf`` for none.
    low, high
        Position range [rad] for every command, ``-inf``/``inf`` for none.

    Notes
    -----
    The state itself is checked, then, unless a bound (the speed's peak times a count of steps
    no stop from this state exceeds) shows the stop far enough inside the range, the stop is
    run ahead with the rule of :func:`axis_stop_velocities`, the velocity and acceleration of
    each step taken from the positions as the stopper takes them, to standstill.
    """
    if not low <= q <= high:
        return False
    v = q - q1
    a = v - (q1 - q2)
    if abs(v) > vbar:
        return False
    peak = _peak_speed(v, a, jerk) if abs(a) <= acc + jerk else math.inf
    if peak <= vbar:
        if low == -math.inf and high == math.inf:
            return True
        steps = 2.0 * (abs(a) / jerk + peak / acc + 2.0 * acc / jerk) + 8.0
        reach = peak * steps
        if low + reach < q < high - reach:
            return True
    x, x1, x2 = q, q1, q2
    for _ in range(MAX_RANGE_STEPS):
        v = x - x1
        a = v - (x1 - x2)
        if v == 0.0 and a == 0.0:
            return True
        v_next = axis_stop_velocities([v], [a], [acc], [jerk])[0]
        x, x1, x2 = x + v_next, x, x1
        if not low <= x <= high or abs(x - x1) > vbar:
            return False
    return False
