"""Speed override: replay a program slower by re-sampling it along its own path.

A program is a sequence of samples ``q_d(0..N-1)``, one per cycle. At a speed override
``0 < r <= 1`` the controller covers ``r`` samples of the program per cycle: cycle ``k`` of the
replayed program is the program at path parameter ``s(k) = r k`` (in samples), so the replayed
program follows the same path ``r`` times as fast and takes ``1/r`` times as many cycles. Between
samples the program has to be interpolated; two interpolations are offered:

``"cubic"`` (default)
    The clamped cubic spline through every sample, with zero slope at both ends (the project's
    convention: the program starts from rest, as samples before the first equal it, and is held
    at its last sample after the end). The spline is twice continuously differentiable, so the
    replayed velocity, acceleration and jerk scale as ``r``, ``r**2`` and ``r**3`` times the
    program's, up to the interpolation error, which is at most ``(5/384) h**4 max|q''''|`` for a
    program sampled from a smooth motion that starts and ends at rest (``h`` = cycle time).
``"linear"``
    The polyline through the samples (the paper's interpolation between samples). Every
    replayed sample lies exactly on the polyline, but the polyline turns all of its corners at
    the samples: with ``r < 1`` the steps that cross a sample carry the whole turn, so the
    replayed acceleration is about ``r`` (not ``r**2``) times the program's, concentrated in
    single steps, and the replayed jerk is of the order of the program's per-step acceleration,
    typically many times the jerk limit. Use it to reproduce the paper's geometry, not to
    simulate a real override.

With ``r = 1`` both return the program itself, bit for bit. Replayed samples at integer ``s``
are the program's samples, bit for bit, for any ``r``.

:func:`resample_in_time` samples a time-stamped program (a planned trajectory's points, at any
times) once per control cycle: with evenly spaced stamps it is :func:`resample_program` at the
override ``cycle_time / spacing``; otherwise the clamped cubic spline through the points at
their times, the same spline for knots of unequal spacing.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from pathstop._validation import FloatArray, as_float_array, check_choice, check_finite
from pathstop.errors import InvalidInputError

__all__ = [
    "INTERPOLATIONS",
    "resample_program",
    "resample_in_time",
    "override_path_parameter",
    "spline_slopes",
    "EVEN_SPACING_TOLERANCE",
]

INTERPOLATIONS = ("cubic", "linear")
"""Interpolations between samples that :func:`resample_program` offers."""

EVEN_SPACING_TOLERANCE = 1e-6
"""Relative spread of the time steps under which :func:`resample_in_time` calls them even."""

_END_TOLERANCE = 1e-9
"""A replayed ``s`` within this many samples of the program's end counts as the end."""


def _check_override(speed_override: Any) -> float:
    if isinstance(speed_override, bool) or not isinstance(
        speed_override, (int, float, np.floating, np.integer)
    ):
        raise InvalidInputError(
            f"speed_override must be a number in (0, 1], got {speed_override!r}"
        )
    value = float(speed_override)
    if not (math.isfinite(value) and 0.0 < value <= 1.0):
        raise InvalidInputError(f"speed_override must lie in (0, 1], got {speed_override!r}")
    return value


def override_path_parameter(n_samples: int, speed_override: float) -> FloatArray:
    """Path parameter ``s(k)`` [samples] of each cycle of the program replayed at an override.

    Parameters
    ----------
    n_samples
        Number of samples ``N >= 1`` of the program.
    speed_override
        Fraction ``r`` of the programmed speed, ``0 < r <= 1``.

    Returns
    -------
    numpy.ndarray
        ``s(k) = r k`` for ``k = 0 .. K`` with ``s(K) = N - 1`` exactly, where ``K`` is the
        first cycle with ``r K >= N - 1`` (the last step is shorter when ``(N - 1) / r`` is not
        an integer). Shape ``(K + 1,)``. For ``r = 1``, ``s(k) = k``.
    """
    override = _check_override(speed_override)
    if isinstance(n_samples, bool) or not isinstance(n_samples, (int, np.integer)):
        raise InvalidInputError(f"n_samples must be an integer, got {n_samples!r}")
    if n_samples < 1:
        raise InvalidInputError(f"n_samples must be at least 1, got {n_samples}")
    end = float(n_samples - 1)
    if override == 1.0:
        return np.arange(n_samples, dtype=np.float64)
    last = max(math.ceil(end / override - _END_TOLERANCE), 0)
    s = np.arange(last + 1, dtype=np.float64) * override
    s[-1] = end
    return s


