"""Braking that can always be held or eased off: stage 3b of ``"ali"``.

A braking step leaves the path parameter with a speed ``sigma`` [samples/step] and a
deceleration ``b = sigma(k-1) - sigma(k)`` [samples/step^2]. With the command on the path,
``q = c(s)``, axis ``i`` then has (the time-warp identities)

    acceleration  c_i'' sigma^2 - c_i' b
    jerk          c_i''' sigma^3 - 3 c_i'' sigma b + c_i' r,    r = b(k-1) - b(k),

where ``c'``, ``c''``, ``c'''`` are the first three derivatives of the curve the command runs
on (:mod:`pathstop.curve`) per sample. On a received segment ``c'`` and ``c''`` lie in the
intervals their Bernstein coefficients span (the convex-hull property: the bounds hold at every
``s`` of the segment, between the samples too, where the quintic bends more than the sample
differences show; the acceleration of a step shorter than a sample meets that). ``c'''`` is the
third difference of the samples: the jerk of a step is a third difference over three steps,
and where ``c''' sigma^3`` counts, at ``sigma`` near 1, that spans about three samples, over
which the curve's third derivative averages to it; pointwise the quintic's third derivative
reaches up to 21 times a jump of the third difference, and bounding it so would forbid braking
near every jerk switch of the desired. Beyond
the newest sample ``k`` a desired that uses at most the share ``phi`` of each acceleration
limit and ``psi`` of each jerk limit (the largest shares its received samples used,
``DesiredPath.share`` and ``DesiredPath.jerk_share``, or ``AliOptions.program_share`` where
that is larger) continues from the slope ``c'(k)`` and the bend ``c''(k)`` of its newest
samples; ``d`` samples on

    c''  lies in  [max(-phi A, c''(k) - psi J d), min(phi A, c''(k) + psi J d)],
    c'   lies in  c'(k) + [max(c''(k) d - psi J d^2 / 2, -phi A d),
                           min(c''(k) d + psi J d^2 / 2, phi A d)],
    |c'''| <= psi J.

A braking state is *recoverable* if one of two continuations keeps every axis within its
limits for every derivative in these intervals (the signs of ``c'`` and ``c''`` adding up the
worst way):

- **hold**: ``b`` held to standstill, ``sigma^2`` falling by ``2 b`` per sample travelled;
- **ease off**: ``b`` taken back as fast as every axis' jerk allows, then coasting (coasting at
  ``sigma <= 1`` keeps the limits on any path that keeps them itself). Taking back ``r`` adds
  ``c_i' r`` to the jerk of axis ``i``: on an axis whose slope has one sign that bounds ``r``
  from above (the jerk it adds) or from below (the jerk it takes off an axis the rest of the
  step's jerk pushes past its limit); the step takes the largest ``r`` of every bound, and the
  state is a dead end where no ``r`` meets them all.

Braking builds up through the axes whose jerk is softest; once it is built up they take as
long to let it go. A state that is not recoverable is a dead end waiting for the next bend of
the path: the step brakes as hard as the planner asks only where the state it leaves is
recoverable, else it takes the hardest braking below that which is (coasting, ``b = 0``,
always is).
"""

from __future__ import annotations

import math

from pathstop.curve import Segment, SegmentCache
from pathstop.path import DesiredPath

__all__ = ["SegmentBounds", "recoverable_braking"]

_BEYOND_GROWTH = 1.5
"""Spacing of the points beyond the newest sample where the bounds are checked: each is this
many times farther than the one before (the bounds grow smoothly with ``d``)."""
_BEYOND_REACH = 1e7
"""Farthest point beyond the newest sample checked [samples]: beyond any stop's travel."""
_BISECTIONS = 12
"""Halvings of the braking between coasting and the planner's: within ``2**-12`` of it."""
_EASE_STEPS = 100_000
"""Most steps the ease-off is followed; one that takes longer counts as not recoverable."""
_MOST_SHARE = 0.999
"""The largest share of a limit the path beyond the newest sample is taken to use: the braking
needs the rest at full speed (with the whole limit no braking state is recoverable there, and a
stop would not begin)."""
_ROUNDING = 1e-9
"""Relative slack on the limits in these checks: rounding, not margin (the step itself is
checked exactly by stage 2)."""

