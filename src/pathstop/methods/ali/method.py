"""The project's arc-length interpolation, ``"ali"``: the paper's idea, made robust.

The paper's ALI (Section III-A, :mod:`pathstop.methods.ali_paper`) takes, each step, the
smallest path parameter ``s`` that satisfies every axis, on straight segments between samples;
on curved paths it runs out of feasible answers and jumps to ``q_d(k)``. This method keeps its
representation -- the command is the point of the desired path at a path parameter ``s(k)``
that never decreases -- and chooses ``s(k)`` in stages (``docs/robust-ali.md`` states each with
its job, its principle and its equations):

1. **The path between samples** is the causal C2 quintic of :mod:`pathstop.curve`, so a step
   shorter than a sample never takes a sample's whole turn.
2. **The feasible interval of s.** The curve is linearised at the zero-jerk continuation
   ``sigma1 + alpha1``; every axis' bounds (20), (21) on ``v_c(k)`` map onto an interval of ``s``
   (:meth:`Ali._shift_range`). A chosen ``s`` is checked on the exact backward differences
   (:meth:`Ali._violation`); Newton steps and a search find the nearest ``s`` that passes, else
   the least bad one is taken with ``feasible=False`` (:meth:`Ali._settle`).
3. **Braking in s**: ``sigma = s(k) - s(k-1)`` follows (13), (14) with the capacities of stage 2.
   No harder than a state from which the braking can be held to standstill or eased off on
   every path within the shares of the limits the received samples used (or
   :attr:`~pathstop.methods.ali.options.AliOptions.program_share`, where larger): stage 3b,
   :mod:`pathstop.methods.ali.recoverable`.
4. **The final approach**, (5)-(10) on the scalar ``s`` with the upward jerk capacity of the
   step (``Tuning.capacity_window``) times ``final_share``, bounded by each axis' jerk through
   its slope over the rest of the stop and, beyond the newest sample, by what a desired within
   its limits can do (:meth:`Ali._final_jerk`).
5. **Straight paths**: the axes decouple, so no axis brakes harder than its own final stop
   (:meth:`Ali._joint_floor`), and once the rest lies on received samples each axis takes its
   own exact stop (:meth:`Ali._line_stop_fits`).
6. **A checked plan**: once the rest of a stop fits into the received samples, a step is taken
   only if a plan to standstill from it passes the exact check (:meth:`Ali._braking_plan`).
7. **Viability** before that: a step after which ``viable_depth`` steps on the extrapolated path
   cannot keep the limits is replaced by one that brakes less (:meth:`Ali._viable`,
   :meth:`Ali._rescue`).
8. **The fallback**: where no ``s`` keeps the limits, every axis stops on its own
   (:mod:`pathstop.methods.axis_stop`), reported ``on_path=False``.

The options are :class:`~pathstop.methods.ali.options.AliOptions`; the numerics are the private
:class:`~pathstop.methods.ali.tuning.Tuning`. With ``final_stop=False`` there is no final
approach and no plan: the velocity reaches zero with the deceleration still on and the step
that holds the stop exceeds the jerk limit (the rebound of the paper's Fig. 8, reported
``feasible=False``) instead of the robot moving back along the path.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass

from pathstop.curve import SegmentCache
from pathstop.final_stop import (
    final_stop_steps,
    reduced_acceleration_limit,
)
from pathstop.methods.ali.final_approach import (
    eased_limit,
    eased_limits,
    least_distance_to_turn,
    own_stop_distance,
)
from pathstop.methods.ali.options import AliOptions
from pathstop.methods.ali.recoverable import SegmentBounds, recoverable_braking
from pathstop.methods.ali.tuning import TUNING, Tuning
from pathstop.methods.axis_stop import axis_stop_velocities, can_keep_limits
from pathstop.methods.base import BrakingMethod, StepLimits, StepOutcome
from pathstop.path import DesiredPath
from pathstop.status import ActiveConstraint, ConstraintKind

__all__ = ["Ali"]

_ROUNDING = 64.0 * 2.0**-52
"""Distance from a line, relative to the largest joint value, within which ``Ali._straight``
counts a sample as on it whatever ``straight_tolerance`` asks: the rounding of the samples
(near standstill the chord per sample is so short that ``1e-9`` of it is below their
rounding)."""
_ACC = ConstraintKind.ACCELERATION
_JERK = ConstraintKind.JERK


def _along_across(row: list[float], unit: list[float]) -> tuple[float, float]:
    """Component of ``row`` along the unit vector ``unit``, and the norm of the rest."""
    along = sum(x * u for x, u in zip(row, unit))
    across = [x - along * u for x, u in zip(row, unit)]
    return along, math.sqrt(sum(x * x for x in across))


@dataclass
class _Range:
    """Bounds on a shift ``delta`` of ``s`` from a linearisation point, per constraint kind."""

    acc_lo: float = -math.inf
    acc_hi: float = math.inf
    jerk_lo: float = -math.inf
    jerk_hi: float = math.inf
    acc_axis: int = 0
    jerk_axis: int = 0
    blocked: bool = False  # an axis that does not move along the path violates a bound

    @property
    def lo(self) -> float:
        return max(self.acc_lo, self.jerk_lo)

    @property
    def hi(self) -> float:
        return min(self.acc_hi, self.jerk_hi)


class Ali(BrakingMethod):
    """Robust arc-length interpolation; see the module docstring for the method."""

    name = "ali"
    own_final_stop = True

    def __init__(self, options: AliOptions | None = None, tuning: Tuning = TUNING) -> None:
        self._options = AliOptions() if options is None else options
        self._tuning = tuning
        depth = tuning.cubic_depth
        self._cubic_depth = self._options.viable_depth if depth is None else depth
        self._cache = SegmentCache()
        self._bounds = SegmentBounds()
        self._s_hist: list[float] | None = None
        self._capacities: list[float] = []
        self._plan: list[float] | None = None
        self._plan_revision = -1
        self._plan_left_path = False
        self._steps = 0
        self._revision: int | None = None  # path revision the curve was last joined to
        self._join: tuple[float, float] | None = None  # where the blend to a revision runs
        self._old: tuple[DesiredPath, SegmentCache] | None = None  # the path before it
        self._join_off_path = False
        self._axis_stop = False  # left the path: every axis brakes on its own
        self._joint_ramp = False  # the path was straight at the trigger: final ramp per axis
        self._straight_start = False  # the received path was one line at the trigger
        self._rest_start = False  # ... and its desired came to rest within the stop
        self._bent_ahead = False  # the joint-space ramp met a bend ahead of s
        self._line_end: int | None = None  # the sample the running line stop ends before

    def reset(self) -> None:
        """Forget the path parameter history, the look-ahead plan and cached segments."""
        self._cache.clear()
        self._bounds.clear()
        self._s_hist = None
        self._capacities = []
        self._plan = None
        self._plan_revision = -1
        self._steps = 0
        self._revision = None
        self._join = None
        self._old = None
        self._join_off_path = False
        self._axis_stop = False
        self._joint_ramp = False
        self._straight_start = False
        self._rest_start = False
        self._bent_ahead = False
        self._line_end = None

    def start_from(self, s1: float, s2: float, s3: float) -> None:
        """Start the stop from ``s`` of the last three commands, newest first [samples].

        Without it the first step takes the command to have followed the desired samples
        (``s(k-m) = k-m``); after a change of speed along the path it did not.
        """
        self._s_hist = [s1, s2, s3]

    def _line_jerk_share(self) -> float:
        """Share of the jerk limits the exact line stop plans with."""
        return self._tuning.rest_line_share if self._rest_start else self._tuning.line_share

    # -- the curve -------------------------------------------------------------------------

    def _point(self, path: DesiredPath, s: float) -> list[float]:
        """Position on the path at ``s``: the curve, blended from the old one after a revision."""
        q = self._curve_point(path, s)
        join = self._join
        if join is not None and join[0] <= s < join[1]:
            u = (s - join[0]) / (join[1] - join[0])
            w = 1.0 - u * u * u * (10.0 + u * (-15.0 + 6.0 * u))  # 1 - smootherstep
            return [a + w * d for a, d in zip(q, self._old_minus_new(path, s))]
        return q

    def _old_minus_new(self, path: DesiredPath, s: float) -> list[float]:
        """Old path minus corrected curve at ``s``.

        Beyond its newest sample the old path is continued with its slope and bend there, so
        that the blend never takes on the corrected curve's shape where old and new samples meet.
        """
        before = self._old_point(s)
        return [a - b for a, b in zip(before, self._curve_point(path, s))]

    def _old_minus_new_slope(self, path: DesiredPath, s: float) -> list[float]:
        """Derivative of :meth:`_old_minus_new` with respect to ``s``."""
        before = self._old_point(s, order=1)
        return [a - b for a, b in zip(before, self._curve_slope(path, s))]

    def _old_point(self, s: float, order: int = 0) -> list[float]:
        """The old path (``order`` 0) or its slope (1) at ``s``, extrapolated past its end."""
        assert self._old is not None
        old_path, old_cache = self._old
        end = float(old_path.newest)
        new_cache, self._cache = self._cache, old_cache
        try:
            if s <= end:
                return (
                    self._curve_point(old_path, s) if order == 0 else self._curve_slope(old_path, s)
                )
            d = s - end
            slope = self._curve_slope(old_path, end)
            bend = self._bend(old_path, end)
            if order == 1:
                return [g + b * d for g, b in zip(slope, bend)]
            at_end = self._curve_point(old_path, end)
            return [x + g * d + 0.5 * b * d * d for x, g, b in zip(at_end, slope, bend)]
        finally:
            self._cache = new_cache

    def _curve_point(self, path: DesiredPath, s: float) -> list[float]:
        """Position on the curve at ``s`` (the newest sample at and beyond ``s = k``)."""
        k = path.newest
        m = math.floor(s)
        if m >= k:
            return list(path.samples[k - path.offset])
        c0, c1, c2, c3, c4, c5 = self._cache.get(path, m)
        t = s - m
        return [
            a + t * (b + t * (c + t * (d + t * (e + t * f))))
            for a, b, c, d, e, f in zip(c0, c1, c2, c3, c4, c5)
        ]

    def _slope(self, path: DesiredPath, s: float) -> list[float]:
        """First derivative of the path at ``s`` [rad/sample] (from the left at ``s = k``)."""
        slope = self._curve_slope(path, s)
        join = self._join
        if join is not None and join[0] <= s < join[1]:
            length = join[1] - join[0]
            u = (s - join[0]) / length
            w = 1.0 - u * u * u * (10.0 + u * (-15.0 + 6.0 * u))
            dw = -30.0 * u * u * (u - 1.0) * (u - 1.0) / length
            gap = self._old_minus_new(path, s)
            gap_slope = self._old_minus_new_slope(path, s)
            return [g + w * e + dw * d for g, e, d in zip(slope, gap_slope, gap)]
        return slope

    def _curve_slope(self, path: DesiredPath, s: float) -> list[float]:
        """First derivative of the curve at ``s`` [rad/sample] (from the left at ``s = k``)."""
        k = path.newest
        if k == 0:
            return [0.0] * path.n_axes
        m = min(math.floor(s), k - 1)
        _, c1, c2, c3, c4, c5 = self._cache.get(path, m)
        t = s - m
        return [
            b + t * (2.0 * c + t * (3.0 * d + t * (4.0 * e + t * 5.0 * f)))
            for b, c, d, e, f in zip(c1, c2, c3, c4, c5)
        ]

    def _bend(self, path: DesiredPath, s: float) -> list[float]:
        """Second derivative of the curve at ``s`` [rad/sample^2]."""
        k = path.newest
        if k == 0:
            return [0.0] * path.n_axes
        m = min(math.floor(s), k - 1)
        _, _, c2, c3, c4, c5 = self._cache.get(path, m)
        t = s - m
        return [
            2.0 * c + t * (6.0 * d + t * (12.0 * e + t * 20.0 * f))
            for c, d, e, f in zip(c2, c3, c4, c5)
        ]

    # -- one step --------------------------------------------------------------------------

    def step(
        self,
        path: DesiredPath,
        q1: list[float],
        v1: list[float],
        a1: list[float],
        s_prev: float,
        limits: StepLimits,
    ) -> StepOutcome:
        """Choose ``s(k)`` by steps 2-5 of the module docstring."""
        k = path.newest
        if self._axis_stop:
            return self._axis_step(q1, v1, a1, s_prev, limits)
        if self._s_hist is None:
            # the command followed the desired samples until now: s(k-m) = k-m
            self._s_hist = [s_prev, s_prev - 1.0, s_prev - 2.0]
        s1, s2, s3 = self._s_hist
        sigma1 = s1 - s2
        alpha1 = sigma1 - (s2 - s3)
        s_top = float(k)
        self._steps += 1
        straight = False  # the received path from s1 on is one line (tested when needed)
        tested = False  # ... and tested this step
        onset = False  # the joint-space ramp runs this step only: its braking still builds up
        if self._steps == 1 and self._options.straight_tolerance >= 0.0:
            straight, tested = self._straight(path, s1), True
            self._straight_start = straight
            self._rest_start = straight and self._comes_to_rest(path, v1, limits)
            self._joint_ramp = straight and (
                not self._rest_start or self._stop_ends_before_rest(path, q1, v1, a1, limits)
            )
            onset = straight and not self._joint_ramp and self._onset_brakes_first(v1, a1, limits)
            onset = onset and self._stop_ends_before_rest(path, q1, v1, a1, limits, halt=True)
        elif self._straight_start and not self._joint_ramp and self._tuning.rest_stop_recheck:
            if self._stop_ends_before_rest(path, q1, v1, a1, limits):
                # the desired can no longer turn back before each axis' own stop ends
                straight, tested = self._straight(path, s1), True
                self._joint_ramp = straight
            elif self._onset_brakes_first(v1, a1, limits) and self._stop_ends_before_rest(
                path, q1, v1, a1, limits, halt=True
            ):
                straight, tested = self._straight(path, s1), True
                onset = straight
        ramp = self._joint_ramp or onset  # the joint-space ramp runs this step
        if self._revision is None:
            self._revision = path.revision
        elif path.revision != self._revision:
            self._start_join(path, s1, q1, limits)
        plan = self._plan if self._plan_revision == path.revision else None
        if plan is not None and self._steps % self._tuning.replan_every:
            # between attempts to improve it, follow the checked plan
            s, q = self._follow(path, plan, s1, q1)
            self._s_hist = [s, s1, s2]
            join = self._join
            on_path = not (join is not None and self._join_off_path and s < join[1])
            return StepOutcome(q, s, None, 1, True, on_path)

        # stage 2: capacities of this step, from the curve linearised at the zero-jerk continuation
        nat = sigma1 + alpha1
        s_lin = min(max(s1 + nat, s1), s_top)
        sigma_lin = s_lin - s1
        q_lin = self._point(path, s_lin)
        slope = self._slope(path, s_lin)
        shift = self._shift_range(slope, q_lin, q1, v1, a1, limits)
        if math.isfinite(shift.acc_lo):
            acc_s = max(sigma1 - (sigma_lin + shift.acc_lo), 0.0)  # deceleration, (13) in s
        else:
            acc_s = 1.0
        if math.isfinite(shift.jerk_lo):
            jerk_down = max(nat - (sigma_lin + shift.jerk_lo), 0.0)  # (14) in s
            jerk_up = max((sigma_lin + shift.jerk_hi) - nat, 0.0)
        else:
            jerk_down = jerk_up = 1.0

        # stage 4: the final approach of Section II-B on the scalar s
        # (on a path straight at the trigger, with no reserve for the unreceived path: its timing
        # cannot matter to the joint-space ramp below)
        reserve = 0.0 if ramp else self._options.beyond_reserve
        if ramp and not tested:
            straight = self._straight(path, s1)  # still straight ahead?
        jerk_final = self._final_jerk(
            path, jerk_up, sigma1, acc_s, s1, s_top, reserve, ramp and straight, limits
        )
        sigma_acc = sigma1 - acc_s
        line = False  # the exact line stop of stage 5 runs this step
        if limits.final_stop and acc_s > 0.0:
            # no upward capacity: plan with almost none, i.e. brake no harder than now
            jerk_final = max(jerk_final, 1e-12 * acc_s)
            s_ramp = sigma1 - reduced_acceleration_limit(sigma1, alpha1, acc_s, jerk_final)
            line = (
                (ramp or (self._tuning.line_stop_at_rest and self._straight_start))
                and self._tuning.line_share > 0.0
                and self._line_stop_fits(path, s1, q1, v1, a1, limits)
            )
            if line:
                # stage 5, the exact line stop: each axis' own final stop, (7)-(10), kappa of (8)
                share = self._line_jerk_share()
                # (with the whole jerk in (10): see eased_limits)
                reduced = eased_limits(
                    v1,
                    a1,
                    limits.acc_target,
                    [share * j for j in limits.jerk_target],
                    limits.jerk_target,
                )
                sigma_acc = self._joint_floor(
                    path, sigma_lin, slope, q_lin, s1, s_top, q1, v1, reduced,
                    self._tuning.line_newton_steps,
                )  # fmt: skip
            elif ramp:
                # and no axis braking harder than its own final stop, (7)-(10) in joint space
                if not straight:
                    self._bent_ahead = True  # a bend ahead: joint_final_share from now on
                if self._bent_ahead or self._rest_start:
                    share = self._tuning.joint_final_share
                else:
                    share = self._tuning.joint_straight_share  # on a line so far: all but rounding
                jerk_t = limits.jerk_target
                reduced = [  # (with the whole jerk in (10): see eased_limits)
                    eased_limit(v, a, acc, share * jerk, jerk)
                    for v, a, acc, jerk in zip(v1, a1, limits.acc_target, jerk_t)
                ]
                tuning = self._tuning
                newton = tuning.rest_newton_steps if self._rest_start else tuning.joint_newton_steps
                joint = self._joint_floor(
                    path, sigma_lin, slope, q_lin, s1, s_top, q1, v1, reduced, newton
                )
                sigma_acc = max(joint, s_ramp)
            else:
                sigma_acc = s_ramp
        sigma_jerk = nat - jerk_down
        if sigma_jerk >= sigma_acc:
            sigma, active = sigma_jerk, ActiveConstraint(shift.jerk_axis, _JERK)
        else:
            sigma, active = sigma_acc, ActiveConstraint(shift.acc_axis, _ACC)
        sigma = min(max(sigma, sigma_lin + shift.lo), sigma_lin + shift.hi)
        recoverable = self._tuning.recoverable and limits.final_stop
        if recoverable and sigma < sigma1 and not (line or ramp):
            # stage 3b: brake no harder than a state that can be held or eased off, on every
            # continuation that uses no more of the limits than the program (stated or seen);
            # its continuations end in the final approach (without it a stop could coast on)
            stated = self._options.program_share
            share = path.share if stated is None else max(stated, path.share)
            jerk_share = path.jerk_share if stated is None else max(stated, path.jerk_share)
            braking = recoverable_braking(
                self._bounds, self._cache, path, s1, sigma1, sigma1 - sigma,
                limits.acc_target, limits.jerk_target, share, jerk_share,
                self._options.viable_margin,
            )  # fmt: skip
            sigma = sigma1 - braking
        if line or ramp:
            # the line stop and the joint-space ramp run at the jerk limit: the range linearised
            # at s_lin would cut them short, so linearise it again where s is
            for _ in range(
                self._tuning.line_newton_steps if line else self._tuning.joint_range_newton_steps
            ):
                at = min(max(s1 + sigma, s1), s_top)
                shift_at = self._shift_range(
                    self._slope(path, at), self._point(path, at), q1, v1, a1, limits
                )
                sigma = min(max(sigma_acc, (at - s1) + shift_at.lo), (at - s1) + shift_at.hi)
        sigma = min(max(sigma, 0.0), s_top - s1)  # s never decreases and stays on known samples

        # stage 2: exact check, and the nearest feasible s if it fails
        s, q, feasible, iterations = self._settle(path, s1 + sigma, s1, q1, v1, a1, limits)
        if s != s1 and limits.final_stop and self._stops_here(path, s1, s2, q1, v1, a1, limits):
            s, q, feasible = s1, q1, True
            self._plan = None

        # stage 6: take a step only if a checked plan to standstill continues from it
        plan = self._plan if self._plan_revision == path.revision else None
        if line and feasible:
            # the line stop is checked each step and ends on received samples; a plan in s
            # would brake it less hard than each axis may
            self._plan = None
        elif plan is not None and not (feasible and s < plan[0]):
            s, q = self._follow(path, plan, s1, q1)
            feasible = True
        elif feasible and limits.final_stop and jerk_final > 0.0 and acc_s > 0.0:
            new_plan = None
            factors = self._tuning.plan_jerk_factors
            if plan is not None:
                factors = factors[self._tuning.plan_factors_skipped :]
            for factor in factors:  # the most aggressive first
                iterations += 1
                new_plan = self._braking_plan(
                    path, s, q, s1, s2, q1, v1, acc_s, factor * jerk_final, limits
                )
                if new_plan is not None or self._plan_left_path:
                    break  # a gentler plan would need even more of the path
            if new_plan is not None:
                self._plan, self._plan_revision = new_plan or None, path.revision
            elif plan is not None:  # no checked continuation from the candidate: keep the plan
                s, q = self._follow(path, plan, s1, q1)
        if (
            feasible
            and limits.final_stop
            and not line  # its next step is the line stop again, on received samples
            and self._plan is None
            and s != s1
            and self._join is None
            and not self._viable(path, s, q, s1, q1, v1, limits)
        ):
            # stage 7: no next step from it, on the path continued by its extrapolation: brake less
            s, q = self._rescue(path, s, q, s1, q1, v1, a1, limits)
        if (
            not feasible
            and limits.final_stop
            and can_keep_limits(a1, limits.acc_target, limits.jerk_target)
        ):
            # stage 8: no point of the path is within the limits: leave it rather than exceed one
            self._axis_stop = True
            self._plan = None
            return self._axis_step(q1, v1, a1, s1, limits)
        self._s_hist = [s, s1, s2]
        join = self._join
        on_path = not (join is not None and self._join_off_path and s < join[1])
        if s == s1 and sigma1 == 0.0:
            return StepOutcome(q, s, None, iterations, feasible, on_path)
        return StepOutcome(q, s, active, iterations, feasible, on_path)

    def _axis_step(
        self, q1: list[float], v1: list[float], a1: list[float], s1: float, limits: StepLimits
    ) -> StepOutcome:
        """A step of the per-axis stop of :mod:`pathstop.methods.axis_stop`, off the path."""
        velocities = axis_stop_velocities(v1, a1, limits.acc_target, limits.jerk_target)
        q = [x + v for x, v in zip(q1, velocities)]
        return StepOutcome(q, s1, None, 1, True, False)

    def before_revision(self, path: DesiredPath) -> None:
        """Keep the path as it is before a revision, to blend from it onto the corrected one."""
        if self._s_hist is None:
            return
        old = DesiredPath(path.n_axes)
        old.offset, old.samples = path.offset, list(path.samples)
        self._old = (old, SegmentCache())

    # -- pieces of a step ------------------------------------------------------------------

    def _start_join(
        self, path: DesiredPath, s1: float, q1: list[float], limits: StepLimits
    ) -> None:
        """After a revision, join the command smoothly onto the corrected curve.

        The path becomes ``w(s) old(s) + (1 - w(s)) new(s)``: the curve before the revision,
        blended into the corrected one with ``w`` falling from 1 to 0 (a smootherstep, flat at
        both ends) until the next sample but one -- or later, for a correction too large to
        reach that soon within the limits; the steps on such a longer join are reported as off
        the path. Blending whole curves keeps the kink that the corrected samples make with the
        older ones (in the backward derivatives) out of the first steps.
        """
        self._revision = path.revision
        self._plan = None
        self._line_end = None
        if self._s_hist is None:
            self._join = None
            return
        if self._old is None:
            self._join = None
            return
        # the size of the correction: old minus new at the command and at the received samples
        old_path = self._old[0]
        gap = [abs(x) for x in self._old_minus_new(path, s1)]
        for m in range(math.floor(s1) + 1, min(old_path.newest, path.newest) + 1):
            for i, (a, b) in enumerate(zip(old_path.sample(m), path.sample(m))):
                gap[i] = max(gap[i], abs(a - b))
        if not any(gap):
            self._join = None
            return
        # long enough that the join alone uses at most join_share of each axis' limits at the
        # current speed: over L samples the smootherstep's second and third derivatives reach
        # 5.78 / L^2 and 60 / L^3
        sigma = max(self._s_hist[0] - self._s_hist[1], 1e-3)
        nominal = float(math.floor(s1) + 2) - s1
        length = nominal
        for e, ab, jb in zip(gap, limits.acc_target, limits.jerk_target):
            share = self._options.join_share
            length = max(
                length,
                sigma * math.sqrt(5.78 * abs(e) / (share * ab)),
                sigma * (60.0 * abs(e) / (share * jb)) ** (1.0 / 3.0),
            )
        self._join = (s1, s1 + length)
        self._join_off_path = length > nominal

    @staticmethod
    def _shift_range(
        slope: list[float],
        q_at: list[float],
        q1: list[float],
        v1: list[float],
        a1: list[float],
        limits: StepLimits,
    ) -> _Range:
        """Shifts of ``s`` from the point ``q_at`` (slope ``slope``) that keep eqs. (20), (21).

        Each axis bounds ``v_c(k) = q_i(s) - q_ci(k-1)`` to ``v1 +- abar`` and
        ``v1 + a1 +- jbar`` (target limits); linearised, these bound the shift of ``s``.
        """
        out = _Range()
        acc_t, jerk_t = limits.acc_target, limits.jerk_target
        for i, g in enumerate(slope):
            x = q_at[i] - q1[i]
            v, w = v1[i], v1[i] + a1[i]
            if g == 0.0:
                if max(v - acc_t[i], w - jerk_t[i]) > x or min(v + acc_t[i], w + jerk_t[i]) < x:
                    out.blocked = True
                continue
            lo_a, hi_a = (v - acc_t[i] - x) / g, (v + acc_t[i] - x) / g
            lo_j, hi_j = (w - jerk_t[i] - x) / g, (w + jerk_t[i] - x) / g
            if g < 0.0:
                lo_a, hi_a, lo_j, hi_j = hi_a, lo_a, hi_j, lo_j
            if lo_a > out.acc_lo:
                out.acc_lo, out.acc_axis = lo_a, i
            if lo_j > out.jerk_lo:
                out.jerk_lo, out.jerk_axis = lo_j, i
            out.acc_hi = min(out.acc_hi, hi_a)
            out.jerk_hi = min(out.jerk_hi, hi_j)
        return out

    def _final_jerk(
        self,
        path: DesiredPath,
        jerk_up: float,
        sigma1: float,
        acc_s: float,
        s1: float,
        s_top: float,
        reserve: float,
        straight: bool,
        limits: StepLimits,
    ) -> float:
        """Jerk in ``s`` [samples/step^3] that the final ramp of (5)-(10) plans with.

        The smallest upward capacity of the last ``capacity_window`` steps (by default this
        step's alone; not used while the joint-space ramp runs on a path still ``straight``
        ahead), no more than each axis' jerk limit through its slope over the rest of the stop,
        times ``final_share``.
        Beyond the newest sample the path is unknown. A desired trajectory within the limits
        steepens its curve by at most ``|q''| d + jbar d^2 / 2`` over ``d`` samples while its
        jerk limit binds, and by at most ``A (d + 5/3)`` at the samples two or more on
        (``A (d + 7/3)`` at the next one) and ``A (d + 2.62)`` between them (its second
        differences are at most ``A``, the acceleration limit; the constants are the sums of
        the curve's weights on them); the smaller of the first and
        ``reserve`` times the second is used there (``beyond_reserve``, or 0 on a straight path).
        """
        self._capacities.append(jerk_up)
        del self._capacities[: -self._tuning.capacity_window]
        capacity = min(self._capacities)
        # on a path still straight ahead with the joint-space ramp (``straight``), each axis'
        # own final stop covers what the capacities guard against: the geometry alone bounds
        # the ramp in s
        jerk = math.inf if straight else capacity
        if jerk > 0.0 and acc_s > 0.0:
            jerk_t = limits.jerk_target
            # more than the rest of the stop needs (reach_margin times the length of a stop whose
            # deceleration peaks at acc_s or, where the jerk reaches no more, at sqrt(sigma1 J))
            peak = min(acc_s, math.sqrt(sigma1 * jerk))
            # (a path straight at the trigger may turn back along itself: there its own floor
            # and credit)
            if self._straight_start:
                floor, credit = (
                    self._tuning.straight_reach_floor,
                    self._tuning.straight_arrival_credit,
                )
            else:
                floor, credit = self._tuning.reach_floor, self._options.arrival_credit
            steps = sigma1 / peak + peak / jerk + floor if peak > 0 else 0.0
            reach = self._tuning.reach_margin * sigma1 * steps
            # samples that arrive while the robot gets there are known by then (a credit of
            # arrival_credit of the stop's steps)
            beyond = max(s1 + reach - s_top - credit * steps, 0.0)
            for fraction in self._tuning.geometry_fractions:
                slopes = self._slope(path, min(s1 + fraction * reach, s_top))
                if fraction == 1.0 and beyond > 0.0:
                    bends = self._bend(path, s_top)
                    acc_c = limits.acc_check
                    slopes = [
                        abs(g)
                        + min(
                            abs(b) * beyond + 0.5 * jerk_t[i] * beyond * beyond,
                            reserve * acc_c[i] * (beyond + 1.0),
                        )
                        for i, (g, b) in enumerate(zip(slopes, bends))
                    ]
                for i, g in enumerate(slopes):
                    if g != 0.0:
                        jerk = min(jerk, jerk_t[i] / abs(g))
        if jerk == math.inf:
            jerk = capacity  # no slope anywhere: nothing but the capacities to go by
        return jerk * self._options.final_share

    def _straight(self, path: DesiredPath, s1: float, last: int | None = None) -> bool:
        """True if the received curve from a few samples behind ``s1`` lies on one line.

        Every sample from ``floor(s1) - 3`` to sample ``last`` (the newest by default), and the
        slope and the bend of the curve there, are no farther from the line through the first
        and the last of those samples than ``straight_tolerance`` times its chord per sample, or
        than their rounding (``_ROUNDING`` times the largest joint value of the two).
        """
        k = path.newest if last is None else last
        first = max(math.floor(s1) - 3, path.offset)
        base = path.sample(first)
        chord = [b - a for a, b in zip(base, path.sample(k))]
        norm = math.sqrt(sum(x * x for x in chord))
        if norm == 0.0:
            return False
        unit = [x / norm for x in chord]
        tolerance = self._options.straight_tolerance * norm / (k - first)
        if tolerance >= 0.0:
            size = max(max(abs(x) for x in base), max(abs(x) for x in path.sample(k)))
            tolerance = max(tolerance, _ROUNDING * size)

        def rows() -> Iterator[list[float]]:
            for m in range(first + 1, k):
                yield [b - a for a, b in zip(base, path.sample(m))]
            yield self._slope(path, float(k))
            yield self._bend(path, float(k))

        for row in rows():
            if _along_across(row, unit)[1] > tolerance:
                return False
        return True

    def _stop_ends_before_rest(
        self, path: DesiredPath, q1: list[float], v1: list[float], a1: list[float],
        limits: StepLimits, halt: bool = False,
    ) -> bool:  # fmt: skip
        """True if every axis' own stop ends before the desired could turn back.

        Each moving axis stops on its own by (7)-(10) with ``joint_final_share`` of its jerk
        (``halt``: brakes with its whole jerk within its acceleration limit until its velocity
        is zero, the soonest it can halt). The desired cannot turn back before it has travelled
        the distance of ``_rooms_to_turn``; a stop that ends within ``rest_stop_share`` of that
        point stays on the line the desired travels, whatever it does later.
        """
        share = self._tuning.rest_stop_share
        rooms = self._rooms_to_turn(path, q1, v1, limits) if share > 0.0 else None
        if rooms is None:
            return False
        acc_t, jerk_t, most = limits.acc_target, limits.jerk_target, self._tuning.plan_max_steps
        for i, sign, room in rooms:
            speed, acc = abs(v1[i]), sign * a1[i]
            if halt:
                ours = least_distance_to_turn(speed, acc, jerk_t[i], most, acc_t[i])
            else:
                jerk = self._tuning.joint_final_share * jerk_t[i]
                ours = own_stop_distance(speed, acc, acc_t[i], jerk, most)
            if not ours <= share * room:
                return False
        return True

    def _rooms_to_turn(
        self, path: DesiredPath, q1: list[float], v1: list[float], limits: StepLimits
    ) -> list[tuple[int, float, float]] | None:
        """Each moving axis' distance, along its velocity, to where the desired could turn back.

        ``(axis, sign of its velocity, distance)``: from ``q1`` to the newest sample, plus the
        least distance the desired travels from there before its velocity changes sign (braking
        with its whole jerk and no acceleration limit, from its velocity and acceleration at the
        newest sample). The desired's jerk is taken as ``jerk_check * (jerk_check /
        jerk_target) * (1 + 1e-6)``: at least the limit itself, for any ``margin``, with the
        tolerance of a limit check. None if fewer than three samples are received or the
        desired no longer moves along some axis' velocity.
        """
        k = path.newest
        if k - 2 < path.offset:
            return None
        q_k, q_k1, q_k2 = path.sample(k), path.sample(k - 1), path.sample(k - 2)
        rooms = []
        for i, v in enumerate(v1):
            if v == 0.0:
                continue
            sign = 1.0 if v > 0.0 else -1.0
            v_d = sign * (q_k[i] - q_k1[i])
            a_d = v_d - sign * (q_k1[i] - q_k2[i])
            if v_d <= 0.0:
                return None
            jerk_c = limits.jerk_check[i]
            jerk_d = jerk_c * (jerk_c / limits.jerk_target[i]) * (1.0 + 1e-6)
            desired = least_distance_to_turn(v_d, a_d, jerk_d, self._tuning.plan_max_steps)
            rooms.append((i, sign, sign * (q_k[i] - q1[i]) + desired))
        return rooms

    def _onset_brakes_first(self, v1: list[float], a1: list[float], limits: StepLimits) -> bool:
        """True if no moving axis' own stop eases its deceleration this step.

        Each axis' own stop is (7)-(10) with ``joint_final_share`` of its jerk: it builds up its
        deceleration, or holds it at the limit, until its ramp-down.
        """
        if not self._tuning.rest_onset_ramp:
            return False
        for v, a, acc, jerk in zip(v1, a1, limits.acc_target, limits.jerk_target):
            if v == 0.0:
                continue
            along = a if v > 0.0 else -a
            decel = reduced_acceleration_limit(
                abs(v), along, acc, self._tuning.joint_final_share * jerk
            )
            if -decel > along:
                return False
        return True

    def _comes_to_rest(self, path: DesiredPath, v1: list[float], limits: StepLimits) -> bool:
        """True if the desired trajectory may turn back within the samples a stop passes.

        That is: slowing along its line as at the newest sample, it comes to rest within
        ``rest_margin`` times the samples that a per-axis stop would pass, or the curve's slope
        there no longer points along the command's velocity. Samples to rest: ``|g|^2 / -(g.b)``
        for the curve's slope ``g`` and bend ``b`` at the newest sample; a per-axis stop from
        ``v`` passes about half its steps in samples, with ``v / A + A / J`` steps where the
        acceleration limit is reached, else ``2 sqrt(v / J)``.
        """
        k = float(path.newest)
        slope, bend = self._slope(path, k), self._bend(path, k)
        if not sum(g * v for g, v in zip(slope, v1)) > 0.0:
            return True  # the curve has turned back by the newest sample
        along = sum(g * b for g, b in zip(slope, bend))
        if not along < 0.0:
            return False
        to_rest = sum(g * g for g in slope) / -along
        acc_t, jerk_t = limits.acc_target, limits.jerk_target
        steps = 0.0
        for v, acc, jerk in zip(v1, acc_t, jerk_t):
            v = abs(v)
            if v * jerk >= acc * acc:
                steps = max(steps, v / acc + acc / jerk)
            else:
                steps = max(steps, 2.0 * math.sqrt(v / jerk))
        return to_rest < self._tuning.rest_margin * 0.5 * steps

    def _joint_floor(
        self,
        path: DesiredPath,
        sigma_lin: float,
        slope: list[float],
        q_lin: list[float],
        s1: float,
        s_top: float,
        q1: list[float],
        v1: list[float],
        reduced: list[float],
        newton_steps: int,
    ) -> float:
        """Smallest advance of ``s`` that brakes no axis harder than its ``reduced`` limit.

        Linearised at ``s_lin = s1 + sigma_lin`` (slope ``slope``, point ``q_lin``), then again
        ``newton_steps`` times where the last linearisation put ``s``: far off where the curve's
        slope changes over the step.
        """
        floor = sigma_lin + self._joint_ramp_shift(slope, q_lin, q1, v1, reduced)
        for _ in range(newton_steps):
            at = min(max(s1 + floor, s1), s_top)
            floor = (at - s1) + self._joint_ramp_shift(
                self._slope(path, at), self._point(path, at), q1, v1, reduced
            )
        return floor

    def _line_stop_fits(
        self, path: DesiredPath, s1: float, q1: list[float], v1: list[float], a1: list[float],
        limits: StepLimits,
    ) -> bool:  # fmt: skip
        """True if the exact line stop may run: each axis' own final stop ends on a received line.

        Every axis, stopping on its own by eqs. (7)-(10) with ``line_share`` of its jerk limit
        from its velocity and acceleration, comes to rest before a received sample ``m``; the
        curve is straight (:meth:`_straight`) from ``floor(s1) - 3`` to sample
        ``m + line_samples_after``; the command's velocity and acceleration point along that
        line (within ``line_alignment``); and no axis is ahead of the profile of (7)-(10) (eq.
        (10) binding by more than 1e-6 of its jerk). Keeps ``m`` in ``_line_end`` if so (else
        ``None``): while the stop runs, it only comes closer.
        """
        end, self._line_end = self._line_end, None
        acc_t, jerk_t = limits.acc_target, limits.jerk_target
        # on the profile of (7)-(10): no axis' deceleration is more than its jerk over (9),
        # where (10) would hold it back (after an onset with the whole jerk, the ramp with
        # line_share of it would lag behind and need more than the limit at the end)
        share = self._line_jerk_share()
        jerks = [share * j for j in jerk_t]
        ratios = [abs(v) / j for v, j in zip(v1, jerks)]
        widest = ratios.index(max(ratios))
        kappa = final_stop_steps(v1[widest], jerks[widest])  # (7), (8)
        if kappa > 0:
            for v, a, acc, jerk in zip(v1, a1, acc_t, jerks):
                limit = abs(v) / (kappa + 1) + kappa / 2.0 * jerk  # (9)
                if 0.0 < limit <= acc and abs(a) - jerk > limit + 1e-6 * jerk:
                    return False
        k = path.newest
        after = self._tuning.line_samples_after
        first = math.floor(s1) + 1
        if first + after > k:
            return False
        if end is not None and end >= first:
            # the line stop ran last step and ends before that sample: it only comes closer
            return self._line_stays_straight(path, s1, q1, v1, a1, end)
        # the farthest a sample that may end the stop lies along each axis' velocity: a
        # simulation beyond it cannot fit (it is given up a relative 1e-12 past it)
        signs = [1.0 if v > 0.0 else -1.0 for v in v1]
        room = [-math.inf] * len(v1)
        for m in range(first, k + 1 - after):
            sample = path.samples[m - path.offset]
            room = [max(r, sign * (x - y)) for r, sign, x, y in zip(room, signs, sample, q1)]
        travel = [0.0] * len(v1)  # each axis' distance to rest, with the sign of its velocity
        for i, v in enumerate(v1):
            if v == 0.0:
                continue
            sign = signs[i]
            most = room[i] * (1.0 + 1e-12)
            jerk = jerks[i]
            speed, acc, distance = abs(v), sign * a1[i], 0.0
            for _ in range(self._tuning.plan_max_steps):
                decel = reduced_acceleration_limit(speed, acc, acc_t[i], jerk)  # (7)-(10)
                speed_next = max(speed + max(-decel, acc - jerk), 0.0)  # (13), (14)
                acc, speed = speed_next - speed, speed_next
                distance += speed
                if speed == 0.0:
                    break
                if distance * (1.0 + 1e-9) > most:
                    return False
            else:
                return False
            travel[i] = sign * distance * (1.0 + 1e-9)
        # the first received sample beyond every axis' rest (with line_samples_after more): the
        # curve up to it is final, so once the line stop runs, it runs to the end
        m = first
        while True:
            if m + after > k:
                return False
            sample = path.samples[m - path.offset]
            if all((x - y) * d >= d * d for x, y, d in zip(sample, q1, travel) if d != 0.0):
                break
            m += 1
        return self._line_stays_straight(path, s1, q1, v1, a1, m)

    def _line_stays_straight(
        self, path: DesiredPath, s1: float, q1: list[float], v1: list[float], a1: list[float],
        m: int,
    ) -> bool:  # fmt: skip
        """The rest of :meth:`_line_stop_fits` for a stop that ends before sample ``m``."""
        last = m + self._tuning.line_samples_after
        if not self._straight(path, s1, last):
            return False
        chord = [b - a for a, b in zip(q1, path.samples[last - path.offset])]
        norm = math.sqrt(sum(x * x for x in chord))
        if norm == 0.0:
            return False
        unit = [x / norm for x in chord]
        for row in (v1, a1):
            along, across = _along_across(row, unit)
            if across > self._tuning.line_alignment * abs(along) + 1e-15:
                return False
        self._line_end = m
        return True

    @staticmethod
    def _joint_ramp_shift(
        slope: list[float],
        q_at: list[float],
        q1: list[float],
        v1: list[float],
        reduced: list[float],
    ) -> float:
        """Smallest shift of ``s`` from ``q_at`` that brakes no axis harder than ``reduced``.

        Each axis moving along the path (its velocity and its slope of one sign) may
        decelerate by at most its reduced limit of eqs. (7)-(10) (see the callers for the
        jerk it is computed with); linearised, as in :meth:`_shift_range`, that bounds the shift
        of ``s`` from below (``-inf``: no axis).
        """
        lowest = -math.inf
        for i, g in enumerate(slope):
            v = v1[i]
            if g == 0.0 or v == 0.0 or (g > 0.0) != (v > 0.0):
                continue
            x = q_at[i] - q1[i]
            r = reduced[i]
            bound = (v - r - x) / g if g > 0.0 else (v + r - x) / g
            lowest = max(lowest, bound)
        return lowest

    def _stops_here(
        self,
        path: DesiredPath,
        s1: float,
        s2: float,
        q1: list[float],
        v1: list[float],
        a1: list[float],
        limits: StepLimits,
    ) -> bool:
        """True if standstill in this step, and holding it, are within the limits."""
        acc_c, jerk_c = limits.acc_check, limits.jerk_check
        for v, a, ac, jc in zip(v1, a1, acc_c, jerk_c):
            if abs(v) > ac or abs(v + a) > jc:  # v_c(k) = 0 gives a = -v1, j = -v1 - a1
                return False
        if self._violation(path, s1, s1, q1, v1, a1, limits)[0] > 0.0:
            return False
        return self._braking_plan(path, s1, q1, s1, s2, q1, v1, 1.0, 1.0, limits) == [s1]

    def _viable(
        self,
        path: DesiredPath,
        s: float,
        q: list[float],
        s1: float,
        q1: list[float],
        v1: list[float],
        limits: StepLimits,
    ) -> bool:
        """True if ``viable_depth`` steps after ``s`` pass the check on the path continued.

        The check of those steps keeps ``viable_margin`` of each limit free.

        Each next sample is predicted by the quadratic through the last three
        (:meth:`DesiredPath.predicted`, as for an ignored sample), one more for each step; each
        step is the nearest that passes the check (:meth:`_settle`) to the one that keeps the
        advance of ``s``. Then ``viable_cubic_depth`` steps must also pass on the path continued
        by the cubic through the last four. The segments to predicted samples are computed for
        this check only.
        """
        k = path.newest
        if k - 2 < path.offset:
            return True
        if self._options.viable_margin > 0.0:
            keep = 1.0 - self._options.viable_margin
            limits = StepLimits(
                [x * keep for x in limits.acc_target],
                [x * keep for x in limits.jerk_target],
                [x * keep for x in limits.acc_check],
                [x * keep for x in limits.jerk_check],
                limits.final_stop,
            )
        samples = path.samples
        for cubic, depth in (
            (False, max(self._options.viable_depth, 1)),
            (True, self._cubic_depth),
        ):
            if cubic and (depth < 1 or k - 3 < path.offset):
                break
            added = 0
            try:
                s_at, q_at, s_prev, q_prev, v_prev = s, q, s1, q1, v1
                for _ in range(depth):
                    samples.append(path.predicted(cubic))
                    added += 1
                    v = [x - y for x, y in zip(q_at, q_prev)]
                    acc = [x - y for x, y in zip(v, v_prev)]
                    s_next, q_next, feasible, _ = self._settle(
                        path, s_at + (s_at - s_prev), s_at, q_at, v, acc, limits
                    )
                    if not feasible:
                        return False
                    s_prev, q_prev, v_prev, s_at, q_at = s_at, q_at, v, s_next, q_next
            finally:
                for j in range(added):
                    samples.pop()
                    self._cache.forget(k + j)
        return True

    def _rescue(
        self,
        path: DesiredPath,
        s: float,
        q: list[float],
        s1: float,
        q1: list[float],
        v1: list[float],
        a1: list[float],
        limits: StepLimits,
    ) -> tuple[float, list[float]]:
        """A step braking less than ``s`` that passes the check and :meth:`_viable`.

        The first of ``rescue_points`` between ``s`` and twice its advance, then of the shares
        ``2**-j`` of that interval (``rescue_halvings``); ``s`` if none does.
        """
        s_hi = min(float(path.newest), s1 + 2.0 * (s - s1))
        n = self._tuning.rescue_points
        tries = [s + (s_hi - s) * j / n for j in range(1, n + 1)]
        if n > 0:  # then ever closer to s, for a corridor narrower than the points' spacing
            halvings = range((n - 1).bit_length(), self._tuning.rescue_halvings + 1)
            tries += [s + (s_hi - s) * 2.0**-j for j in halvings]
        for s_try in tries:
            g, q_try = self._violation(path, s_try, s1, q1, v1, a1, limits)
            if g <= 0.0 and self._viable(path, s_try, q_try, s1, q1, v1, limits):
                return s_try, list(q_try)
        return s, q

    def _follow(
        self, path: DesiredPath, plan: list[float], s1: float, q1: list[float]
    ) -> tuple[float, list[float]]:
        """Take the next step of the checked plan."""
        s = plan[0]
        self._plan = plan[1:] or None
        return s, (q1 if s == s1 else self._point(path, s))

    def _violation(
        self,
        path: DesiredPath,
        s: float,
        s1: float,
        q1: list[float],
        v1: list[float],
        a1: list[float],
        limits: StepLimits,
    ) -> tuple[float, list[float]]:
        """Largest excess over a check limit at ``s``, in units of that limit (<= 0: feasible)."""
        q = q1 if s == s1 else self._point(path, s)
        worst = -math.inf
        acc_c, jerk_c = limits.acc_check, limits.jerk_check
        for i, qi in enumerate(q):
            acc = (qi - q1[i]) - v1[i]
            worst = max(worst, abs(acc) / acc_c[i] - 1.0, abs(acc - a1[i]) / jerk_c[i] - 1.0)
        return worst, q

    def _braking_plan(
        self,
        path: DesiredPath,
        s0: float,
        q0: list[float],
        s1: float,
        s2: float,
        q1: list[float],
        v1: list[float],
        acc_s: float,
        jerk_s: float,
        limits: StepLimits,
    ) -> list[float] | None:
        """Path parameters of a scalar final stop after step ``s0``, each step checked exactly.

        The stop is the one-axis final stop of Section II-B in ``s`` with constant limits
        ``acc_s`` and ``jerk_s``, from the state ``s(k) = s0``, ``s(k-1) = s1``, ``s(k-2) = s2``.
        Its last step takes exactly ``jerk_s`` in exact arithmetic and, in floats, often a
        rounding more; a step may take up to ``jerk_s / final_share`` before the plan is given up
        (the exact check of every step decides).
        Returns the ``s`` of the steps after this one up to standstill, or ``None`` if a step
        leaves the received path or exceeds a check limit (``_plan_left_path`` tells the first,
        if no earlier step of the plan failed the check). The checks use the arithmetic of a
        later step exactly, so following the plan passes them.
        """
        # the scalar stop first: cheap, and most plans early in a stop leave the received path.
        # Before it, a lower bound on its length in closed form: the deceleration grows by at
        # most jerk_s per step, so sigma_i >= sigma - i decel - jerk_s i (i + 1) / 2
        self._plan_left_path = False
        s_top = float(path.newest)
        sigma, decel = s0 - s1, max((s1 - s2) - (s0 - s1), 0.0)
        if sigma > 0.0 and jerk_s > 0.0:
            half = 0.5 * jerk_s
            root = math.sqrt((decel + half) ** 2 + 4.0 * half * sigma)
            steps = (root - (decel + half)) / jerk_s
            n = int(steps)  # steps while the bound stays positive
            shortest = n * sigma - decel * n * (n + 1) / 2.0 - half * n * (n + 1) * (n + 2) / 3.0
            if s0 + shortest > s_top:
                self._plan_left_path = True
                return None
            # where the deceleration reaches its cap max(acc_s, decel) within those steps, the
            # same bound with the cap, summed step by step, is tighter
            cap = max(acc_s, decel)
            if decel + steps * jerk_s > cap:
                lo, d, dist = sigma, decel, 0.0
                for _ in range(self._tuning.plan_max_steps):  # no longer than the stop itself
                    d = min(d + jerk_s, cap)
                    lo -= d
                    if lo <= 0.0:
                        break
                    dist += lo
                    if s0 + dist > s_top:
                        self._plan_left_path = True
                        return None
        plan: list[float] = []
        sa, sb, sc = s0, s1, s2
        # a step may take up to the whole jerk of which the ramp plans final_share (the stop of
        # (7)-(10) ends with a step of exactly its jerk, in floats often a rounding more); the
        # exact check decides
        jerk_most = jerk_s / self._options.final_share
        # each step is checked on the curve as soon as it is planned, with the arithmetic of
        # the later steps: most plans that fail do so at their first steps, and the scalar stop
        # after them need not be simulated
        acc_c, jerk_c = limits.acc_check, limits.jerk_check
        qa = q0
        va = [x - y for x, y in zip(q0, q1)]
        aa = [x - y for x, y in zip(va, v1)]
        for _ in range(self._tuning.plan_max_steps):
            sigma = sa - sb
            alpha = sigma - (sb - sc)
            if sigma == 0.0 and alpha == 0.0:
                return plan
            acc_plan = reduced_acceleration_limit(sigma, alpha, acc_s, jerk_s)  # (7)-(10)
            sigma_next = max(sigma - acc_plan, sigma + alpha - jerk_s, 0.0)  # (13), (14)
            sn = sa + sigma_next
            if sigma_next > sigma + alpha + jerk_most:
                return None
            if sn > s_top:
                self._plan_left_path = True
                return None
            qn = qa if sn == sa else self._point(path, sn)
            for i, x in enumerate(qn):
                acc = (x - qa[i]) - va[i]
                if abs(acc) > acc_c[i] or abs(acc - aa[i]) > jerk_c[i]:
                    return None
            vn = [x - y for x, y in zip(qn, qa)]
            aa = [x - y for x, y in zip(vn, va)]
            va, qa = vn, qn
            plan.append(sn)
            sc, sb, sa = sb, sa, sn
        return None

    def _settle(
        self,
        path: DesiredPath,
        s_plan: float,
        s1: float,
        q1: list[float],
        v1: list[float],
        a1: list[float],
        limits: StepLimits,
    ) -> tuple[float, list[float], bool, int]:
        """The planned ``s`` if it passes the check, else the nearest that does, else the least bad.

        Returns ``(s, q, feasible, iterations)``.
        """
        g, q = self._violation(path, s_plan, s1, q1, v1, a1, limits)
        if g <= 0.0:
            return s_plan, list(q), True, 1
        iterations = 1
        s_top = float(path.newest)
        best = (g, s_plan, q)
        # Newton steps: re-linearise at s and move to the nearest point of the feasible range,
        # nudged inward
        s = s_plan
        for _ in range(self._tuning.newton_steps):
            shift = self._shift_range(self._slope(path, s), q, q1, v1, a1, limits)
            if shift.blocked or shift.lo > shift.hi:
                break
            if shift.lo > 0.0:
                delta = shift.lo + 1e-3 * (shift.hi - shift.lo)
            elif shift.hi < 0.0:
                delta = shift.hi - 1e-3 * (shift.hi - shift.lo)
            else:
                delta = 0.0
            s = min(max(s + delta, s1), s_top)
            iterations += 1
            g, q = self._violation(path, s, s1, q1, v1, a1, limits)
            if g <= 0.0:
                return s, list(q), True, iterations
            if g < best[0]:
                best = (g, s, q)
        # a search on both sides of the plan, then bisection toward it; then, if wide_search,
        # over the whole range from s1 to the newest sample (where the desired slows down, the
        # only steps within the limits may be well ahead of a plan that brakes)
        span = max(2.0 * (s_plan - s1), 1e-6)
        spans = [(span, span)]
        if self._tuning.wide_search and s_plan + span < s_top:
            spans.append((s_top - s_plan, s_plan - s1))
        for up, down in spans:
            previous = {1.0: s_plan, -1.0: s_plan}
            for j in range(1, self._tuning.search_points + 1):
                for side in (1.0, -1.0):
                    s = s_plan + side * (up if side > 0 else down) * j / self._tuning.search_points
                    if s < s1 or s > s_top:
                        continue
                    iterations += 1
                    g, q = self._violation(path, s, s1, q1, v1, a1, limits)
                    if g < best[0]:
                        best = (g, s, q)
                    if g <= 0.0:
                        lo, hi, q_hi = previous[side], s, q
                        for _ in range(30):
                            mid = 0.5 * (lo + hi)
                            iterations += 1
                            g_mid, q_mid = self._violation(path, mid, s1, q1, v1, a1, limits)
                            if g_mid <= 0.0:
                                hi, q_hi = mid, q_mid
                            else:
                                lo = mid
                        return hi, list(q_hi), True, iterations
                    previous[side] = s
        _, s_best, q_best = best
        return s_best, list(q_best), False, iterations
