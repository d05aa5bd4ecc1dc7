"""The online stopper: one :meth:`Stopper.update` per control cycle."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from pathstop._validation import FloatArray, as_trajectory, check_choice, check_fraction
from pathstop.checks import backward_differences
from pathstop.errors import InvalidInputError
from pathstop.final_stop import reduced_acceleration_limits
from pathstop.limits import Limits
from pathstop.methods import METHODS, AliOptions, check_options, make_method
from pathstop.methods.ali.compiled import COMPILED_AVAILABLE, PURE_PYTHON
from pathstop.methods.axis_stop import axis_stop_velocities, stop_keeps_range
from pathstop.methods.base import StepLimits, velocity_and_acceleration, violates
from pathstop.path import KEEP_BEHIND, DesiredPath, point_to_segments
from pathstop.speed_change import SpeedChange
from pathstop.status import StepFlags, StepInfo, StepStatus, StopperState, flags_of

__all__ = [
    "Stopper",
    "DEFAULT_MARGIN",
    "DEFAULT_PATH_TOLERANCE",
    "DESIRED_POLICIES",
    "MAX_BRIDGED_SAMPLES",
    "MAX_ROUNDING_MARGIN",
    "SAMPLES_AHEAD",
    "ROUNDING_ULPS",
    "rounding_margins",
]

DEFAULT_MARGIN = 1e-7
"""Relative margin inside the limits: the paper's epsilon, as a fraction of each limit."""

ROUNDING_ULPS = 16.0
"""Units in the last place of a position that a limit's margin covers at least: a third
difference of rounded positions carries up to 4 of them, the curve's evaluation a few more."""


DEFAULT_PATH_TOLERANCE = 1e-4
"""Distance [rad] from the path beyond which a command is reported ``OFF_PATH``: three times
the largest gap between ``"ali"``'s curve and the polyline through the samples in the corpus."""

DESIRED_POLICIES = ("pass", "stop")
"""What a :class:`Stopper` does while following with a desired over the acceleration or jerk
limits: pass it through (and report it), or start a stop."""

MAX_BRIDGED_SAMPLES = 10
"""Consecutive ignored samples (invalid or late) the extrapolation of the path bridges: at the
next one the stream counts as ended (:meth:`Stopper.end_path` at the last sample of the path)."""

OVER_LIMIT = 1.0 + 1e-6
"""A ratio of a difference to its limit above this exceeds the limit (``docs/definitions.md``)."""

SAMPLES_AHEAD = 256
"""Received samples ahead of the command beyond which :attr:`Stopper.needs_sample` is False:
more than a change of speed reads ahead (:mod:`pathstop.speed_change`) and a stop's plan
needs."""

MAX_ROUNDING_MARGIN = 1e-2
"""Largest share of a limit the rounding of the positions may take: a per-step limit that
float64 resolves more coarsely than this at the first sample's positions is rejected, and a
stop elsewhere keeps at most this margin."""


def rounding_margins(q: Any, per_step_limits: Any, margin: float) -> list[float]:
    """Relative margin per axis: ``margin``, or the rounding of positions near ``q`` if larger.

    The rounding is :data:`ROUNDING_ULPS` units in the last place of ``2 max(|q_i|, 1)`` (a
    stop may travel some way, and a third difference of positions near 1 rad rounds no
    finer), relative to the axis' per-step limit.
    """
    return [
        max(margin, ROUNDING_ULPS * math.ulp(2.0 * max(abs(float(x)), 1.0)) / float(limit))
        for x, limit in zip(q, per_step_limits)
    ]


def _plain_reach(per_step_limit: float, margin: float) -> float:
    """Largest power of two ``x`` with :func:`rounding_margins` ``== margin`` for ``|q| <= x``.

    ``-1`` where even positions near 0 round more coarsely than ``margin`` of the limit.
    """
    limit = float(per_step_limit)
    if ROUNDING_ULPS * math.ulp(2.0) / limit > margin:
        return -1.0
    reach = 1.0
    while reach < 2.0**1000 and ROUNDING_ULPS * math.ulp(4.0 * reach) / limit <= margin:
        reach *= 2.0
    return reach


def desired_ratio(
    samples: list[list[float]], abar: list[float], jbar: list[float], vbar: list[float] | None
) -> float:
    """Largest ``|a|/abar``, ``|j|/jbar`` (``|v|/vbar``) of the newest of ``samples``.

    Backward differences of the last four samples (fewer repeat the oldest of them). Every
    cycle computes it: the compiled core has the same, bit for bit (``COMPILED_STEP``).
    """
    worst, _ = desired_shares(samples, abar, jbar)
    if vbar is not None:
        d0 = samples[-1]
        d1 = samples[-2] if len(samples) >= 2 else d0
        for x0, x1, limit in zip(d0, d1, vbar):
            r = abs(x0 - x1) / limit
            if r > worst:
                worst = r
    return worst


def desired_shares(
    samples: list[list[float]], abar: list[float], jbar: list[float]
) -> tuple[float, float]:
    """:func:`desired_ratio` without velocities, and its largest ``|j|/jbar`` alone.

    The compiled core has the same, bit for bit.
    """
    d0 = samples[-1]
    d1 = samples[-2] if len(samples) >= 2 else d0
    d2 = samples[-3] if len(samples) >= 3 else d1
    d3 = samples[-4] if len(samples) >= 4 else d2
    worst = jerk_worst = 0.0
    for x0, x1, x2, x3, a_limit, j_limit in zip(d0, d1, d2, d3, abar, jbar):
        w = x1 - x2
        a = (x0 - x1) - w  # a(k) = v(k) - v(k-1)
        r = abs(a) / a_limit
        if r > worst:
            worst = r
        r = abs(a - (w - (x2 - x3))) / j_limit  # j(k) = a(k) - a(k-1)
        if r > worst:
            worst = r
        if r > jerk_worst:
            jerk_worst = r
    return worst, jerk_worst


def path_distance(
    q: list[float],
    samples: list[list[float]],
    offset: int,
    end: int,
    s: float,
    tolerance: float,
    near: int,
) -> tuple[float, int]:
    """Distance [rad] of ``q`` from the polyline through ``samples``, and its nearest segment.

    ``samples[i]`` is sample ``offset + i``, ``end`` the last sample of the path. With a path
    parameter ``s``: the distance to the polyline's point at ``s`` if that is within
    ``tolerance`` (the segment is then ``-1``: none was searched), else the distance to the
    nearest of the segments from ``floor(s) - 2`` to ``floor(s) + 3``. With ``s`` NaN: the
    nearest of the nine segments from ``near - 1``. The segment is an absolute sample index.
    Every braking cycle computes it: the compiled core has the same, bit for bit.
    """
    last = end - offset
    if s == s:
        m = math.floor(s)
        if m >= end:
            d = math.dist(q, samples[last])
        else:
            f = s - m
            d = math.dist(
                q, [a + f * (b - a) for a, b in zip(samples[m - offset], samples[m + 1 - offset])]
            )
        if d <= tolerance:
            return d, -1
        first = min(max(m - 2 - offset, 0), last)
        d, nearest = point_to_segments(q, samples, first, min(max(m + 3 - offset, first), last))
    else:
        first = min(max(near - 1 - offset, 0), last)
        d, nearest = point_to_segments(q, samples, first, min(first + 9, last))
    return d, nearest + offset


