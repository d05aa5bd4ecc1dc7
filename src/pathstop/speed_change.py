"""A change of speed along the path: slow down to a fraction of the program's speed, or resume.

The command runs on the curve through the desired samples (:mod:`pathstop.curve`) at the path
parameter ``s`` [samples]; its speed ``sigma = s(k) - s(k-1)`` [samples/cycle] is 1 at the
program's timing. A change of speed takes ``sigma`` from where it is to a target ``f`` in
``(0, 1]`` and holds it there (the stop, ``f = 0``, is the braking method's).

With ``alpha = sigma(k) - sigma(k-1)`` and ``zeta = alpha(k) - alpha(k-1)``, axis ``i`` on the
path has, to first order (the time-warp identities of :mod:`pathstop.methods.ali.recoverable`),

    acceleration  c_i'' sigma^2 + c_i' alpha
    jerk          c_i''' sigma^3 + 3 c_i'' sigma alpha + c_i' zeta

per cycle, where ``c'``, ``c''``, ``c'''`` are the curve's derivatives in ``s``. At a constant
speed ``sigma <= 1`` the program's own motion is scaled: its acceleration by ``sigma^2`` and its
jerk by ``sigma^3``, so it keeps the limits the program keeps. Changing the speed needs the
room the program leaves. Over the stretch of path the change can still reach, with ``C_n`` the
largest ``|c^(n)|`` per axis (received segments: the Bernstein bounds of
:class:`~pathstop.methods.ali.recoverable.SegmentBounds`; beyond the newest sample: a desired
that uses no more of the limits than the samples received so far did) and ``u = max(sigma, f)``
the highest speed of the change, it keeps every limit while

    |alpha| <= alpha_max = min_i min((A_i - C2_i u^2) / C1_i, (J_i - C3_i u^3) / (6 C2_i u))
    |zeta|  <= zeta_max  = min_i (J_i - C3_i u^3 - 3 C2_i u alpha_max) / C1_i

(half the jerk room goes to the term in ``alpha``, the other half to changing it). Within these
bounds the speed moves to ``f`` as a double integrator with a jerk bound does, time-optimally:
each cycle takes the ``alpha`` whose fastest release (``alpha - zeta``, ``alpha - 2 zeta``, ...,
0) ends exactly at ``f``. The speed never passes ``f``: it never falls below a lower target and
comes back, nor rises above a higher one.

The first-order terms leave out the discrete remainder, so every command is checked against the
limits on its backward differences; where the planned one fails, the step takes the feasible
``s`` nearest to it on the way to the step that keeps ``alpha`` (then to the one that keeps
``sigma``). A step with neither reports itself infeasible, and the stopper brakes instead.
"""

from __future__ import annotations

import math

from pathstop.curve import SegmentCache
from pathstop.methods.ali.recoverable import Bounds, SegmentBounds
from pathstop.methods.base import StepLimits, violates
from pathstop.path import DesiredPath

__all__ = ["SpeedChange", "release_gain"]

_REACH_STEPS = 64
"""Most segments ahead of the command over which the path's derivatives bound a change of
speed: the bounds cover the rest of the change up to this far, and are taken again each cycle."""
_BISECTIONS = 30
"""Halvings in the search for ``alpha`` and for the nearest feasible ``s``."""
_FREE = 1.0
"""Change of ``alpha`` or ``zeta`` per cycle where the path does not move [samples/cycle^n]."""
_MOST_SHARE = 0.999
"""The largest share of a limit the path beyond the newest sample is taken to use."""


def release_gain(alpha: float, zeta: float) -> float:
    """Speed gained by ``alpha`` this cycle and by letting it go at ``zeta`` per cycle after.

    ``alpha + (alpha - zeta) + (alpha - 2 zeta) + ...`` over the terms of ``alpha``'s sign, the
    last of them partial [samples/cycle]; odd in ``alpha``, growing with it, continuous.
    """
    if zeta <= 0.0:
        return alpha if alpha == 0.0 else math.copysign(math.inf, alpha)
    x = abs(alpha)
    n = math.ceil(x / zeta) - 1  # full terms after this cycle's
    gain = (n + 1) * x - zeta * n * (n + 1) / 2.0
    return math.copysign(gain, alpha)


