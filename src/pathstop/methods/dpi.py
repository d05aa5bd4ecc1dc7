"""Direct pose interpolation (DPI), paper Section II-A, eqs. (1)-(4)."""

from __future__ import annotations

import math

from pathstop.methods.base import BrakingMethod, StepLimits, StepOutcome, violates
from pathstop.path import DesiredPath
from pathstop.status import ActiveConstraint, ConstraintKind

__all__ = ["Dpi"]


class Dpi(BrakingMethod):
    """Scale the increment toward the next desired pose by one common factor ``alpha``.

    Exactly as printed: each axis bounds only the braking side of its constraint, with the sign
    of ``±abar`` (``±jbar``) chosen so that the numerator of (2) ((3)) is smallest in magnitude,
    each ``alpha_i`` truncated to ``[0, 1]``, and the axis skipped where ``q_di(k) = q_ci(k-1)``.
    The command lies on the straight line from ``q_c(k-1)`` to ``q_d(k)``, which cuts corners
    on curved paths (Section II-C). A step whose result exceeds a limit (the unbounded side) is
    reported as not feasible. DPI has no path parameter: ``s`` is ``nan``.
    """

    name = "dpi"
    uses_path_parameter = False

    def step(
        self,
        path: DesiredPath,
        q1: list[float],
        v1: list[float],
        a1: list[float],
        s_prev: float,
        limits: StepLimits,
    ) -> StepOutcome:
        """Compute the braking step by eqs. (1)-(4); see the class docstring."""
        q_d = path.samples[-1]  # q_d(k)
        alpha = 0.0
        active: ActiveConstraint | None = None
        for i, (qd, qc) in enumerate(zip(q_d, q1)):
            d = qd - qc
            if d == 0.0:
                continue
            v = v1[i]
            acc = limits.acc_target[i]
            if abs(v) > acc:
                alpha_a = min(max((v - math.copysign(acc, v)) / d, 0.0), 1.0)  # (2)
                if alpha_a > alpha:
                    alpha, active = alpha_a, ActiveConstraint(i, ConstraintKind.ACCELERATION)
            w = v + a1[i]
            jerk = limits.jerk_target[i]
            if abs(w) > jerk:
                alpha_j = min(max((w - math.copysign(jerk, w)) / d, 0.0), 1.0)  # (3)
                if alpha_j > alpha:
                    alpha, active = alpha_j, ActiveConstraint(i, ConstraintKind.JERK)  # (4)
        q = [qc + alpha * (qd - qc) for qd, qc in zip(q_d, q1)]  # (1)
        feasible = not violates(q, q1, v1, a1, limits)
        return StepOutcome(q, math.nan, active, 1, feasible)
