"""Offline speed changes: a desired array and speed events in, a checked run out, by the Stopper."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from pathstop._validation import FloatArray, check_fraction, check_index
from pathstop.checks import LimitReport, check_limits, has_rebound, path_deviation
from pathstop.errors import InvalidInputError
from pathstop.limits import Limits
from pathstop.methods import AliOptions
from pathstop.simulate import DEFAULT_EXTRA_STEPS, _checked_program, _follow_before
from pathstop.speed_change import release_gain
from pathstop.status import StepInfo, StepStatus, StopperState
from pathstop.stopper import DEFAULT_MARGIN, DEFAULT_PATH_TOLERANCE, Stopper

__all__ = [
    "SpeedEvent",
    "SpeedReport",
    "SpeedResult",
    "cycles_to_target",
    "forced_past",
    "simulate_speed",
]

SpeedEvent = tuple[int, float]
"""``(k, fraction)``: :meth:`Stopper.set_speed` ``(fraction)`` before the update of cycle ``k``."""

_STOP_STATUSES = frozenset(
    (StepStatus.BRAKING, StepStatus.STOPPED, StepStatus.OFF_PATH, StepStatus.INFEASIBLE)
)

SPEED_TOLERANCE = 1e-9
"""Slack on the speed along the path [samples/cycle] in :meth:`SpeedResult.check`: rounding."""
_FORCED_WIDENINGS = 8
"""Times :func:`forced_past` widens the stretch it bounds the path over to the release's reach."""


def forced_past(
    q_desired: FloatArray, s: float, speed: float, alpha: float, target: float, limits: Limits
) -> bool:
    """True if a speed ``speed`` changing by ``alpha`` per cycle at ``s`` must pass ``target``.

    With ``c1``, ``c2``, ``c3`` the first three derivatives of the path in ``s``, axis ``i``
    has the jerk ``c3_i sigma^3 + 3 c2_i sigma alpha + c1_i zeta`` on the path
    (:mod:`pathstop.speed_change`), so no command within the jerk limits ``J_i`` changes
    ``alpha`` by more than ``zeta_max = min_i (J_i + |c3_i| u^3 + 3 |c2_i| u |alpha|) / |c1_i|``
    per cycle, at speeds up to ``u``: the smallest slope and the largest bends of the desired's
    differences over the stretch the release travels (the most the path there allows). If
    letting ``alpha`` go at ``zeta_max`` still takes the speed past ``target``, no command
    stays short of it. Independent of the method; first order, as the identity is.
    """
    toward = target - speed
    if alpha == 0.0 or alpha * toward < 0.0 and abs(toward) > SPEED_TOLERANCE:
        return False  # not moving towards the target, or moving away from it
    q = np.asarray(q_desired, dtype=float)
    m = int(np.floor(s))
    if m < 3 or m + 4 >= q.shape[0]:
        return False
    jerk = np.asarray(limits.jbar)
    reach, after = 4, math.inf
    for _ in range(_FORCED_WIDENINGS):
        window = q[m - 3 : m + reach + 1]
        slope = np.abs(np.diff(window, axis=0)).min(axis=0)
        bend = np.abs(np.diff(window, 2, axis=0)).max(axis=0)
        third = np.abs(np.diff(window, 3, axis=0)).max(axis=0)
        moving = slope > 0.0
        if not np.any(moving):
            return False
        u = max(speed, speed + (after if math.isfinite(after) else 0.0), target)
        room = jerk + third * u**3 + 3.0 * bend * u * abs(alpha)
        zeta = float(np.min(room[moving] / slope[moving]))
        after = release_gain(alpha, zeta) - alpha  # the speed still gained after this cycle
        u = max(speed, speed + after, target)
        wanted = math.ceil(math.ceil(abs(alpha) / zeta) * u) + 2  # samples the release travels
        if wanted <= reach or m + reach + 1 >= q.shape[0]:
            break
        reach = wanted
    return abs(after) > abs(toward) + SPEED_TOLERANCE


