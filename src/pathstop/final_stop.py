"""Final stop without rebound: the reduced acceleration limit of Section II-B, eqs. (5)-(10).

Braking as hard as the limits allow reaches ``v = 0`` with ``a != 0``; the jerk limit then
forces motion in the next steps (the rebound of the paper's Fig. 8). Section II-B shrinks the
acceleration limit each step so that ``a -> 0`` when ``v -> 0``. Everything here is in
per-step units (paper appendix); the caller passes limits already reduced by the margin
``epsilon`` of the paper.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

__all__ = ["final_stop_steps", "reduced_acceleration_limit", "reduced_acceleration_limits"]


def final_stop_steps(v_prev: float, jbar: float) -> int:
    """Smallest integer ``kappa_i`` with ``kappa_i >= -1.5 + sqrt(0.25 + 2|v|/jbar)``, eq. (7).

    ``kappa_i`` is the number of steps of constant jerk ``jbar`` after which the velocity
    ``v_prev`` can be zero (eqs. (5)-(6)). It is -1 for ``v_prev = 0``.
    """
    return _steps_for_ratio(abs(v_prev) / jbar)


def _steps_for_ratio(ratio: float) -> int:
    """Eq. (7) for ``ratio = |v| / jbar``, settled on (6) itself against rounding of the root."""
    kappa = math.ceil(-1.5 + math.sqrt(0.25 + 2.0 * ratio))  # (7)
    if kappa > 2**50:
        # (6) in floats cannot tell kappa from kappa - 1 any more (and the loops would not end)
        return kappa
    while kappa > -1 and ratio <= (kappa + 1) * kappa / 2.0:
        kappa -= 1
    while ratio > (kappa + 2) * (kappa + 1) / 2.0:  # (6)
        kappa += 1
    return kappa


def reduced_acceleration_limits(
    v_prev: Sequence[float],
    a_prev: Sequence[float],
    abar: Sequence[float],
    jbar: Sequence[float],
) -> list[float]:
    """Acceleration limit ``abar'(k)`` per axis for a final stop without rebound, eqs. (8)-(10).

    Parameters
    ----------
    v_prev, a_prev
        Commanded velocity ``v_c(k-1)`` and acceleration ``a_c(k-1)`` per axis [rad/step],
        [rad/step^2].
    abar, jbar
        Per-step acceleration and jerk limits per axis, already reduced by the margin epsilon.

    Returns
    -------
    list of float
        ``abar'_i(k)``; equal to ``abar_i`` where the paper leaves the limit unmodified
        (``kappa <= 0``, or (9) giving a value ``<= 0`` or ``> abar_i``).
    """
    # (8): kappa_i grows with |v_i| / jbar_i, so the largest ratio gives the largest kappa_i
    kappa = _steps_for_ratio(max(abs(v) / j for v, j in zip(v_prev, jbar)))
    if kappa <= 0:
        return list(abar)
    reduced = []
    half = kappa / 2.0
    for v, a, ab, jb in zip(v_prev, a_prev, abar, jbar):
        limit = abs(v) / (kappa + 1) + half * jb  # (9)
        if limit <= 0.0 or limit > ab:
            reduced.append(ab)
        else:
            reduced.append(max(limit, abs(a) - jb))  # (10)
    return reduced


def reduced_acceleration_limit(v_prev: float, a_prev: float, abar: float, jbar: float) -> float:
    """:func:`reduced_acceleration_limits` for one axis, without lists (the same arithmetic)."""
    kappa = _steps_for_ratio(abs(v_prev) / jbar)  # (7), (8)
    if kappa <= 0:
        return abar
    limit = abs(v_prev) / (kappa + 1) + kappa / 2.0 * jbar  # (9)
    if limit <= 0.0 or limit > abar:
        return abar
    return max(limit, abs(a_prev) - jbar)  # (10)
