"""Braking that can always be held or eased off: stage 3b of ``"ali"``, with ``program_share``.

A braking step leaves the path parameter with a speed ``sigma`` [samples/step] and a
deceleration ``b = sigma(k-1) - sigma(k)`` [samples/step^2]. With the command on the path,
``q = c(s)``, axis ``i`` then has (the time-warp identities)

    acceleration  c_i'' sigma^2 - c_i' b
    jerk          c_i''' sigma^3 - 3 c_i'' sigma b + c_i' r,    r = b(k-1) - b(k),

where ``c'``, ``c''``, ``c'''`` are the path's first, second and third differences per sample.
On received samples they are known; beyond the newest sample ``k`` a desired that uses at most
the share ``phi`` of each limit (``AliOptions.program_share``) is bounded, ``d`` samples on, by

    |c''| <= min(phi A, |c''(k)| + phi J d),   |c'''| <= phi J,
    |c'|  <= min(|c'(k)| + |c''(k)| d + phi J d^2 / 2, |c'(k)| + phi A d).

A braking state is *recoverable* if one of two continuations keeps every axis within its
limits on the received samples (exactly, with signs) and on every such continuation beyond
them (with the bounds, signs adding up the worst way):

- **hold**: ``b`` held to standstill, ``sigma^2`` falling by ``2 b`` per sample travelled;
- **ease off**: ``b`` taken back as fast as every axis' jerk allows, then coasting (coasting at
  ``sigma <= 1`` keeps the limits on any path that keeps them itself).

Braking builds up through the axes whose jerk is softest; once it is built up they take as
long to let it go. A state that is not recoverable is a dead end waiting for the next bend of
the path: the step brakes as hard as the planner asks only where the state it leaves is
recoverable, else it takes the hardest braking below that which is (coasting, ``b = 0``,
always is).
"""

from __future__ import annotations

import math

__all__ = ["PathDifferences", "recoverable_braking"]

_BEYOND_GROWTH = 1.5
"""Spacing of the points beyond the newest sample where the bounds are checked: each is this
many times farther than the one before (the bounds grow smoothly with ``d``)."""
_BEYOND_REACH = 1e7
"""Farthest point beyond the newest sample checked [samples]: beyond any stop's travel."""
_BISECTIONS = 12
"""Halvings of the braking between coasting and the planner's: within ``2**-12`` of it."""
_EASE_STEPS = 100_000
"""Most steps the ease-off is followed; one that takes longer counts as not recoverable."""
_ROUNDING = 1e-9
"""Relative slack on the limits in these checks: rounding, not margin (the step itself is
checked exactly by stage 2)."""

Differences = tuple[list[float], list[float], list[float]]


class PathDifferences:
    """First, second and third differences of the received samples, computed once each.

    ``at(path, m)``: ``c'(m) = q(m+1) - q(m)``, ``c''(m) = q(m+1) - 2 q(m) + q(m-1)``,
    ``c'''(m) = q(m+1) - 3 q(m) + 3 q(m-1) - q(m-2)`` [rad per sample^n], signed.
    """

    __slots__ = ("_rows", "_revision")

    def __init__(self) -> None:
        self._rows: dict[int, Differences] = {}
        self._revision = -1

    def clear(self) -> None:
        """Forget every row (a new stop)."""
        self._rows.clear()

    def at(self, samples: list[list[float]], offset: int, revision: int, m: int) -> Differences:
        """The differences at sample ``m`` (``offset + 2 <= m < newest``)."""
        if revision != self._revision:
            self._rows.clear()
            self._revision = revision
        row = self._rows.get(m)
        if row is None:
            q0, q1, q2, q3 = (samples[m - 2 - offset], samples[m - 1 - offset],
                              samples[m - offset], samples[m + 1 - offset])  # fmt: skip
            row = (
                [d - c for c, d in zip(q2, q3)],
                [d - 2.0 * c + b for b, c, d in zip(q1, q2, q3)],
                [d - 3.0 * c + 3.0 * b - a for a, b, c, d in zip(q0, q1, q2, q3)],
            )
            self._rows[m] = row
        return row


def _rests(sigma: float, b: float, steepest: list[float], jerk: list[float]) -> bool:
    """The speed ``sigma`` covers letting go of ``b`` at the jerk limits on slopes ``steepest``."""
    rate = min((j / v for j, v in zip(jerk, steepest) if v > 0.0), default=math.inf)
    return sigma >= b * b / (2.0 * rate)