Bounds = tuple[list[float], list[float], list[float], list[float], list[float], list[float]]
"""Per axis ``(lo1, hi1, lo2, hi2, lo3, hi3)``: ``lo_n <= c^(n) <= hi_n`` [rad/sample^n]
(``lo3 = hi3``, the third difference of the samples)."""


class SegmentBounds:
    """The intervals of ``c'``, ``c''``, ``c'''`` over each received segment, made once each.

    ``at(cache, path, m)``: over segment ``m`` (``m <= s <= m + 1``) of the curve, the least
    and the greatest Bernstein coefficient of ``c'`` and of ``c''``, and the third difference
    of the samples at ``m`` for ``c'''``, per axis.
    """

    __slots__ = ("_rows", "_revision")

    def __init__(self) -> None:
        self._rows: dict[int, Bounds] = {}
        self._revision = -1

    def clear(self) -> None:
        """Forget every row (a new stop)."""
        self._rows.clear()

    def at(self, cache: SegmentCache, path: DesiredPath, m: int) -> Bounds:
        """The bounds over segment ``m`` (``path.offset + 3 <= m < path.newest``)."""
        if path.revision != self._revision:
            self._rows.clear()
            self._revision = path.revision
        row = self._rows.get(m)
        if row is None:
            off, samples = path.offset, path.samples
            q0, q1, q2, q3 = (samples[m - 2 - off], samples[m - 1 - off], samples[m - off],
                              samples[m + 1 - off])  # fmt: skip
            third = [d - 3.0 * c + 3.0 * b - a for a, b, c, d in zip(q0, q1, q2, q3)]
            row = _segment_bounds(cache.get(path, m), third)
            self._rows[m] = row
        return row


def _segment_bounds(coefficients: Segment, third: list[float]) -> Bounds:
    """Bounds of ``c'`` and ``c''`` over ``q(m + t) = sum c_n t^n``, ``0 <= t <= 1``, and ``c'''``.

    ``c'`` and ``c''`` lie between the least and the greatest of their Bernstein coefficients;
    ``c'''`` is taken as ``third``, the third difference of the samples (module docstring).
    """
    _, c1, c2, c3, c4, c5 = coefficients
    lo1, hi1, lo2, hi2 = [], [], [], []
    for a1, a2, a3, a4, a5 in zip(c1, c2, c3, c4, c5):
        # c'(t) = a1 + 2 a2 t + 3 a3 t^2 + 4 a4 t^3 + 5 a5 t^4, degree 4
        first = (a1, a1 + 0.5 * a2, a1 + a2 + 0.5 * a3, a1 + 1.5 * a2 + 1.5 * a3 + a4,
                 a1 + 2.0 * a2 + 3.0 * a3 + 4.0 * a4 + 5.0 * a5)  # fmt: skip
        # c''(t) = 2 a2 + 6 a3 t + 12 a4 t^2 + 20 a5 t^3, degree 3
        second = (2.0 * a2, 2.0 * a2 + 2.0 * a3, 2.0 * a2 + 4.0 * a3 + 4.0 * a4,
                  2.0 * a2 + 6.0 * a3 + 12.0 * a4 + 20.0 * a5)  # fmt: skip
        lo1.append(min(first))
        hi1.append(max(first))
        lo2.append(min(second))
        hi2.append(max(second))
    return lo1, hi1, lo2, hi2, third, third