def cycles_to_target(
    speed: FloatArray, q: FloatArray, k: int, end: int, fraction: float
) -> int | None:
    """Cycles from row ``k`` until ``fraction`` is reached, before row ``end`` (else ``None``).

    ``speed`` is the speed along the path per row and ``q`` the commands. A target above 0 is
    reached at the first row whose speed is within :data:`SPEED_TOLERANCE` of it; a stop at
    standstill (``q(k) == q(k-1) == q(k-2)``).
    """
    for row in range(k, min(end, speed.shape[0])):
        if fraction == 0.0:
            if (
                row >= 2
                and np.array_equal(q[row], q[row - 1])
                and (np.array_equal(q[row - 1], q[row - 2]))
            ):
                return row - k
        elif abs(speed[row] - fraction) <= SPEED_TOLERANCE:
            return row - k
    return None


@dataclass(frozen=True)
class SpeedReport:
    """Limits, path and speed report of a run with speed changes (:meth:`SpeedResult.check`).

    Attributes
    ----------
    limits
        The limit report of every command (backward differences, relative tolerance 1e-6).
    max_path_deviation
        Largest distance of a command from the polyline through the desired samples [rad].
    rebound
        True if a stop (target 0) reversed or moved again at standstill before the next event.
    overshoot
        True if the speed along the path passed a target and came back: below a lower target,
        or above a higher one (by more than :data:`SPEED_TOLERANCE`), from where the change of
        speed took over (a stop under way brakes on until its braking lies within the room of
        the change, :meth:`~pathstop.speed_change.SpeedChange.takes_over`), where it could
        have stayed short of it (see ``forced``).
    forced
        Events whose target the speed passed because it could not stay short of it: the target
        was set while the speed moved towards it faster than any jerk within the limits lets it
        stop changing (:func:`forced_past`). Indices into :attr:`SpeedResult.events`.
    unheld
        Events above 0 whose speed, once it had reached the target, left it by more than
        :data:`SPEED_TOLERANCE` before the next event or the program's last sample.
    hold_deviation
        The largest ``|speed - target|`` of those events after their target was reached
        [fraction of the program's speed].
    unreached
        Events whose target was not reached before the next event (or the end of the run), as
        indices into :attr:`SpeedResult.events`. A stop counts as reached at standstill.
    """

    limits: LimitReport
    max_path_deviation: float
    rebound: bool
    overshoot: bool
    unreached: tuple[int, ...]
    forced: tuple[int, ...] = ()
    unheld: tuple[int, ...] = ()
    hold_deviation: float = 0.0

    @property
    def ok(self) -> bool:
        """Within every limit, no rebound, no overshoot, every target reached and held."""
        return (
            self.limits.ok
            and not self.rebound
            and not self.overshoot
            and not self.unreached
            and not self.unheld
        )


