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

__all__ = ["axis_stop_velocities", "can_keep_limits"]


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
