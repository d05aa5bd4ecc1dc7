"""The desired-path buffer: the samples received so far, in per-step units.

The desired trajectory is a sequence of joint positions ``q_d(0), q_d(1), ...``, one per cycle.
The path parameter ``s`` is a real number in samples: ``s = m`` is sample ``m``. Samples are kept
as plain Python floats: the per-step code works on short vectors, where floats beat numpy calls.

Only a window of recent samples is kept, so that an online stopper runs for days in constant
memory: sample ``m`` is ``samples[m - offset]``. Methods index with absolute sample numbers, so
results never depend on how much was dropped.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

__all__ = ["DesiredPath", "KEEP_BEHIND", "point_to_segments"]

KEEP_BEHIND = 4
"""Samples kept before ``floor(s)``: context for curves through the samples."""

_TRIM_SLACK = 256  # drop old samples in batches of at least this many


def point_to_segments(
    q: list[float], samples: list[list[float]], first: int, last: int
) -> tuple[float, int]:
    """Distance from ``q`` to the polyline through ``samples[first..last]``; its nearest segment.

    Parameters
    ----------
    q
        A position [rad], ``n_axes`` floats.
    samples
        Positions [rad]; the polyline joins ``samples[m]`` and ``samples[m + 1]`` for
        ``first <= m < last`` (the point ``samples[first]`` when ``first == last``).
    first, last
        List indices, ``0 <= first <= last < len(samples)``.

    Returns
    -------
    distance, index
        Euclidean distance [rad] and the list index ``m`` of the nearest segment.
    """
    best = math.inf
    nearest = first
    for m in range(first, max(last, first + 1)):
        a = samples[m]
        b = samples[m + 1] if m < last else a
        rr = re = ee = 0.0
        for qi, ai, bi in zip(q, a, b):
            r = qi - ai
            e = bi - ai
            rr += r * r
            re += r * e
            ee += e * e
        t = re / ee if ee > 0.0 else 0.0
        t = 0.0 if t < 0.0 else 1.0 if t > 1.0 else t
        d2 = rr - t * (2.0 * re - t * ee)
        if d2 < best:
            best, nearest = d2, m
    return math.sqrt(best) if best > 0.0 else 0.0, nearest


class DesiredPath:
    """Samples ``q_d(offset..k)`` received so far.

    Parameters
    ----------
    n_axes
        Number of axes of every sample.
    """

    __slots__ = ("n_axes", "samples", "offset", "revision", "share", "jerk_share")

    def __init__(self, n_axes: int) -> None:
        self.n_axes = n_axes
        self.samples: list[list[float]] = []
        self.offset = 0  # absolute index of samples[0]
        self.revision = 0  # incremented whenever received samples are replaced
        self.share = 0.0
        """Largest share of an acceleration or jerk limit that a received sample used, its
        backward differences over the limits (kept by :class:`~pathstop.Stopper`, which knows
        them; samples forgotten included)."""
        self.jerk_share = 0.0
        """The same for the jerk limits alone (``<= share``)."""

    def count_shares(self, share: float, jerk_share: float) -> None:
        """Raise :attr:`share` and :attr:`jerk_share` to those of a sample taken."""
        if share > self.share:
            self.share = share
        if jerk_share > self.jerk_share:
            self.jerk_share = jerk_share

    def __len__(self) -> int:
        """Number of samples received, including those no longer kept."""
        return self.offset + len(self.samples)

    @property
    def newest(self) -> int:
        """Index ``k`` of the newest sample (-1 before the first)."""
        return self.offset + len(self.samples) - 1

    def sample(self, m: int) -> list[float]:
        """Sample ``q_d(m)``; ``m`` must not be older than the kept window."""
        return self.samples[m - self.offset]

    def predicted(self, cubic: bool = False) -> list[float]:
        """The next sample, extrapolated: the quadratic through the last three kept samples.

        It continues their velocity and acceleration; a desired trajectory within the limits
        differs from it by at most ``jbar`` (its third difference). With two samples kept the
        line through them, with one that sample. There must be at least one. With ``cubic``
        and four samples kept, the cubic through the last four: it also continues their jerk,
        and differs from a desired trajectory by the change of its jerk.
        """
        samples = self.samples
        last = samples[-1]
        if len(samples) < 2:
            return list(last)
        if len(samples) < 3:
            return [2.0 * a - b for a, b in zip(last, samples[-2])]
        if cubic and len(samples) >= 4:
            return [
                4.0 * a - 6.0 * b + 4.0 * c - d
                for a, b, c, d in zip(last, samples[-2], samples[-3], samples[-4])
            ]
        return [3.0 * a - 3.0 * b + c for a, b, c in zip(last, samples[-2], samples[-3])]

    def append(self, sample: list[float]) -> None:
        """Append the next sample (a list of ``n_axes`` finite floats)."""
        self.samples.append(sample)

    def extend_tail(self, tail: list[list[float]], received: int) -> None:
        """Record ``received`` new samples of which only the last ``len(tail)`` are given."""
        dropped = received - len(tail)
        if dropped > 0:
            self.offset += len(self.samples) + dropped
            self.samples = tail
        else:
            self.samples.extend(tail)

    def forget_before(self, m: int) -> None:
        """Allow samples older than ``m`` to be dropped (done in batches)."""
        excess = m - self.offset
        if excess >= _TRIM_SLACK:
            del self.samples[:excess]
            self.offset = m

    def replace(self, start: int, samples: Sequence[list[float]]) -> None:
        """Replace samples from index ``start`` on by ``samples`` (a sensor correction)."""
        begin = start - self.offset
        self.samples[begin : begin + len(samples)] = [list(s) for s in samples]
        self.revision += 1
