"""An independent lower bound on stop steps: a linear program per axis (scipy.optimize.linprog).

For one axis with history q(t-3), q(t-2), q(t-1), find the smallest K such that positions
q(t), ..., q(t+K) exist with |a| <= abar and |j| <= jbar at every step t..t+K+1 (backward
differences) and q(t+K) = q(t+K-1) = q(t+K-2) (standstill at t+K, docs/definitions.md).
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linprog


def axis_feasible(history: np.ndarray, abar: float, jbar: float, steps: int) -> bool:
    # HiGHS' tolerances are absolute (about 1e-7): work in units of abar, relative to q(t-1)
    scale = abar
    history = (np.asarray(history, dtype=float) - float(history[-1])) / scale
    abar, jbar = 1.0, jbar / scale
    q3, q2, q1 = (float(x) for x in history)
    n = steps + 1  # unknowns q(t..t+K)
    rows, lo_hi = [], []

    def pos(idx: int) -> tuple[np.ndarray, float]:
        # q(t + idx) as (coefficients over unknowns, constant)
        coeff = np.zeros(n)
        if idx >= 0:
            coeff[min(idx, n - 1)] = 1.0  # after standstill the position is held
            return coeff, 0.0
        return coeff, {-1: q1, -2: q2, -3: q3}[idx]

    def add(combo: list[tuple[float, int]], bound: float) -> None:
        coeff = np.zeros(n)
        const = 0.0
        for weight, idx in combo:
            c, k = pos(idx)
            coeff += weight * c
            const += weight * k
        rows.append(coeff)
        lo_hi.append((-bound - const, bound - const))

    for i in range(0, steps + 2):
        add([(1, i), (-2, i - 1), (1, i - 2)], abar)
        add([(1, i), (-3, i - 1), (3, i - 2), (-1, i - 3)], jbar)
    a_ub, b_ub = [], []
    for row, (lo, hi) in zip(rows, lo_hi):
        a_ub.append(row)
        b_ub.append(hi)
        a_ub.append(-row)
        b_ub.append(-lo)
    a_eq, b_eq = [], []
    if steps >= 2:
        for d in (1, 2):
            row = np.zeros(n)
            row[steps] = 1.0
            row[steps - d] -= 1.0
            a_eq.append(row)
            b_eq.append(0.0)
    else:
        # standstill within 0 or 1 steps involves the known history
        for d in (1, 2):
            coeff, const = pos(steps)
            other, oconst = pos(steps - d)
            a_eq.append(coeff - other)
            b_eq.append(oconst - const)
    res = linprog(
        np.zeros(n),
        A_ub=np.array(a_ub),
        b_ub=np.array(b_ub),
        A_eq=np.array(a_eq),
        b_eq=np.array(b_eq),
        bounds=[(None, None)] * n,
        method="highs",
    )
    return bool(res.status == 0)


def lp_stop_steps(history: np.ndarray, abar: float, jbar: float, max_steps: int = 2000) -> int:
    """Smallest K for which :func:`axis_feasible` holds (exponential then binary search)."""
    lo, hi = 0, 1
    while not axis_feasible(history, abar, jbar, hi):
        lo, hi = hi, hi * 2
        if hi > max_steps:
            raise RuntimeError("no stop found")
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if axis_feasible(history, abar, jbar, mid):
            hi = mid
        else:
            lo = mid
    return hi if not axis_feasible(history, abar, jbar, lo) else lo