def _no_plain_sample(q_d_k: Any, n: int) -> list[float] | None:
    """Without the compiled core every sample is read by :meth:`Stopper._read_sample`."""
    return None


_desired_ratio, _path_distance, _plain_sample = desired_ratio, path_distance, _no_plain_sample
_desired_shares = desired_shares
COMPILED_STEP = False
"""The stopper computes :func:`desired_ratio` and :func:`path_distance` in the compiled core
(``pathstop._ali_c``, the same bits), and reads a plain float64 sample there; else (without
the extension, with ``PATHSTOP_PURE_PYTHON``) with the functions here."""
if COMPILED_AVAILABLE and not PURE_PYTHON:
    try:
        from pathstop._ali_c import desired_ratio as _c_ratio
        from pathstop._ali_c import desired_shares as _c_shares
        from pathstop._ali_c import path_distance as _c_distance
        from pathstop._ali_c import plain_sample as _c_plain_sample
    except ImportError:  # an extension built from an older source: the functions here
        pass
    else:
        _desired_ratio, _path_distance, _plain_sample = _c_ratio, _c_distance, _c_plain_sample
        _desired_shares = _c_shares
        COMPILED_STEP = True

_REAL_TYPES = (int, float, np.integer, np.floating)  # what a sample's entries may be
_new_tuple = tuple.__new__
_FLOAT64 = np.dtype(np.float64)
# Enum members as module globals: looking one up on its class costs about 150 ns, several
# times per control cycle
_S_BRAKING = StepStatus.BRAKING
_S_FOLLOWING = StepStatus.FOLLOWING
_S_INFEASIBLE = StepStatus.INFEASIBLE
_S_INVALID_SAMPLE = StepStatus.INVALID_SAMPLE
_S_OFF_PATH = StepStatus.OFF_PATH
_S_PATH_END = StepStatus.PATH_END
_S_STOPPED = StepStatus.STOPPED
_S_OVERRIDE = StepStatus.OVERRIDE
_F_INFEASIBLE = StepFlags.INFEASIBLE.value
_F_OFF_PATH = StepFlags.OFF_PATH.value
_F_PAST_PATH_END = StepFlags.PAST_PATH_END.value
_F_DESIRED_OVER_LIMITS = StepFlags.DESIRED_OVER_LIMITS.value
_F_INVALID_SAMPLE = StepFlags.INVALID_SAMPLE.value
_F_LATE_SAMPLE = StepFlags.LATE_SAMPLE.value
_F_RANGE_STOP = StepFlags.RANGE_STOP.value
_F_LEFT_PATH = StepFlags.LEFT_PATH.value
_NO_FLAGS = StepFlags.NONE
_F_STATUS = (
    _F_INFEASIBLE | _F_INVALID_SAMPLE | _F_LATE_SAMPLE | _F_PAST_PATH_END | _F_OFF_PATH
)  # the flags that set the status of a braking or held step
_FLAGS = tuple(flags_of(bits) for bits in range(256))  # flags_of without its call
_BRAKING = StopperState.BRAKING
_FOLLOWING = StopperState.FOLLOWING
_STOPPED = StopperState.STOPPED
_OVERRIDE = StopperState.OVERRIDE


