"""Arc-length interpolation (ALI) exactly as printed: paper Section III-A, eqs. (11)-(22), Fig. 3.

Between samples the path is straight (linear interpolation). The first piece of the path at
step ``k`` runs from the current command ``q_c(k-1)`` (at ``s(k-1)``) to the next sample
``q_d(floor(s(k-1)) + 1)`` (eqs. (15), (19)); the pieces after it join consecutive samples
(eqs. (16), (18)); the path ends at the newest sample ``q_d(k)``, ``s = k``.
"""

from __future__ import annotations

import math

from pathstop.methods.base import BrakingMethod, StepLimits, StepOutcome
from pathstop.path import DesiredPath
from pathstop.status import ActiveConstraint, ConstraintKind

__all__ = ["AliPaper"]

_ACC = ConstraintKind.ACCELERATION
_JERK = ConstraintKind.JERK


class AliPaper(BrakingMethod):
    """ALI as printed: the smallest ``s`` that satisfies every axis, by the iteration of Fig. 3.

    Each iteration checks the command at the current ``s`` against (20) and (21). For every
    violated constraint it takes the braking-side target of (13) or (14), with the sign of
    ``±abar`` (``±jbar``) opposite to ``v_ci(k-1)`` (``v_ci(k-1) + a_ci(k-1)``) as printed, or,
    where that is zero, toward the violated side. It finds the smallest ``s_*i >= s`` where axis
    ``i`` of the interpolated path reaches the target (eqs. (15)-(17), (22)) and moves ``s`` to
    the largest of these (12).

    Choices where the paper is silent, exposed in ``StepOutcome.feasible``:

    * when no ``s`` in ``[s, k]`` reaches a target, ``s_*i = k`` (the paper's "at the latest");
    * when an iteration cannot increase ``s`` although a constraint is still violated, or the
      iteration count reaches ``max_iterations``, ``s(k) = k``;
    * a step that ends at ``s = k`` with a violated constraint, i.e. the jump
      ``q_c(k) = q_d(k)``, is returned with ``feasible=False``.
    """

    name = "ali-paper"
    max_iterations = 64

    def step(
        self,
        path: DesiredPath,
        q1: list[float],
        v1: list[float],
        a1: list[float],
        s_prev: float,
        limits: StepLimits,
    ) -> StepOutcome:
        """Compute the braking step by the iteration of Fig. 3; see the class docstring."""
        samples, off = path.samples, path.offset
        k = path.newest
        m1 = math.floor(s_prev) + 1  # end of the first piece, floor(s(k-1)) + 1
        acc_t, jerk_t = limits.acc_target, limits.jerk_target
        acc_c, jerk_c = limits.acc_check, limits.jerk_check
        s = s_prev
        q = q1
        active: ActiveConstraint | None = None
        iterations = 0
        while True:
            iterations += 1
            s_next = s
            violated = False
            for i, (qi, qc) in enumerate(zip(q, q1)):
                acc = (qi - qc) - v1[i]
                jerk = acc - a1[i]
                if abs(acc) > acc_c[i]:  # (20)
                    violated = True
                    v = v1[i]
                    sign = math.copysign(1.0, v if v != 0.0 else acc)
                    target = qc + v - sign * acc_t[i]  # (13)
                    s_i = _smallest_s(i, target, s, s_prev, m1, q1, samples, off, k)
                    if s_i > s_next:
                        s_next, active = s_i, ActiveConstraint(i, _ACC)
                if abs(jerk) > jerk_c[i]:  # (21)
                    violated = True
                    w = v1[i] + a1[i]
                    sign = math.copysign(1.0, w if w != 0.0 else jerk)
                    target = qc + w - sign * jerk_t[i]  # (14)
                    s_i = _smallest_s(i, target, s, s_prev, m1, q1, samples, off, k)
                    if s_i > s_next:
                        s_next, active = s_i, ActiveConstraint(i, _JERK)
            if not violated:
                return StepOutcome(list(q), s, active, iterations, True)
            if s >= k:
                return StepOutcome(list(samples[k - off]), float(k), active, iterations, False)
            if s_next <= s or iterations >= self.max_iterations:
                s_next = float(k)
            s = s_next  # (12)
            q = _point(s, s_prev, m1, q1, samples, off, k)


def _point(
    s: float,
    s_prev: float,
    m1: int,
    q1: list[float],
    samples: list[list[float]],
    off: int,
    k: int,
) -> list[float]:
    """Interpolated position ``q_I(s)`` on the linear path of this step, eqs. (18), (19)."""
    if s <= m1:
        t = (s - s_prev) / (m1 - s_prev)
        return [qa + t * (qb - qa) for qa, qb in zip(q1, samples[m1 - off])]  # (19)
    m = math.floor(s)
    if m >= k:
        return list(samples[k - off])
    t = s - m
    qa_row, qb_row = samples[m - off], samples[m + 1 - off]
    return [qa + t * (qb - qa) for qa, qb in zip(qa_row, qb_row)]  # (18)


def _smallest_s(
    axis: int,
    target: float,
    s_low: float,
    s_prev: float,
    m1: int,
    q1: list[float],
    samples: list[list[float]],
    off: int,
    k: int,
) -> float:
    """Smallest ``s`` in ``[s_low, k]`` where axis ``axis`` of the path reaches ``target``.

    Tests the first piece by (15), then the segments ``floor(s) = m1, ..., k - 1`` by (16)
    under (17) and (22). Returns ``k`` when no piece reaches the target.
    """
    if s_low < m1:
        qa, qb = q1[axis], samples[m1 - off][axis]
        if qb != qa:
            s = s_prev + (target - qa) * (m1 - s_prev) / (qb - qa)  # (15)
            if s_low <= s < m1:  # (22)
                return s
        elif target == qa:
            return s_low
    m = max(m1, math.floor(s_low))
    while m < k:
        qa, qb = samples[m - off][axis], samples[m + 1 - off][axis]
        if qb != qa:
            s = m + (target - qa) / (qb - qa)  # (16)
            if m <= s < m + 1 and s >= s_low:  # (17), (22)
                return s
        elif target == qa:
            return max(float(m), s_low)
        m += 1
    return float(k)
