"""The final approach to standstill of one axis: eqs. (7)-(10) of Section II-B in "ali".

The paper's final stop reduces the deceleration limit so that the jerk brings acceleration and
velocity to zero together (no rebound). ``"ali"`` applies it per axis on straight paths and to
the path parameter elsewhere; these functions are its one-axis pieces, shared by both.
"""

from __future__ import annotations

import math

from pathstop.final_stop import reduced_acceleration_limit, reduced_acceleration_limits

__all__ = ["eased_limit", "eased_limits", "least_distance_to_turn", "own_stop_distance"]


def eased_limits(
    v1: list[float], a1: list[float], abar: list[float], jbar: list[float], jerk: list[float]
) -> list[float]:
    """Eqs. (7)-(10) with the ``kappa`` of (8), planned with ``jbar``, but (10) with ``jerk``.

    ``jerk >= jbar`` is the whole jerk the step may take. (9) puts each axis' deceleration on
    the profile of (7)-(9) for ``jbar``; (10) only keeps it from easing off by more than the
    jerk of one step. With ``jbar`` in (10) too, an axis that the rounding of the commanded
    positions leaves braking a little harder than its profile is never brought back: (10)
    binds and carries the excess on, the next rounding adds to it, and the last step must take
    about ``(kappa + 1)`` times the excess of a step more than ``jbar``. Where ``abar / jbar``
    is hundreds of steps that exceeds what ``jbar`` leaves free, no point of the path is within
    the limits at the end of the stop, and it ends off the path with a rebound. With the whole
    jerk in (10), the step eases back onto the profile at once while it is ahead of it by less
    than ``jerk - jbar``.
    """
    profile = reduced_acceleration_limits(v1, [0.0] * len(v1), abar, jbar)  # (7)-(9)
    return [eased(p, a, ab, j) for p, a, ab, j in zip(profile, a1, abar, jerk)]


def eased_limit(v1: float, a1: float, abar: float, jbar: float, jerk: float) -> float:
    """:func:`eased_limits` for one axis with its own ``kappa`` of (7)."""
    return eased(reduced_acceleration_limit(v1, 0.0, abar, jbar), a1, abar, jerk)  # (7)-(9)


def eased(profile: float, a1: float, abar: float, jerk: float) -> float:
    """Eq. (10) with the whole ``jerk`` of the step, on the ``profile`` of (7)-(9)."""
    return profile if profile >= abar else max(profile, abs(a1) - jerk)


def own_stop_distance(speed: float, acc: float, abar: float, jbar: float, most: int) -> float:
    """Distance to rest of one axis' stop by (7)-(10) from ``speed > 0`` and ``acc``.

    ``inf`` if it takes more than ``most`` steps, or if it is no stop within ``jbar``: where the
    axis is ahead of the profile of (7)-(10), the deceleration left at standstill is more than
    the jerk can take back (by more than 1e-6 of it).
    """
    distance = 0.0
    most_jerk = jbar * (1.0 + 1e-6)
    for _ in range(most):
        decel = reduced_acceleration_limit(speed, acc, abar, jbar)  # (7)-(10)
        speed_next = max(speed + max(-decel, acc - jbar), 0.0)  # (13), (14)
        acc_next = speed_next - speed
        if acc_next - acc > most_jerk:
            return math.inf
        acc, speed = acc_next, speed_next
        distance += speed
        if speed == 0.0:
            return distance if -acc <= most_jerk else math.inf
    return math.inf


def least_distance_to_turn(
    speed: float, acc: float, jbar: float, most: int, abar: float = math.inf
) -> float:
    """Least distance an axis at ``speed > 0`` and ``acc`` travels before its velocity turns.

    Braking with its whole jerk ``jbar`` and its acceleration limit ``abar`` (none by default),
    until the velocity changes sign; ``inf`` if that takes more than ``most`` steps.
    """
    distance = 0.0
    for _ in range(most):
        acc = max(acc - jbar, -abar)
        speed += acc
        if speed <= 0.0:
            return distance
        distance += speed
    return math.inf