def _worst_acceleration(
    lo1: float, hi1: float, lo2: float, hi2: float, speed2: float, b: float
) -> float:
    """The largest ``|c'' speed2 - c' b|`` over ``c'`` in ``[lo1, hi1]``, ``c''`` in ``[lo2, hi2]``.

    ``speed2 = sigma^2 >= 0`` and ``b > 0``: the expression grows with ``c''`` and falls with
    ``c'``, so its extremes are at two corners of the box.
    """
    return max(abs(hi2 * speed2 - lo1 * b), abs(lo2 * speed2 - hi1 * b))


def _rests(sigma: float, b: float, steepest: list[float], jerk: list[float]) -> bool:
    """The speed ``sigma`` covers letting go of ``b`` at the jerk limits on slopes ``steepest``."""
    rate = min((j / v for j, v in zip(jerk, steepest) if v > 0.0), default=math.inf)
    return sigma >= b * b / (2.0 * rate)


def recoverable_braking(
    bounds: SegmentBounds,
    cache: SegmentCache,
    path: DesiredPath,
    s1: float,
    sigma1: float,
    braking: float,
    acc: list[float],
    jerk: list[float],
    share: float,
    jerk_share: float,
    margin: float = 0.0,
) -> float:
    """The hardest deceleration ``<= braking`` whose state is recoverable (module docstring).

    Parameters
    ----------
    bounds, cache, path
        The bounds of the received segments, the curve's segments, and the received samples.
    s1, sigma1
        Path parameter and speed of the step before [samples, samples/step].
    braking
        The planner's deceleration ``sigma1 - sigma`` [samples/step^2], ``> 0``.
    acc, jerk
        Per-step acceleration and jerk limits the braking aims at, per axis.
    share, jerk_share
        The share of each acceleration limit and of each jerk limit that the path beyond the
        newest sample uses at most (``AliOptions.program_share``, or the shares the received
        samples used, ``DesiredPath.share`` and ``DesiredPath.jerk_share``), each at most
        ``_MOST_SHARE``.
    margin
        ``AliOptions.viable_margin``: the share of each limit these continuations keep free
        (they follow ``s`` in continuous time, the step in steps).
    """
    keep = 1.0 - margin
    share = min(share, _MOST_SHARE)
    jerk_share = min(jerk_share, _MOST_SHARE)
    acc = [a * keep for a in acc]
    jerk = [j * keep for j in jerk]
    newest, offset, samples = path.newest, path.offset, path.samples
    if newest - 4 < offset:
        return braking  # too few samples to bound the path beyond them
    first = max(math.floor(s1), offset + 3)  # the segment the command is on
    received = [(m, bounds.at(cache, path, m)) for m in range(first, newest)]
    q0, q1, q2 = samples[newest - 2 - offset], samples[newest - 1 - offset], samples[-1]
    shared_acc = [share * a for a in acc]
    shared_jerk = [jerk_share * j for j in jerk]
    low_jerk = [-j for j in shared_jerk]
    slope = [c - b for b, c in zip(q1, q2)]
    bend = [min(max(c - 2.0 * b + a, -aa), aa) for a, b, c, aa in zip(q0, q1, q2, shared_acc)]

    def beyond(d: float) -> Bounds:
        """Bounds on ``c'``, ``c''``, ``c'''`` ``d`` samples beyond the newest one."""
        lo1, hi1, lo2, hi2 = [], [], [], []
        for v, a, j, aa in zip(slope, bend, shared_jerk, shared_acc):
            grown = 0.5 * j * d * d
            lo1.append(v + max(a * d - grown, -aa * d))
            hi1.append(v + min(a * d + grown, aa * d))
            lo2.append(max(-aa, a - j * d))
            hi2.append(min(aa, a + j * d))
        return lo1, hi1, lo2, hi2, low_jerk, shared_jerk

    far: list[tuple[float, Bounds]] = []
    d = 1.0
    while d < _BEYOND_REACH:
        far.append((newest + d, beyond(d)))
        d *= _BEYOND_GROWTH
    acc_top = [a * (1.0 + _ROUNDING) for a in acc]
    jerk_top = [j * (1.0 + _ROUNDING) for j in jerk]
    axes = range(len(acc))

    def holds(b: float) -> bool:
        """``b`` held, then let go at rest, keeps every axis within its limits.

        Letting go of ``b`` at the rate ``rate`` takes ``b**2 / (2 rate)`` of speed; near rest
        the rate is ``J / |c'|`` on every axis, so the speed must still cover that.
        """
        sigma = sigma1 - b
        s = s1 + sigma
        s2 = sigma * sigma
        steepest = [0.0] * len(acc)
        for points in (received, far):
            for m, (lo1, hi1, lo2, hi2, lo3, hi3) in points:
                x = m - s
                if x < -1.0:
                    continue  # behind the segment the command is on
                rest = s2 - 2.0 * b * x  # sigma^2 where the segment starts
                if rest <= 0.0:
                    return _rests(sigma, b, steepest, jerk)
                r = math.sqrt(rest)
                for i in axes:
                    steepest[i] = max(steepest[i], -lo1[i], hi1[i])
                    q2 = _worst_acceleration(lo1[i], hi1[i], lo2[i], hi2[i], rest, b)
                    q3 = max(abs(hi3[i] * rest * r - 3.0 * lo2[i] * r * b),
                             abs(lo3[i] * rest * r - 3.0 * hi2[i] * r * b))  # fmt: skip
                    if q2 > acc_top[i] or q3 > jerk_top[i]:
                        return False
        return _rests(sigma, b, steepest, jerk)

    def segment(m: int) -> Bounds:
        """The bounds over segment ``m``, received or beyond the newest sample."""
        if m < newest:
            return received[max(m, first) - first][1]
        return beyond(m - newest + 1.0)

    def eases_off(b: float) -> bool:
        """``b`` taken back as fast as the jerk limits allow keeps every axis within them."""
        sigma = sigma1 - b
        s = s1 + sigma
        for _ in range(_EASE_STEPS):
            if b <= 0.0:
                return True  # coasting from here keeps the limits
            lo1, hi1, lo2, hi2, lo3, hi3 = segment(math.floor(s))
            rate, least = math.inf, 0.0  # the release r this step: least <= r <= rate
            s2 = sigma * sigma
            for i in axes:
                q2 = _worst_acceleration(lo1[i], hi1[i], lo2[i], hi2[i], s2, b)
                top = hi3[i] * s2 * sigma - 3.0 * lo2[i] * sigma * b  # plus c' r
                bottom = lo3[i] * s2 * sigma - 3.0 * hi2[i] * sigma * b
                if q2 > acc_top[i]:
                    return False
                # c' r lies in [lo1 r, hi1 r] (r >= 0): each sign of the slope bounds r
                if hi1[i] > 0.0:
                    rate = min(rate, (jerk[i] - top) / hi1[i])
                elif hi1[i] < 0.0:
                    least = max(least, (jerk[i] - top) / hi1[i])
                elif top > jerk[i]:
                    return False
                if lo1[i] < 0.0:
                    rate = min(rate, (jerk[i] + bottom) / -lo1[i])
                elif lo1[i] > 0.0:
                    least = max(least, (-jerk[i] - bottom) / lo1[i])
                elif bottom < -jerk[i]:
                    return False
            rate = min(rate, b)
            if rate < least:
                return False  # no release within the jerk limits of every axis
            b -= rate
            sigma -= b
            if sigma <= 0.0:
                return False  # at rest with the braking still on
            s += sigma
        return False

    def recoverable(b: float) -> bool:
        return holds(b) or eases_off(b)

    if recoverable(braking):
        return braking
    lo, hi = 0.0, braking  # coasting is recoverable
    for _ in range(_BISECTIONS):
        mid = 0.5 * (lo + hi)
        if recoverable(mid):
            lo = mid
        else:
            hi = mid
    return lo
