"""What a user would pick instead of pathstop: classic velocity scaling and Ruckig stops.

These are reference points for the benchmark, kept apart from pathstop's methods. Each is an
online object with the :class:`~pathstop.Stopper` interface (``update`` once per cycle,
``trigger`` to start the stop, ``state``), and :func:`simulate_baseline` runs one offline and
returns a :class:`~pathstop.StopResult`, so that exactly the same checks apply.

``classic``
    Classic velocity scaling, the paper's reference [1]: the increment toward the newest desired
    pose is scaled by one common factor ``alpha`` from the acceleration limit of the most
    critical axis (paper eqs. (1), (2) and (4) without the jerk term (3)); no jerk limit, no final
    stop. On a straight line it stays on the path; on curves it cuts corners like DPI.
``time-scaling``
    The program's time scaled by a speed factor that falls from 1 to 0 at a limited rate, as
    speed-scaling trajectory controllers do: on the path (the C2 curve through the samples that
    ``ali`` runs on), with the ramp a user would set from the acceleration limits; the jerk
    limits and the bends of the path are not looked at.
``ruckig-per-axis``
    Ruckig's velocity interface with target velocity and acceleration 0 and no synchronisation:
    each axis stops time-optimally on its own (continuous time). Off the path on anything but
    lucky straight lines; the continuous-time counterpart of :func:`pathstop.lower_bound_steps`.
``ruckig-sync``
    The same with time synchronisation: every axis reaches standstill at the same instant. What
    a Ruckig user gets today; off the path on curves.

Ruckig plans in continuous time. Its state at the trigger is taken from the cubic through the
last four commanded positions (so that a trajectory that continued with constant jerk would be
continued without a kink in its differences), and its trajectory is sampled once per cycle by
Ruckig's own online loop; the samples are then checked with the same backward differences as
everything else. Ruckig is the optional extra ``bench``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from pathstop._validation import (
    FloatArray,
    as_trajectory,
    check_choice,
    check_fraction,
    check_index,
)
from pathstop.curve import SegmentCache
from pathstop.errors import InvalidInputError, MissingExtraError
from pathstop.limits import Limits
from pathstop.path import KEEP_BEHIND, DesiredPath
from pathstop.simulate import DEFAULT_EXTRA_STEPS, StopResult, StopStatus
from pathstop.status import StopperState
from pathstop.stopper import DEFAULT_MARGIN

__all__ = [
    "BASELINES",
    "ClassicScaling",
    "RuckigStop",
    "TimeScaling",
    "make_baseline",
    "simulate_baseline",
]

BASELINES = ("classic", "time-scaling", "ruckig-per-axis", "ruckig-sync")
"""Names accepted by :func:`make_baseline` and :func:`simulate_baseline`."""


def _checked_limits(limits: Any) -> Limits:
    if not isinstance(limits, Limits):
        raise InvalidInputError(f"limits must be a pathstop.Limits, got {type(limits).__name__}")
    return limits


class _OnlineBaseline:
    """Following, history of the last four commands and standstill detection."""

    def __init__(self, limits: Limits) -> None:
        self.limits = _checked_limits(limits)
        self._n = limits.n_axes
        self.reset()

    @property
    def n_axes(self) -> int:
        """Number of axes."""
        return self._n

    @property
    def state(self) -> StopperState:
        """Following, braking or stopped."""
        return self._state

    @property
    def k(self) -> int:
        """Index of the last cycle (-1 before the first update)."""
        return self._k

    def reset(self) -> None:
        """Forget every sample and return to following."""
        self._state = StopperState.FOLLOWING
        self._trigger_pending = False
        self._k = -1
        self._history: list[list[float]] = []  # q_c(k-4), ..., q_c(k-1), oldest first

    def trigger(self) -> None:
        """Request a stop: the next :meth:`update` is the first braking step."""
        if self._state is StopperState.FOLLOWING:
            self._trigger_pending = True

    def follow(self, q_desired: Any) -> None:
        """Feed many samples while following, as :meth:`update` on each would, in one call."""
        if self._state is not StopperState.FOLLOWING or self._trigger_pending:
            raise InvalidInputError(f"follow() needs a following baseline, it is {self._state}")
        rows = as_trajectory(q_desired, "q_desired", self._n)
        for row in rows[-4:].tolist():
            self._remember(row)
        self._k += rows.shape[0]
        self._took(rows[-(KEEP_BEHIND + 1) :].tolist(), rows.shape[0])

    def update(self, q_d_k: Any) -> FloatArray:
        """Take the desired sample ``q_d(k)`` [rad], shape ``(n_axes,)``; return ``q_c(k)``.

        Unlike :class:`~pathstop.Stopper`, a baseline does not guard the control loop: a
        non-finite or wrongly shaped sample raises :class:`~pathstop.InvalidInputError`.
        """
        sample = [float(x) for x in q_d_k]
        if len(sample) != self._n or not all(math.isfinite(x) for x in sample):
            raise InvalidInputError(f"q_d_k must be finite with shape ({self._n},), got {q_d_k!r}")
        self._k += 1
        self._took([sample], 1)
        if self._trigger_pending:
            self._trigger_pending = False
            self._state = StopperState.BRAKING
            self._start_braking()
        if self._state is StopperState.FOLLOWING:
            q = sample
        elif self._state is StopperState.STOPPED:
            q = self._history[-1]
        else:
            q = self._brake(sample)
            if q == self._history[-1] and q == self._history[-2]:
                self._state = StopperState.STOPPED
        self._remember(q)
        return np.array(q)

    def _remember(self, q: list[float]) -> None:
        if not self._history:
            self._history = [q, q, q]  # samples before the first equal it
        self._history = [*self._history[-3:], q]

    def _took(self, tail: list[list[float]], count: int) -> None:
        """Hook called with the desired samples taken: ``count`` of them, the last ``tail``."""

    def _start_braking(self) -> None:
        """Hook called before the first braking step."""

    def _brake(self, sample: list[float]) -> list[float]:
        raise NotImplementedError


class ClassicScaling(_OnlineBaseline):
    """Classic velocity scaling [1]: one common factor from the most critical axis's acceleration.

    Each braking step ``q_c(k) = q_c(k-1) + alpha (q_d(k) - q_c(k-1))`` (eq. (1)), with
    ``alpha = max_i alpha_ai`` (eq. (4)) and ``alpha_ai`` from eq. (2): the factor at which axis
    ``i`` decelerates by exactly its acceleration limit, truncated to ``[0, 1]``, evaluated only
    where ``|v_ci(k-1)|`` exceeds the limit and ``q_di(k) != q_ci(k-1)``. No jerk limit and no
    final stop: expect jerk violations at the start and the end of every stop.

    Parameters
    ----------
    limits
        Acceleration limits are used; jerk limits are ignored by design.
    margin
        Relative margin inside the acceleration limit, as for :class:`~pathstop.Stopper`.
    """

    def __init__(self, limits: Limits, margin: float = DEFAULT_MARGIN) -> None:
        if not (isinstance(margin, (int, float)) and 0.0 <= margin <= 1e-3):
            raise InvalidInputError(f"margin must be a number in [0, 1e-3], got {margin!r}")
        self._abar = [float(x) * (1.0 - margin) for x in _checked_limits(limits).abar]
        super().__init__(limits)

    def _brake(self, sample: list[float]) -> list[float]:
        q1, q2 = self._history[-1], self._history[-2]
        alpha = 0.0
        for qd, qc, qc2, abar in zip(sample, q1, q2, self._abar):
            d = qd - qc
            v = qc - qc2
            if d != 0.0 and abs(v) > abar:
                alpha = max(alpha, min(max((v - math.copysign(abar, v)) / d, 0.0), 1.0))  # (2)
        return [qc + alpha * (qd - qc) for qd, qc in zip(sample, q1)]  # (1)


class TimeScaling(_OnlineBaseline):
    """The program's time scaled by a rate-limited factor: a stop as speed scaling makes it.

    The command is the program at a time ``tau`` [samples] that advances each cycle by the speed
    factor ``f``, ``tau(k) = tau(k-1) + f(k)``, on the C2 curve through the samples
    (:mod:`pathstop.curve`, the curve ``ali`` runs on), so it never leaves the path. At the
    trigger ``f`` falls from 1 to 0 by ``1 / ramp`` per cycle, with ``ramp = max_i |v_i| /
    abar_i`` steps for the velocity ``v`` of the commands at the trigger [rad/step] and the
    acceleration limits [rad/step^2]: the ramp a user would set so that a straight line at
    constant speed decelerates every axis within its limit. The jerk limits are not looked at
    (the deceleration jumps at both ends of the ramp), nor are the bends of the path or the
    program's own changes of speed during the ramp: there the limits may be exceeded.
    :meth:`set_speed` moves the factor to any fraction at the same rate, and back up from
    standstill (the speed override of speed-scaling controllers).

    Parameters
    ----------
    limits
        Acceleration limits set the ramp; jerk limits are ignored by design.
    """

    def __init__(self, limits: Limits) -> None:
        self._abar = [float(x) for x in _checked_limits(limits).abar]
        super().__init__(limits)

    def reset(self) -> None:
        """Forget every sample and return to following."""
        super().reset()
        self._path = DesiredPath(self._n)
        self._cache = SegmentCache()
        self._factor = 1.0
        self._rate = 1.0
        self._tau = 0.0
        self._target = 0.0

    @property
    def speed(self) -> float:
        """The speed factor ``f`` of the last cycle [-]: 1 while following, 0 stopped."""
        if self._state is StopperState.FOLLOWING:
            return 1.0
        return 0.0 if self._state is StopperState.STOPPED else self._factor

    def trigger(self) -> None:
        """Request a stop: the factor falls to 0 (``set_speed(0)``)."""
        self.set_speed(0.0)

    def set_speed(self, fraction: float) -> None:
        """Move the factor to ``fraction`` of the program's speed, ``0 <= fraction <= 1``.

        At the ramp's rate (set at the first change from the speed of the commands then), from
        the next :meth:`update`; from standstill too (a resume).
        """
        self._target = check_fraction(fraction, "fraction")
        state = self._state
        if state is StopperState.FOLLOWING:
            self._trigger_pending = self._target < 1.0
        elif state is StopperState.STOPPED:
            if self._target > 0.0:
                self._state = StopperState.OVERRIDE
        else:
            self._state = StopperState.OVERRIDE if self._target > 0.0 else StopperState.BRAKING

    def _took(self, tail: list[list[float]], count: int) -> None:
        path = self._path
        path.extend_tail(tail, count)
        if self._state is StopperState.FOLLOWING:  # only a scaled command reads those behind
            path.forget_before(path.newest - KEEP_BEHIND)

    def _start_braking(self) -> None:
        q1, q2 = self._history[-1], self._history[-2]
        ramp = max((abs(a - b) / abar for a, b, abar in zip(q1, q2, self._abar)), default=0.0)
        self._rate = 1.0 / max(ramp, 1.0)
        self._factor = 1.0
        self._tau = float(self._k - 1)  # the command before was the sample before
        if self._target > 0.0:
            self._state = StopperState.OVERRIDE

    def _brake(self, sample: list[float]) -> list[float]:
        path = self._path
        if self._factor > self._target:
            self._factor = max(self._factor - self._rate, self._target)
        else:
            self._factor = min(self._factor + self._rate, self._target)
        self._tau = min(self._tau + self._factor, float(path.newest))
        m = min(math.floor(self._tau), path.newest - 1)
        t = self._tau - m
        c0, c1, c2, c3, c4, c5 = self._cache.get(path, m)
        path.forget_before(m - KEEP_BEHIND)
        return [
            a + t * (b + t * (c + t * (d + t * (e + t * f))))
            for a, b, c, d, e, f in zip(c0, c1, c2, c3, c4, c5)
        ]


class RuckigStop(_OnlineBaseline):
    """Ruckig's velocity interface, target velocity 0: a stop that ignores the path.

    Parameters
    ----------
    limits
        Acceleration and jerk limits and the cycle time (Ruckig's ``delta_time``).
    synchronization
        ``"none"``: every axis stops time-optimally on its own; ``"time"``: all axes reach
        standstill together.

    Raises
    ------
    MissingExtraError
        If ``ruckig`` is not installed (``pip install pathstop[bench]``).

    Notes
    -----
    At the first braking step Ruckig starts from ``q_c(k-1)`` with velocity and acceleration of
    the cubic through ``q_c(k-4..k-1)``; every update then advances Ruckig's online loop by one
    cycle. After Ruckig reports ``Finished`` the final position is held. A Ruckig error is
    recorded in :attr:`error` and the position is held from there (a jump to rest).
    """

    def __init__(self, limits: Limits, synchronization: str = "none") -> None:
        _checked_limits(limits)
        check_choice(synchronization, "synchronization", ("none", "time"))
        try:
            import ruckig
        except ImportError as error:
            raise MissingExtraError("ruckig", "bench", "the Ruckig baselines") from error
        self._ruckig = ruckig
        self.synchronization = synchronization
        n = limits.n_axes
        self.otg = ruckig.Ruckig(n, limits.cycle_time)
        self.input = ruckig.InputParameter(n)
        self.output = ruckig.OutputParameter(n)
        self.input.control_interface = ruckig.ControlInterface.Velocity
        self.input.synchronization = (
            ruckig.Synchronization.No if synchronization == "none" else ruckig.Synchronization.Time
        )
        self.input.max_acceleration = [float(x) for x in limits.max_acceleration]
        self.input.max_jerk = [float(x) for x in limits.max_jerk]
        self.input.target_velocity = [0.0] * n
        self.input.target_acceleration = [0.0] * n
        self.error: str | None = None
        self.duration = math.nan  # of the planned stop [s]
        super().__init__(limits)

    def _start_braking(self) -> None:
        self.set_input_from_history()

    def set_input_from_history(self) -> None:
        """Set Ruckig's input to the state of the last four commands and reset its planner.

        Called by the first braking :meth:`update`; public so that a benchmark can drive
        :attr:`otg` with :attr:`input` and :attr:`output` itself.
        """
        q4, q3, q2, q1 = self._history
        t0 = self.limits.cycle_time
        velocity, acceleration = [], []
        for p1, p2, p3, p4 in zip(q1, q2, q3, q4):
            v = p1 - p2  # backward differences at k-1 [rad/step^n]
            a = v - (p2 - p3)
            j = a - ((p2 - p3) - (p3 - p4))
            velocity.append((v + a / 2.0 + j / 3.0) / t0)  # derivatives of the cubic at k-1
            acceleration.append((a + j) / t0**2)
        self.input.current_position = list(q1)
        self.input.current_velocity = velocity
        self.input.current_acceleration = acceleration
        self._finished = False
        self.otg.reset()

    def _brake(self, sample: list[float]) -> list[float]:
        if self._finished or self.error is not None:
            return self._history[-1]
        result = self.otg.update(self.input, self.output)
        if result not in (self._ruckig.Result.Working, self._ruckig.Result.Finished):
            self.error = str(result)
            return self._history[-1]
        if self.output.new_calculation:
            self.duration = float(self.output.trajectory.duration)
        q = [float(x) for x in self.output.new_position]
        self.output.pass_to_input(self.input)
        self._finished = result == self._ruckig.Result.Finished
        return q


def make_baseline(name: str, limits: Limits) -> ClassicScaling | TimeScaling | RuckigStop:
    """A new online baseline object by name, one of :data:`BASELINES`."""
    check_choice(name, "baseline", BASELINES)
    if name == "classic":
        return ClassicScaling(limits)
    if name == "time-scaling":
        return TimeScaling(limits)
    return RuckigStop(limits, "none" if name == "ruckig-per-axis" else "time")


def simulate_baseline(
    q_desired: Any,
    trigger: int,
    limits: Limits,
    baseline: str,
    extra_steps: int = DEFAULT_EXTRA_STEPS,
) -> StopResult:
    """Run a baseline stop offline, as :func:`pathstop.simulate_stop` runs a method.

    Parameters
    ----------
    q_desired
        Desired joint positions [rad], shape ``(N, n_axes)``; held at the last row after it.
    trigger
        Index of the first braking step, ``1 <= trigger <= N - 1``.
    limits
        Acceleration and jerk limits and the cycle time.
    baseline
        One of :data:`BASELINES`.
    extra_steps
        Cycles simulated beyond the end of ``q_desired`` before giving up (``NOT_STOPPED``).

    Returns
    -------
    StopResult
        Commanded positions from sample 0 to standstill; ``s`` is ``nan`` while braking and
        ``steps`` is empty. ``status`` is ``INFEASIBLE`` if Ruckig returned an error,
        ``PATH_END`` if braking went on past the last desired sample, else ``STOPPED``
        (or ``NOT_STOPPED``).
    """
    q_desired = as_trajectory(q_desired, "q_desired", _checked_limits(limits).n_axes)
    n_samples = q_desired.shape[0]
    if n_samples < 2:
        raise InvalidInputError(f"q_desired needs at least 2 samples, got {n_samples}")
    trigger = check_index(trigger, "trigger", 1, n_samples - 1)
    extra_steps = check_index(extra_steps, "extra_steps", 0, 10**9)
    stopper = make_baseline(baseline, limits)
    stopper.follow(q_desired[:trigger])
    stopper.trigger()
    rows: list[FloatArray] = list(q_desired[:trigger])
    path_end = False
    for k in range(trigger, n_samples + extra_steps):
        rows.append(stopper.update(q_desired[min(k, n_samples - 1)]))
        if stopper.state is StopperState.STOPPED:
            break
        path_end = path_end or k >= n_samples  # braking on the held last sample
    if stopper.state is not StopperState.STOPPED:
        status = StopStatus.NOT_STOPPED
    elif isinstance(stopper, RuckigStop) and stopper.error is not None:
        status = StopStatus.INFEASIBLE
    elif path_end:
        status = StopStatus.PATH_END
    else:
        status = StopStatus.STOPPED
    q = np.array(rows)
    q.setflags(write=False)
    s = np.full(q.shape[0], np.nan)
    s[:trigger] = np.arange(trigger, dtype=np.float64)
    s.setflags(write=False)
    return StopResult(q, s, trigger, q.shape[0] - 1, status, q_desired, limits, ())