@dataclass(frozen=True)
class SpeedResult:
    """Result of :func:`simulate_speed`.

    Attributes
    ----------
    q
        Commanded positions [rad], one row per cycle from sample 0, shape ``(M, n)``.
    s
        Path parameter of each command [samples].
    speed
        :attr:`Stopper.speed` after each cycle, as a fraction of the program's speed [-].
    lag
        :attr:`Stopper.lag` after each cycle [samples].
    steps
        :attr:`Stopper.last_step` of each cycle from the first event on.
    first
        Row of ``steps[0]`` (the first event's cycle).
    events
        The events, as given.
    end_index
        The row at which the command came to rest at the end of the program, or ``None`` if it
        had not within the simulated cycles.
    """

    q: FloatArray
    s: FloatArray
    speed: FloatArray
    lag: FloatArray
    steps: tuple[StepInfo, ...] = field(repr=False)
    first: int
    events: tuple[SpeedEvent, ...]
    end_index: int | None
    q_desired: FloatArray = field(repr=False)
    limits: Limits = field(repr=False)

    @property
    def statuses(self) -> tuple[StepStatus, ...]:
        """:attr:`StepInfo.status` of each step from the first event on."""
        return tuple(step.status for step in self.steps)

    def _braking(self, row: int) -> bool:
        """True if the command of ``row`` was a braking step (or standstill of a stop)."""
        index = row - self.first
        if not 0 <= index < len(self.steps):
            return False
        return self.steps[index].status in _STOP_STATUSES

    def reach_steps(self) -> list[int | None]:
        """Cycles from each event until its target was reached (``None``: not before the next).

        A target above 0 is reached at the first cycle whose speed is within
        :data:`SPEED_TOLERANCE` of it; a stop at standstill.
        """
        rows = self.speed.shape[0]
        return [
            cycles_to_target(
                self.speed,
                self.q,
                k,
                self.events[i + 1][0] if i + 1 < len(self.events) else rows,
                fraction,
            )
            for i, (k, fraction) in enumerate(self.events)
        ]

    def check(self) -> SpeedReport:
        """Limits, deviation from the desired polyline, rebound, targets passed, reached, held."""
        limit_report = check_limits(self.q, self.limits)
        deviation = path_deviation(self.q[self.first :], self.q_desired)
        rows = self.speed.shape[0]
        rebound = overshoot = False
        unreached, forced, unheld = [], [], []
        hold_deviation = 0.0
        reached = self.reach_steps()
        at_end = np.flatnonzero(self.s >= self.q_desired.shape[0] - 1)
        program_end = int(at_end[0]) if at_end.size else rows  # the speed falls to 0 there
        for i, (k, fraction) in enumerate(self.events):
            end = min(self.events[i + 1][0] if i + 1 < len(self.events) else rows, rows)
            steps = reached[i]
            if steps is None and k < min(rows, program_end):
                unreached.append(i)
            if k >= rows:
                continue
            if fraction == 0.0:
                rebound = rebound or has_rebound(self.q[:end], start=k)
                continue
            if steps is not None:
                held = self.speed[k + steps : min(end, program_end)]
                deviation_after = float(np.abs(held - fraction).max()) if held.size else 0.0
                hold_deviation = max(hold_deviation, deviation_after)
                if deviation_after > SPEED_TOLERANCE:
                    unheld.append(i)
            # from where the change takes over (a stop under way brakes on until it can)
            begin = k
            while begin < min(end, program_end) and self._braking(begin):
                begin += 1
            ahead = self.speed[begin : min(end, program_end)]
            if steps is not None:
                ahead = ahead[: max(k + steps + 1 - begin, 0)]
            start = float(self.speed[begin - 1])
            if start >= fraction:  # down to the target, or held: never below it
                passed = bool(np.any(ahead < fraction - SPEED_TOLERANCE))
            else:  # up to the target: never above it
                passed = bool(np.any(ahead > fraction + SPEED_TOLERANCE))
            if passed and begin >= 2:
                alpha = float(self.speed[begin - 1] - self.speed[begin - 2])
                s = float(self.s[begin - 1])
                if forced_past(self.q_desired, s, start, alpha, fraction, self.limits):
                    forced.append(i)
                    passed = False
            overshoot = overshoot or passed
        return SpeedReport(
            limit_report,
            float(deviation.max()),
            rebound,
            overshoot,
            tuple(unreached),
            tuple(forced),
            tuple(unheld),
            hold_deviation,
        )