def recoverable_braking(
    differences: PathDifferences,
    samples: list[list[float]],
    offset: int,
    revision: int,
    newest: int,
    s1: float,
    sigma1: float,
    braking: float,
    acc: list[float],
    jerk: list[float],
    share: float,
    margin: float = 0.0,
) -> float:
    """The hardest deceleration ``<= braking`` whose state is recoverable (module docstring).

    Parameters
    ----------
    s1, sigma1
        Path parameter and speed of the step before [samples, samples/step].
    braking
        The planner's deceleration ``sigma1 - sigma`` [samples/step^2], ``> 0``.
    acc, jerk
        Per-step acceleration and jerk limits the braking aims at, per axis.
    share
        ``AliOptions.program_share``: the share of each limit the path beyond the newest
        sample uses at most.
    margin
        ``AliOptions.viable_margin``: the share of each limit these continuations keep free
        (they run on sample differences, the step on the curve through the samples).
    """
    keep = 1.0 - margin
    acc = [a * keep for a in acc]
    jerk = [j * keep for j in jerk]
    if newest - 3 < offset:
        return braking  # too few samples to bound the path beyond them
    first = max(math.ceil(s1), offset + 2)
    received = [(m, differences.at(samples, offset, revision, m)) for m in range(first, newest)]
    q0, q1, q2 = samples[newest - 2 - offset], samples[newest - 1 - offset], samples[-1]
    slope = [abs(c - b) for b, c in zip(q1, q2)]
    bend = [abs(c - 2.0 * b + a) for a, b, c in zip(q0, q1, q2)]
    shared_acc = [share * a for a in acc]
    shared_jerk = [share * j for j in jerk]

    def beyond(d: float) -> Differences:
        """Bounds on ``|c'|, |c''|, |c'''|`` ``d`` samples beyond the newest one."""
        return (
            [
                min(v + a * d + 0.5 * j * d * d, v + aa * d)
                for v, a, j, aa in zip(slope, bend, shared_jerk, shared_acc)
            ],  # fmt: skip
            [min(aa, a + j * d) for a, j, aa in zip(bend, shared_jerk, shared_acc)],
            shared_jerk,
        )

    far: list[tuple[float, Differences]] = []
    d = 1.0
    while d < _BEYOND_REACH:
        far.append((newest + d, beyond(d)))
        d *= _BEYOND_GROWTH
    acc_top = [a * (1.0 + _ROUNDING) for a in acc]
    jerk_top = [j * (1.0 + _ROUNDING) for j in jerk]

    def holds(b: float) -> bool:
        """``b`` held, then let go at rest, keeps every axis within its limits.

        Letting go of ``b`` at the rate ``rate`` takes ``b**2 / (2 rate)`` of speed; near rest
        the rate is ``J / |c'|`` on every axis, so the speed must still cover that.
        """
        sigma = sigma1 - b
        s = s1 + sigma
        s2 = sigma * sigma
        steepest = [0.0] * len(acc)
        for exact, points in ((True, received), (False, far)):
            for m, (v, a, j) in points:
                x = m - s
                if x < -1.0:
                    continue  # behind the segment the command is on
                rest = s2 - 2.0 * b * x  # sigma^2 when the command gets there
                if rest <= 0.0:
                    return _rests(sigma, b, steepest, jerk)
                r = math.sqrt(rest)
                for i, vi in enumerate(v):
                    if abs(vi) > steepest[i]:
                        steepest[i] = abs(vi)
                for vi, ai, ji, a_top, j_top in zip(v, a, j, acc_top, jerk_top):
                    if exact:
                        q2 = abs(ai * rest - vi * b)
                        q3 = abs(ji * rest * r - 3.0 * ai * r * b)
                    else:
                        q2 = vi * b + ai * rest
                        q3 = ji * rest * r + 3.0 * ai * r * b
                    if q2 > a_top or q3 > j_top:
                        return False
        return _rests(sigma, b, steepest, jerk)

    def eases_off(b: float) -> bool:
        """``b`` taken back as fast as the jerk limits allow keeps every axis within them."""
        sigma = sigma1 - b
        s = s1 + sigma
        for _ in range(_EASE_STEPS):
            if b <= 0.0:
                return True  # coasting from here keeps the limits
            m = math.floor(s)
            if m < newest:
                # the segment the command is on (the last one, where s1 ran up to it)
                v, a, j = differences.at(samples, offset, revision, min(max(m, first), newest - 1))
                exact = True
            else:
                v, a, j = beyond(m - newest + 1.0)
                exact = False
            rate = math.inf
            s2 = sigma * sigma
            for vi, ai, ji, j_lim, a_top in zip(v, a, j, jerk, acc_top):
                if exact:
                    q2 = abs(ai * s2 - vi * b)
                    q3 = ji * s2 * sigma - 3.0 * ai * sigma * b  # plus vi * rate
                    room = j_lim - q3 if vi >= 0.0 else j_lim + q3
                    if abs(q3) > j_lim:
                        return False
                else:
                    q2 = vi * b + ai * s2
                    room = j_lim - (ji * s2 * sigma + 3.0 * ai * sigma * b)
                if q2 > a_top or room < 0.0:
                    return False
                if vi != 0.0:
                    rate = min(rate, room / abs(vi))
            b = max(b - rate, 0.0)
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