def spline_slopes(q: FloatArray) -> FloatArray:
    """Slopes ``dq/ds`` [per sample] at every sample of the clamped cubic spline.

    Parameters
    ----------
    q
        Samples, shape ``(N, n_axes)``, unit spacing in ``s``.

    Returns
    -------
    numpy.ndarray
        Shape ``(N, n_axes)``; zero at both ends. The interior slopes solve the tridiagonal
        system ``m(j-1) + 4 m(j) + m(j+1) = 3 (q(j+1) - q(j-1))`` (continuity of the second
        derivative at every interior sample), by the Thomas algorithm.
    """
    n = q.shape[0]
    slopes = np.zeros_like(q)
    if n < 3:
        return slopes
    rhs = 3.0 * (q[2:] - q[:-2])  # rows j = 1 .. N-2; m(0) = m(N-1) = 0 drop out
    size = n - 2
    factor = np.empty(size)
    reduced = np.empty_like(rhs)
    factor[0] = 0.25
    reduced[0] = rhs[0] * 0.25
    for j in range(1, size):
        pivot = 4.0 - factor[j - 1]
        factor[j] = 1.0 / pivot
        reduced[j] = (rhs[j] - reduced[j - 1]) / pivot
    interior = slopes[1:-1]
    interior[-1] = reduced[-1]
    for j in range(size - 2, -1, -1):
        interior[j] = reduced[j] - factor[j] * interior[j + 1]
    return slopes


def resample_program(
    q_desired: Any, speed_override: float, interpolation: str = "cubic"
) -> FloatArray:
    """The program replayed at ``speed_override`` times its speed, one sample per cycle.

    Parameters
    ----------
    q_desired
        Program samples [rad], shape ``(N, n_axes)``, one per cycle.
    speed_override
        Fraction ``r`` of the programmed speed, ``0 < r <= 1``.
    interpolation
        ``"cubic"`` (clamped cubic spline through the samples, default) or ``"linear"``
        (polyline through the samples); see the module docstring for what each implies.

    Returns
    -------
    numpy.ndarray
        Replayed samples, shape ``(K + 1, n_axes)`` with ``K`` as in
        :func:`override_path_parameter` (``2N - 1`` rows for ``r = 0.5``). Row ``k`` is the
        program at ``s = r k``; rows at integer ``s`` are program samples bit for bit, and
        ``r = 1`` returns a copy of the program.
    """
    check_choice(interpolation, "interpolation", INTERPOLATIONS)
    q = as_float_array(q_desired, "q_desired")
    if q.ndim == 1:
        q = q.reshape(-1, 1)
    if q.ndim != 2 or q.shape[0] == 0 or q.shape[1] == 0:
        raise InvalidInputError(
            f"q_desired must have shape (N, n_axes) with N >= 1, got shape {q.shape}"
        )
    check_finite(q, "q_desired")
    s = override_path_parameter(q.shape[0], speed_override)
    if float(speed_override) == 1.0:  # s(k) = k: the program itself
        same: FloatArray = q.copy()
        return same
    segment = np.minimum(np.floor(s).astype(np.intp), q.shape[0] - 1)
    t = (s - segment)[:, None]
    on_sample = t[:, 0] == 0.0
    inner = np.flatnonzero(~on_sample)
    out = np.empty((s.size, q.shape[1]))
    out[on_sample] = q[segment[on_sample]]
    m = segment[inner]
    t_in = t[inner]
    q0, q1 = q[m], q[m + 1]
    if interpolation == "linear":
        out[inner] = q0 + t_in * (q1 - q0)
        return out
    slopes = spline_slopes(q)
    m0, m1 = slopes[m], slopes[m + 1]
    t2 = t_in * t_in
    t3 = t2 * t_in
    h00 = 2.0 * t3 - 3.0 * t2 + 1.0  # cubic Hermite basis on [0, 1]
    h10 = t3 - 2.0 * t2 + t_in
    h01 = -2.0 * t3 + 3.0 * t2
    h11 = t3 - t2
    out[inner] = h00 * q0 + h10 * m0 + h01 * q1 + h11 * m1
    result: FloatArray = out
    return result


