"""The online stopper: one :meth:`Stopper.update` per control cycle."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from pathstop._validation import FloatArray, as_trajectory, check_choice
from pathstop.errors import InvalidInputError
from pathstop.final_stop import reduced_acceleration_limits
from pathstop.limits import Limits
from pathstop.methods import METHODS, AliOptions, check_options, make_method
from pathstop.methods.base import StepLimits, velocity_and_acceleration
from pathstop.path import KEEP_BEHIND, DesiredPath
from pathstop.status import StepInfo, StepStatus, StopperState

__all__ = ["Stopper", "DEFAULT_MARGIN", "MAX_ROUNDING_MARGIN", "ROUNDING_ULPS", "rounding_margins"]

DEFAULT_MARGIN = 1e-7
"""Relative margin inside the limits: the paper's epsilon, as a fraction of each limit."""

ROUNDING_ULPS = 16.0
"""Units in the last place of a position that a limit's margin covers at least: a third
difference of rounded positions carries up to 4 of them, the curve's evaluation a few more."""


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
_BRAKING = StopperState.BRAKING
_FOLLOWING = StopperState.FOLLOWING
_STOPPED = StopperState.STOPPED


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
    """

    def __init__(
        self,
        limits: Limits,
        method: str = "ali",
        final_stop: bool = True,
        margin: float = DEFAULT_MARGIN,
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
        self.limits = limits
        self.method = method
        self.final_stop = bool(final_stop)
        self.margin = float(margin)
        self.options = check_options(options, method)
        self._method = make_method(method, self.options)
        # the method computes its step from the last three commands (its own final stop, or none)
        self._from_history = not (self.final_stop and not self._method.own_final_stop)
        n = limits.n_axes
        self._n = n
        self._shape = (n,)
        self._static_limits: StepLimits
        self._acc_check_factor: list[float]
        self._set_margins([0.0] * n)
        self._plain_limits = (self._static_limits, self._acc_check_factor)
        # positions up to which the rounding stays within ``margin`` of every limit
        self._plain_reach = min(
            min(_plain_reach(a, margin), _plain_reach(j, margin))
            for a, j in zip(limits.abar, limits.jbar)
        )
        self._margins_raised = False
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
        self._last: StepInfo | None = None
        self._path_end: tuple[int, list[float], list[float]] | None = None
        self._method.reset()

    def trigger(self) -> None:
        """Request a stop: the next :meth:`update` is the first braking step."""
        if self._state is _FOLLOWING:
            self._trigger_pending = True

    def revise_path(self, start_index: int, samples: Any) -> None:
        """Replace received desired samples from ``start_index`` on, as a sensor correction does.

        Parameters
        ----------
        start_index
            Index of the first sample replaced. It must lie ahead of the path parameter,
            ``start_index > floor(s)``, and the samples replaced must have been received
            (``start_index + len(samples) - 1 <= k``).
        samples
            The corrected samples [rad], shape ``(M, n_axes)``, finite.

        Notes
        -----
        The robot continues from where it is to the corrected path: the paper's ALI through its
        first piece from ``q_c(k-1)`` (eqs. (15), (19)), the robust ALI through a smooth join
        onto the corrected curve before the next sample. While following, nothing received lies
        ahead of the command, and DPI only ever aims at the newest sample: the next
        :meth:`update` carries a correction there. Raises :class:`InvalidInputError` naming the
        index when it is behind ``floor(s)`` or beyond the newest sample.
        """
        rows = as_trajectory(samples, "samples", self._n)
        if isinstance(start_index, bool) or not isinstance(start_index, (int, np.integer)):
            raise InvalidInputError(f"start_index must be an integer, got {start_index!r}")
        start = int(start_index)
        newest = self._path.newest
        if self._state is not _BRAKING or math.isnan(self._s):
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
        self._method.before_revision(self._path)
        self._path.replace(start, rows.tolist())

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
        Never raises on a bad sample inside the loop: a non-finite or wrongly shaped sample is
        ignored (replaced by the extrapolation of the last segment), reported as
        ``StepStatus.INVALID_SAMPLE``, and, while following, starts a stop on the path known so
        far. While braking, a sample equal to the previous one means the desired path has
        ended (or stopped changing): from then on the path continues along its last segment,
        later samples are ignored, and steps past the end are reported as
        ``StepStatus.PATH_END``.
        """
        sample = self._read_sample(q_d_k)
        invalid = sample is None
        if sample is None:
            if not self._path.samples:
                raise InvalidInputError(
                    f"the first sample must be finite with shape ({self._n},), got {q_d_k!r}"
                )
            sample = self._predicted_sample()
            if self._state is _FOLLOWING:
                self._trigger_pending = True
        elif self._state is _BRAKING:
            sample = self._check_path_end(sample)
        self._path.append(sample)
        k = self._path.newest
        if k == 0:
            self._check_resolution(sample)
            self._q1 = self._q2 = self._q3 = sample
        if self._trigger_pending:
            self._trigger_pending = False
            if max(map(abs, self._q1)) > self._plain_reach:
                self._set_margins(self._q1)
                self._margins_raised = True
            elif self._margins_raised:
                self._static_limits, self._acc_check_factor = self._plain_limits
                self._margins_raised = False
            self._state = _BRAKING
            self._s = float(k - 1) if k > 0 else 0.0
            self._path_end = None
            self._method.reset()
        if self._state is _FOLLOWING:
            q = sample
            self._s = float(k)
            info = StepInfo(k, float(k), _S_FOLLOWING)
            self._path.forget_before(k - KEEP_BEHIND)
        elif self._state is _STOPPED:
            q = self._q1
            info = StepInfo(k, self._s, _S_STOPPED)
        else:
            q, info = self._brake(k)
        if invalid:
            info = StepInfo(
                k, info.s, _S_INVALID_SAMPLE, info.active, info.iterations, info.feasible
            )
        elif self._path_end is not None and info.status is not _S_FOLLOWING:
            end_q, direction = self._path_end[1], self._path_end[2]
            if sum((a - b) * d for a, b, d in zip(q, end_q, direction)) > 0.0:
                info = StepInfo(k, info.s, _S_PATH_END, info.active, info.iterations, info.feasible)
        self._q3, self._q2, self._q1 = self._q2, self._q1, q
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
        Equivalent, bit for bit, to calling :meth:`update` on every row while following, but
        without the per-row cost: only the last samples are kept, so an offline stop or a stop
        map costs the length of the stop, not the position of its trigger. Raises
        :class:`InvalidInputError` on a non-finite row or when not following (it is meant for
        offline use, not the control loop).
        """
        if self._state is not _FOLLOWING or self._trigger_pending:
            raise InvalidInputError(
                f"follow() needs the stopper to be following, it is {self._state.value}"
                + (" with a trigger pending" if self._trigger_pending else "")
            )
        rows = as_trajectory(q_desired, "q_desired", self._n)
        if rows.shape[0] == 0:
            return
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
        k = self._path.newest
        self._s = float(k)
        self._last = StepInfo(k, float(k), _S_FOLLOWING)

    # ----------------------------------------------------------------------------------------
    # internals

    def _predicted_sample(self) -> list[float]:
        """The next sample, extrapolated (for a sample that is ignored).

        Past the path's end along its last segment, else :meth:`DesiredPath.predicted`: the
        quadratic through the last three samples, so the curve through the samples bends no
        more than a desired trajectory within the limits does. A linear extrapolation would flip
        the curvature at the ignored sample.
        """
        if self._path_end is not None:
            return self._extrapolated(self._path.newest + 1)
        return self._path.predicted()

    def _check_path_end(self, sample: list[float]) -> list[float]:
        """While braking, a sample equal to the previous one ends the path (or it has ended).

        From then on the path continues along the direction of its last segment (for as far as a
        stop needs, then it is held), so that a stop that needs more path than is left keeps the
        limits and ends as close to the end as they allow; steps past the end are reported as
        ``PATH_END``.
        """
        samples = self._path.samples
        if self._path_end is None:
            if sample != samples[-1]:
                return sample
            last = samples[-1]
            before = samples[-2] if len(samples) >= 2 else last
            self._path_end = (self._path.newest, list(last), [a - b for a, b in zip(last, before)])
        return self._extrapolated(self._path.newest + 1)

    def _extrapolated(self, m: int) -> list[float]:
        """Sample ``m`` past the path's end.

        Along the last segment, for as many samples as a stop from the last segment's speed
        needs under these limits, then held.
        """
        assert self._path_end is not None
        end, end_q, direction = self._path_end
        reach = 10 + max(
            math.ceil(abs(d) / a + a / j)
            for d, a, j in zip(direction, self.limits.abar, self.limits.jbar)
        )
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

    def _brake(self, k: int) -> tuple[list[float], StepInfo]:
        q1, q2, q3 = self._q1, self._q2, self._q3
        if not self._from_history:
            v1, a1 = velocity_and_acceleration(q1, q2, q3)
            plain = self._static_limits
            acc_target = reduced_acceleration_limits(v1, a1, plain.acc_target, plain.jerk_target)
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
        self._s = s
        self._path.forget_before((k if s != s else math.floor(s)) - KEEP_BEHIND)  # nan: k
        if not feasible:
            status = _S_INFEASIBLE
        elif not on_path:
            status = _S_OFF_PATH
        else:
            status = _S_BRAKING
        if q == q1 and q1 == q2:
            self._state = _STOPPED
            if feasible:
                status = _S_STOPPED
        # StepInfo(...) without its Python-level __new__ (the hot path of a braking cycle)
        return q, _new_tuple(StepInfo, (k, s, status, active, iterations, feasible))
