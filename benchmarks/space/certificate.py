"""A certificate that an on-path stop within the limits existed, independent of any method.

A stop that leaves the path is a failure of the method only if it could have stayed on it.
This module searches, with hindsight (every desired sample known), for a stop that stays on
the C2 curve through the samples (:mod:`pathstop.curve`, the curve ``ali`` commands on; its
distance from the sample polyline is the chord gap the benchmark allows) and keeps every limit:

1. **The time-warp family.** ``q(k) = curve(s(k))`` with ``s(k) - s(k-1) = sigma(k - t + 1)``,
   ``s(t-1) = t-1`` and ``sigma(i) = 1`` for ``i <= D`` (the stop waits ``D`` steps), then
   ``sigma(i) = 1 - S((i - D) / M)`` with ``S`` the C3 smoothstep ``35x^4 - 84x^5 + 70x^6 -
   20x^7`` (so speed, acceleration and jerk along the path change smoothly), and ``sigma = 0``
   from ``i = D + M`` on. With ``q' = c' sigma``, ``q'' = c'' sigma^2 + c' sigma'`` and ``q''' =
   c''' sigma^3 + 3 c'' sigma sigma' + c' sigma''``, a slow enough warp keeps every limit
   wherever the desired keeps them with some margin. ``M`` is searched geometrically from the
   per-axis lower bound, and refined by bisection; ``D`` from a few delays.
2. **An optimiser with hindsight** where no warp works: the sequential linear program of
   :mod:`benchmarks.onpath_optimum` (``s(m) <= m``, so no point is visited before it exists)
   from the least bad warp.
3. **The program's own stop**: where the desired itself comes to rest within the limits, not
   braking at all (``s(k) = k``) is an on-path stop, the slowest one. A program that ends at
   rest therefore always has a certificate; only an infeasible desired, or one that never
   comes to rest, can leave a stop without one.

A certificate is checked independently of the search: positions rebuilt from ``s``, limits by
:func:`pathstop.check_limits` and strictly (no tolerance), standstill by
:func:`pathstop.standstill_index`, no rebound by :func:`pathstop.has_rebound`, ``s`` never
decreasing and never ahead of the newest sample. No certificate is a statement about what
this search found: the stop is then reported as unavoidable, with the reason.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

import pathstop
from benchmarks.onpath_optimum import Curve

__all__ = ["Certificate", "certify", "warp_parameters", "warp_s"]

DELAYS = (0, 2, 5, 10, 20, 40)
"""Steps a warp may wait before it brakes."""
GROWTH = 1.25
"""Ratio of successive ramp lengths ``M`` tried."""
LONGEST_RATIO = 60.0
"""Longest ramp tried, as a multiple of the per-axis lower bound."""
OPTIMISER_STEPS = 600
"""Longest stop handed to the optimiser (its linear programs grow with the stop)."""
OPTIMISER_ITERATIONS = 60
"""Sequential linear programs per stop length the optimiser may solve."""


@dataclass(frozen=True)
class Certificate:
    """Whether an on-path stop within the limits was found, and which."""

    found: bool
    kind: str
    """``"warp"``, ``"optimiser"``, ``"program"`` or ``""`` (none found)."""
    steps: int | None
    """Stop steps of the stop found (standstill index minus trigger)."""
    s: np.ndarray | None
    """Its path parameter, from row 0 through standstill."""
    reason: str
    """Why no certificate was found (empty if one was)."""


def _smooth(x: np.ndarray) -> np.ndarray:
    x = np.clip(x, 0.0, 1.0)
    return np.asarray(x**4 * (35.0 + x * (-84.0 + x * (70.0 - 20.0 * x))))


def warp_s(trigger: int, delay: int, ramp: int, hold: int = 3) -> np.ndarray:
    """Path parameter of the warp, rows ``0 .. trigger + delay + ramp + hold``."""
    i = np.arange(1, delay + ramp + hold + 1, dtype=float)
    sigma = np.where(i <= delay, 1.0, 1.0 - _smooth((i - delay) / ramp))
    before = np.arange(trigger, dtype=float)
    return np.concatenate([before, (trigger - 1) + np.cumsum(sigma)])


def warp_parameters(lower_bound: int) -> list[int]:
    """Ramp lengths ``M`` tried, shortest first."""
    first = max(3, lower_bound)
    ramps = [first]
    while ramps[-1] < LONGEST_RATIO * first:
        ramps.append(max(ramps[-1] + 1, int(math.ceil(ramps[-1] * GROWTH))))
    return ramps


def _ratio(curve: Curve, s: np.ndarray, trigger: int, limits: pathstop.Limits) -> float:
    rows = s[max(trigger - 3, 0) :]
    q, _ = curve.eval(rows)
    start = trigger - max(trigger - 3, 0)
    a = np.diff(q, n=2, axis=0)[start - 2 :]
    j = np.diff(q, n=3, axis=0)[start - 3 :]
    return float(max((np.abs(a) / limits.abar).max(), (np.abs(j) / limits.jbar).max()))


def _verify(
    curve: Curve, s: np.ndarray, trigger: int, limits: pathstop.Limits
) -> tuple[bool, int | None, str]:
    """Independent check of a candidate; returns (ok, stop steps, what failed)."""
    if np.any(np.diff(s) < 0.0):
        return False, None, "s decreases"
    if np.any(s > np.arange(s.size) + 1e-9):
        return False, None, "s runs ahead of the newest sample"
    q, _ = curve.eval(s)
    report = pathstop.check_limits(q, limits, start=trigger)
    if not report.ok or report.worst_ratio > 1.0:
        return False, None, f"limit ratio {report.worst_ratio:.6g}"
    stop = pathstop.standstill_index(q, start=trigger)
    if stop is None:
        return False, None, "no standstill"
    if pathstop.has_rebound(q, start=trigger):
        return False, None, "rebound"
    return True, stop - trigger, ""


def certify(
    q_desired: np.ndarray,
    trigger: int,
    limits: pathstop.Limits,
    lower_bound: int,
    use_optimiser: bool = True,
    curve: Curve | None = None,
) -> Certificate:
    """Search for an on-path stop within the limits of the stop triggered at ``trigger``."""
    history = pathstop.check_limits(q_desired[:trigger], limits)
    if not history.ok:
        return Certificate(False, "", None, None, "the desired exceeds a limit before the trigger")
    ramps = warp_parameters(lower_bound)
    if curve is None:  # the samples the longest warp can reach (segment m needs up to m + 1)
        rows = min(q_desired.shape[0], trigger + max(DELAYS) + ramps[-1] + 8)
        curve = Curve(q_desired[:rows])
        end = curve.s_max if rows == q_desired.shape[0] else float(rows - 1)
    else:
        end = curve.s_max
    best: tuple[float, np.ndarray] | None = None
    for delay in DELAYS:
        feasible: int | None = None
        failed = 0
        for ramp in ramps:
            s = warp_s(trigger, delay, ramp)
            if s[-1] >= end:
                break
            ratio = _ratio(curve, s, trigger, limits)
            if best is None or ratio < best[0]:
                best = (ratio, s)
            if ratio <= 1.0:
                feasible = ramp
                break
            failed = ramp
        if feasible is None:
            continue
        lo, hi = failed, feasible  # bisection for the shortest ramp of this delay
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if _ratio(curve, warp_s(trigger, delay, mid), trigger, limits) <= 1.0:
                hi = mid
            else:
                lo = mid
        s = warp_s(trigger, delay, hi)
        ok, steps, _ = _verify(curve, s, trigger, limits)
        if ok:
            return Certificate(True, "warp", steps, s, "")
    if use_optimiser and best is not None:
        found = _optimise(curve, best[1], trigger, limits, end)
        if found is not None:
            return found
    own = _program_stop(q_desired, trigger, limits)
    if own is not None:
        return own
    worst = "no warp" if best is None else f"least limit ratio of a warp {best[0]:.4g}"
    return Certificate(False, "", None, None, f"no on-path stop found ({worst})")


def _program_stop(
    q_desired: np.ndarray, trigger: int, limits: pathstop.Limits
) -> Certificate | None:
    """The desired itself, if it comes to rest within the limits: ``s(k) = k`` to its rest."""
    if not pathstop.check_limits(q_desired, limits, start=trigger).ok:
        return None
    rest = pathstop.standstill_index(q_desired, start=trigger)
    if rest is None or np.any(q_desired[rest:] != q_desired[rest]):
        return None
    s = np.arange(rest + 3, dtype=float)
    s[rest:] = rest
    return Certificate(True, "program", rest - trigger, s, "")


def _optimise(
    curve: Curve, s_warp: np.ndarray, trigger: int, limits: pathstop.Limits, end: float
) -> Certificate | None:
    from benchmarks.onpath_optimum import StopProblem

    moving = np.flatnonzero(np.diff(s_warp[trigger - 1 :]) > 0.0)
    steps = int(moving[-1]) + 3 if moving.size else 3
    for k in (steps, 2 * steps):
        if k > OPTIMISER_STEPS:
            break
        x0 = np.interp(
            np.arange(trigger, trigger + k - 1) - (trigger - 1),
            np.linspace(0.0, k - 1, steps),
            s_warp[trigger - 1 : trigger - 1 + steps],
        )
        problem = StopProblem(curve, trigger, k, limits.abar, limits.jbar, causal=True)
        problem.hi = np.minimum(problem.hi, end)
        x, ratio, _ = problem.solve(np.asarray(x0, dtype=float), OPTIMISER_ITERATIONS)
        if ratio > 1.0:
            continue
        s = np.concatenate([np.arange(trigger, dtype=float), x, np.repeat(x[-1:], 3)])
        ok, stop_steps, _ = _verify(curve, s, trigger, limits)
        if ok:
            return Certificate(True, "optimiser", stop_steps, s, "")
    return None