def simulate_speed(
    q_desired: Any,
    events: Sequence[SpeedEvent],
    limits: Limits,
    method: str = "ali",
    margin: float = DEFAULT_MARGIN,
    path_tolerance: float = DEFAULT_PATH_TOLERANCE,
    options: AliOptions | None = None,
    extra_steps: int = DEFAULT_EXTRA_STEPS,
) -> SpeedResult:
    """Run a program with speed changes offline by feeding ``q_desired`` to a Stopper.

    Parameters
    ----------
    q_desired
        Desired joint positions [rad], shape ``(N, n_axes)``, one row per cycle; the path ends
        at the last row (:meth:`Stopper.end_path` after it).
    events
        ``(k, fraction)`` pairs, ``k`` non-decreasing and ``k >= 1``: ``set_speed(fraction)``
        before the update of cycle ``k`` (``fraction`` 0 is :meth:`Stopper.trigger`, 1
        :meth:`Stopper.resume`). ``k`` may lie beyond ``N`` (the stream has ended).
    limits
        Acceleration and jerk limits and the cycle time.
    method, margin, path_tolerance, options
        As for :class:`~pathstop.Stopper` (``set_speed`` needs ``method="ali"``).
    extra_steps
        Cycles simulated beyond the end of ``q_desired`` and the last event before the run is
        given up (``end_index`` is then ``None``).

    Returns
    -------
    SpeedResult
        Offline equals online bit for bit: ``q`` is what the online stopper returns.
    """
    q_desired = _checked_program(q_desired, limits)
    n_samples = q_desired.shape[0]
    extra_steps = check_index(extra_steps, "extra_steps", 0, 10**9)
    checked: list[SpeedEvent] = []
    for i, event in enumerate(events):
        try:
            k, fraction = event
        except (TypeError, ValueError):
            raise InvalidInputError(
                f"events[{i}] must be a pair (k, fraction), got {event!r}"
            ) from None
        k = check_index(k, f"events[{i}] cycle", 1, 10**9)
        if checked and k < checked[-1][0]:
            raise InvalidInputError(
                f"events must be in cycle order: events[{i}] at {k} after {checked[-1][0]}"
            )
        checked.append((k, check_fraction(fraction, f"events[{i}] fraction")))
    stopper = Stopper(limits, method=method, margin=margin, path_tolerance=path_tolerance,
                      options=options)  # fmt: skip
    if method != "ali" and checked:
        stopper.set_speed(checked[0][1])  # raises the method's error
    first = min(checked[0][0], n_samples) - 1 if checked else n_samples
    first = _follow_before(stopper, q_desired, first)
    rows: list[FloatArray] = []
    s_values: list[float] = []
    speeds: list[float] = []
    lags: list[float] = []
    steps: list[StepInfo] = []
    held = q_desired[-1]
    last_event = checked[-1][0] if checked else 0
    horizon = max(n_samples, last_event + 1) + extra_steps
    next_event = 0
    end_index = None
    for k in range(first, horizon):
        if k == n_samples:
            stopper.end_path()
        while next_event < len(checked) and checked[next_event][0] == k:
            stopper.set_speed(checked[next_event][1])
            next_event += 1
        rows.append(stopper.update(q_desired[k] if k < n_samples else held))
        info = stopper.last_step
        assert info is not None
        s_values.append(info.s)
        speeds.append(stopper.speed)
        lags.append(stopper.lag)
        if checked and k >= checked[0][0]:
            steps.append(info)
        if (
            k >= last_event
            and stopper.state is StopperState.STOPPED
            and (stopper.path_ended or not checked or checked[-1][1] == 0.0)
        ):
            if stopper.path_ended and checked and checked[-1][1] > 0.0:
                end_index = k
            break
    q = np.concatenate([q_desired[:first], np.array(rows)])
    q.setflags(write=False)
    before = np.arange(first, dtype=np.float64)
    s = np.concatenate([before, np.array(s_values)])
    speed = np.concatenate([np.ones(first), np.array(speeds)])
    lag = np.concatenate([np.zeros(first), np.array(lags)])
    for array in (s, speed, lag):
        array.setflags(write=False)
    first_event = checked[0][0] if checked else q.shape[0]
    return SpeedResult(q, s, speed, lag, tuple(steps), first_event, tuple(checked), end_index,
                       q_desired, limits)  # fmt: skip
