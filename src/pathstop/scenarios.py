"""The paper's two experiments (Section IV) on the KUKA KR 16-2, as desired joint trajectories.

Both scenarios are Cartesian LIN motions of the TCP in the vertical plane ``x = 1.0 m`` with the
tool pointing down (the workspace of the bundled data file), sampled at the data file's 250 Hz,
turned into joint samples by the closed-form inverse kinematics of :class:`~pathstop.KR16`.

Each LIN starts and ends at rest. Its speed along the line rises and falls with a smoothstep
profile ``v(u) = speed * (3 u^2 - 2 u^3)``: continuous acceleration, bounded jerk, so the desired
joint trajectory stays within the default acceleration and jerk limits (measured margins are in
``docs/experiments.md`` and checked by the tests).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from pathstop._validation import FloatArray, as_float_array
from pathstop.checks import LimitReport, check_limits
from pathstop.errors import InvalidInputError
from pathstop.kinematics import KR16
from pathstop.limits import Limits

__all__ = ["Scenario", "blended_lin", "sine_overlay", "smoothstep_distance"]


@dataclass(frozen=True)
class Scenario:
    """A desired trajectory of the KR 16-2 with the trigger step of its experiment.

    Attributes
    ----------
    name
        Short name (``"blend"`` or ``"sine"``).
    q
        Desired joint samples [rad], shape ``(N, 6)``, one per cycle; read-only.
    tcp
        The Cartesian TCP samples [m] the joint samples were computed from, shape ``(N, 3)``.
    trigger
        Default trigger step (index of the first braking step).
    limits
        The limit set of the experiment (default: the data file's).
    robot
        The kinematics used.
    description
        One line describing the motion and where the trigger lies.
    """

    name: str
    q: FloatArray
    tcp: FloatArray
    trigger: int
    limits: Limits
    robot: KR16 = field(repr=False)
    description: str = ""

    @property
    def n_samples(self) -> int:
        """Number of samples ``N``."""
        return int(self.q.shape[0])

    @property
    def cycle_time(self) -> float:
        """Cycle time [s]."""
        return self.limits.cycle_time

    @property
    def time(self) -> FloatArray:
        """Time of each sample [s], shape ``(N,)``."""
        return np.arange(self.n_samples, dtype=np.float64) * self.cycle_time

    def desired_limit_use(self) -> LimitReport:
        """How much of the limits the desired trajectory itself uses, over all samples."""
        return check_limits(self.q, self.limits)


def smoothstep_distance(t: Any, duration: float) -> FloatArray:
    """Distance covered at unit final speed by a smoothstep speed ramp from rest.

    Parameters
    ----------
    t
        Time since the start of the ramp [s], any shape; negative values give 0.
    duration
        Length of the ramp [s]: the speed is ``3 u^2 - 2 u^3`` with ``u = t / duration``, and
        1 after the ramp.

    Returns
    -------
    numpy.ndarray
        ``integral of the speed from 0 to t`` [m per m/s], same shape as ``t``.
    """
    tau = np.asarray(t, dtype=np.float64)
    u = np.clip(tau / duration, 0.0, 1.0)
    inside = duration * (u**3 - 0.5 * u**4)
    ramped = np.where(tau >= duration, tau - 0.5 * duration, inside)
    result: FloatArray = np.where(tau <= 0.0, 0.0, ramped).astype(np.float64)
    return result


def _lin_distance(
    t: FloatArray, start_time: float, length: float, speed: float, ramp_up: float, ramp_down: float
) -> FloatArray:
    """Distance [m] along one LIN at times ``t``: smoothstep up, cruise, smoothstep down."""
    end_time = start_time + length / speed + 0.5 * (ramp_up + ramp_down)
    result: FloatArray = speed * (
        smoothstep_distance(t - start_time, ramp_up)
        - smoothstep_distance(t - (end_time - ramp_down), ramp_down)
    )
    return result


def _positive(value: Any, field_name: str) -> float:
    number = as_float_array(value, field_name)
    if number.ndim != 0 or not math.isfinite(float(number)) or float(number) <= 0.0:
        raise InvalidInputError(f"{field_name} must be a positive finite number, got {value!r}")
    return float(number)


def _point(value: Any, field_name: str) -> FloatArray:
    point = as_float_array(value, field_name)
    if point.shape != (3,) or not np.all(np.isfinite(point)):
        raise InvalidInputError(
            f"{field_name} must be a finite point (x, y, z) in [m], got {np.asarray(value)!r}"
        )
    return point


def _read_only(array: FloatArray) -> FloatArray:
    array.setflags(write=False)
    return array


def blended_lin(
    speed: float = 1.0,
    vertical_length: float = 0.5,
    horizontal_length: float = 0.5,
    ramp_time: float = 0.4,
    blend_time: float | None = None,
    start: Any = (1.0, -0.25, 1.05),
    trigger_fraction: float = 0.25,
    cycle_time: float | None = None,
    robot: KR16 | None = None,
) -> Scenario:
    """The paper's first experiment: a vertical and a horizontal LIN with maximum blending.

    The TCP moves down from ``start`` by ``vertical_length``, then along ``+y`` by
    ``horizontal_length``, in the plane ``x = start[0]``, tool pointing down. The blend overlaps
    the deceleration of the vertical LIN with the acceleration of the horizontal one, with the
    same smoothstep profile, so that ``|v_vertical| + |v_horizontal| = speed`` throughout the
    blend, as in the paper.

    Parameters
    ----------
    speed
        Programmed TCP speed of both LINs [m/s]; default 1.0 (the paper's).
    vertical_length, horizontal_length
        Lengths of the two LINs [m]; default 0.5 each.
    ramp_time
        Duration [s] of the acceleration at the start of the vertical LIN and of the
        deceleration at the end of the horizontal one; default 0.4.
    blend_time
        Duration [s] of the blend. Default ``None``: maximum blending, the longest blend the
        lengths allow (no cruise phase): ``2 min(lengths) / speed - ramp_time``, 0.6 s with the
        defaults.
    start
        Start point of the TCP ``(x, y, z)`` [m]; default ``(1.0, -0.25, 1.05)``, so that the
        path stays in the workspace box of the data file (``y`` in [-0.25, 0.25], ``z`` in
        [0.55, 1.05]).
    trigger_fraction
        Where in the blend the stop is triggered, as a fraction of the blend time; the trigger
        is the first sample at or after that time. Default 0.25: the stop (about half as long
        as the blend) then runs through the middle of the blend, where the path turns.
    cycle_time
        Sampling period [s]; default the data file's 0.004 s (250 Hz).
    robot
        Kinematics; default the bundled :class:`~pathstop.KR16`.

    Returns
    -------
    Scenario
        With the defaults: 351 samples, blend from sample 100 to 250, trigger at sample 138.
    """
    robot = KR16() if robot is None else robot
    speed = _positive(speed, "speed")
    vertical_length = _positive(vertical_length, "vertical_length")
    horizontal_length = _positive(horizontal_length, "horizontal_length")
    ramp_time = _positive(ramp_time, "ramp_time")
    t0 = robot.cycle_time if cycle_time is None else _positive(cycle_time, "cycle_time")
    origin = _point(start, "start")
    shorter = min(vertical_length, horizontal_length)
    longest_blend = 2.0 * shorter / speed - ramp_time
    if longest_blend <= 0.0:
        raise InvalidInputError(
            f"ramp_time must be below {2.0 * shorter / speed} s for LINs of {shorter} m at "
            f"{speed} m/s, got {ramp_time}"
        )
    blend = longest_blend if blend_time is None else _positive(blend_time, "blend_time")
    if blend > longest_blend * (1.0 + 1e-12):
        raise InvalidInputError(
            f"blend_time must be at most {longest_blend} s (maximum blending for these lengths, "
            f"speed and ramp_time), got {blend}"
        )
    fraction = float(trigger_fraction)
    if not 0.0 <= fraction < 1.0:
        raise InvalidInputError(f"trigger_fraction must lie in [0, 1), got {trigger_fraction!r}")
    vertical_end = vertical_length / speed + 0.5 * (ramp_time + blend)
    blend_start = vertical_end - blend
    total = blend_start + horizontal_length / speed + 0.5 * (blend + ramp_time)
    n = int(math.ceil(total / t0 - 1e-9)) + 1
    t: FloatArray = np.arange(n, dtype=np.float64) * t0
    down = _lin_distance(t, 0.0, vertical_length, speed, ramp_time, blend)
    across = _lin_distance(t, blend_start, horizontal_length, speed, blend, ramp_time)
    tcp = np.repeat(origin[None, :], n, axis=0)
    tcp[:, 1] += across
    tcp[:, 2] -= down
    trigger = int(math.ceil((blend_start + fraction * blend) / t0 - 1e-9))
    q = robot.ik_path(tcp)
    description = (
        f"vertical LIN {vertical_length} m down, horizontal LIN {horizontal_length} m along +y, "
        f"x = {origin[0]} m, {speed} m/s, blend {blend:.3g} s (samples "
        f"{int(round(blend_start / t0))}-{int(round(vertical_end / t0))}); trigger at sample "
        f"{trigger}, {fraction:g} into the blend"
    )
    return Scenario(
        "blend", _read_only(q), _read_only(tcp), trigger, robot.limits(t0), robot, description
    )


def sine_overlay(
    speed: float = 1.0,
    length: float = 1.0,
    amplitude: float = 0.01,
    wavelength: float = 0.5,
    ramp_time: float = 0.4,
    start: Any = (1.0, -0.5, 0.8),
    trigger_distance: float | None = None,
    cycle_time: float | None = None,
    robot: KR16 | None = None,
) -> Scenario:
    """The paper's second experiment: a horizontal LIN overlaid with a vertical sine.

    The TCP moves along ``+y`` from ``start`` by ``length`` at ``speed``, and its height follows
    ``z = start_z + amplitude * sin(2 pi d / wavelength)`` of the distance ``d`` travelled, in
    the plane ``x = start[0]``, tool pointing down. At constant speed this is the paper's
    constant horizontal velocity overlaid with a sine in time (frequency ``speed / wavelength``,
    2 Hz with the defaults); tying the sine to the distance lets the motion start and end at
    rest.

    Parameters
    ----------
    speed
        Horizontal TCP speed [m/s]; default 1.0 (the paper's).
    length
        Length of the horizontal LIN [m]; default 1.0.
    amplitude
        Amplitude of the vertical sine [m]; default 0.01.
    wavelength
        Horizontal distance of one period of the sine [m]; default 0.5.
    ramp_time
        Duration [s] of the smoothstep acceleration and deceleration of the LIN; default 0.4.
    start
        Start point of the TCP ``(x, y, z)`` [m]; default ``(1.0, -0.5, 0.8)`` (the height of
        the home pose).
    trigger_distance
        Distance along the LIN [m] at which the stop is triggered (the first sample at or past
        it). Default ``None``: the rising zero crossing of the sine nearest to the middle of the
        LIN, i.e. on a slope of the sine as in the paper (0.5 m, sample 175, with the defaults).
    cycle_time
        Sampling period [s]; default the data file's 0.004 s (250 Hz).
    robot
        Kinematics; default the bundled :class:`~pathstop.KR16`.

    Returns
    -------
    Scenario
        With the defaults: 351 samples, trigger at sample 175.
    """
    robot = KR16() if robot is None else robot
    speed = _positive(speed, "speed")
    length = _positive(length, "length")
    amplitude = _positive(amplitude, "amplitude")
    wavelength = _positive(wavelength, "wavelength")
    ramp_time = _positive(ramp_time, "ramp_time")
    t0 = robot.cycle_time if cycle_time is None else _positive(cycle_time, "cycle_time")
    origin = _point(start, "start")
    total = length / speed + ramp_time
    n = int(math.ceil(total / t0 - 1e-9)) + 1
    t: FloatArray = np.arange(n, dtype=np.float64) * t0
    distance = _lin_distance(t, 0.0, length, speed, ramp_time, ramp_time)
    if trigger_distance is None:
        crossing = wavelength * round(0.5 * length / wavelength)
        if crossing <= 0.0 or crossing >= length:
            crossing = 0.5 * length
        trigger_at = crossing
    else:
        trigger_at = float(trigger_distance)
        if not 0.0 < trigger_at < length:
            raise InvalidInputError(
                f"trigger_distance must lie in (0, {length}) m, got {trigger_distance!r}"
            )
    tcp = np.repeat(origin[None, :], n, axis=0)
    tcp[:, 1] += distance
    tcp[:, 2] += amplitude * np.sin(2.0 * math.pi * distance / wavelength)
    trigger = int(np.searchsorted(distance, trigger_at - 1e-12))
    q = robot.ik_path(tcp)
    description = (
        f"horizontal LIN {length} m along +y at {speed} m/s, x = {origin[0]} m, overlaid with "
        f"a vertical sine of {amplitude} m amplitude and {wavelength} m wavelength; trigger at "
        f"sample {trigger}, {trigger_at:.3g} m along the LIN"
    )
    return Scenario(
        "sine", _read_only(q), _read_only(tcp), trigger, robot.limits(t0), robot, description
    )