class SpeedChange:
    """The path parameter of a command that changes its speed along the path (module docstring).

    Parameters
    ----------
    target
        Speed to reach and hold, as a fraction of the program's, in ``(0, 1]``.
    s_history
        ``s`` of the last three commands, newest first [samples].
    """

    __slots__ = ("target", "_s", "_sigma", "_alpha", "_cache", "_bounds")

    def __init__(self, target: float, s_history: tuple[float, float, float]) -> None:
        self.target = target
        s1, s2, s3 = s_history
        self._s = s1
        self._sigma = s1 - s2
        self._alpha = self._sigma - (s2 - s3)
        self._cache = SegmentCache()
        self._bounds = SegmentBounds()

    @property
    def speed(self) -> float:
        """Speed of the last command along the path [samples/cycle]."""
        return self._sigma

    @property
    def settled(self) -> bool:
        """True once the speed is the target and no longer changes."""
        return self._sigma == self.target and self._alpha == 0.0

    def takes_over(self, path: DesiredPath, limits: StepLimits) -> bool:
        """True if the speed and acceleration it starts from lie within its room.

        A stop under way brakes on until they do (or to standstill): a change of speed takes
        over a braking that uses more of the limits than its room only to fall behind it.
        """
        room = _Room(self._derivative_bounds(path, self._s, _REACH_STEPS, limits), limits)
        sigma, alpha = self._sigma, self._alpha
        if alpha == 0.0:
            return True
        rate = room.release_rate(sigma, alpha)
        if not (abs(alpha) <= room.acceleration(sigma, math.copysign(1.0, alpha)) and rate > 0.0):
            return False
        return sigma + release_gain(alpha, rate) >= 0.0  # released before the speed is 0

    def point(self, path: DesiredPath, s: float) -> list[float]:
        """The command at ``s``: the curve through the samples [rad]."""
        return self._cache.point(path, s)

    def step(
        self,
        path: DesiredPath,
        q1: list[float],
        v1: list[float],
        a1: list[float],
        limits: StepLimits,
        last: float,
    ) -> tuple[list[float], float, bool]:
        """The command of this cycle: ``(q, s, feasible)``.

        ``q1``, ``v1``, ``a1`` are the last command and its velocity and acceleration (backward
        differences, per cycle); ``last`` is the farthest ``s`` the command may reach (the newest
        sample, or the last one of a path that ended).
        """
        s1, sigma1, alpha1 = self._s, self._sigma, self._alpha
        if self.settled:
            alpha = within = 0.0
        else:
            alpha, within = self._alpha_toward_target(path, sigma1, alpha1, s1, limits)
        sigma = self.target if alpha == self.target - sigma1 else max(sigma1 + alpha, 0.0)
        s = s1 + sigma
        if s > last:
            s, sigma = last, last - s1
        q = self.point(path, s)
        if violates(q, q1, v1, a1, limits):
            found = None
            # the room's alpha, then keep alpha, then keep sigma: short of the target first,
            # past it only where nothing short of it keeps the limits
            low, high = s1 + min(sigma1, self.target), s1 + max(sigma1, self.target)
            candidates = (s1 + sigma1 + within, s1 + sigma1 + alpha1, s1 + sigma1)
            for keep in [min(max(x, low), high) for x in candidates] + list(candidates):
                found = self._nearest_feasible(path, s, min(max(keep, s1), last), q1, v1, a1,
                                               limits)  # fmt: skip
                if found is not None:
                    break
            if found is None:
                return q, s, False
            s, q = found
            sigma = s - s1
        self._alpha = sigma - sigma1
        self._sigma = sigma
        self._s = s
        return q, s, True

    def _nearest_feasible(
        self,
        path: DesiredPath,
        planned: float,
        keep: float,
        q1: list[float],
        v1: list[float],
        a1: list[float],
        limits: StepLimits,
    ) -> tuple[float, list[float]] | None:
        """The feasible ``s`` nearest to ``planned`` between it and ``keep``, if ``keep`` is one."""
        q = self.point(path, keep)
        if violates(q, q1, v1, a1, limits):
            return None
        good, good_q, bad = keep, q, planned
        for _ in range(_BISECTIONS):
            mid = 0.5 * (good + bad)
            q = self.point(path, mid)
            if violates(q, q1, v1, a1, limits):
                bad = mid
            else:
                good, good_q = mid, q
        return good, good_q

    # ----------------------------------------------------------------------------------------

    def _alpha_toward_target(
        self, path: DesiredPath, sigma1: float, alpha1: float, s1: float, limits: StepLimits
    ) -> tuple[float, float]:
        """``alpha`` of this cycle, and the nearest one within the room if that is not.

        The first is the one whose fastest release ends at the target; it lies outside the room
        only where the room narrowed since the cycle before (the exact check then decides).
        """
        target = self.target
        top = max(sigma1, target)
        room = _Room(self._derivative_bounds(path, s1, _REACH_STEPS, limits), limits)
        # the change's reach: the rest of it at its highest speed (bounded again each cycle)
        alpha_top = min(room.acceleration(top, 1.0), room.acceleration(top, -1.0))
        zeta_top = min(room.jerk(top, -alpha_top, alpha_top, 1.0),
                       room.jerk(top, -alpha_top, alpha_top, -1.0))  # fmt: skip
        if alpha_top > 0.0 and zeta_top > 0.0:
            steps = abs(target - sigma1) / alpha_top + (abs(alpha1) + alpha_top) / zeta_top + 2.0
            reach = math.ceil(steps * top) + 1
            if reach < _REACH_STEPS:
                room = _Room(self._derivative_bounds(path, s1, reach, limits), limits)
        gap = target - sigma1
        up = gap > 0.0 or (gap == 0.0 and alpha1 < 0.0)
        sign = 1.0 if up else -1.0
        # the change of alpha this cycle: the room at the largest speed and alpha it can reach
        low = alpha1 - room.jerk(sigma1, alpha1, alpha1, -1.0)
        high = alpha1 + room.jerk(sigma1, alpha1, alpha1, 1.0)
        fastest = sigma1 + max(high, 0.0)
        jump_up = room.jerk(fastest, low, high, 1.0)
        jump_down = room.jerk(fastest, low, high, -1.0)

        def release(alpha: float) -> tuple[float, bool]:
            """Speed change of ``alpha`` and its release; whether it keeps the room and v >= 0."""
            if alpha == 0.0:
                return 0.0, True
            highest = sigma1
            if alpha > 0.0:  # the speed rises while the release lasts
                highest = min(sigma1 + release_gain(alpha, room.release_rate(top, alpha)), top)
            rate = room.release_rate(highest, alpha)
            gain = release_gain(alpha, rate)
            fits = abs(alpha) <= room.acceleration(highest, math.copysign(1.0, alpha))
            return gain, fits and rate > 0.0 and sigma1 + gain >= 0.0

        # along t = sign * alpha (towards the target), the alphas that keep the room and the
        # speed >= 0 form an interval; the step takes the one nearest the target whose release
        # ends short of it, or at it
        def keeps(t: float) -> bool:
            return release(sign * t)[1]

        def short(t: float) -> bool:
            gain = release(sign * t)[0]
            return gain <= gap if up else gain >= gap

        if up:
            t_back, t_ahead = alpha1 - jump_down, alpha1 + jump_up
        else:
            t_back, t_ahead = -(alpha1 + jump_up), -(alpha1 - jump_down)
        if (
            alpha1 - jump_down <= gap <= alpha1 + jump_up
            and keeps(sign * gap)
            and (release(gap)[0] == gap)
        ):
            return gap, gap  # the target this cycle, and alpha back to 0 the next
        if keeps(t_back):
            t_in = t_back
        elif keeps(t_ahead) or keeps(0.5 * (t_back + t_ahead)):
            # keeping the room bounds t from one side or the other: find the edge
            inner = 0.5 * (t_back + t_ahead) if not keeps(t_ahead) else t_ahead
            outer = t_back
            for _ in range(_BISECTIONS):
                mid = 0.5 * (inner + outer)
                if keeps(mid):
                    inner = mid
                else:
                    outer = mid
            t_in = inner
        else:  # beyond the room: alpha back to 0 as fast as the limits allow
            return 0.0, alpha1
        if not short(t_in):
            return self._landing(sign * t_in, gap, room, top, up), sign * t_in
        if keeps(t_ahead) and short(t_ahead):
            return sign * t_ahead, sign * t_ahead
        low, high = t_in, t_ahead
        for _ in range(_BISECTIONS):
            mid = 0.5 * (low + high)
            if keeps(mid) and short(mid):
                low = mid
            else:
                high = mid
        return sign * low, sign * low

    @staticmethod
    def _landing(near: float, gap: float, room: _Room, top: float, up: bool) -> float:
        """The ``alpha`` beyond ``near`` whose release at the room's rate ends at the target."""
        rate = room.release_rate(top, near)
        if rate <= 0.0:
            return 0.0  # no room to change the speed: hold it, as nearly as the limits allow
        low, high = (min(gap, 0.0), near) if up else (near, max(gap, 0.0))
        for _ in range(_BISECTIONS):
            mid = 0.5 * (low + high)
            if release_gain(mid, rate) <= gap:
                low = mid
            else:
                high = mid
        return low if up else high

    def _derivative_bounds(
        self, path: DesiredPath, s1: float, reach: int, limits: StepLimits
    ) -> Bounds:
        """Signed bounds on the first three derivatives, ``reach`` segments from ``s1``."""
        n = path.n_axes
        lo1, lo2, lo3 = [math.inf] * n, [math.inf] * n, [math.inf] * n
        hi1, hi2, hi3 = [-math.inf] * n, [-math.inf] * n, [-math.inf] * n
        newest, offset = path.newest, path.offset
        first = max(math.floor(s1), offset + 3)
        end = math.floor(s1) + reach
        for m in range(first, min(end, newest)):
            a1, b1, a2, b2, a3, _ = self._bounds.at(self._cache, path, m)
            for i in range(n):
                lo1[i], hi1[i] = min(lo1[i], a1[i]), max(hi1[i], b1[i])
                lo2[i], hi2[i] = min(lo2[i], a2[i]), max(hi2[i], b2[i])
                lo3[i], hi3[i] = min(lo3[i], a3[i]), max(hi3[i], a3[i])
        if end >= newest and newest - 2 >= offset:
            # beyond the newest sample: a desired that uses no more of the limits than so far,
            # from the slope and bend of its newest samples
            samples = path.samples
            q0, q1, q2 = samples[newest - 2 - offset], samples[newest - 1 - offset], samples[-1]
            d = float(end - newest + 1)
            share = min(path.share, _MOST_SHARE)
            jerk_share = min(path.jerk_share, _MOST_SHARE)
            for i in range(n):
                acc = share * limits.acc_check[i]
                jerk = jerk_share * limits.jerk_check[i]
                slope, bend = q2[i] - q1[i], q2[i] - 2.0 * q1[i] + q0[i]
                grown = 0.5 * jerk * d * d
                lo1[i] = min(lo1[i], slope, slope + max(bend * d - grown, -acc * d))
                hi1[i] = max(hi1[i], slope, slope + min(bend * d + grown, acc * d))
                lo2[i] = min(lo2[i], max(-acc, bend - jerk * d))
                hi2[i] = max(hi2[i], min(acc, bend + jerk * d))
                lo3[i], hi3[i] = min(lo3[i], -jerk), max(hi3[i], jerk)
        for bounds in (lo1, lo2, lo3):  # no segment in reach: the path does not move
            for i, x in enumerate(bounds):
                if x == math.inf:
                    bounds[i] = 0.0
        for bounds in (hi1, hi2, hi3):
            for i, x in enumerate(bounds):
                if x == -math.inf:
                    bounds[i] = 0.0
        return lo1, hi1, lo2, hi2, lo3, hi3