def _time_spline_slopes(times: FloatArray, q: FloatArray) -> FloatArray:
    """Slopes ``dq/dt`` at the knots of the clamped cubic spline with knots at ``times``.

    Zero at both ends; the interior slopes solve, for knot spacings ``h``,
    ``h(j) m(j-1) + 2 (h(j-1) + h(j)) m(j) + h(j-1) m(j+1)
    = 3 (h(j) d(j-1) + h(j-1) d(j))`` with ``d(j) = (q(j+1) - q(j)) / h(j)`` (continuity of the
    second derivative), by the Thomas algorithm.
    """
    n = q.shape[0]
    slopes = np.zeros_like(q)
    if n < 3:
        return slopes
    h = np.diff(times)
    d = np.diff(q, axis=0) / h[:, None]
    lower, upper = h[1:], h[:-1]  # coefficients of m(j-1) and m(j+1), rows j = 1 .. n-2
    diagonal = 2.0 * (h[:-1] + h[1:])
    rhs = 3.0 * (h[1:, None] * d[:-1] + h[:-1, None] * d[1:])
    size = n - 2
    factor = np.empty(size)
    reduced = np.empty_like(rhs)
    factor[0] = upper[0] / diagonal[0]
    reduced[0] = rhs[0] / diagonal[0]
    for j in range(1, size):
        pivot = diagonal[j] - lower[j] * factor[j - 1]
        factor[j] = upper[j] / pivot
        reduced[j] = (rhs[j] - lower[j] * reduced[j - 1]) / pivot
    interior = slopes[1:-1]
    interior[-1] = reduced[-1]
    for j in range(size - 2, -1, -1):
        interior[j] = reduced[j] - factor[j] * interior[j + 1]
    return slopes


def resample_in_time(times: Any, q: Any, cycle_time: float) -> FloatArray:
    """A time-stamped program sampled once per control cycle, from its first stamp on.

    Parameters
    ----------
    times
        Time stamps [s] of the points, strictly increasing, shape ``(N,)``.
    q
        Positions [rad] at the stamps, shape ``(N, n_axes)``.
    cycle_time
        Control cycle [s].

    Returns
    -------
    numpy.ndarray
        Shape ``(K + 1, n_axes)``: row ``k`` is the program at ``times[0] + k * cycle_time``,
        ``K`` the first cycle at or past the last stamp, the last row the last point. With
        stamps evenly spaced by ``dt >= cycle_time`` (steps within
        :data:`EVEN_SPACING_TOLERANCE`), this is ``resample_program(q, cycle_time / dt)``;
        otherwise the clamped cubic spline (zero end velocities) through the points at their
        stamps, which for even stamps is the same curve.

    Raises
    ------
    InvalidInputError
        For stamps that are not finite or not strictly increasing, naming the first such index.
    """
    stamps = as_float_array(times, "times")
    points = as_float_array(q, "q")
    if points.ndim == 1:
        points = points.reshape(-1, 1)
    if stamps.ndim != 1 or points.ndim != 2 or stamps.size != points.shape[0]:
        raise InvalidInputError(
            f"times must have shape (N,) and q shape (N, n_axes), got {stamps.shape} and "
            f"{points.shape}"
        )
    if stamps.size < 2:
        raise InvalidInputError(f"a timed program needs at least 2 points, got {stamps.size}")
    check_finite(stamps, "times")
    check_finite(points, "q")
    period = as_float_array(cycle_time, "cycle_time")
    if period.ndim != 0 or not (math.isfinite(float(period)) and float(period) > 0.0):
        raise InvalidInputError(f"cycle_time must be a positive number, got {cycle_time!r}")
    t0 = float(period)
    steps = np.diff(stamps)
    bad = np.flatnonzero(~(steps > 0.0))
    if bad.size:
        index = int(bad[0]) + 1
        raise InvalidInputError(
            f"times[{index}] = {float(stamps[index])!r} s is not after times[{index - 1}] = "
            f"{float(stamps[index - 1])!r} s: stamps must be strictly increasing"
        )
    spacing = float(np.median(steps))
    if float(np.abs(steps - spacing).max()) <= EVEN_SPACING_TOLERANCE * spacing and (spacing >= t0):
        return resample_program(points, t0 / spacing if spacing > t0 else 1.0)
    relative = stamps - stamps[0]
    end = float(relative[-1])
    last = max(math.ceil(end / t0 - _END_TOLERANCE), 1)
    t = np.arange(last + 1, dtype=np.float64) * t0
    t[-1] = end
    segment = np.clip(np.searchsorted(relative, t, side="right") - 1, 0, stamps.size - 2)
    h = (relative[segment + 1] - relative[segment])[:, None]
    u = (t[:, None] - relative[segment][:, None]) / h
    slopes = _time_spline_slopes(relative, points)
    q0, q1 = points[segment], points[segment + 1]
    m0, m1 = slopes[segment] * h, slopes[segment + 1] * h
    u2 = u * u
    u3 = u2 * u
    out = (
        (2.0 * u3 - 3.0 * u2 + 1.0) * q0
        + (u3 - 2.0 * u2 + u) * m0
        + (-2.0 * u3 + 3.0 * u2) * q1
        + (u3 - u2) * m1
    )
    on_knot = u[:, 0] == 0.0
    out[on_knot] = q0[on_knot]
    out[-1] = points[-1]
    result: FloatArray = out
    return result
