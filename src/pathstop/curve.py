"""A causal C2 curve through the desired samples: quintic Hermite with backward derivatives.

Between samples ``m`` and ``m + 1`` the curve is the quintic Hermite segment through ``q_d(m)``
and ``q_d(m + 1)`` whose first and second derivatives at both ends are the backward estimates

* ``T(m) = (11 q(m) - 18 q(m-1) + 9 q(m-2) - 2 q(m-3)) / 6`` [rad/sample] and
* ``C(m) = 2 q(m) - 5 q(m-1) + 4 q(m-2) - q(m-3)`` [rad/sample^2]

(samples before 0 equal sample 0). Segment ``m`` therefore depends only on samples up to
``m + 1``: once that sample has arrived the segment never changes (unless a sensor revises it),
the curve is causal and the newest segment needs no guess about the future. Adjacent segments
share ``T`` and ``C``, so the curve is C2: direction and curvature turn continuously, and a
braking step shorter than a sample no longer takes a sample's whole turn.
With straight segments (the paper's interpolation) the turn of a sample lands in one step; with
a C1 cubic its curvature still jumps at every sample, which shows as a jerk spike each time a
braking step crosses one.

Both estimates are exact for cubics, so the curve through the samples of a cubic is that cubic:
between its switches a jerk-limited desired keeps its own jerk between the samples too. A
second-order tangent, ``(3 q(m) - 4 q(m-1) + q(m-2)) / 2``, would give the curve through a
cubic's samples a third derivative from -9 to 21 times the cubic's within every segment.

Coefficients are plain floats, per axis: ``q(m + t) = c0 + c1 t + ... + c5 t^5`` for ``t`` in
``[0, 1]``.
"""

from __future__ import annotations

import math

from pathstop.path import DesiredPath

__all__ = ["Segment", "curvature", "segment", "SegmentCache", "tangent"]

Segment = tuple[list[float], list[float], list[float], list[float], list[float], list[float]]
"""Per-axis coefficients ``(c0, ..., c5)`` of one segment: ``q(m + t) = sum c_n t^n``."""


def tangent(path: DesiredPath, m: int) -> list[float]:
    """Backward tangent ``T(m) = (11 q(m) - 18 q(m-1) + 9 q(m-2) - 2 q(m-3)) / 6`` [rad/sample]."""
    off = path.offset
    samples = path.samples
    q0 = samples[m - off]
    q1 = samples[max(m - 1, 0) - off]
    q2 = samples[max(m - 2, 0) - off]
    q3 = samples[max(m - 3, 0) - off]
    return [(11.0 * a - 18.0 * b + 9.0 * c - 2.0 * d) / 6.0 for a, b, c, d in zip(q0, q1, q2, q3)]


def curvature(path: DesiredPath, m: int) -> list[float]:
    """Backward second derivative ``(2 q(m) - 5 q(m-1) + 4 q(m-2) - q(m-3))`` [rad/sample^2]."""
    off = path.offset
    samples = path.samples
    q0 = samples[m - off]
    q1 = samples[max(m - 1, 0) - off]
    q2 = samples[max(m - 2, 0) - off]
    q3 = samples[max(m - 3, 0) - off]
    return [2.0 * a - 5.0 * b + 4.0 * c - d for a, b, c, d in zip(q0, q1, q2, q3)]


def segment(path: DesiredPath, m: int) -> Segment:
    """Quintic Hermite coefficients ``(c0, ..., c5)`` of the segment from ``m`` to ``m + 1``."""
    off = path.offset
    p0 = path.samples[m - off]
    p1 = path.samples[m + 1 - off]
    v0, v1 = tangent(path, m), tangent(path, m + 1)
    a0, a1 = curvature(path, m), curvature(path, m + 1)
    c3, c4, c5 = [], [], []
    for i in range(len(p0)):
        d = p1[i] - p0[i]
        c3.append(10.0 * d - 6.0 * v0[i] - 4.0 * v1[i] - 1.5 * a0[i] + 0.5 * a1[i])
        c4.append(-15.0 * d + 8.0 * v0[i] + 7.0 * v1[i] + 1.5 * a0[i] - a1[i])
        c5.append(6.0 * d - 3.0 * v0[i] - 3.0 * v1[i] - 0.5 * a0[i] + 0.5 * a1[i])
    return (p0, v0, [0.5 * x for x in a0], c3, c4, c5)


class SegmentCache:
    """Segments by index, computed once; cleared when the path is revised."""

    __slots__ = ("_segments", "_revision", "_offset")

    def __init__(self) -> None:
        self._segments: dict[int, Segment] = {}
        self._revision = -1
        self._offset = -1

    def get(self, path: DesiredPath, m: int) -> Segment:
        """Segment ``m`` of ``path`` (from sample ``m`` to ``m + 1``)."""
        if path.revision != self._revision:
            self._segments.clear()
            self._revision = path.revision
        seg = self._segments.get(m)
        if seg is None:
            seg = segment(path, m)
            self._segments[m] = seg
            if len(self._segments) > 64:
                for old in sorted(self._segments)[:32]:
                    del self._segments[old]
        return seg

    def point(self, path: DesiredPath, s: float) -> list[float]:
        """Position on the curve at ``s`` [samples]: the newest sample at and beyond it."""
        k = path.newest
        m = math.floor(s)
        if m >= k:
            return list(path.samples[k - path.offset])
        c0, c1, c2, c3, c4, c5 = self.get(path, m)
        t = s - m
        return [
            a + t * (b + t * (c + t * (d + t * (e + t * f))))
            for a, b, c, d, e, f in zip(c0, c1, c2, c3, c4, c5)
        ]

    def forget(self, m: int) -> None:
        """Forget segment ``m`` (computed from a sample that was only predicted)."""
        self._segments.pop(m, None)

    def clear(self) -> None:
        """Forget every segment."""
        self._segments.clear()