class Stopper:
    """Follow a stream of desired joint positions and, once triggered, stop on the path.

    Parameters
    ----------
    limits
        Joint acceleration and jerk limits and the cycle time.
    method
        ``"ali"`` (default, the project's best arc-length interpolation), ``"ali-paper"``
        (Section III-A exactly as printed) or ``"dpi"`` (Section II-A).
    final_stop
        Apply the reduced acceleration limit of Section II-B, eqs. (5)-(10), so that the
        robot reaches standstill without rebound. With ``False`` the paper's Fig. 8 rebound
        appears.
    desired_over_limits
        While following, a desired sample over the acceleration or jerk limits
        (:attr:`StepInfo.desired_ratio` above ``1 + 1e-6``) is passed through and reported
        (``"pass"``, default) or starts a stop (``"stop"``). Velocity and position limits are
        never passed through: a sample that would cross one (or leave no stop within it) starts
        a stop in either case.
    path_tolerance
        Distance [rad] from the path beyond which a command is reported ``OFF_PATH``
        (:data:`DEFAULT_PATH_TOLERANCE`), a positive number.
    margin
        Relative margin epsilon inside every limit (the paper's ``abar - epsilon``). The method
        aims at ``(1 - 2 margin)`` times each limit and accepts a step up to ``(1 - margin)``
        times it, so rounding never crosses a limit. Must lie in ``[0, 1e-3]``. Where the
        rounding of the positions is a larger share of a per-step limit (small limits at short
        cycle times and positions of several radians), a stop keeps that share free instead
        (:func:`rounding_margins`, set when the stop starts); a first sample at which it would
        exceed :data:`MAX_ROUNDING_MARGIN` raises :class:`InvalidInputError`.
    options
        :class:`~pathstop.AliOptions` of ``method="ali"`` (default: ``AliOptions()``); other
        methods take none.

    Examples
    --------
    >>> import numpy as np, pathstop
    >>> limits = pathstop.Limits([5.0, 5.0], [50.0, 50.0], cycle_time=0.004)
    >>> stopper = pathstop.Stopper(limits)
    >>> for k in range(200):
    ...     if k == 50:
    ...         stopper.trigger()
    ...     q_c = stopper.update(np.array([0.004 * k, 0.002 * k]))
    >>> stopper.state
    <StopperState.STOPPED: 'stopped'>

    Notes
    -----
    Before the trigger the command equals the desired sample. ``trigger()`` makes the next
    ``update`` the first braking step. From then on each command depends only on the samples
    received so far, so an offline run (:func:`pathstop.simulate_stop`) gives the same bits.
    Standstill is the first braking step ``k`` with ``q_c(k) = q_c(k-1) = q_c(k-2)``; the
    command is held there.

    The stream contract: every sample is a sample of the path; the path ends only at
    :meth:`end_path`. A sample that repeats its predecessor exactly while the desired was
    moving (stopping there would exceed a limit) is a late packet: like a non-finite one it is
    ignored, the path is continued by extrapolation, and while following a stop starts. A
    repeat after the desired came to rest within the limits is a sample (the program holds
    still). With a velocity or position limit in ``limits``, every command keeps it: a step is
    taken only if the per-axis stop of :mod:`pathstop.methods.axis_stop` from the state it
    reaches keeps both; otherwise every axis brakes on its own from the state before
    (``StepFlags.RANGE_STOP``).
    """

    def __init__(
        self,
        limits: Limits,
        method: str = "ali",
        final_stop: bool = True,
        margin: float = DEFAULT_MARGIN,
        desired_over_limits: str = "pass",
        path_tolerance: float = DEFAULT_PATH_TOLERANCE,
        options: AliOptions | None = None,
    ) -> None:
        if not isinstance(limits, Limits):
            raise InvalidInputError(
                f"limits must be a pathstop.Limits, got {type(limits).__name__}"
            )
        check_choice(method, "method", tuple(METHODS))
        if not isinstance(final_stop, (bool, np.bool_)):
            raise InvalidInputError(f"final_stop must be True or False, got {final_stop!r}")
        if not (isinstance(margin, (int, float)) and 0.0 <= margin <= 1e-3):
            raise InvalidInputError(f"margin must be a number in [0, 1e-3], got {margin!r}")
        check_choice(desired_over_limits, "desired_over_limits", DESIRED_POLICIES)
        if not (
            isinstance(path_tolerance, (int, float))
            and not isinstance(path_tolerance, bool)
            and 0.0 < path_tolerance < math.inf
        ):
            raise InvalidInputError(
                f"path_tolerance must be a positive finite distance in rad, got {path_tolerance!r}"
            )
        self.desired_over_limits = desired_over_limits
        self._stop_on_over = desired_over_limits == "stop"
        self.path_tolerance = float(path_tolerance)
        self.limits = limits
        self.method = method
        self.final_stop = bool(final_stop)
        self.margin = float(margin)
        self.options = check_options(options, method)
        self._method = make_method(method, self.options)
        self._resumable = method == "ali"  # set_speed and resume()
        # the method computes its step from the last three commands (its own final stop, or none)
        self._from_history = not (self.final_stop and not self._method.own_final_stop)
        n = limits.n_axes
        self._n = n
        self._shape = (n,)
        self._static_limits: StepLimits
        self._acc_check_factor: list[float]
        self._set_margins([0.0] * n)
        self._plain_limits: tuple[StepLimits, list[float]] = (
            self._static_limits,
            self._acc_check_factor,
        )
        # positions up to which the rounding stays within ``margin`` of every limit
        self._plain_reach = min(
            min(_plain_reach(a, margin), _plain_reach(j, margin))
            for a, j in zip(limits.abar, limits.jbar)
        )
        self._margins_raised = False
        self._abar = [float(x) for x in limits.abar]
        self._jbar = [float(x) for x in limits.jbar]
        self._vbar_limit = None if limits.vbar is None else [float(x) for x in limits.vbar]
        # a late packet: stopping at the previous sample would exceed one of these
        self._rest_speed = [
            min(float(a), float(j)) * OVER_LIMIT for a, j in zip(limits.abar, limits.jbar)
        ]
        self._rest_jerk = [float(j) * OVER_LIMIT for j in limits.jbar]
        self._range = limits.has_motion_range
        self._vbar = (
            [math.inf] * n
            if limits.vbar is None
            else [float(x) * (1.0 - self.margin) for x in limits.vbar]
        )
        ranges = limits.position_limits
        self._low = [-math.inf] * n if ranges is None else [float(x) for x in ranges[:, 0]]
        self._high = [math.inf] * n if ranges is None else [float(x) for x in ranges[:, 1]]
        self.reset()

    # ----------------------------------------------------------------------------------------
    # public interface

    @property
    def n_axes(self) -> int:
        """Number of axes."""
        return self._n

    @property
    def state(self) -> StopperState:
        """Following, braking or stopped."""
        return self._state

    @property
    def desired_share(self) -> float:
        """Largest share of an acceleration or jerk limit any received desired sample used.

        ``max |a| / abar, |j| / jbar`` over the backward differences of every sample taken
        since the stopper was made or reset (``follow`` and revisions included): what
        ``"ali"`` assumes the desired may use beyond the newest sample, unless
        ``AliOptions.program_share`` is larger.
        """
        return self._path.share

    @property
    def last_step(self) -> StepInfo | None:
        """Diagnostics of the last :meth:`update`, ``None`` before the first."""
        return self._last

    @property
    def k(self) -> int:
        """Index of the last cycle (-1 before the first update)."""
        return self._path.newest

    @property
    def s(self) -> float:
        """Path parameter of the last command in samples (``nan`` for DPI while braking)."""
        return self._s

    @property
    def speed(self) -> float:
        """Speed of the command along the path, as a fraction of the program's [-].

        The change of :attr:`s` over the last cycle: 1 while following (the command is the
        desired sample of each cycle), falling to 0 while braking, 0 once stopped and before
        the first update; ``nan`` for DPI while braking (no path parameter). Under
        :meth:`set_speed` it moves to the fraction asked for and holds it.
        """
        if self._state is _FOLLOWING:
            return 1.0 if self._last is not None else 0.0
        if self._state is _STOPPED:
            return 0.0
        if self._state is _OVERRIDE and self._change is not None:
            return self._change.speed
        return self._s - self._s_before

    @property
    def lag(self) -> float:
        """Samples the command is behind the newest received sample, ``k - s`` [samples].

        0 while following; it grows while the robot brakes or runs slower than the program and
        the stream goes on, and stays constant once a resume has reached the program's speed.
        ``nan`` for DPI while braking (no path parameter); 0 before the first update.
        """
        if self._last is None:
            return 0.0
        return self._path.newest - self._s

    @property
    def stop_start(self) -> int | None:
        """Index of the first braking step of the current stop, ``None`` while following."""
        return self._stop_start

    @property
    def path_ended(self) -> bool:
        """True once :meth:`end_path` was called."""
        return self._path_end is not None

    @property
    def path(self) -> DesiredPath:
        """The desired samples received so far (read it; change it only through the API)."""
        return self._path

    def reset(self) -> None:
        """Forget every sample and return to following."""
        self._path = DesiredPath(self._n)
        self._state = _FOLLOWING
        self._trigger_pending = False
        self._q1: list[float] = []
        self._q2: list[float] = []
        self._q3: list[float] = []
        self._s = math.nan
        self._s_before = math.nan
        self._last: StepInfo | None = None
        self._path_end: tuple[int, list[float], list[float], int] | None = None
        self._stop_start: int | None = None
        self._ignored = 0  # consecutive samples ignored
        self._predicted_newest = False  # the newest sample of the path is an extrapolation
        self._received: list[float] = []  # the last sample received and taken
        self._range_stop = False
        self._near = 0  # nearest segment of a method without path parameter
        self._speed_target = 1.0  # set_speed's fraction of the program's speed
        self._change: SpeedChange | None = None  # the change of speed under way (OVERRIDE)
        self._change_pending = False  # the next update starts or redirects a change of speed
        self._s_history = (math.nan, math.nan, math.nan)  # s of the last three commands
        self._method.reset()

    def trigger(self) -> None:
        """Request a stop: the next :meth:`update` is the first braking step.

        While following or under :meth:`set_speed`; a stop under way or reached stays one (a
        resume asked for in the same cycle is withdrawn). The fastest stop: the same commands as
        ``set_speed(0)``.
        """
        self._speed_target = 0.0
        self._change_pending = False
        if self._state is _FOLLOWING or self._state is _OVERRIDE:
            self._trigger_pending = True

    def set_speed(self, fraction: float) -> None:
        """Change the speed along the path to ``fraction`` of the program's, from the next update.

        Parameters
        ----------
        fraction
            Target speed as a fraction of the program's [-], ``0 <= fraction <= 1``. The
            command changes its speed along the path as fast as the limits allow, within them
            and on the path (:mod:`pathstop.speed_change`), and then holds it; ``0`` is
            :meth:`trigger`. Any sequence of calls is allowed, at any cycle: following, during a
            change of speed, during a stop and at standstill (a resume).

        Notes
        -----
        Under a speed other than the program's the command falls behind the newest sample
        (:attr:`lag`); after :meth:`resume` it runs at the program's timing, :attr:`lag` samples
        behind, and ends at the program's last sample. The samples ahead of the command are
        kept while it is behind (``docs/speed-override.md``). Needs ``method="ali"``; raises
        :class:`InvalidInputError` for another method or a fraction outside ``[0, 1]``.
        """
        if not self._resumable:
            raise InvalidInputError(
                f"set_speed needs method='ali' (a path parameter with a planned stop), "
                f"this stopper uses method={self.method!r}"
            )
        target = check_fraction(fraction, "fraction")
        if target == 0.0:
            self.trigger()
            return
        self._speed_target = target
        state = self._state
        if state is _FOLLOWING:
            self._trigger_pending = False
            self._change_pending = target < 1.0
        elif state is _OVERRIDE:
            self._trigger_pending = False
            self._change_pending = True
        else:  # braking or stopped: from the state the stop reached
            self._change_pending = True

    def resume(self) -> None:
        """Return to the program's speed: :meth:`set_speed` ``(1)``."""
        self.set_speed(1.0)

    def end_path(self) -> None:
        """Declare the end of the stream: the last sample received is the last point of the path.

        Samples given to later :meth:`update` calls are ignored. While following, a stop starts
        (the next :meth:`update` is its first braking step): a desired that came to rest stops
        at its last sample; one still moving is braked on the path and, if the stop needs more
        path than is left, along the direction of its last segment, for as far as a stop from
        that segment's speed needs and no farther than the position limits (then held). Steps
        past the last sample report ``PATH_END``. Raises :class:`InvalidInputError` before the
        first sample; a second call does nothing.
        """
        samples = self._path.samples
        if not samples:
            raise InvalidInputError("end_path() needs at least one sample received by update()")
        if self._path_end is not None:
            return
        last = samples[-1]
        before = samples[-2] if len(samples) >= 2 else last
        direction = [a - b for a, b in zip(last, before)]
        limits = self.limits
        reach = 10 + max(
            math.ceil(abs(d) / a + a / j) for d, a, j in zip(direction, limits.abar, limits.jbar)
        )
        for x, d, low, high in zip(last, direction, self._low, self._high):
            if d > 0.0 and high < math.inf:
                reach = min(reach, max(math.floor((high - x) / d), 0))
            elif d < 0.0 and low > -math.inf:
                reach = min(reach, max(math.floor((low - x) / d), 0))
        self._path_end = (self._path.newest, list(last), direction, reach)
        if self._state is _FOLLOWING or (self._state is _OVERRIDE and self._moving()):
            # (behind a desired that came to rest, a change of speed runs on to its end)
            self._trigger_pending = True

    def revise_path(self, start_index: int, samples: Any) -> None:
        """Replace received desired samples from ``start_index`` on, as a sensor correction does.

        Parameters
        ----------
        start_index
            Index of the first sample replaced. It must lie ahead of the path parameter,
            ``start_index > floor(s)`` (at an overridden speed ``start_index > floor(s) + 1``),
            and the samples replaced must have been received (``start_index + len(samples) -
            1 <= k``).
        samples
            The corrected samples [rad], shape ``(M, n_axes)``, finite.

        Notes
        -----
        The robot continues from where it is to the corrected path: the paper's ALI through its
        first piece from ``q_c(k-1)`` (eqs. (15), (19)), the robust ALI through a smooth join
        onto the corrected curve before the next sample. At an overridden speed
        (:meth:`set_speed`) the change of speed goes on along the corrected curve, every
        command checked against the limits as before (where the correction leaves no command
        within them, a stop takes over); the segment of the curve the command is on, up to
        sample ``floor(s) + 1``, cannot be revised then. While following, nothing received lies
        ahead of the command, and DPI only ever aims at the newest sample: the next
        :meth:`update` carries a correction there. Raises :class:`InvalidInputError` naming the
        index when it is behind those samples or beyond the newest sample.
        """
        rows = as_trajectory(samples, "samples", self._n)
        if isinstance(start_index, bool) or not isinstance(start_index, (int, np.integer)):
            raise InvalidInputError(f"start_index must be an integer, got {start_index!r}")
        start = int(start_index)
        newest = self._path.newest
        overridden = self._state is _OVERRIDE
        if not (self._state is _BRAKING or overridden) or math.isnan(self._s):
            lowest = newest + 1
            why = (
                "while following"
                if self._state is _FOLLOWING
                else "once stopped"
                if self._state is _STOPPED
                else "with DPI"
            )
            raise InvalidInputError(
                f"start_index {start} cannot be revised {why}: only samples ahead of the path "
                f"parameter can be, and none is (the first would be {lowest}); send the "
                f"corrected sample with the next update()"
            )
        if overridden:
            # the change of speed runs on the curve as it is: the segment under the command,
            # which ends at sample floor(s) + 1, must stay (a stop joins onto a new one)
            lowest = math.floor(self._s) + 2
            if start < lowest:
                raise InvalidInputError(
                    f"start_index {start} cannot be revised at an overridden speed (set_speed):"
                    f" the command at s = {self._s:.6g} runs on the curve up to sample "
                    f"{lowest - 1}; only samples from {lowest} on can be revised"
                )
        else:
            lowest = math.floor(self._s) + 1
            if start < lowest:
                raise InvalidInputError(
                    f"start_index {start} is behind the path parameter s = {self._s:.6g}: only "
                    f"samples from {lowest} on can be revised"
                )
        last = start + rows.shape[0] - 1
        if last > newest:
            raise InvalidInputError(
                f"samples would replace up to index {last}, beyond the newest sample {newest}; "
                f"later samples arrive through update()"
            )
        if not overridden:
            self._method.before_revision(self._path)
        path = self._path
        path.replace(start, rows.tolist())
        samples, offset = path.samples, path.offset
        for m in range(start, min(last + 3, newest) + 1):  # the differences the rows enter
            window = samples[max(m - 3 - offset, 0) : m + 1 - offset]  # what desired_ratio reads
            path.count_shares(*_desired_shares(window, self._abar, self._jbar))

    def update(self, q_d_k: Any) -> FloatArray:
        """Take the desired sample of this cycle and return the commanded position.

        Parameters
        ----------
        q_d_k
            Desired joint position ``q_d(k)`` [rad], shape ``(n_axes,)``.

        Returns
        -------
        numpy.ndarray
            Commanded position ``q_c(k)`` [rad], shape ``(n_axes,)``.

        Notes
        -----
        Never raises on a bad sample inside the loop: a non-finite or wrongly shaped sample, or
        a late packet (a sample equal to its predecessor while the desired was moving), is
        ignored (replaced by the extrapolation of the path), reported as
        ``StepStatus.INVALID_SAMPLE``, and, while following, starts a stop on the path known so
        far. After :data:`MAX_BRIDGED_SAMPLES` ignored samples in a row the stream counts as
        ended (:meth:`end_path`). After :meth:`end_path` every sample is ignored.
        :attr:`last_step` reports the step's status, every condition that holds (``flags``),
        the estimated distance of the command from the path and the desired's own use of the
        limits (``docs/stream-contract.md``).
        """
        # a finite float64 array of the right shape, read in C; anything else read here
        sample = _plain_sample(q_d_k, self._n)
        if sample is None:
            sample = self._read_sample(q_d_k)
        path = self._path
        samples = path.samples
        bits = 0
        self._s_before = self._s  # for speed: the path parameter of the command before
        if self._path_end is not None:
            sample = self._extrapolated(path.newest + 1)
        elif sample is None:
            if not samples:
                raise InvalidInputError(
                    f"the first sample must be finite with shape ({self._n},), got {q_d_k!r}"
                )
            bits = _F_INVALID_SAMPLE
        elif (
            samples
            and sample == (self._received if self._predicted_newest else samples[-1])
            and self._moving()
        ):
            # a repeat of the last sample taken (not of its extrapolation)
            bits = _F_LATE_SAMPLE
        elif self._predicted_newest and sample != self._received and self._delayed(sample):
            # the sample of the cycle before, arriving one cycle late: it replaces its
            # prediction, and this cycle's sample is predicted in turn
            self._method.before_revision(path)
            path.replace(path.newest, [sample])
            path.count_shares(*_desired_shares(samples, self._abar, self._jbar))
            self._received = sample
            sample = path.predicted()
        else:
            self._predicted_newest = False
            self._received = sample
        if bits:
            self._ignored += 1
            if self._ignored > MAX_BRIDGED_SAMPLES:
                self.end_path()  # the stream has stalled
                assert self._path_end is not None
                sample = self._extrapolated(path.newest + 1)
            else:
                sample = path.predicted()
                self._predicted_newest = True
            if self._state is _FOLLOWING or self._state is _OVERRIDE:
                self._trigger_pending = True
        else:
            self._ignored = 0
        assert sample is not None
        path.append(sample)
        k = path.newest
        if k == 0:
            self._check_resolution(sample)
            self._check_range(sample)
            self._q1 = self._q2 = self._q3 = sample
        ratio = 0.0
        if self._path_end is None:
            share, jerk_share = _desired_shares(samples, self._abar, self._jbar)
            ratio = (
                share
                if self._vbar_limit is None
                else _desired_ratio(samples, self._abar, self._jbar, self._vbar_limit)
            )
            path.count_shares(share, jerk_share)
        if ratio > OVER_LIMIT:
            bits |= _F_DESIRED_OVER_LIMITS
        return self._cycle(k, sample, bits, ratio)

    @property
    def needs_sample(self) -> bool:
        """False while the stopper holds enough samples ahead of the command to skip one.

        While braking, stopped or under :meth:`set_speed`, with at least
        :data:`SAMPLES_AHEAD` received samples ahead of the command (:attr:`lag`): an
        application that pauses its own interpolator then calls :meth:`advance` instead of
        :meth:`update`, and the samples kept stay bounded however long the robot is slow or at
        rest. Always True while following.
        """
        state = self._state
        if state is _FOLLOWING or self._trigger_pending:
            return True
        if state is _STOPPED and self._path_end is not None:
            return False  # at rest on a path that ended: nothing more will come
        lag = self._path.newest - self._s
        return not lag >= SAMPLES_AHEAD  # (nan without a path parameter: a sample each cycle)

    def advance(self) -> FloatArray:
        """A control cycle without a new desired sample: the command of this cycle.

        For an application that pauses its own interpolator while :attr:`needs_sample` is
        False: the path does not grow, the command goes on along the samples received (a
        stop, a change of speed, or standstill held), and :attr:`k` stays the index of the
        newest sample. Raises :class:`InvalidInputError` while :attr:`needs_sample` is True.
        """
        if self.needs_sample:
            raise InvalidInputError(
                f"advance() needs {SAMPLES_AHEAD} samples ahead of the command, the stopper "
                f"has lag {self.lag:.6g} while {self._state.value}: call update() with the "
                f"next sample"
            )
        self._s_before = self._s
        path = self._path
        return self._cycle(path.newest, path.samples[-1], 0, 0.0)

    def _cycle(self, k: int, sample: list[float], bits: int, ratio: float) -> FloatArray:
        """The command of cycle ``k`` once its sample (or none, :meth:`advance`) is taken."""
        path = self._path
        if self._state is _FOLLOWING and not self._trigger_pending:
            if (self._stop_on_over and ratio > OVER_LIMIT) or (
                self._range and not self._range_ok(sample, self._targets_at(sample))
            ):
                self._trigger_pending = True
        if self._trigger_pending:
            self._trigger_pending = False
            self._change_pending = False
            self._set_stop_margins()
            if self._state is _OVERRIDE:
                self._start_stop_from_change(k)
            else:
                self._state = _BRAKING
                self._s = float(k - 1) if k > 0 else 0.0
                self._stop_start = k
                self._range_stop = False
                self._near = max(k - 1, 0)
                self._method.reset()
        elif self._change_pending:
            self._change_pending = False
            self._start_change(k)
        if self._state is _FOLLOWING:
            q = sample
            self._s = float(k)
            self._s_history = (float(k), float(k - 1), float(k - 2))
            info = StepInfo(k, float(k), _S_FOLLOWING, None, 0, True, 0.0, ratio, flags_of(bits))
            path.forget_before(k - KEEP_BEHIND)
            self._q3, self._q2, self._q1 = self._q2, self._q1, q
            self._last = info
            return np.array(q)
        held = self._state is _STOPPED
        changed = False  # the command of a change of speed that went on
        if self._state is _OVERRIDE:
            q, s, feasible, status = self._change_step(k)
            active, iterations = None, 1
            changed = self._state is not _BRAKING  # (else it could not go on within the limits)
        if held:
            q = self._q1
            last = self._last
            assert last is not None
            s, active, iterations, feasible, distance = self._s, None, 0, True, last.path_distance
            off_path = bool(last.flags.value & _F_OFF_PATH)
            # held where the stop ended: past the end of the path or not, off the curve or not
            bits |= last.flags.value & (_F_LEFT_PATH | _F_PAST_PATH_END)
            status = _S_STOPPED
            # a resume goes on from the command: the samples ahead of it stay (a method
            # without resume reads none of them)
            path.forget_before((min(math.floor(s), k) if self._resumable else k) - KEEP_BEHIND)
        else:
            if not changed:
                q, s, active, iterations, feasible, status, on_path = self._brake(k)
                if not on_path:
                    bits |= _F_LEFT_PATH
            # the estimated distance from the path (past the end of an ended path, from its
            # last sample); off the path only beyond the tolerance and the samples' bend
            tolerance = self.path_tolerance
            last_index = k if self._path_end is None else self._path_end[0]
            distance, nearest = _path_distance(
                q, path.samples, path.offset, last_index, s, tolerance, self._near
            )
            if s != s:
                self._near = nearest  # without a path parameter: where to look next step
            off_path = distance > tolerance and self._off_path(distance, nearest, last_index)
        if self._range_stop:
            bits |= _F_RANGE_STOP
        if not feasible:
            bits |= _F_INFEASIBLE
        if off_path:
            bits |= _F_OFF_PATH
        end = self._path_end
        if end is not None and not held:
            end_q, direction = end[1], end[2]
            if sum((a - b) * d for a, b, d in zip(q, end_q, direction)) > 0.0:
                bits |= _F_PAST_PATH_END
        if bits & _F_STATUS:  # the first of them that holds names the step
            if bits & _F_INFEASIBLE:
                status = _S_INFEASIBLE
            elif bits & (_F_INVALID_SAMPLE | _F_LATE_SAMPLE):
                status = _S_INVALID_SAMPLE
            elif bits & _F_PAST_PATH_END:
                status = _S_PATH_END
            elif status is not _S_STOPPED:  # off the path
                status = _S_OFF_PATH
        # StepInfo(...) without its Python-level __new__ (the hot path of a braking cycle)
        info = _new_tuple(
            StepInfo,
            (k, s, status, active, iterations, feasible, distance, ratio, _FLAGS[bits]),
        )
        self._q3, self._q2, self._q1 = self._q2, self._q1, q
        self._s_history = (s, self._s_history[0], self._s_history[1])
        self._last = info
        return np.array(q)

    def follow(self, q_desired: Any) -> None:
        """Feed many samples while following, as ``update`` on each would, in one call.

        Parameters
        ----------
        q_desired
            Desired positions [rad], shape ``(M, n_axes)``, all finite.

        Notes
        -----
        Equivalent, bit for bit, to calling :meth:`update` on every row, but without the
        per-row cost: only the last samples are kept, so an offline stop or a stop map costs
        the length of the stop, not the position of its trigger. Where a row would start a stop
        by itself (a late packet, or, with velocity or position limits or
        ``desired_over_limits="stop"``, any row may), the rows are given to :meth:`update` one
        by one, and the stopper may be braking afterwards. Raises :class:`InvalidInputError` on
        a non-finite row or when not following (it is meant for offline use, not the control
        loop).
        """
        if self._state is not _FOLLOWING or self._trigger_pending:
            raise InvalidInputError(
                f"follow() needs the stopper to be following, it is {self._state.value}"
                + (" with a trigger pending" if self._trigger_pending else "")
            )
        rows = as_trajectory(q_desired, "q_desired", self._n)
        if rows.shape[0] == 0:
            return
        if self._path_end is not None or self._range or self._stop_on_over or self._has_late(rows):
            for row in rows:
                self.update(row)
            return
        self._path.count_shares(*self._shares_of(rows))
        tail = rows[-(KEEP_BEHIND + 1) :].tolist()
        if self._path.newest < 0:
            first = rows[0].tolist()
            self._check_resolution(first)
            history = [first, first, first] + tail
        else:
            history = [self._q3, self._q2, self._q1] + tail
        history = history[-3:]
        self._q3, self._q2, self._q1 = history[0], history[1], history[2]
        self._path.extend_tail(tail, rows.shape[0])
        self._received = tail[-1]  # the last sample taken, as update() keeps it
        k = self._path.newest
        self._s = float(k)
        ratio = _desired_ratio(self._path.samples, self._abar, self._jbar, self._vbar_limit)
        bits = _F_DESIRED_OVER_LIMITS if ratio > OVER_LIMIT else 0
        self._last = StepInfo(k, float(k), _S_FOLLOWING, None, 0, True, 0.0, ratio, flags_of(bits))

    # ----------------------------------------------------------------------------------------
    # internals

    def _shares_of(self, rows: FloatArray) -> tuple[float, float]:
        """The largest :func:`desired_shares` over ``rows`` given next.

        The same bits as :meth:`update` computes row by row: the differences of each row
        with the three samples before it (at the first sample, repeats of it).
        """
        before = self._path.samples[-3:]  # (backward_differences repeats the oldest, as update)
        x = np.concatenate((np.array(before, dtype=float).reshape(-1, self._n), rows))
        _, a, j = backward_differences(x)
        jerk = float(np.max(np.abs(j[len(before) :]) / np.asarray(self._jbar)))
        return max(float(np.max(np.abs(a[len(before) :]) / np.asarray(self._abar))), jerk), jerk

    def _has_late(self, rows: FloatArray) -> bool:
        """True if a row of ``rows`` (given after the samples so far) would be a late packet."""
        samples = self._path.samples
        if samples:
            before = np.array(samples[-3:])
            history = np.concatenate([np.repeat(before[:1], 3 - before.shape[0], axis=0), before])
        else:
            history = np.repeat(rows[:1], 3, axis=0)
        full = np.concatenate([history, rows])
        repeats = np.flatnonzero(np.all(full[3:] == full[2:-1], axis=1)) + 3
        if repeats.size == 0:
            return False
        v1 = full[repeats - 1] - full[repeats - 2]
        a1 = v1 - (full[repeats - 2] - full[repeats - 3])
        rest_speed = np.array(self._rest_speed)
        rest_jerk = np.array(self._rest_jerk)
        return bool(np.any((np.abs(v1) > rest_speed) | (np.abs(v1 + a1) > rest_jerk)))

    def _delayed(self, sample: list[float]) -> bool:
        """True if ``sample`` is the one the newest (predicted) sample of the path stands for.

        After an ignored sample, a stream may go on one cycle late: the sample received is then
        nearer the prediction of the cycle before than the prediction of this one. It can
        replace that prediction while braking, ahead of the path parameter.
        """
        if self._state is not _BRAKING and self._state is not _OVERRIDE:
            return False
        path = self._path
        s = self._s
        if s == s and math.floor(s) >= path.newest:
            return False
        last = path.samples[-1]
        ahead = path.predicted()
        to_last = sum((a - b) ** 2 for a, b in zip(sample, last))
        to_ahead = sum((a - b) ** 2 for a, b in zip(sample, ahead))
        return to_last < to_ahead

    def _moving(self) -> bool:
        """True if stopping at the newest sample would exceed a limit: the desired was moving.

        Coming to rest at ``q_d(k-1)`` gives ``a(k) = -v(k-1)``, ``j(k) = -v(k-1) - a(k-1)``
        and, held, ``j(k+1) = v(k-1)``; a repeat of ``q_d(k-1)`` after a desired for which one
        of these exceeds its limit is a late packet.
        """
        samples = self._path.samples
        if self._predicted_newest and len(samples) >= 2:
            samples = samples[:-1]  # up to the sample taken, without its extrapolation
        d1 = samples[-1]
        d2 = samples[-2] if len(samples) >= 2 else d1
        d3 = samples[-3] if len(samples) >= 3 else d2
        for x1, x2, x3, speed, jerk in zip(d1, d2, d3, self._rest_speed, self._rest_jerk):
            v = x1 - x2
            if abs(v) > speed or abs(v + v - (x2 - x3)) > jerk:
                return True
        return False

    def _check_range(self, sample: list[float]) -> None:
        """Reject a first sample outside the position limits."""
        for axis, (x, low, high) in enumerate(zip(sample, self._low, self._high)):
            if not low <= x <= high:
                raise InvalidInputError(
                    f"the first sample is outside position_limits: axis {axis} is at {x:g} rad, "
                    f"its range is [{low:g}, {high:g}] rad"
                )

    def _targets_at(self, q: list[float]) -> StepLimits:
        """The per-step limits of a stop that starts at the command ``q`` (as ``update`` sets)."""
        if max(map(abs, q)) <= self._plain_reach:
            return self._plain_limits[0]
        kept = (self._static_limits, self._acc_check_factor)
        self._set_margins(q)
        targets = self._static_limits
        self._static_limits, self._acc_check_factor = kept
        return targets

    def _range_ok(self, q: list[float], limits: StepLimits) -> bool:
        """True if ``q`` after the last two commands leaves a per-axis stop within the range."""
        for args in zip(
            q,
            self._q1,
            self._q2,
            limits.acc_target,
            limits.jerk_target,
            self._vbar,
            self._low,
            self._high,
        ):
            if not stop_keeps_range(*args):
                return False
        return True

    def _off_path(self, d: float, nearest: int, end: int) -> bool:
        """True if the distance ``d`` (beyond :attr:`path_tolerance`) is off the path.

        Farther than :attr:`path_tolerance` plus a quarter of the largest second difference
        of the samples from two before the ``nearest`` segment to two after it, up to ``end``
        (a curve through the samples, shaped by them, runs up to about an eighth of it from
        their polyline: the samples do not say where the path runs between).
        """
        path = self._path
        samples = path.samples
        nearest -= path.offset
        bend = 0.0
        for i in range(max(nearest - 2, 1), min(nearest + 3, end - path.offset)):
            a, b, c = samples[i - 1], samples[i], samples[i + 1]
            bend = max(bend, math.sqrt(sum((x - 2.0 * y + z) ** 2 for x, y, z in zip(a, b, c))))
        return d > self.path_tolerance + 0.25 * bend

    def _extrapolated(self, m: int) -> list[float]:
        """Sample ``m`` past the path's end.

        Along the last segment, for as many samples as a stop from the last segment's speed
        needs under these limits and the position limits allow (:meth:`end_path`), then held.
        """
        assert self._path_end is not None
        end, end_q, direction, reach = self._path_end
        steps = min(m - end, reach)
        return [a + steps * d for a, d in zip(end_q, direction)]

    def _read_sample(self, q_d_k: Any) -> list[float] | None:
        """The sample as a list of finite floats, or ``None`` if it is not one.

        Accepted: a float or integer array of shape ``(n_axes,)``, or a sequence of ``n_axes``
        real numbers. Booleans, strings, complex numbers and other objects are not samples.
        """
        sample: list[float]
        try:
            if type(q_d_k) is np.ndarray and q_d_k.dtype is _FLOAT64 and q_d_k.shape == self._shape:
                sample = q_d_k.tolist()  # the usual case: Python floats already
            elif isinstance(q_d_k, np.ndarray):
                if q_d_k.shape != self._shape:
                    return None
                kind = q_d_k.dtype.kind
                if kind == "f" and q_d_k.dtype.itemsize == 8:
                    sample = q_d_k.tolist()  # already Python floats  # type: ignore[assignment, unused-ignore]
                elif kind in "fiu":
                    sample = [float(x) for x in q_d_k.tolist()]
                else:
                    return None
            elif isinstance(q_d_k, (str, bytes, bytearray)):
                return None
            else:
                sample = []
                for x in q_d_k:
                    if type(x) is not float and (
                        isinstance(x, (bool, np.bool_)) or not isinstance(x, _REAL_TYPES)
                    ):
                        return None
                    sample.append(float(x))
        except (TypeError, ValueError):
            return None
        if len(sample) != self._n:
            return None
        total = sum(sample)
        if total - total != 0.0:  # a nan or inf entry (or a sum that overflows): look closer
            for x in sample:
                if x - x != 0.0:
                    return None
        return sample

    def _set_margins(self, q: list[float]) -> None:
        """Per-axis targets and check limits of a stop that starts at the command ``q``.

        Each limit keeps the relative margin ``margin`` free, and at least the rounding of
        positions of up to twice ``|q|`` (:func:`rounding_margins`): a tighter margin than the
        rounding of the commanded positions would ask the method for differences that float64
        cannot represent there. Sets :attr:`_static_limits` and the factors from a target to
        its check limit (:attr:`_acc_check_factor` for the reduced accelerations of methods
        without their own final stop).
        """
        limits, margin = self.limits, self.margin
        acc_margin = [min(m, MAX_ROUNDING_MARGIN) for m in rounding_margins(q, limits.abar, margin)]
        jerk_margin = [
            min(m, MAX_ROUNDING_MARGIN) for m in rounding_margins(q, limits.jbar, margin)
        ]
        acc_target = [float(x) * (1.0 - 2.0 * m) for x, m in zip(limits.abar, acc_margin)]
        jerk_target = [float(x) * (1.0 - 2.0 * m) for x, m in zip(limits.jbar, jerk_margin)]
        self._acc_check_factor = [(1.0 - m) / (1.0 - 2.0 * m) for m in acc_margin]
        jerk_check_factor = [(1.0 - m) / (1.0 - 2.0 * m) for m in jerk_margin]
        self._static_limits = StepLimits(
            acc_target,
            jerk_target,
            [x * f for x, f in zip(acc_target, self._acc_check_factor)],
            [x * f for x, f in zip(jerk_target, jerk_check_factor)],
            self.final_stop,
        )

    def _check_resolution(self, sample: list[float]) -> None:
        """Reject limits that float64 cannot resolve at the positions of the first sample."""
        limits = self.limits
        for name, per_step, si, unit in (
            ("max_acceleration", limits.abar, limits.max_acceleration, "rad/s^2"),
            ("max_jerk", limits.jbar, limits.max_jerk, "rad/s^3"),
        ):
            for axis, m in enumerate(rounding_margins(sample, per_step, 0.0)):
                if m > MAX_ROUNDING_MARGIN:
                    raise InvalidInputError(
                        f"{name} of axis {axis} is {si[axis]:g} {unit}: at cycle time "
                        f"{limits.cycle_time:g} s that is {per_step[axis]:.3g} rad per step, "
                        f"below what float64 resolves at the position {sample[axis]:g} rad "
                        f"(its rounding would take {m:.2g} of the limit, more than "
                        f"{MAX_ROUNDING_MARGIN:g}); use a longer cycle time or larger limits"
                    )

    def _set_stop_margins(self) -> None:
        """Margins for the positions where a stop or a change of speed starts (rounding)."""
        if max(map(abs, self._q1)) > self._plain_reach:
            self._set_margins(self._q1)
            self._margins_raised = True
        elif self._margins_raised:
            self._static_limits, self._acc_check_factor = self._plain_limits
            self._margins_raised = False

    def _start_stop_from_change(self, k: int) -> None:
        """The stop starts from the command of a change of speed (its ``s`` history)."""
        self._state = _BRAKING
        self._change = None
        self._stop_start = k
        self._range_stop = False
        self._near = max(math.floor(self._s), 0)
        self._method.reset()
        self._method.start_from(*self._s_history)  # type: ignore[attr-defined]

    def _start_change(self, k: int) -> None:
        """Start a change of speed, or redirect the one under way to the new target.

        From following, the command before was the sample before; from a stop, the change
        starts from the state the stop reached, if that is on the path (a stop that left it, or
        ran past the end of an ended path, stays a stop), once its braking lies within the
        change's room (:meth:`SpeedChange.takes_over`; the stop brakes on until then).
        """
        target = self._speed_target
        state = self._state
        if state is _OVERRIDE:
            assert self._change is not None
            self._change.target = target
            return
        if state is _FOLLOWING:
            history = (float(k - 1), float(k - 2), float(k - 3)) if k > 0 else (0.0, 0.0, 0.0)
        else:
            last = self._last
            left = last is not None and bool(
                last.flags.value & (_F_LEFT_PATH | _F_OFF_PATH | _F_PAST_PATH_END)
            )
            ended = self._path_end is not None and self._s >= self._path_end[0]
            if left or ended or self._range_stop or self._s != self._s:
                return
            history = self._s_history
        stated = self.options.program_share if isinstance(self.options, AliOptions) else None
        change = SpeedChange(target, history, stated)
        if state is _BRAKING and not change.takes_over(self._path, self._static_limits):
            self._change_pending = True  # the stop brakes on until the change can take over
            return
        self._set_stop_margins()
        self._s = history[0]
        self._s_history = history
        self._change = change
        self._state = _OVERRIDE
        self._stop_start = None

    def _change_step(self, k: int) -> tuple[list[float], float, bool, StepStatus]:
        """One step of the change of speed; a stop starts where it cannot go on (then braking)."""
        change = self._change
        assert change is not None
        q1 = self._q1
        v1, a1 = velocity_and_acceleration(q1, self._q2, self._q3)
        limits = self._static_limits
        end = self._path_end
        last = k if end is None else min(k, end[0])  # (an ended path came to rest at its end)
        q, s, feasible = change.step(self._path, q1, v1, a1, limits, float(last))
        if not feasible:
            self._start_stop_from_change(k)
            return q, s, False, _S_BRAKING
        if self._range and not self._range_ok(q, limits):
            self._start_stop_from_change(k)
            self._range_stop = True
            return q, s, False, _S_BRAKING
        self._s = s
        self._path.forget_before(math.floor(s) - KEEP_BEHIND)
        if end is not None and s >= end[0] and q == q1 and q1 == self._q2:
            self._state = _STOPPED  # at the end of a path that came to rest
            self._change = None
            return q, s, True, _S_STOPPED
        return q, s, True, _S_OVERRIDE

    def _brake(self, k: int) -> tuple[list[float], float, Any, int, bool, StepStatus, bool]:
        q1, q2, q3 = self._q1, self._q2, self._q3
        if self._range_stop:
            q, feasible = self._range_step()
            s, active, iterations, on_path = self._s, None, 1, False
        else:
            if not self._from_history:
                v1, a1 = velocity_and_acceleration(q1, q2, q3)
                plain = self._static_limits
                acc_target = reduced_acceleration_limits(
                    v1, a1, plain.acc_target, plain.jerk_target
                )
                limits = StepLimits(
                    acc_target,
                    plain.jerk_target,
                    [x * f for x, f in zip(acc_target, self._acc_check_factor)],
                    plain.jerk_check,
                    self.final_stop,
                )
                outcome = self._method.step(self._path, q1, v1, a1, self._s, limits)
            else:
                outcome = self._method.step_from_history(
                    self._path, q1, q2, q3, self._s, self._static_limits
                )
            q, s, active, iterations, feasible, on_path = outcome
            if self._range and not self._range_ok(q, self._static_limits):
                # the step would leave no stop within the velocity or position limits
                self._range_stop = True
                q, feasible = self._range_step()
                s, active, on_path = self._s, None, False
            self._s = s
        # keep the samples from the command's on (without a path parameter, from the nearest
        # segment) and the path's last one
        keep = min(k, self._near) if s != s else math.floor(s)
        if self._path_end is not None:
            keep = min(keep, self._path_end[0])
        self._path.forget_before(keep - KEEP_BEHIND)
        status = _S_BRAKING
        if q == q1 and q1 == q2:
            self._state = _STOPPED
            status = _S_STOPPED
        return q, s, active, iterations, feasible, status, on_path

    def _range_step(self) -> tuple[list[float], bool]:
        """A step of the per-axis stop (:mod:`pathstop.methods.axis_stop`) and its feasibility."""
        q1 = self._q1
        v1, a1 = velocity_and_acceleration(q1, self._q2, self._q3)
        limits = self._static_limits
        velocities = axis_stop_velocities(v1, a1, limits.acc_target, limits.jerk_target)
        q = [x + v for x, v in zip(q1, velocities)]
        return q, not violates(q, q1, v1, a1, limits)