class _Room:
    """The room a change of speed has (module docstring), from signed bounds on the path.

    Per axis ``c'`` in ``[l1, h1]``, ``c''`` in ``[l2, h2]``, ``c'''`` in ``[l3, h3]`` over the
    stretch the change can reach, at speeds ``0 <= sigma <= u``: the terms take the signs they
    have there, so braking on an axis the program accelerates (or driving on one it brakes)
    gets the room the program leaves on that side.
    """

    __slots__ = ("_axes",)

    def __init__(self, bounds: Bounds, limits: StepLimits) -> None:
        lo1, hi1, lo2, hi2, lo3, hi3 = bounds
        self._axes = [
            axis
            for axis in zip(lo1, hi1, lo2, hi2, lo3, hi3, limits.acc_target, limits.jerk_target)
            if any(axis[:6])
        ]

    def acceleration(self, u: float, sign: float) -> float:
        """Largest ``|alpha|`` of the sign ``sign`` at speeds up to ``u``.

        Within the acceleration room, and using at most half of the jerk room for
        ``3 c'' sigma alpha``.
        """
        best = _FREE
        u2 = u * u
        for l1, h1, l2, h2, l3, h3, a, j in self._axes:
            low, high = min(l2, 0.0) * u2, max(h2, 0.0) * u2  # c'' sigma^2
            if sign > 0.0:  # c' alpha within [l1 alpha, h1 alpha]
                if h1 > 0.0:
                    best = min(best, max(a - high, 0.0) / h1)
                if l1 < 0.0:
                    best = min(best, max(a + low, 0.0) / -l1)
            else:
                if l1 < 0.0:
                    best = min(best, max(a - high, 0.0) / -l1)
                if h1 > 0.0:
                    best = min(best, max(a + low, 0.0) / h1)
            bend = max(-l2, h2)
            if bend > 0.0 and u > 0.0:
                third = max(-l3, h3)
                best = min(best, max(j - third * u2 * u, 0.0) / (6.0 * bend * u))
        return best

    def jerk(self, u: float, alpha_low: float, alpha_high: float, sign: float) -> float:
        """Largest ``|zeta|`` of the sign ``sign`` at speeds up to ``u``, ``alpha`` in between."""
        best = _FREE
        u3 = u * u * u
        for l1, h1, l2, h2, l3, h3, _, j in self._axes:
            corners = (l2 * alpha_low, l2 * alpha_high, h2 * alpha_low, h2 * alpha_high)
            low = min(l3, 0.0) * u3 + 3.0 * u * min(min(corners), 0.0)  # c''' s^3 + 3 c'' s a
            high = max(h3, 0.0) * u3 + 3.0 * u * max(max(corners), 0.0)
            if sign > 0.0:  # c' zeta within [l1 zeta, h1 zeta]
                if h1 > 0.0:
                    best = min(best, max(j - high, 0.0) / h1)
                if l1 < 0.0:
                    best = min(best, max(j + low, 0.0) / -l1)
            else:
                if l1 < 0.0:
                    best = min(best, max(j - high, 0.0) / -l1)
                if h1 > 0.0:
                    best = min(best, max(j + low, 0.0) / h1)
        return best

    def release_rate(self, u: float, alpha: float) -> float:
        """Largest change per cycle that takes ``alpha`` back towards 0 at speeds up to ``u``."""
        if alpha > 0.0:
            return self.jerk(u, 0.0, alpha, -1.0)
        return self.jerk(u, alpha, 0.0, 1.0)
