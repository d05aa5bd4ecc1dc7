"""Joint limits: SI at the boundary, per-step units inside (paper appendix, eqs. 23-26)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from pathstop._validation import FloatArray, as_float_array, as_per_axis, check_finite
from pathstop.errors import InvalidInputError

__all__ = ["Limits", "MIN_CYCLE_TIME", "MAX_CYCLE_TIME", "PER_STEP_CYCLE_TIME"]

MIN_CYCLE_TIME = 1e-4
"""Shortest cycle time accepted [s] (0.1 ms, 10 kHz)."""

PER_STEP_CYCLE_TIME = 2.0**-10
"""Cycle time [s] of :meth:`Limits.from_per_step` by default: about 1 ms, and a power of two,
so that per-step limits convert to SI and back without rounding."""

MAX_CYCLE_TIME = 0.1
"""Longest cycle time accepted [s] (100 ms, 10 Hz): a value above it is most likely a cycle
time in milliseconds given where seconds are meant."""


@dataclass(frozen=True, init=False)
class Limits:
    """Per-axis acceleration and jerk limits, optional velocity and position limits, the cycle time.

    Parameters
    ----------
    max_acceleration
        Maximum absolute joint acceleration per axis in [rad/s^2] (or [m/s^2] for a linear
        axis). Shape ``(n_axes,)``; a scalar needs ``n_axes``.
    max_jerk
        Maximum absolute joint jerk per axis in [rad/s^3]. Shape ``(n_axes,)``.
    cycle_time
        Sampling period ``T0`` of the controller in [s], for example 0.004 for 250 Hz; it must
        lie in [:data:`MIN_CYCLE_TIME`, :data:`MAX_CYCLE_TIME`] (0.1 ms to 100 ms).
    n_axes
        Number of axes, only needed when both limits are scalars.
    max_velocity
        Optional maximum absolute joint velocity per axis in [rad/s] (or [m/s]), shape
        ``(n_axes,)`` or a scalar for every axis. ``None`` (default): no velocity limit.
    position_limits
        Optional joint range per axis in [rad] (or [m]), shape ``(n_axes, 2)``: ``[min, max]``
        per row, ``min < max``. ``None`` (default): no position limit.

    Notes
    -----
    The methods work in per-step units, as the paper's appendix does: with backward differences
    ``v(k) = q(k) - q(k-1)``, ``a(k) = v(k) - v(k-1)`` and ``j(k) = a(k) - a(k-1)``, the limits
    become ``abar = max_acceleration * T0**2`` and ``jbar = max_jerk * T0**3``. A controller such
    as the KUKA KRC4 checks exactly these differences. The velocity limit becomes
    ``vbar = max_velocity * T0`` per step, checked on ``|v(k)|``; positions are checked as they
    are. A :class:`~pathstop.Stopper` never commands a position outside ``position_limits`` nor
    a step faster than ``vbar``.
    """

    max_acceleration: FloatArray
    max_jerk: FloatArray
    cycle_time: float
    abar: FloatArray = field(repr=False)
    jbar: FloatArray = field(repr=False)
    max_velocity: FloatArray | None = None
    position_limits: FloatArray | None = None
    vbar: FloatArray | None = field(repr=False, default=None)

    def __init__(
        self,
        max_acceleration: Any,
        max_jerk: Any,
        cycle_time: float,
        n_axes: int | None = None,
        max_velocity: Any = None,
        position_limits: Any = None,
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
        if not MIN_CYCLE_TIME <= t <= MAX_CYCLE_TIME:
            raise InvalidInputError(
                f"cycle_time is in seconds and must lie in [{MIN_CYCLE_TIME:g}, "
                f"{MAX_CYCLE_TIME:g}] s (0.1 ms to 100 ms), got {t:g} s"
                + (f"; for {t:g} ms pass {t / 1000.0:g}" if t >= 1.0 else "")
            )
        for name, value in (
            ("max_acceleration", acc),
            ("max_jerk", jerk),
            ("abar", acc * t**2),
            ("jbar", jerk * t**3),
        ):
            value.setflags(write=False)
            object.__setattr__(self, name, value)
        object.__setattr__(self, "cycle_time", t)
        n = acc.size
        vel: FloatArray | None = None
        vbar: FloatArray | None = None
        if max_velocity is not None:
            vel = as_per_axis(max_velocity, "max_velocity", n)
            for axis, value in enumerate(vel):
                if value <= 0.0:
                    raise InvalidInputError(
                        f"max_velocity of axis {axis} must be positive, got {value}"
                    )
            vbar = vel * t
            vel.setflags(write=False)
            vbar.setflags(write=False)
        ranges: FloatArray | None = None
        if position_limits is not None:
            ranges = as_float_array(position_limits, "position_limits")
            if ranges.ndim == 1 and ranges.size == 2 and n == 1:
                ranges = ranges.reshape(1, 2)
            if ranges.shape != (n, 2):
                raise InvalidInputError(
                    f"position_limits must have shape ({n}, 2), one [min, max] per axis, "
                    f"got shape {ranges.shape}"
                )
            check_finite(ranges, "position_limits")
            for axis, (low, high) in enumerate(ranges.tolist()):
                if not low < high:
                    raise InvalidInputError(
                        f"position_limits of axis {axis} must have min < max, got [{low}, {high}]"
                    )
            ranges.setflags(write=False)
        object.__setattr__(self, "max_velocity", vel)
        object.__setattr__(self, "vbar", vbar)
        object.__setattr__(self, "position_limits", ranges)

    @property
    def n_axes(self) -> int:
        """Number of axes."""
        return int(self.max_acceleration.size)

    @property
    def has_motion_range(self) -> bool:
        """True if a velocity or a position limit is set."""
        return self.vbar is not None or self.position_limits is not None

    @classmethod
    def from_per_step(cls, abar: Any, jbar: Any, cycle_time: float = PER_STEP_CYCLE_TIME) -> Limits:
        """Build limits from per-step values ``abar`` [rad/step^2] and ``jbar`` [rad/step^3].

        ``cycle_time`` [s] sets the SI values ``abar / T0**2`` and ``jbar / T0**3``; the default,
        :data:`PER_STEP_CYCLE_TIME` (a power of two), gives back ``abar`` and ``jbar`` exactly.
        """
        abar_array = as_per_axis(abar, "abar")
        jbar_array = as_per_axis(jbar, "jbar", abar_array.size)
        return cls(abar_array / cycle_time**2, jbar_array / cycle_time**3, cycle_time)

    @classmethod
    def for_robot(
        cls,
        robot: Any,
        path: str | Path,
        cycle_time: float | None = None,
        motion_limits: bool = True,
    ) -> Limits:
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
        motion_limits
            Also take the robot's velocity limits (``max_velocity`` [rad/s]) and position range
            (``lower``, ``upper`` [rad]) where it states them (a URDF does) and the file does
            not: every command then keeps them (:class:`Limits`). ``False``: acceleration and
            jerk only.
        """
        from pathstop.input_files import read_limits

        names = getattr(robot, "joint_names", None)
        if names is None:
            raise InvalidInputError(
                f"robot must name its joints (joint_names), got {type(robot).__name__}"
            )
        limits = read_limits(path, cycle_time, tuple(str(name) for name in names))
        if not motion_limits:
            return limits
        velocity = limits.max_velocity
        if velocity is None:
            velocity = _finite_per_axis(getattr(robot, "max_velocity", None), limits.n_axes)
        positions = limits.position_limits
        lower = _finite_per_axis(getattr(robot, "lower", None), limits.n_axes)
        upper = _finite_per_axis(getattr(robot, "upper", None), limits.n_axes)
        if positions is None and lower is not None and upper is not None:
            positions = np.stack([lower, upper], axis=1)
        return Limits(
            limits.max_acceleration,
            limits.max_jerk,
            limits.cycle_time,
            max_velocity=velocity,
            position_limits=positions,
        )

    def scaled(self, factor: float) -> Limits:
        """Return these limits with acceleration and jerk multiplied by ``factor``.

        Velocity and position limits are kept as they are.
        """
        return Limits(
            self.max_acceleration * factor,
            self.max_jerk * factor,
            self.cycle_time,
            max_velocity=self.max_velocity,
            position_limits=self.position_limits,
        )


def _finite_per_axis(values: Any, n_axes: int) -> FloatArray | None:
    """``values`` as ``n_axes`` floats if it has that many and all are finite, else ``None``."""
    if values is None:
        return None
    array = np.asarray(values, dtype=np.float64).reshape(-1)
    if array.size != n_axes or not np.all(np.isfinite(array)):
        return None
    return array
