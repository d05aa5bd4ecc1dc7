"""Joint limits: SI at the boundary, per-step units inside (paper appendix, eqs. 23-26)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from pathstop._validation import FloatArray, as_float_array, as_per_axis
from pathstop.errors import InvalidInputError

__all__ = ["Limits"]


@dataclass(frozen=True, init=False)
class Limits:
    """Per-axis acceleration and jerk limits and the cycle time.

    Parameters
    ----------
    max_acceleration
        Maximum absolute joint acceleration per axis in [rad/s^2] (or [m/s^2] for a linear
        axis). Shape ``(n_axes,)``; a scalar needs ``n_axes``.
    max_jerk
        Maximum absolute joint jerk per axis in [rad/s^3]. Shape ``(n_axes,)``.
    cycle_time
        Sampling period ``T0`` of the controller in [s], for example 0.004 for 250 Hz.
    n_axes
        Number of axes, only needed when both limits are scalars.

    Notes
    -----
    The methods work in per-step units, as the paper's appendix does: with backward differences
    ``v(k) = q(k) - q(k-1)``, ``a(k) = v(k) - v(k-1)`` and ``j(k) = a(k) - a(k-1)``, the limits
    become ``abar = max_acceleration * T0**2`` and ``jbar = max_jerk * T0**3``. A controller such
    as the KUKA KRC4 checks exactly these differences.
    """

    max_acceleration: FloatArray
    max_jerk: FloatArray
    cycle_time: float
    abar: FloatArray = field(repr=False)
    jbar: FloatArray = field(repr=False)

    def __init__(
        self,
        max_acceleration: Any,
        max_jerk: Any,
        cycle_time: float,
        n_axes: int | None = None,
    ) -> None:
        acc = as_float_array(max_acceleration, "max_acceleration")
        jerk = as_float_array(max_jerk, "max_jerk")
        if n_axes is None:
            sizes = {a.size for a in (acc, jerk) if a.ndim == 1}
            if len(sizes) > 1:
                raise InvalidInputError(
                    f"max_jerk must have {acc.size} entries (one per axis, as max_acceleration), "
                    f"got {jerk.size}"
                )
            n_axes = sizes.pop() if sizes else None
            if n_axes is None and acc.ndim == 0 and jerk.ndim == 0:
                raise InvalidInputError("n_axes is required when both limits are scalars")
        acc = as_per_axis(acc, "max_acceleration", n_axes)
        jerk = as_per_axis(jerk, "max_jerk", n_axes)
        for name, values in (("max_acceleration", acc), ("max_jerk", jerk)):
            for axis, value in enumerate(values):
                if value <= 0.0:
                    raise InvalidInputError(f"{name} of axis {axis} must be positive, got {value}")
        t0 = as_float_array(cycle_time, "cycle_time")
        if t0.ndim != 0 or not np.isfinite(t0) or float(t0) <= 0.0:
            raise InvalidInputError(
                f"cycle_time must be a positive finite number, got {cycle_time!r}"
            )
        t = float(t0)
        for name, value in (
            ("max_acceleration", acc),
            ("max_jerk", jerk),
            ("abar", acc * t**2),
            ("jbar", jerk * t**3),
        ):
            value.setflags(write=False)
            object.__setattr__(self, name, value)
        object.__setattr__(self, "cycle_time", t)

    @property
    def n_axes(self) -> int:
        """Number of axes."""
        return int(self.max_acceleration.size)

    @classmethod
    def from_per_step(cls, abar: Any, jbar: Any, cycle_time: float = 1.0) -> Limits:
        """Build limits from per-step values ``abar`` [rad/step^2] and ``jbar`` [rad/step^3]."""
        abar_array = as_per_axis(abar, "abar")
        jbar_array = as_per_axis(jbar, "jbar", abar_array.size)
        return cls(abar_array / cycle_time**2, jbar_array / cycle_time**3, cycle_time)

    @classmethod
    def for_robot(cls, robot: Any, path: str | Path, cycle_time: float | None = None) -> Limits:
        """Acceleration and jerk limits of a robot from a limits file (a URDF states none).

        Parameters
        ----------
        robot
            A robot model with ``joint_names`` (:func:`pathstop.robots.from_urdf`,
            :class:`pathstop.KR16`); the limits come in its axis order.
        path
            JSON or YAML limits file (:func:`pathstop.input_files.read_limits`); its
            ``max_acceleration`` [rad/s^2] and ``max_jerk`` [rad/s^3] may map joint names to
            values, or list one value per joint in the robot's order.
        cycle_time
            Cycle time [s] if the file states none.
        """
        from pathstop.input_files import read_limits

        names = getattr(robot, "joint_names", None)
        if names is None:
            raise InvalidInputError(
                f"robot must name its joints (joint_names), got {type(robot).__name__}"
            )
        return read_limits(path, cycle_time, tuple(str(name) for name in names))

    def scaled(self, factor: float) -> Limits:
        """Return these limits with acceleration and jerk multiplied by ``factor``."""
        return Limits(self.max_acceleration * factor, self.max_jerk * factor, self.cycle_time)
