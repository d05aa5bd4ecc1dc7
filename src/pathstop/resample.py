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
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from pathstop._validation import FloatArray, as_float_array, check_choice, check_finite
from pathstop.errors import InvalidInputError

__all__ = ["INTERPOLATIONS", "resample_program", "override_path_parameter", "spline_slopes"]

INTERPOLATIONS = ("cubic", "linear")
"""Interpolations between samples that :func:`resample_program` offers."""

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
