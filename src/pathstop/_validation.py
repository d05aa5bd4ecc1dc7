"""Conversion of user arrays at the public boundary, with errors that name field, axis and value."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pathstop.errors import InvalidInputError

FloatArray = NDArray[np.float64]


def as_float_array(value: Any, field: str) -> FloatArray:
    """Return ``value`` as a float64 array or raise :class:`InvalidInputError` naming ``field``.

    Floats and integers are accepted; booleans, strings, complex numbers and other objects are
    not (numpy would convert ``"12"`` or ``True`` silently).
    """
    try:
        raw = np.asarray(value)
        if raw.dtype.kind not in "fiu":
            raise TypeError(f"dtype {raw.dtype}")
        array = np.array(raw, dtype=np.float64)
    except (TypeError, ValueError) as error:
        raise InvalidInputError(
            f"{field} must be numeric (real floats or integers), got {value!r}"
        ) from error
    return array


def check_finite(array: FloatArray, field: str) -> None:
    """Raise if any entry of ``array`` is NaN or infinite, naming the first bad entry."""
    bad = np.argwhere(~np.isfinite(array))
    if bad.size:
        index = tuple(int(i) for i in bad[0])
        if array.ndim == 1:
            where = f"axis {index[0]}"
        elif array.ndim == 2:
            where = f"sample {index[0]}, axis {index[1]}"
        else:
            where = f"index {index}"
        raise InvalidInputError(f"{field} must be finite: {where} is {array[index]}")


def as_per_axis(value: Any, field: str, n_axes: int | None = None) -> FloatArray:
    """Return a finite 1-D per-axis array; a scalar is broadcast when ``n_axes`` is given."""
    array = as_float_array(value, field)
    if array.ndim == 0 and n_axes is not None:
        array = np.full(n_axes, float(array))
    if array.ndim != 1 or array.size == 0:
        raise InvalidInputError(
            f"{field} must be a non-empty 1-D sequence with one value per axis, "
            f"got shape {array.shape}"
        )
    if n_axes is not None and array.size != n_axes:
        raise InvalidInputError(
            f"{field} must have {n_axes} entries (one per axis), got {array.size}"
        )
    check_finite(array, field)
    return array


def as_trajectory(value: Any, field: str, n_axes: int) -> FloatArray:
    """Return a finite ``(N, n_axes)`` trajectory with ``N >= 1``."""
    array = as_float_array(value, field)
    if array.ndim == 1 and n_axes == 1:
        array = array.reshape(-1, 1)
    if array.ndim != 2 or array.shape[1] != n_axes or array.shape[0] == 0:
        raise InvalidInputError(
            f"{field} must have shape (N, {n_axes}) with N >= 1, got shape {array.shape}"
        )
    check_finite(array, field)
    return array


def check_choice(value: str, field: str, choices: Sequence[str]) -> str:
    """Raise unless ``value`` is one of ``choices``, listing them."""
    if value not in choices:
        raise InvalidInputError(
            f"unknown {field} {value!r}; available: {', '.join(repr(c) for c in choices)}"
        )
    return value


def check_index(value: Any, field: str, low: int, high: int) -> int:
    """Return ``value`` as an int in ``[low, high]`` or raise naming the range."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise InvalidInputError(f"{field} must be an integer, got {value!r}")
    if not low <= int(value) <= high:
        raise InvalidInputError(f"{field} must lie in [{low}, {high}], got {int(value)}")
    return int(value)


def check_fraction(value: Any, field: str) -> float:
    """Return ``value`` as a float in ``[0, 1]`` or raise naming ``field`` and the value."""
    if (
        isinstance(value, bool)
        or not isinstance(value, (int, float, np.integer, np.floating))
        or not 0.0 <= float(value) <= 1.0
    ):
        raise InvalidInputError(f"{field} must be a number in [0, 1], got {value!r}")
    return float(value)
