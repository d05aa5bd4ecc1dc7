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

The first-order terms leave out the discrete remainder: the ``alpha`` a cycle takes is one
whose release, followed with every command checked exactly, stays short of the target, and
every command is checked against the limits on its backward differences; where the planned one
fails, the step takes the feasible ``s`` nearest to it on the way to the step that keeps
``alpha`` (then to the one that keeps ``sigma``, then to the slowest and the fastest step the
cycle's bound allows: between samples that use the whole jerk limit the curve can exceed it at
the speed held and below). A step with none of these reports itself infeasible, and the
stopper brakes instead. A target set while the speed moves towards it faster than the limits
let it stop changing is passed, as little as they allow.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator

from pathstop.curve import SegmentCache
from pathstop.methods.ali.recoverable import Bounds, SegmentBounds
from pathstop.methods.base import StepLimits, violates
from pathstop.path import DesiredPath

__all__ = ["SpeedChange", "release_gain"]

_REACH_STEPS = 64
"""Most segments ahead of the command over which the path's derivatives bound a change of
speed: the bounds cover the rest of the change up to this far, and are taken again each cycle."""
_STEP_REACH = 3
"""Segments from the command's over which the path bounds the change of ``alpha`` in one cycle
(a step travels at most one sample, and the jerk of a step spans three)."""
_SPEED_LEVELS = 4
"""Speeds (equal parts of the highest) at which the room of each segment is taken: a release
is checked at the lowest level at or above the speed it has there."""
_RELEASE_STEPS = 400
"""Most cycles a release is followed; one that takes longer counts as leaving the room."""
_BISECTIONS = 30
"""Halvings in the search for ``alpha`` and for the nearest feasible ``s``."""
_EXACT_BISECTIONS = 12
"""Halvings in the exactly checked release: its nearest feasible steps and the ``alpha`` whose
release keeps the limits (within ``2**-12`` of the step's range)."""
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
    program_share
        ``AliOptions.program_share``: the share of each limit the desired may use beyond the
        newest sample, where that is more than its received samples have used (``None``: what
        they used). A program that starts at rest has used none at its first samples.
    """

    __slots__ = ("target", "_s", "_sigma", "_alpha", "_cache", "_bounds", "_rows", "_merged",
                 "_here", "_here_fresh", "_beyond_bounds", "_path_key",
                 "_program_share")  # fmt: skip

    def __init__(
        self,
        target: float,
        s_history: tuple[float, float, float],
        program_share: float | None = None,
    ) -> None:
        self.target = target
        self._program_share = program_share
        s1, s2, s3 = s_history
        self._s = s1
        self._sigma = s1 - s2
        self._alpha = self._sigma - (s2 - s3)
        self._cache = SegmentCache()
        self._bounds = SegmentBounds()
        # what is read again within a cycle and across cycles (_sync keeps it to the path as it
        # is; the limits are the stopper's, the same every cycle): the bounds of received
        # segments and their rooms with their neighbours, by index, until a revision; the room
        # of the segments a step from floor(s) lands on, by floor(s), until a revision where
        # they are received, else for this cycle; the bounds beyond the newest sample
        self._rows: dict[int, Bounds] = {}
        self._merged: dict[int, _Room] = {}
        self._here: dict[int, _Room] = {}
        self._here_fresh: dict[int, _Room] = {}
        self._beyond_bounds: _Beyond | None = None
        self._path_key: tuple[int, int, int, float, float] = (-1, -1, -1, 0.0, 0.0)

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
        self._sync(path, limits)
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
        self._sync(path, limits)
        s1, sigma1, alpha1 = self._s, self._sigma, self._alpha
        if self.settled:
            alpha = within = 0.0
        else:
            alpha, within = self._alpha_toward_target(path, (q1, v1, a1), s1, limits, last)
        sigma = self.target if alpha == self.target - sigma1 else max(sigma1 + alpha, 0.0)
        s = s1 + sigma
        if s > last:
            s, sigma = last, last - s1
        q = self.point(path, s)
        if violates(q, q1, v1, a1, limits):
            found = None
            # the room's alpha, then keep alpha, then keep sigma: short of the target first,
            # past it only where nothing short of it keeps the limits; last, the slowest and
            # the fastest step the room allows (between the samples the curve can take more of
            # a limit than the samples do where they use all of it, at any speed)
            low, high = s1 + min(sigma1, self.target), s1 + max(sigma1, self.target)
            candidates = (s1 + sigma1 + within, s1 + sigma1 + alpha1, s1 + sigma1)

            def keeps() -> Iterator[float]:
                yield from (min(max(x, low), high) for x in candidates)
                yield from candidates
                least, most, _, _ = self._jumps(path, s1, sigma1, alpha1, limits)  # only here
                yield from (s1 + sigma1 + least, s1 + sigma1 + most)

            for keep in keeps():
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
        bisections: int = _BISECTIONS,
    ) -> tuple[float, list[float]] | None:
        """The feasible ``s`` nearest to ``planned`` between it and ``keep``, if ``keep`` is one."""
        q = self.point(path, keep)
        if violates(q, q1, v1, a1, limits):
            return None
        good, good_q, bad = keep, q, planned
        for _ in range(bisections):
            mid = 0.5 * (good + bad)
            q = self.point(path, mid)
            if violates(q, q1, v1, a1, limits):
                bad = mid
            else:
                good, good_q = mid, q
        return good, good_q

    # ----------------------------------------------------------------------------------------

    def _alpha_toward_target(
        self,
        path: DesiredPath,
        command: tuple[list[float], list[float], list[float]],
        s1: float,
        limits: StepLimits,
        last: float,
    ) -> tuple[float, float]:
        """``alpha`` of this cycle, and the nearest one within the room if that is not.

        The first is the one whose fastest release ends at the target; it lies outside the room
        only where the room narrowed since the cycle before (the exact check then decides).
        ``command`` is the last command's ``(q, v, a)``; ``last`` the farthest ``s`` received.
        """
        target = self.target
        sigma1, alpha1 = self._sigma, self._alpha
        top = max(sigma1, target)
        whole = _Room(self._derivative_bounds(path, s1, _REACH_STEPS, limits), limits)
        room = whole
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
        low, high, jump_down, jump_up = self._jumps(path, s1, sigma1, alpha1, limits)

        # the release of each alpha, followed segment by segment over the stretch it reaches:
        # the room of each segment (with its neighbours: a step's jerk spans three samples) at
        # _SPEED_LEVELS speeds up to the change's highest, for the alphas this step can take
        box_low, box_high = min(low, 0.0), max(high, 0.0)
        first_m = math.floor(s1)
        rooms = self._segment_rooms(path, first_m, limits, whole)
        speeds = [top * (level + 1) / _SPEED_LEVELS for level in range(_SPEED_LEVELS)]
        known: dict[tuple[int, int, bool], tuple[float, float]] = {}

        def room_at(level: int, j: int, positive: bool) -> tuple[float, float]:
            """Largest |alpha| and release rate of the sign, at segment ``j`` and a level."""
            key = (level, j, positive)
            found = known.get(key)
            if found is None:
                room, u = rooms(j), speeds[level]
                if positive:  # alpha > 0, released by zeta < 0
                    found = room.acceleration(u, 1.0), room.jerk(u, box_low, box_high, -1.0)
                else:
                    found = room.acceleration(u, -1.0), room.jerk(u, box_low, box_high, 1.0)
                known[key] = found
            return found

        far = _REACH_STEPS - 1
        last_level = _SPEED_LEVELS - 1
        per_level = _SPEED_LEVELS / top if top > 0.0 else 0.0

        def level_of(sigma: float, a: float) -> int:
            """The speed level of a step from ``sigma`` by ``a``: this step's and the last's."""
            return min(max(math.ceil(max(sigma, sigma + a) * per_level) - 1, 0), last_level)

        released: dict[float, tuple[float, bool]] = {}

        def release(alpha: float) -> tuple[float, bool]:
            """Speed change of ``alpha`` and its release; whether it keeps the room and v >= 0."""
            found = released.get(alpha)
            if found is None:
                found = released[alpha] = follow(alpha)
            return found

        def follow(alpha: float) -> tuple[float, bool]:
            if alpha == 0.0:
                return 0.0, True
            positive = alpha > 0.0
            a, sigma, s, gain = alpha, sigma1, s1, 0.0
            for _ in range(_RELEASE_STEPS):
                level = level_of(sigma, a)
                sigma += a
                gain += a
                s += sigma
                if sigma < 0.0:
                    return gain, False
                j = min(math.floor(s) - first_m, far)
                most, rate = room_at(level, j, positive)
                if abs(a) > most:
                    return gain, False
                if a == 0.0:
                    return gain, True
                if rate <= 0.0:
                    return gain, False
                a = _let_go(a, rate)
            return gain, False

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

        def exact(t: float) -> bool:
            """True if the release of ``sign * t``, every command checked exactly, stays short.

            The room's terms are first order: where the path bends hard the exact jerk of a
            step is larger, and a release planned to the room's edge would pass the target.
            """
            return self._exact_release(path, command, s1, sign * t, sign, limits, last, rates)

        def rates(s: float, sigma: float, a: float) -> float:
            """The release rate the cycle at ``s`` allows: its segment's, and the step's own."""
            planned = room_at(level_of(sigma, a), min(math.floor(s) - first_m, far), a > 0.0)[1]
            _, _, fall, rise = self._jumps(path, s, sigma, a, limits)
            return min(planned, fall if a > 0.0 else rise)

        if (
            alpha1 - jump_down <= gap <= alpha1 + jump_up
            and keeps(sign * gap)
            and (release(gap)[0] == gap)
            and exact(sign * gap)
        ):
            return gap, gap  # the target this cycle, and alpha back to 0 the next
        if keeps(t_back):
            t_in = t_back
        elif keeps(t_ahead) or keeps(0.5 * (t_back + t_ahead)):
            # keeping the room bounds t from one side or the other: find the edge
            inner = 0.5 * (t_back + t_ahead) if not keeps(t_ahead) else t_ahead
            t_in = _edge(inner, t_back, keeps, _BISECTIONS)
        else:  # beyond the room: alpha back to 0 as fast as the limits allow
            return 0.0, alpha1
        if not short(t_in):
            return self._landing(sign * t_in, gap, room, top, up), sign * t_in

        def allowed(t: float) -> bool:
            return keeps(t) and short(t)

        chosen = t_ahead if allowed(t_ahead) else _edge(t_in, t_ahead, allowed, _BISECTIONS)
        if chosen != t_in and not exact(chosen) and exact(t_in):
            chosen = _edge(t_in, chosen, exact, _EXACT_BISECTIONS)
        return sign * chosen, sign * chosen

    def _exact_release(
        self,
        path: DesiredPath,
        command: tuple[list[float], list[float], list[float]],
        s1: float,
        alpha: float,
        sign: float,
        limits: StepLimits,
        last: float,
        rate: Callable[[float, float, float], float],
    ) -> bool:
        """True if ``alpha`` and its release keep the limits exactly and end short of the target.

        ``sign`` is the direction of the change (+1 up to the target, -1 down to it).

        The release lets ``alpha`` go at the room's rate ``rate(s, sigma, alpha)`` each cycle,
        or, where that command exceeds a limit, at the nearest rate that does not, as the step
        does; it lands on the target where a slower release reaches it. Beyond ``last`` (the
        newest sample) the room's bounds alone decide; so does a first command that is not
        feasible (the step's own check handles it).
        """
        target = self.target
        q1, v1, a1 = command
        sigma, s, a = self._sigma, s1, alpha
        for count in range(_RELEASE_STEPS):
            held = a
            if count:
                if a == 0.0:
                    return True  # released, short of the target or on it
                r = rate(s, sigma, a)
                a = _let_go(a, r)
                if (sigma + a - target) * sign > 0.0:
                    return False  # past the target at the fastest release
                if (sigma + held - target) * sign >= 0.0 and abs(target - sigma) <= r:
                    a = target - sigma  # a slower release lands on it, and lets go the next
            planned = s + sigma + a
            if planned > last:
                return True
            q = self.point(path, planned)
            if violates(q, q1, v1, a1, limits):
                if count == 0:
                    return True
                keep = s + sigma + (held if (sigma + held - target) * sign <= 0.0
                                    else target - sigma)  # fmt: skip
                found = self._nearest_feasible(path, planned, keep, q1, v1, a1, limits,
                                               _EXACT_BISECTIONS)  # fmt: skip
                if found is None:
                    return False
                planned, q = found
                a = planned - s - sigma
            v = [x - y for x, y in zip(q, q1)]
            q1, v1, a1 = q, v, [x - y for x, y in zip(v, v1)]
            sigma += a
            s = planned
            if sigma < 0.0:
                return False
        return False

    def _jumps(
        self, path: DesiredPath, s1: float, sigma1: float, alpha1: float, limits: StepLimits
    ) -> tuple[float, float, float, float]:
        """The change of ``alpha`` this cycle allows: ``(low, high, down, up)``.

        From the room where the step lands (the segments it can reach), at the largest speed
        and ``alpha`` it can reach: ``alpha`` may fall by ``down`` and rise by ``up``; ``low``
        and ``high`` bound it first, at the last command's speed and ``alpha``.
        """
        m = math.floor(s1)
        here = self._here.get(m) or self._here_fresh.get(m)
        if here is None:
            here = _Room(self._derivative_bounds(path, s1, _STEP_REACH, limits), limits)
            received = path.offset + 3 <= m and m + _STEP_REACH < path.newest
            (self._here if received else self._here_fresh)[m] = here
        low = alpha1 - here.jerk(sigma1, alpha1, alpha1, -1.0)
        high = alpha1 + here.jerk(sigma1, alpha1, alpha1, 1.0)
        fastest = sigma1 + max(high, 0.0)
        return low, high, here.jerk(fastest, low, high, -1.0), here.jerk(fastest, low, high, 1.0)

    @staticmethod
    def _landing(near: float, gap: float, room: _Room, top: float, up: bool) -> float:
        """The ``alpha`` beyond ``near`` whose release at the room's rate ends at the target."""
        rate = room.release_rate(top, near)
        if rate <= 0.0:
            return 0.0  # no room to change the speed: hold it, as nearly as the limits allow
        if up:  # the largest alpha whose release gains no more than the gap
            return _edge(min(gap, 0.0), near, lambda x: release_gain(x, rate) <= gap, _BISECTIONS)
        return _edge(max(gap, 0.0), near, lambda x: release_gain(x, rate) > gap, _BISECTIONS)

    def _segment_rooms(
        self, path: DesiredPath, first: int, limits: StepLimits, whole: _Room
    ) -> Callable[[int], _Room]:
        """The room of segment ``first + j`` with its neighbours, for ``0 <= j < _REACH_STEPS``.

        The last one is ``whole``, the room of the whole stretch, which also covers everything
        beyond it. Rooms are made when first asked for; the bounds of a received segment, and
        the room of one whose neighbours are received too, are kept until the path is revised.
        """
        kept, kept_rooms = self._rows, self._merged
        for m in [m for m in kept if m < first - 1]:
            del kept[m]
            kept_rooms.pop(m + 1, None)
        newest = path.newest
        beyond = self._beyond()
        fresh: dict[int, Bounds] = {}  # rows that change with the newest sample
        made: dict[int, _Room] = {}

        def row(m: int) -> Bounds:
            found = kept.get(m) or fresh.get(m)
            if found is None:
                found = self._row(path, m, limits, beyond)
                if m + 1 < newest:
                    kept[m] = found  # received: it stays as it is until a revision
                else:
                    fresh[m] = found
            return found

        def room(j: int) -> _Room:
            if j >= _REACH_STEPS - 1:
                return whole
            m = first + j
            found = kept_rooms.get(m) or made.get(m)
            if found is None:
                a, b, c = row(m - 1), row(m), row(m + 1)
                merged = tuple(
                    list(map(min, a[n], b[n], c[n]))
                    if n % 2 == 0
                    else list(map(max, a[n], b[n], c[n]))
                    for n in range(6)
                )
                found = _Room(merged, limits)  # type: ignore[arg-type]
                if m + 2 < newest:  # its rows and its neighbours' are kept
                    kept_rooms[m] = found
                else:
                    made[m] = found
            return found

        return room

    def _sync(self, path: DesiredPath, limits: StepLimits) -> None:
        """Keep what is kept to the path as it is.

        A revision forgets it all; a new sample what depends on the newest one (the bounds
        beyond it, the rooms that reach it).
        """
        key = (path.revision, path.newest, path.offset, path.share, path.jerk_share)
        if key == self._path_key:
            return
        if path.revision != self._path_key[0]:
            self._rows.clear()
            self._merged.clear()
            self._here.clear()
        m = math.floor(self._s)
        for behind in [j for j in self._here if j < m - 2]:
            del self._here[behind]
        self._here_fresh.clear()
        self._beyond_bounds = _Beyond(path, limits, self._program_share)
        self._path_key = key

    def _beyond(self) -> _Beyond:
        """The bounds beyond the newest sample (made by :meth:`_sync`)."""
        assert self._beyond_bounds is not None
        return self._beyond_bounds

    def _row(self, path: DesiredPath, m: int, limits: StepLimits, beyond: _Beyond) -> Bounds:
        """Signed bounds over segment ``m`` alone (beyond the newest sample: up to its end)."""
        if path.offset + 3 <= m < path.newest:
            lo1, hi1, lo2, hi2, lo3, _ = self._bounds.at(self._cache, path, m)
            return lo1, hi1, lo2, hi2, lo3, lo3
        if m >= path.newest and beyond.ready:
            return beyond.at(float(m - path.newest + 1))
        return self._derivative_bounds(path, float(m), 1, limits)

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
            lo1, hi1 = list(map(min, lo1, a1)), list(map(max, hi1, b1))
            lo2, hi2 = list(map(min, lo2, a2)), list(map(max, hi2, b2))
            lo3, hi3 = list(map(min, lo3, a3)), list(map(max, hi3, a3))
        beyond = self._beyond()
        if end >= newest and beyond.ready:
            far = beyond.at(float(end - newest + 1))
            for bounds, other, pick in zip((lo1, hi1, lo2, hi2, lo3, hi3), far, (min, max) * 3):
                bounds[:] = list(map(pick, bounds, other))
        for bounds in (lo1, lo2, lo3):  # no segment in reach: the path does not move
            for i, x in enumerate(bounds):
                if x == math.inf:
                    bounds[i] = 0.0
        for bounds in (hi1, hi2, hi3):
            for i, x in enumerate(bounds):
                if x == -math.inf:
                    bounds[i] = 0.0
        return lo1, hi1, lo2, hi2, lo3, hi3


def _let_go(alpha: float, rate: float) -> float:
    """``alpha`` taken ``rate`` closer to 0, not past it."""
    return alpha - rate if alpha > rate else (alpha + rate if alpha < -rate else 0.0)


def _edge(good: float, bad: float, holds: Callable[[float], bool], halvings: int) -> float:
    """The ``x`` nearest ``bad`` between ``good`` (where ``holds``) and ``bad`` that holds."""
    for _ in range(halvings):
        mid = 0.5 * (good + bad)
        if holds(mid):
            good = mid
        else:
            bad = mid
    return good


def _slope_room(l1: float, h1: float, above: float, below: float, sign: float) -> float:
    """Largest ``x >= 0`` with ``c' sign x`` within ``[-below, above]`` for ``c'`` in ``[l1, h1]``.

    ``above`` and ``below`` are the room the rest of the term leaves up to the limit and down to
    minus it (less than 0 counts as none); a slope of one sign bounds one side only.
    """
    best = _FREE
    if sign > 0.0:
        if h1 > 0.0:
            best = min(best, max(above, 0.0) / h1)
        if l1 < 0.0:
            best = min(best, max(below, 0.0) / -l1)
    else:
        if l1 < 0.0:
            best = min(best, max(above, 0.0) / -l1)
        if h1 > 0.0:
            best = min(best, max(below, 0.0) / h1)
    return best


class _Beyond:
    """Bounds on the path beyond the newest sample, by distance from it.

    A desired that uses no more of the limits than the samples so far did (or ``stated``, the
    program's share, where that is more), from the slope and bend of its newest samples. With a
    stated share the bounds hold from the first sample on (at rest before it).
    """

    __slots__ = ("ready", "_axes")

    def __init__(self, path: DesiredPath, limits: StepLimits, stated: float | None = None) -> None:
        newest, offset = path.newest, path.offset
        self.ready = newest - 2 >= offset or (stated is not None and newest >= offset)
        self._axes: list[tuple[float, float, float, float]] = []
        if self.ready:
            samples = path.samples
            q2 = samples[-1]
            q1 = samples[newest - 1 - offset] if newest - 1 >= offset else q2
            q0 = samples[newest - 2 - offset] if newest - 2 >= offset else q1
            share, jerk_share = path.share, path.jerk_share
            if stated is not None:
                share, jerk_share = max(stated, share), max(stated, jerk_share)
            share, jerk_share = min(share, _MOST_SHARE), min(jerk_share, _MOST_SHARE)
            self._axes = [
                (c - b, c - 2.0 * b + a, share * acc, jerk_share * jerk)
                for a, b, c, acc, jerk in zip(q0, q1, q2, limits.acc_check, limits.jerk_check)
            ]

    def at(self, d: float) -> Bounds:
        """Bounds from the newest sample to ``d`` samples beyond it."""
        lo1, hi1, lo2, hi2, lo3, hi3 = [], [], [], [], [], []
        for slope, bend, acc, jerk in self._axes:
            grown = 0.5 * jerk * d * d
            lo1.append(min(slope, slope + max(bend * d - grown, -acc * d)))
            hi1.append(max(slope, slope + min(bend * d + grown, acc * d)))
            lo2.append(max(-acc, bend - jerk * d))
            hi2.append(min(acc, bend + jerk * d))
            lo3.append(-jerk)
            hi3.append(jerk)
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
            # c'' sigma^2 within [low, high], c' alpha within [l1 alpha, h1 alpha]
            low, high = min(l2, 0.0) * u2, max(h2, 0.0) * u2
            best = min(best, _slope_room(l1, h1, a - high, a + low, sign))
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
            best = min(best, _slope_room(l1, h1, j - high, j + low, sign))  # c' zeta
        return best

    def release_rate(self, u: float, alpha: float) -> float:
        """Largest change per cycle that takes ``alpha`` back towards 0 at speeds up to ``u``."""
        if alpha > 0.0:
            return self.jerk(u, 0.0, alpha, -1.0)
        return self.jerk(u, alpha, 0.0, 1.0)
